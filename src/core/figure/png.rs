//! The PNG writer: the figure's SVG ([`super::svg::figure_svg`]) rasterised by resvg, with the
//! font egui ships (Ubuntu Light, from `epaint_default_fonts`) loaded from the binary and no
//! system fonts, so a PNG looks the same on every machine and in CI.

use super::model::Figure;
use super::svg::{FONT_FAMILY, Page, figure_svg};
use resvg::{tiny_skia, usvg};
use std::sync::Arc;

/// The sizes (px) of the application icon's PNGs, rendered from `assets/icon/gyrolab.svg`
/// (256 px) by `cargo run --example icon`.
pub const ICON_SIZES: [u32; 4] = [32, 64, 128, 256];

/// The application icon at 256 px, as the window is given it.
pub const ICON_256: &[u8] = include_bytes!("../../../assets/icon/gyrolab-256.png");

/// A PNG's pixels as straight (not premultiplied) RGBA rows: (width, height, bytes); None if the
/// bytes are not a PNG.
pub fn decode_rgba(png: &[u8]) -> Option<(u32, u32, Vec<u8>)> {
    let pix = tiny_skia::Pixmap::decode_png(png).ok()?;
    let rgba = pix
        .pixels()
        .iter()
        .flat_map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue(), c.alpha()]
        })
        .collect();
    Some((pix.width(), pix.height(), rgba))
}

/// Errors of the PNG writer.
#[derive(Debug, thiserror::Error)]
pub enum PngError {
    #[error("the figure's SVG did not parse: {0}")]
    Svg(String),
    #[error("a {0}×{1} px image cannot be allocated")]
    Size(u32, u32),
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

/// The figure as PNG bytes, `scale` × the page size in pixels (2 for slides and theses).
pub fn figure_png(fig: &Figure, page: Page, scale: f32) -> Result<Vec<u8>, PngError> {
    svg_to_png(&figure_svg(fig, page), scale)
}

/// Rasterises an SVG text made by [`figure_svg`].
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>, PngError> {
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(epaint_default_fonts::UBUNTU_LIGHT.to_vec());
    db.load_font_data(epaint_default_fonts::HACK_REGULAR.to_vec());
    let opt = usvg::Options {
        font_family: FONT_FAMILY.into(),
        fontdb: Arc::new(db),
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| PngError::Svg(e.to_string()))?;
    let size = tree.size();
    let (w, h) = (
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    );
    let mut pixmap = tiny_skia::Pixmap::new(w, h).ok_or(PngError::Size(w, h))?;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| PngError::Encode(e.to_string()))
}
