//! The change detection of `gyrolab dynamic` on simulated 2 h, 100 Hz logs (N = 0.005 °/s/√Hz,
//! K = 2·10⁻⁵ °/s/√s; W = 600 s, S = 60 s): how often a stationary log gets a flag (N, B), and
//! how often, and how near 80 min, a log whose white noise doubles there gets its N flag.
//! `cargo run --release --example dynamic_false_alarms [SEEDS]` (default 200).
#![allow(clippy::unwrap_used)]
use gyrolab::core::log::Series;
use gyrolab::core::noise::dynamic::{DynamicOptions, dynamic_allan};
use gyrolab::core::units::Unit;

fn log(seed: u64, double: bool) -> Series {
    let (fs, n) = (100.0, 720_000);
    let mut rng = gyrolab::core::simulate::Rng::new(seed);
    let mut rw = 0.0;
    Series {
        samples: (0..n)
            .map(|i| {
                rw += 2e-5 * (1.0f64 / fs).sqrt() * rng.normal();
                let white = 0.005 * fs.sqrt() * rng.normal();
                white
                    * if double && i as f64 / fs >= 4800.0 {
                        2.0
                    } else {
                        1.0
                    }
                    + rw
            })
            .collect(),
        rate_hz: fs,
        units: Unit::DegPerS,
        source: "sim".into(),
        column: "x".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
        segments: Default::default(),
        clock: None,
    }
}

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(200);
    let opts = DynamicOptions {
        window_s: Some(600.0),
        step_s: Some(60.0),
        ..Default::default()
    };
    let (mut n_false, mut b_false, mut any_false) = (0, 0, 0);
    let (mut found, mut within, mut other) = (0, 0, 0);
    let mut onset_err: Vec<f64> = Vec::new();
    for seed in 0..seeds {
        let d = dynamic_allan(&log(5000 + seed, false), &opts).unwrap();
        let n = d.changes.iter().any(|c| c.term == "N");
        let b = d.changes.iter().any(|c| c.term == "B");
        n_false += usize::from(n);
        b_false += usize::from(b);
        any_false += usize::from(n || b);
        let d = dynamic_allan(&log(9000 + seed, true), &opts).unwrap();
        let nc: Vec<_> = d.changes.iter().filter(|c| c.term == "N").collect();
        if let Some(c) = nc.iter().find(|c| (c.from_s - 4800.0).abs() <= 1200.0) {
            found += 1;
            onset_err.push(c.from_s - 4800.0);
            within += usize::from((c.from_s - 4800.0).abs() <= 120.0);
        }
        // flags elsewhere: an N change away from the doubling, or a B change before it
        other += usize::from(
            nc.iter().any(|c| (c.from_s - 4800.0).abs() > 1200.0)
                || d.changes.iter().any(|c| c.term == "B" && c.to_s < 4200.0),
        );
    }
    onset_err.sort_by(f64::total_cmp);
    println!("stationary logs ({seeds} seeds): a flag in {any_false} (N {n_false}, B {b_false})");
    println!(
        "doubling at 80 min: N flagged in {found}/{seeds}, half made within ±2 windows (120 s) in {within}; flags elsewhere in {other}"
    );
    if !onset_err.is_empty() {
        println!(
            "  onset error: median {:+.0} s, range {:+.0} … {:+.0} s",
            onset_err[onset_err.len() / 2],
            onset_err[0],
            onset_err[onset_err.len() - 1]
        );
    }
}
