//! The embedded DejaVu Sans font, registered with plotters as `sans-serif`.

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::PlotError;

/// DejaVu Sans (see `assets/fonts/`), embedded so no system fonts are needed.
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Whether the font registration succeeded. A process-wide `OnceLock` on purpose: plotters keeps
/// its font table in a process-global registry, so registering is a once-per-process side effect
/// (not a cache of computed data, which would belong to the caller).
static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the embedded font once; every public drawing function calls
/// this before touching a backend.
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn font_registers_and_measures() {
        ensure_font().expect("font");
        let font = plotters::style::IntoFont::into_font(("sans-serif", 20.0));
        let (w, h) = font.box_size("Hello").expect("layout");
        assert!(w > 20 && h > 5, "{w}x{h}");
    }
}
