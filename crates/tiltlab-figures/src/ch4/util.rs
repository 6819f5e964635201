//! Shared pieces of the Chapter 4 generators: the shipped scenario files, the architectures, one
//! recorded run as a curve, traces as CSV columns and as plot panels.

use rayon::prelude::*;
use tiltlab_scenario::{ControllerKind, Scenario};
use tiltlab_sim::closed_loop::{RunIndexes, TraceSample};
use tiltlab_sim::wind::{DragLaw, WindConfig};

use crate::FigureError;
use crate::plot::{LegendPosition, LinePlot, Series, VLine};
use crate::registry::fmt_f64;

/// A scenario file shipped in `scenarios/`, compiled in.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Source {
    /// Path relative to the repository root (for messages and notes).
    pub file: &'static str,
    /// The file's text.
    pub text: &'static str,
}

/// Scenario A (no wind, HC).
pub(crate) const SCENARIO_A: Source = Source {
    file: "scenarios/ch4-a.toml",
    text: include_str!("../../../../scenarios/ch4-a.toml"),
};
/// Scenario B (wind, HC; the drag law is whatever the file says).
pub(crate) const SCENARIO_B: Source = Source {
    file: "scenarios/ch4-b.toml",
    text: include_str!("../../../../scenarios/ch4-b.toml"),
};
/// Scenario B with quadratic drag (supplementary).
pub(crate) const SCENARIO_B_QUADRATIC: Source = Source {
    file: "scenarios/ch4-b-quadratic.toml",
    text: include_str!("../../../../scenarios/ch4-b-quadratic.toml"),
};
/// Scenario C (yaw ramps, HC).
pub(crate) const SCENARIO_C: Source = Source {
    file: "scenarios/ch4-c.toml",
    text: include_str!("../../../../scenarios/ch4-c.toml"),
};
/// FC-ideal on scenario A (no delay, no noise).
pub(crate) const SCENARIO_FC_IDEAL: Source = Source {
    file: "scenarios/ch4-fc-ideal.toml",
    text: include_str!("../../../../scenarios/ch4-fc-ideal.toml"),
};

/// Parses `src`; `controller` overrides the file's controller.
pub(crate) fn load(
    src: Source,
    controller: Option<ControllerKind>,
) -> Result<Scenario, FigureError> {
    let mut sc = Scenario::from_toml(src.text, src.file)?;
    if let Some(c) = controller {
        sc.controller.kind = c;
    }
    Ok(sc)
}

/// Short name of a controller kind.
pub(crate) fn controller_name(c: ControllerKind) -> &'static str {
    c.label()
}

/// The force law of a wind configuration, in words.
pub(crate) fn drag_description(w: &WindConfig) -> String {
    if !w.force_enabled {
        return "no aerodynamic force".into();
    }
    match w.drag {
        DragLaw::Quadratic { cd } => {
            format!("quadratic drag F = ½ρ C_d A ‖d_w‖ d_w with C_d = {cd}")
        }
        DragLaw::ThesisLinear => "the thesis's linear law F = ρ A d_w".into(),
        other => format!("{other:?}"),
    }
}

/// Stable short name of the drag law (for JSON facts).
pub(crate) fn drag_key(w: &WindConfig) -> String {
    if !w.force_enabled {
        return "none".into();
    }
    match w.drag {
        DragLaw::Quadratic { cd } => format!("quadratic(cd={cd})"),
        DragLaw::ThesisLinear => "thesis-linear".into(),
        other => format!("{other:?}"),
    }
}

/// How one architecture is labelled and coloured in the pictures.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Arch {
    /// Display name ("FC-ideal").
    pub name: &'static str,
    /// Column prefix in data files ("fc_ideal").
    pub key: &'static str,
    /// Palette index.
    pub color: usize,
}

/// FC without delay and noise.
pub(crate) const FC_IDEAL: Arch = Arch {
    name: "FC-ideal",
    key: "fc_ideal",
    color: 2,
};
/// FC.
pub(crate) const FC: Arch = Arch {
    name: "FC",
    key: "fc",
    color: 0,
};
/// HC.
pub(crate) const HC: Arch = Arch {
    name: "HC",
    key: "hc",
    color: 1,
};

/// One recorded run.
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    /// Legend label.
    pub label: String,
    /// Column prefix.
    pub key: String,
    /// Palette index.
    pub color: usize,
    /// Run index within the campaign.
    pub run: u64,
    /// Samples at every controller sample (100 Hz), up to the divergence.
    pub trace: Vec<TraceSample>,
    /// Divergence time (s) and reason.
    pub divergence: Option<(f64, String)>,
    /// Index means of the run (up to its divergence).
    pub indexes: RunIndexes,
}

impl Curve {
    /// Divergence time, if any.
    pub fn diverged_at(&self) -> Option<f64> {
        self.divergence.as_ref().map(|d| d.0)
    }
}

/// One job of [`run_curves`].
pub(crate) struct Job<'a> {
    /// The scenario.
    pub sc: &'a Scenario,
    /// Run index.
    pub run: u64,
    /// Label.
    pub label: String,
    /// Column prefix.
    pub key: String,
    /// Palette index.
    pub color: usize,
}

impl<'a> Job<'a> {
    /// Run `run` of `sc`, labelled as `arch`.
    pub fn new(sc: &'a Scenario, run: u64, arch: Arch) -> Self {
        Job {
            sc,
            run,
            label: arch.name.to_string(),
            key: arch.key.to_string(),
            color: arch.color,
        }
    }
}

/// Runs the jobs in parallel (each deterministic) and returns their curves in job order.
pub(crate) fn run_curves(jobs: &[Job<'_>]) -> Result<Vec<Curve>, FigureError> {
    jobs.par_iter()
        .map(|j| {
            let o = j.sc.run_one(j.run, true)?;
            Ok(Curve {
                label: j.label.clone(),
                key: j.key.clone(),
                color: j.color,
                run: j.run,
                trace: o.trace,
                divergence: o.divergence.map(|d| {
                    (
                        d.t,
                        format!(
                            "{} ({})",
                            tiltlab_scenario::records::reason_name(d.reason),
                            d.detail
                        ),
                    )
                }),
                indexes: o.indexes,
            })
        })
        .collect()
}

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

/// Formats a value with about three significant digits (scientific below 1e−3 and above 1e6).
pub(crate) fn sig3(v: f64) -> String {
    if !v.is_finite() {
        return fmt_f64(v);
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let dec = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.dec$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formatting() {
        assert_eq!(sig3(0.0), "0");
        assert_eq!(sig3(0.04213), "0.0421");
        assert_eq!(sig3(1.352), "1.35");
        assert_eq!(sig3(10994.6), "10995");
        assert_eq!(sig3(7.9e-5), "7.90e-5");
        assert_eq!(sig3(22.43), "22.4");
    }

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

    #[test]
    fn shipped_scenarios_parse() {
        for src in [
            SCENARIO_A,
            SCENARIO_B,
            SCENARIO_B_QUADRATIC,
            SCENARIO_C,
            SCENARIO_FC_IDEAL,
        ] {
            load(src, None).unwrap_or_else(|e| panic!("{}: {e}", src.file));
        }
    }
}
