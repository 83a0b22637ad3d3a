//! Renders the icon `assets/icon/gyrolab.svg` to the PNG sizes the desktop entry and the window
//! use (32, 64, 128, 256 px), with the same resvg as the figure exports:
//! `cargo run --example icon`. `tests/packaging.rs` checks the PNGs are these renders.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/icon");
    let svg = std::fs::read_to_string(dir.join("gyrolab.svg"))?;
    for size in gyrolab::core::figure::png::ICON_SIZES {
        let png = gyrolab::core::figure::png::svg_to_png(&svg, size as f32 / 256.0)?;
        std::fs::write(dir.join(format!("gyrolab-{size}.png")), png)?;
        println!("wrote assets/icon/gyrolab-{size}.png");
    }
    Ok(())
}
