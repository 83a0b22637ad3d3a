//! What the example programs share (a module, not an example: cargo builds only `examples/*.rs`).
#![allow(dead_code)]
use gyrolab::core::log::Series;
use gyrolab::core::units::Unit;

/// Issue 33's simulated log: 2 h at 100 Hz, N = 0.005 °/s/√Hz and K = 2·10⁻⁵ °/s/√s; the white
/// noise doubles from 80 min on when `double`; a warm-up of the bias 0.05·e^(−t/120 s) °/s
/// scaled by `warm`.
pub fn issue_log(seed: u64, double: bool, warm: f64) -> Series {
    let (fs, n) = (100.0, 720_000);
    let mut rng = gyrolab::core::simulate::Rng::new(seed);
    let mut rw = 0.0;
    Series::from_samples(
        (0..n)
            .map(|i| {
                rw += 2e-5 * (1.0f64 / fs).sqrt() * rng.normal();
                let white = 0.005 * fs.sqrt() * rng.normal();
                let gain = if double && i as f64 / fs >= 4800.0 {
                    2.0
                } else {
                    1.0
                };
                white * gain + rw + warm * 0.05 * (-(i as f64 / fs) / 120.0).exp()
            })
            .collect(),
        fs,
        Unit::DegPerS,
        "sim",
    )
}
