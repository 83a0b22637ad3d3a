//! The static-log guard's statistic on real logs: std(rate) / ADEV(τ₀) per channel
//! (`cargo run --release --example motion_probe -- FILE…`).
use gyrolab::core::log::{ChannelSel, load_channels};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for f in std::env::args().skip(1) {
        let series = load_channels(
            std::path::Path::new(&f),
            &Default::default(),
            &ChannelSel::All,
        )?;
        for s in series {
            let m = gyrolab::core::preprocess::motion::static_check(&s.samples);
            println!("{f} {}: {m:?}", s.column);
        }
    }
    Ok(())
}
