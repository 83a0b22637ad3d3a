#![allow(clippy::unwrap_used)]
//! What a packager ships: the icon (every PNG the render of the SVG, the window's the 256 px
//! one), the desktop entry, the licence files and the package's file list.

use gyrolab::core::figure::png::{ICON_256, ICON_SIZES, decode_rgba, svg_to_png};
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_icon_png_is_the_render_of_the_svg() {
    let dir = root().join("assets/icon");
    let svg = std::fs::read_to_string(dir.join("gyrolab.svg")).unwrap();
    for size in ICON_SIZES {
        let png = std::fs::read(dir.join(format!("gyrolab-{size}.png"))).unwrap();
        let (w, h, rgba) = decode_rgba(&png).unwrap();
        assert_eq!((w, h), (size, size));
        // not blank: the dark tile covers most of it, the curve is white
        let opaque = rgba.chunks(4).filter(|p| p[3] == 255).count();
        assert!(
            opaque > (size * size / 2) as usize,
            "{size}: {opaque} opaque"
        );
        assert!(
            rgba.chunks(4)
                .any(|p| p[0] > 240 && p[1] > 240 && p[2] > 240)
        );
        // the committed PNG is what `cargo run --example icon` renders now
        let fresh = svg_to_png(&svg, size as f32 / 256.0).unwrap();
        assert_eq!(
            decode_rgba(&fresh).unwrap().2,
            rgba,
            "{size}: rerun the icon example"
        );
    }
    // the window is given the 256 px icon
    let icon = gyrolab::gui::window_icon().unwrap();
    let (w, h, rgba) = decode_rgba(ICON_256).unwrap();
    assert_eq!((icon.width, icon.height), (256, 256));
    assert_eq!((w, h), (256, 256));
    assert_eq!(icon.rgba, rgba);
}

#[test]
fn the_desktop_entry_is_valid() {
    let p = root().join("assets/gyrolab.desktop");
    let text = std::fs::read_to_string(&p).unwrap();
    for key in [
        "Type=Application",
        "Exec=gyrolab gui %f",
        "Icon=gyrolab",
        "Categories=Science;Education;DataVisualization;",
        "MimeType=text/csv;",
    ] {
        assert!(text.contains(key), "{key}");
    }
    match Command::new("desktop-file-validate").arg(&p).output() {
        Ok(o) => {
            let msg = String::from_utf8_lossy(&o.stdout);
            assert!(o.status.success(), "{msg}");
            // hints are advice; errors and warnings are not allowed
            assert!(
                !msg.contains("error:") && !msg.contains("warning:"),
                "{msg}"
            );
        }
        Err(_) => eprintln!(
            "desktop-file-validate is not installed (Debian's desktop-file-utils): only the keys were checked"
        ),
    }
}

#[test]
fn the_package_holds_the_sources_and_licences_but_no_corpora() {
    let o = Command::new(env!("CARGO"))
        .args(["package", "--list", "--allow-dirty", "--offline"])
        .current_dir(root())
        .output()
        .unwrap();
    if !o.status.success() {
        // outside a checkout (a packaged copy) there is nothing to list
        eprintln!(
            "cargo package --list failed here: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        return;
    }
    let list = String::from_utf8(o.stdout).unwrap();
    let files: Vec<&str> = list.lines().collect();
    for must in [
        "LICENSE-MIT",
        "LICENSE-APACHE",
        "README.md",
        "Cargo.lock",
        "src/main.rs",
    ] {
        assert!(files.contains(&must), "{must} missing from the package");
    }
    for f in &files {
        assert!(
            !f.starts_with("fuzz/") && !f.starts_with("sample-data/") && !f.starts_with("target/"),
            "{f} should not be packaged"
        );
    }
    // no file over 1 MB
    for f in &files {
        if let Ok(m) = std::fs::metadata(root().join(f)) {
            assert!(m.len() < 1 << 20, "{f}: {} bytes", m.len());
        }
    }
}
