//! Where a drawing goes: an RGB bitmap (then PNG bytes) or an SVG document.

use image::RgbImage;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::register_font;

/// The picture `draw` makes on a `size` bitmap (pixels).
///
/// # Errors
/// `draw`'s message, or plotters' if the drawing cannot be finished.
pub fn bitmap(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
) -> Result<RgbImage, String> {
    register_font();
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(RgbImage::from_raw(size.0, size.1, buf).expect("a buffer of the bitmap's size"))
}

/// The SVG document `draw` makes on a `size` canvas (pixels).
///
/// # Errors
/// `draw`'s message, or plotters' if the drawing cannot be finished.
pub fn svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
) -> Result<String, String> {
    register_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// `img` encoded as an 8-bit RGB PNG.
///
/// # Errors
/// The encoder's message.
pub fn png_bytes(img: &RgbImage) -> Result<Vec<u8>, String> {
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(png)
}
