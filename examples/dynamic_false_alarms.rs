//! The change detection of `gyrolab dynamic` on simulated 2 h, 100 Hz logs (N = 0.005 °/s/√Hz,
//! K = 2·10⁻⁵ °/s/√s; W = 600 s, S = 60 s): how often a stationary log gets a flag (N, B), and
//! how often, and how near 80 min, a log whose white noise doubles there gets its N flag; and
//! how often the warm-up detector finds a warm-up on logs with and without one (W = 120 s).
//! `cargo run --release --example dynamic_false_alarms [SEEDS]` (default 200).
#![allow(clippy::unwrap_used)]
use gyrolab::core::log::Series;
use gyrolab::core::noise::dynamic::{DynamicOptions, dynamic_allan};

mod common;

fn log(seed: u64, double: bool) -> Series {
    common::issue_log(seed, double, 0.0)
}

fn log_with(seed: u64, double: bool, warm: f64) -> Series {
    common::issue_log(seed, double, warm)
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
    // the run test in each window: windows flagged of those tested, on the stationary logs
    let (mut rt_flagged, mut rt_tested) = (0usize, 0usize);
    let (mut found, mut within, mut other) = (0, 0, 0);
    let mut onset_err: Vec<f64> = Vec::new();
    for seed in 0..seeds {
        let d = dynamic_allan(&log(5000 + seed, false), &opts).unwrap();
        if let Some(r) = &d.run_tests {
            rt_flagged += r.flagged;
            rt_tested += r.tested;
        }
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
    // the warm-up (W = 120 s, S = 30 s): found on the warm-up logs within ±60 s of where it
    // settles (tests/dynamic.rs defines that moment), never on the stationary ones
    let wopts = DynamicOptions {
        window_s: Some(120.0),
        step_s: Some(30.0),
        warmup_window_s: Some(120.0),
        ..Default::default()
    };
    let (mut wu_false, mut wu_found, mut wu_within) = (0, 0, 0);
    let mut wu_err: Vec<f64> = Vec::new();
    for seed in 0..seeds {
        wu_false += usize::from(
            dynamic_allan(&log(13000 + seed, false), &wopts)
                .unwrap()
                .warmup
                .is_some(),
        );
        if let Some(w) = dynamic_allan(&log_with(17000 + seed, false, 1.0), &wopts)
            .unwrap()
            .warmup
        {
            wu_found += 1;
            let sigma = (0.005f64.powi(2) / 120.0 + 4e-10 * 120.0 / 3.0).sqrt();
            // the difference of the means either side of b: A e^(−b/τ)(τ/W)(e^(W/τ) − 1)(1 − e^(−W/τ))
            let gap = (1.0f64.exp() - 1.0) * (1.0 - (-1.0f64).exp());
            let settle = 120.0 * (0.05 * gap / (w.z * 2f64.sqrt() * sigma)).ln();
            wu_err.push(w.end_s - settle);
            wu_within += usize::from((w.end_s - settle).abs() <= 60.0);
        }
    }
    wu_err.sort_by(f64::total_cmp);
    println!(
        "warm-up (W 120 s, S 30 s): found on {wu_found}/{seeds} warm-up logs, within ±60 s of the settling in {wu_within}; on {wu_false}/{seeds} stationary logs"
    );
    if !wu_err.is_empty() {
        println!(
            "  end error: median {:+.0} s, range {:+.0} … {:+.0} s",
            wu_err[wu_err.len() / 2],
            wu_err[0],
            wu_err[wu_err.len() - 1]
        );
    }
    onset_err.sort_by(f64::total_cmp);
    println!("stationary logs ({seeds} seeds): a flag in {any_false} (N {n_false}, B {b_false})");
    println!(
        "  the run test in each window (20 segments, 5 % each): {rt_flagged} of {rt_tested} windows flagged ({:.1} %)",
        100.0 * rt_flagged as f64 / rt_tested.max(1) as f64
    );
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
