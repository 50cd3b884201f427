//! Drawing shared by every picture and figure: the run's pictures and movie ([`crate::output`]),
//! the validation's figures ([`crate::validation`]) and the study's ([`crate::study::figures`]).
//! Labels are in the DejaVu Sans font of `assets/fonts/`, embedded once ([`font`]) and used through
//! plotters' `ab_glyph` backend, so no system font library is needed; [`canvas`] draws on a bitmap
//! or an SVG and encodes PNG; [`chart`] draws x–y charts, each caller in its own [`Look`].

pub mod canvas;
pub mod chart;
pub mod font;

pub use canvas::{bitmap, png_bytes, svg};
pub use chart::{
    Chart, Colours, GRID, Look, Ranges, Series, Style, Ticks, draw_legend, style_mesh,
};
pub use font::{draw_text, register_font};
