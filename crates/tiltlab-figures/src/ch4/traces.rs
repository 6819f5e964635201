//! Traces of the Chapter 4 runs as data and pictures: the plotted quantities (pose, errors, wind),
//! trace tables for the CSVs, thinning and the plot panels.

use super::runs::Curve;
use tiltlab_plot::{LegendPosition, LinePlot, Series, VLine};
use tiltlab_sim::closed_loop::TraceSample;

/// A scalar read from a trace sample, with its CSV column suffix and axis label.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quantity {
    /// CSV column suffix ("x_m").
    pub column: &'static str,
    /// Axis label ("x [m]").
    pub axis: &'static str,
    /// The value of a sample.
    pub of: fn(&TraceSample) -> f64,
    /// The reference's value, if the quantity has one.
    pub reference: Option<fn(&TraceSample) -> f64>,
}

/// x, y, z, φ, θ, ψ (m, deg) with their references.
pub(crate) const POSE: [Quantity; 6] = [
    Quantity {
        column: "x_m",
        axis: "x [m]",
        of: |s| s.p.x,
        reference: Some(|s| s.p_r.x),
    },
    Quantity {
        column: "y_m",
        axis: "y [m]",
        of: |s| s.p.y,
        reference: Some(|s| s.p_r.y),
    },
    Quantity {
        column: "z_m",
        axis: "z [m]",
        of: |s| s.p.z,
        reference: Some(|s| s.p_r.z),
    },
    Quantity {
        column: "roll_deg",
        axis: "φ (roll) [deg]",
        of: |s| s.delta.x.to_degrees(),
        reference: Some(|s| s.delta_r.x.to_degrees()),
    },
    Quantity {
        column: "pitch_deg",
        axis: "θ (pitch) [deg]",
        of: |s| s.delta.y.to_degrees(),
        reference: Some(|s| s.delta_r.y.to_degrees()),
    },
    Quantity {
        column: "yaw_deg",
        axis: "ψ (yaw) [deg]",
        of: |s| s.delta.z.to_degrees(),
        reference: Some(|s| s.delta_r.z.to_degrees()),
    },
];

/// e_p (m) and e_a (deg).
pub(crate) const ERRORS: [Quantity; 2] = [
    Quantity {
        column: "e_p_m",
        axis: "e_p = ‖p − p_r‖ [m]",
        of: |s| s.e_p,
        reference: None,
    },
    Quantity {
        column: "e_a_deg",
        axis: "e_a = 2 arccos|q·q_r| [deg]",
        of: |s| s.e_a.to_degrees(),
        reference: None,
    },
];

/// Wind velocity at the vehicle (m/s, world frame).
pub(crate) const WIND: [Quantity; 3] = [
    Quantity {
        column: "wind_x_m_s",
        axis: "wind x [m/s]",
        of: |s| s.wind.x,
        reference: None,
    },
    Quantity {
        column: "wind_y_m_s",
        axis: "wind y [m/s]",
        of: |s| s.wind.y,
        reference: None,
    },
    Quantity {
        column: "wind_z_m_s",
        axis: "wind z [m/s]",
        of: |s| s.wind.z,
        reference: None,
    },
];

/// ψ − ψ_r wrapped to (−180°, 180°].
pub(crate) fn yaw_error_deg(s: &TraceSample) -> f64 {
    let e = (s.delta.z - s.delta_r.z).to_degrees();
    let w = (e + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 { 180.0 } else { w }
}

/// The curve with the longest trace (the reference is read from it).
pub(crate) fn longest(curves: &[Curve]) -> Option<&Curve> {
    curves.iter().max_by_key(|c| c.trace.len())
}

/// Time-series columns: `t_s`, the references of the quantities that have one (`ref_*`), then
/// every quantity of every curve (`<key>_<column>`). Samples are aligned by index (every run
/// samples at the same controller instants); a diverged run's cells after its divergence are
/// `NaN`.
pub(crate) fn trace_table(
    curves: &[Curve],
    quantities: &[Quantity],
) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header = vec!["t_s".to_string()];
    for q in quantities.iter().filter(|q| q.reference.is_some()) {
        header.push(format!("ref_{}", q.column));
    }
    for c in curves {
        for q in quantities {
            header.push(format!("{}_{}", c.key, q.column));
        }
    }
    let Some(base) = longest(curves) else {
        return (header, Vec::new());
    };
    let rows = base
        .trace
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let mut r = vec![b.t];
            for q in quantities {
                if let Some(f) = q.reference {
                    r.push(f(b));
                }
            }
            for c in curves {
                let s = c.trace.get(i);
                for q in quantities {
                    r.push(s.map_or(f64::NAN, |s| (q.of)(s)));
                }
            }
            r
        })
        .collect();
    (header, rows)
}

/// At most `max` points of `samples` (evenly thinned, last sample kept) as `(t, f(s))`.
pub(crate) fn thinned(
    samples: &[TraceSample],
    f: impl Fn(&TraceSample) -> f64,
    max: usize,
) -> Vec<(f64, f64)> {
    if samples.is_empty() {
        return Vec::new();
    }
    let step = samples.len().div_ceil(max.max(2)).max(1);
    let mut v: Vec<(f64, f64)> = samples.iter().step_by(step).map(|s| (s.t, f(s))).collect();
    if let Some(last) = samples.last()
        && v.last().map(|p| p.0) != Some(last.t)
    {
        v.push((last.t, f(last)));
    }
    v
}

/// Points per curve in the pictures (the CSV keeps every sample).
pub(crate) const PLOT_POINTS: usize = 1500;

/// A y range fitting `points`, ignoring a diverging curve's last second (the blow-up is then
/// clipped at the panel's edge instead of squashing every other curve).
fn y_range(
    curves: &[Curve],
    f: fn(&TraceSample) -> f64,
    reference: Option<&[(f64, f64)]>,
) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut add = |v: f64| {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    };
    for c in curves {
        let until = c.diverged_at().map_or(f64::INFINITY, |t| t - 1.0);
        for s in c.trace.iter().filter(|s| s.t <= until) {
            add(f(s));
        }
    }
    for &(_, v) in reference.unwrap_or(&[]) {
        add(v);
    }
    if lo > hi {
        return None;
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.06 * span
    } else {
        (0.1 * lo.abs()).max(0.05)
    };
    Some((lo - pad, hi + pad))
}

/// One panel: quantity `q` of every curve against t, the reference dashed on top, an unlabelled
/// dashed vertical line at every divergence (the legend entry gives its time), and a legend when
/// `legend` is not hidden.
pub(crate) fn panel(
    q: &Quantity,
    curves: &[Curve],
    legend: LegendPosition,
    title: &str,
) -> LinePlot {
    let mut series: Vec<Series> = curves
        .iter()
        .map(|c| {
            let label = match c.diverged_at() {
                Some(t) => format!("{} (diverges at {t:.2} s)", c.label),
                None => c.label.clone(),
            };
            Series::line(label, thinned(&c.trace, q.of, PLOT_POINTS)).with_color(c.color)
        })
        .collect();
    // The reference goes on top, so it stays visible where a curve tracks it exactly.
    let mut reference = None;
    if let (Some(f), Some(base)) = (q.reference, longest(curves)) {
        let pts = thinned(&base.trace, f, PLOT_POINTS);
        series.push(Series::reference("reference", pts.clone()));
        reference = Some(pts);
    }
    let vlines = curves
        .iter()
        .filter_map(|c| {
            c.diverged_at().map(|t| VLine {
                x: t,
                label: String::new(),
            })
        })
        .collect();
    LinePlot {
        title: title.to_string(),
        x_label: "t [s]".into(),
        y_label: q.axis.into(),
        series,
        vlines,
        y_range: y_range(curves, q.of, reference.as_deref()),
        legend,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_error_wraps() {
        let mut s = TraceSample {
            t: 0.0,
            p: Default::default(),
            p_r: Default::default(),
            delta: Default::default(),
            delta_r: Default::default(),
            e_p: 0.0,
            e_a: 0.0,
            u_n: 0.0,
            u_e: 0.0,
            wind: Default::default(),
        };
        s.delta.z = (350f64).to_radians();
        s.delta_r.z = (-5f64).to_radians();
        assert!((yaw_error_deg(&s) - (-5.0)).abs() < 1e-9);
    }
}
