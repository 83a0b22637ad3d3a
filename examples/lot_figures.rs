//! The lot's figures as PNG, to look at them: `cargo run --release --example lot_figures --
//! DIR OUT_DIR [SPEC.toml]` analyses every log in DIR as `gyrolab batch` does and writes each
//! figure of `core::figure::lot::lot_figures` to OUT_DIR/NAME.png.
use gyrolab::core::figure::{FigureFormat, lot::lot_figures, write_figure};
use gyrolab::core::log::{ChannelSel, LoadOptions};
use gyrolab::core::session::lot as batch;
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (dir, out) = match (args.first(), args.get(1)) {
        (Some(d), Some(o)) => (PathBuf::from(d), PathBuf::from(o)),
        _ => return Err("usage: lot_figures DIR OUT_DIR [SPEC.toml]".into()),
    };
    let spec = match args.get(2) {
        Some(p) => Some(
            gyrolab::core::noise::spec::Spec::parse(
                &std::fs::read_to_string(p).map_err(|e| e.to_string())?,
            )
            .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    let files = batch::expand(&[dir]).map_err(|e| e.to_string())?;
    let results = batch::run_batch(
        &files,
        &LoadOptions::default(),
        &ChannelSel::All,
        spec.as_ref(),
        gyrolab::core::noise::spec::From::default(),
        2,
        |_| {},
    );
    let stats = batch::lot_stats(&results);
    std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
    for f in lot_figures(&results, &stats, spec.as_ref()) {
        let p = out.join(format!("{}.png", f.name));
        write_figure(&f, FigureFormat::Png, &p).map_err(|e| e.to_string())?;
        println!("{}", p.display());
    }
    Ok(())
}
