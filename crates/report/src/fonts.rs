//! The font the PNG and GIF figures draw their text with, carried in the crate.
//!
//! plotters draws text through its pure-Rust `ab_glyph` path, which looks fonts
//! up only in a table the program fills: no fontconfig, FreeType or system font
//! is needed, so the figures draw the same on a machine with only a Rust
//! toolchain. SVG figures write their text as text, but plotters still measures
//! it (captions, legends, label areas) with the registered font.

use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

use crate::plot::{DrawError, Drawn};

/// DejaVu Sans 2.37 (Bitstream Vera licence, `fonts/LICENSE-DejaVu.txt`).
static DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The family every figure asks for; plotters' own labels ask for it too.
const FAMILY: &str = "sans-serif";

/// Registers the carried font as [`FAMILY`], once per process, before anything
/// is drawn or measured. Bold or italic text falls back to it (plotters uses
/// the normal style when a style is missing).
///
/// # Errors
/// When the embedded font cannot be parsed, as the error of the drawing that
/// needed it (every later drawing gets the same error).
pub(crate) fn register() -> Drawn {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS)
                .map_err(|_| "the embedded DejaVu Sans font cannot be parsed".to_string())
        })
        .clone()
        .map_err(DrawError)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_embedded_font_registers() {
        super::register().unwrap();
        // A second call is a no-op.
        super::register().unwrap();
    }
}
