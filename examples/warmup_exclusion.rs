//! What leaving out the warm-up `gyrolab dynamic` finds does to the noise terms: the issue's
//! 2 h, 100 Hz log (N = 0.005 °/s/√Hz, K = 2·10⁻⁵ °/s/√s, the bias 0.05·e^(−t/120 s) °/s), the
//! five-term fit and the slope read-off of the whole log, of the log with the suggested
//! exclusion, and of the same log without a warm-up.
//! `cargo run --release --example warmup_exclusion [SEEDS]` (default 20).
#![allow(clippy::unwrap_used)]
use gyrolab::core::log::Series;
use gyrolab::core::noise::dynamic::{DynamicOptions, dynamic_allan};
use gyrolab::core::noise::{AllanSettings, allan_report};
use gyrolab::core::units::Term;

mod common;

fn log(seed: u64, warm: f64) -> Series {
    common::issue_log(seed, false, warm)
}

fn terms(s: &Series) -> [Option<f64>; 4] {
    let r = allan_report(s, &AllanSettings::default()).unwrap();
    let fit = |t| {
        r.noise
            .fit
            .as_ref()
            .and_then(|f| f.get(t))
            .and_then(|e| e.value)
    };
    let slope = |t| r.noise.slopes.terms.get(t).and_then(|e| e.value);
    [fit(Term::B), fit(Term::K), slope(Term::B), slope(Term::K)]
}

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(20);
    let opts = DynamicOptions {
        window_s: Some(120.0),
        step_s: Some(30.0),
        warmup_window_s: Some(120.0),
        ..Default::default()
    };
    let mut rows: Vec<[[Option<f64>; 4]; 3]> = Vec::new();
    for seed in 0..seeds {
        let warm = log(17000 + seed, 1.0);
        let end = dynamic_allan(&warm, &opts).unwrap().warmup.map(|w| w.end_s);
        let mut cut = warm.clone();
        if let Some(e) = end {
            cut.exclude(&format!("0:{e}").parse().unwrap()).unwrap();
        }
        rows.push([terms(&warm), terms(&cut), terms(&log(17000 + seed, 0.0))]);
    }
    let names = ["B (fit)", "K (fit)", "B (read-off)", "K (read-off)"];
    println!("median over {seeds} seeds: whole log with warm-up | warm-up excluded | no warm-up");
    for (q, name) in names.iter().enumerate() {
        let med = |c: usize| {
            let mut v: Vec<f64> = rows.iter().filter_map(|r| r[c][q]).collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied()
        };
        let f = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v:.3e}"));
        println!(
            "  {name:13} {:>10} | {:>10} | {:>10}",
            f(med(0)),
            f(med(1)),
            f(med(2))
        );
    }
}
