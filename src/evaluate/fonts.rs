//! The one typeface of every figure, embedded in the binary (DejaVu Sans, licence in
//! `assets/fonts/LICENSE-DejaVu.txt`) so PNG text renders identically on a machine without
//! system fonts. Registered with plotters under the family `sans-serif`, the name its SVG
//! output also uses, so SVG viewers pick their own sans-serif face.

use std::sync::OnceLock;

use plotters::style::FontStyle;

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name figures use.
pub const FAMILY: &str = "sans-serif";

/// Registers the embedded font once per process; an error only if the embedded bytes are not
/// a font (a broken build).
pub fn ensure_registered() -> Result<(), &'static str> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err("the embedded DejaVu Sans font could not be parsed")
    }
}
