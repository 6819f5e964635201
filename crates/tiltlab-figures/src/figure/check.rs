//! [`Check`]: one typed comparison against a number or statement printed in the thesis, built in
//! one place. A constructor states the rule ([`Tolerance`]) and computes `agrees` from the
//! numbers; the texts recorded in the manifest are the thesis's value as printed and ours.

/// How a [`Check`] decides whether our value agrees with the thesis's.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Tolerance {
    /// `|ours − thesis| ≤ tol`, in the quantity's unit.
    Absolute(f64),
    /// `|ours − thesis| ≤ rtol · |thesis|` (absolute when the thesis's value is 0).
    Relative(f64),
    /// `ours`, rounded to `decimals` places, equals the thesis's printed value.
    Printed {
        /// Decimal places the thesis prints (may be negative: −2 rounds to hundreds).
        decimals: i32,
    },
    /// The generator's own rule, stated in the check's `what` (or the spec's tolerance); the
    /// verdict is the generator's.
    Rule,
    /// No verdict: a qualitative comparison, explained in the notes.
    Qualitative,
}

/// One comparison against a number printed in the thesis.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What is compared (e.g. "V_FB at α = 42°").
    pub what: String,
    /// The thesis's value as printed.
    pub thesis: String,
    /// Our value.
    pub ours: String,
    /// The rule `agrees` was decided by.
    pub tolerance: Tolerance,
    /// Whether it agrees at the stated tolerance (`None`: qualitative, see notes).
    pub agrees: Option<bool>,
}

impl Check {
    fn with(
        what: impl Into<String>,
        thesis: impl Into<String>,
        ours: impl Into<String>,
        tolerance: Tolerance,
        agrees: Option<bool>,
    ) -> Self {
        Self {
            what: what.into(),
            thesis: thesis.into(),
            ours: ours.into(),
            tolerance,
            agrees,
        }
    }

    /// `|ours − thesis| ≤ tol`: agrees when both values are finite and within `tol`. The texts
    /// are [`Check::shown`] defaults: the thesis's value in shortest form, ours by [`sig3`].
    pub fn absolute(what: impl Into<String>, thesis: f64, ours: f64, tol: f64) -> Self {
        let agrees = (ours - thesis).abs() <= tol;
        Self::with(
            what,
            super::number::fmt_f64(thesis),
            sig3(ours),
            Tolerance::Absolute(tol),
            Some(agrees),
        )
    }

    /// `|ours − thesis| ≤ rtol · |thesis|` (absolute when `thesis` is 0): agrees when both
    /// values are finite and within the bound. Texts as [`Check::absolute`].
    pub fn relative(what: impl Into<String>, thesis: f64, ours: f64, rtol: f64) -> Self {
        let agrees = rel_diff(ours, thesis) <= rtol;
        Self::with(
            what,
            super::number::fmt_f64(thesis),
            sig3(ours),
            Tolerance::Relative(rtol),
            Some(agrees),
        )
    }

    /// `ours` rounded to `decimals` places equals the printed `thesis`. Texts as
    /// [`Check::absolute`].
    pub fn printed(what: impl Into<String>, thesis: f64, decimals: i32, ours: f64) -> Self {
        let agrees = rounds_to(ours, thesis, decimals);
        Self::with(
            what,
            super::number::fmt_f64(thesis),
            sig3(ours),
            Tolerance::Printed { decimals },
            Some(agrees),
        )
    }

    /// A comparison decided by the generator's own rule (`holds`), stated in `what`.
    pub fn rule(
        what: impl Into<String>,
        thesis: impl Into<String>,
        ours: impl Into<String>,
        holds: bool,
    ) -> Self {
        Self::with(what, thesis, ours, Tolerance::Rule, Some(holds))
    }

    /// A qualitative comparison: no verdict (`agrees` is `None`), see the notes.
    pub fn qualitative(
        what: impl Into<String>,
        thesis: impl Into<String>,
        ours: impl Into<String>,
    ) -> Self {
        Self::with(what, thesis, ours, Tolerance::Qualitative, None)
    }

    /// A rule check whose verdict may be missing (`None`: not decidable on this run, e.g. a
    /// column with no data); the texts say why.
    pub fn rule_or_none(
        what: impl Into<String>,
        thesis: impl Into<String>,
        ours: impl Into<String>,
        holds: Option<bool>,
    ) -> Self {
        let tolerance = if holds.is_some() {
            Tolerance::Rule
        } else {
            Tolerance::Qualitative
        };
        Self::with(what, thesis, ours, tolerance, holds)
    }

    /// Replaces the recorded texts (the thesis's value exactly as printed, e.g. "~55°", and ours
    /// with its context), keeping the rule and the verdict.
    #[must_use]
    pub fn shown(mut self, thesis: impl Into<String>, ours: impl Into<String>) -> Self {
        self.thesis = thesis.into();
        self.ours = ours.into();
        self
    }
}

/// Relative difference `|a − b| / |b|` (absolute when b = 0).
pub fn rel_diff(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        (a - b).abs()
    } else {
        ((a - b) / b).abs()
    }
}

/// Whether `value` rounded to `decimals` places equals `printed`.
pub fn rounds_to(value: f64, printed: f64, decimals: i32) -> bool {
    let s = 10_f64.powi(decimals);
    ((value * s).round() - (printed * s).round()).abs() < 0.5
}

/// Formats a value with about three significant digits (scientific below 1e−3 and above 1e6):
/// the one number format of the checks' texts.
pub fn sig3(v: f64) -> String {
    if !v.is_finite() {
        return super::number::fmt_f64(v);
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
    fn constructors_decide_agreement() {
        let c = Check::absolute("α", 55.0, 54.7, 0.5);
        assert_eq!(
            (c.agrees, c.thesis.as_str(), c.ours.as_str()),
            (Some(true), "55", "54.7")
        );
        assert_eq!(c.tolerance, Tolerance::Absolute(0.5));
        assert_eq!(Check::absolute("α", 55.0, 54.4, 0.5).agrees, Some(false));
        assert_eq!(
            Check::absolute("α", 55.0, f64::NAN, 0.5).agrees,
            Some(false)
        );
        assert_eq!(Check::relative("V", 100.0, 100.9, 0.01).agrees, Some(true));
        assert_eq!(Check::relative("V", 100.0, 98.9, 0.01).agrees, Some(false));
        assert_eq!(Check::relative("V", 0.0, 1e-3, 1e-2).agrees, Some(true));
        assert_eq!(Check::printed("α", 36.8, 1, 36.8249).agrees, Some(true));
        assert_eq!(Check::printed("α", 36.8, 1, 36.86).agrees, Some(false));
        let q = Check::qualitative("shape", "a bump", "a bump").shown("x", "y");
        assert_eq!(
            (q.agrees, q.thesis.as_str(), q.ours.as_str()),
            (None, "x", "y")
        );
        assert_eq!(
            Check::rule_or_none("w", "t", "o", None).tolerance,
            Tolerance::Qualitative
        );
    }
}
