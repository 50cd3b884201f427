//! The font of every label, and text drawn straight into a picture.

use std::sync::Once;

use image::RgbImage;
use plotters::prelude::*;

/// DejaVu Sans, the only font the pictures and figures use.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped DejaVu Sans as plotters' `sans-serif`; every drawing calls it first, and
/// only the first call does anything.
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A valid TrueType font (a test parses it), so this cannot fail at run time.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// `text` drawn into `img` with its top left at `(x, y)`, in DejaVu Sans of `size` pixels.
pub fn draw_text(img: &mut RgbImage, text: &str, (x, y): (i32, i32), size: f64) {
    register_font();
    let dims = img.dimensions();
    let root = BitMapBackend::with_buffer(img, dims).into_drawing_area();
    // The font is registered, so drawing cannot fail; a label is not worth an error either way.
    let _ = root.draw(&Text::new(
        text.to_string(),
        (x, y),
        ("sans-serif", size).into_font().color(&BLACK),
    ));
    let _ = root.present();
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_shipped_font_parses() {
        assert!(
            plotters::style::register_font(
                "test-sans",
                plotters::style::FontStyle::Normal,
                super::FONT
            )
            .is_ok()
        );
    }
}
