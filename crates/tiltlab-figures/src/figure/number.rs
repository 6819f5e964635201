//! How numbers are written into data files and comparisons: shortest round-trip
//! representation, `NaN`, `inf`, `-inf`.

/// Formats a float for data files: shortest round-trip repr, `NaN`, `inf`, `-inf`.
pub fn fmt_f64(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v}")
    }
}
