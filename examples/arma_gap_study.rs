//! ARMA by AIC on a log with a gap: the kept-ranges likelihood against the gap-free log's fit and
//! against the bridged series (the ranges joined end to end, as before issue 32).
//! `cargo run --release --example arma_gap_study [SEEDS] [N]` (defaults 20, 20000 at 10 Hz).
//!
//! Each seed simulates ARMA(2,1) φ = (1.3, −0.4), θ = 0.5, σ² = 1 (AR roots 0.8 and 0.5, MA root −0.5: no factor cancels) and
//! removes 10 % of the cells two ways: one block (the 41st–50th percent), or 50 blocks spread
//! evenly. For each variant the ARMA grid p ≤ 3, q ≤ 2 is fitted; the gap-free log's ARMA(2,1)
//! standard errors come from the numerical Hessian of its exact log-likelihood. Printed: how
//! often the best AIC order is (2,1) and is the gap-free log's, and the coefficients' distance
//! from the gap-free log's in its standard errors (median over seeds of the largest of the three;
//! the share of seeds with all three within one SE).
#![allow(clippy::unwrap_used)]
use gyrolab::core::simulate::{self, ArmaSpec, SimSpec};
use gyrolab::core::timeseries::arma::{self, Order};

fn arma_series(n: usize, seed: u64) -> Vec<f64> {
    let spec = SimSpec {
        rate_hz: 10.0,
        duration_s: n as f64 / 10.0,
        arma: Some(ArmaSpec {
            ar: vec![1.3, -0.4],
            ma: vec![0.5],
            sigma2: 1.0,
        }),
        seed,
        ..Default::default()
    };
    simulate::simulate(&spec).unwrap().samples
}

/// Standard errors of (φ1, φ2, θ1) from the Hessian of −log L at the fit.
fn standard_errors(y: &[f64], c: &[f64]) -> Vec<f64> {
    let f = |u: &[f64]| -arma::loglik(y, &u[..2], &u[2..], false).unwrap().loglik;
    let h = 1e-4;
    let k = c.len();
    let mut hess = nalgebra::DMatrix::zeros(k, k);
    for i in 0..k {
        for j in 0..k {
            let at = |di: f64, dj: f64| {
                let mut u = c.to_vec();
                u[i] += di;
                u[j] += dj;
                f(&u)
            };
            hess[(i, j)] = (at(h, h) - at(h, -h) - at(-h, h) + at(-h, -h)) / (4.0 * h * h);
        }
    }
    let inv = hess.try_inverse().unwrap();
    (0..k).map(|i| inv[(i, i)].sqrt()).collect()
}

fn coefficients(g: &arma::ArmaGrid) -> Vec<f64> {
    let f = g.get(Order::new(2, 1)).unwrap();
    vec![f.ar[0], f.ar[1], f.ma[0]]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(20);
    let n: usize = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(20_000);
    let scenarios: [(&str, Vec<std::ops::Range<usize>>); 2] = [
        (
            "one block of 10 %",
            std::iter::once(4 * n / 10..5 * n / 10).collect(),
        ),
        (
            "50 blocks, 10 % in all",
            (0..50)
                .map(|b| {
                    let at = n / 50 * b + n / 100;
                    at..at + n / 500
                })
                .collect(),
        ),
    ];
    for (name, holes) in &scenarios {
        let (mut best, mut same) = ([0usize; 3], [0usize; 3]);
        let (mut dist, mut within) = ([Vec::new(), Vec::new()], [0usize; 2]);
        for seed in 0..seeds {
            let y = arma_series(n, 1000 + seed);
            let full = arma::arma_grid(&y, 0..=3, 0..=2).unwrap();
            let c0 = coefficients(&full);
            let se = standard_errors(&y, &c0);
            // the kept ranges and the bridged series
            let mut ranges: Vec<&[f64]> = Vec::new();
            let mut from = 0;
            for h in holes {
                ranges.push(&y[from..h.start]);
                from = h.end;
            }
            ranges.push(&y[from..]);
            let joined: Vec<f64> = ranges.concat();
            let kept = arma::arma_grid_ranges(&ranges, 0..=3, 0..=2, None).unwrap();
            let bridged = arma::arma_grid(&joined, 0..=3, 0..=2).unwrap();
            for (i, g) in [&full, &kept, &bridged].iter().enumerate() {
                best[i] += usize::from(g.best_aic == Order::new(2, 1));
                same[i] += usize::from(g.best_aic == full.best_aic);
            }
            for (i, g) in [&kept, &bridged].iter().enumerate() {
                let c = coefficients(g);
                let z = c
                    .iter()
                    .zip(&c0)
                    .zip(&se)
                    .map(|((a, b), s)| (a - b).abs() / s)
                    .fold(0.0f64, f64::max);
                dist[i].push(z);
                within[i] += usize::from(z < 1.0);
            }
            if seed == 0 {
                println!(
                    "{name}, seed 0: gap-free (2,1) {c0:.4?} ± {se:.4?}; kept {:.4?}; bridged {:.4?}",
                    coefficients(&kept),
                    coefficients(&bridged)
                );
            }
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        println!("{name} ({seeds} seeds, n = {n}):");
        for (i, label) in ["gap-free", "kept ranges", "bridged"].iter().enumerate() {
            print!(
                "  {label:12} best AIC (2,1) {:>3}/{seeds}, the gap-free log's order {:>3}/{seeds}",
                best[i], same[i]
            );
            if i > 0 {
                print!(
                    "; (2,1) coefficients: median max |Δ|/SE {:.3}, all within 1 SE {}/{seeds}",
                    median(&mut dist[i - 1]),
                    within[i - 1]
                );
            }
            println!();
        }
    }
}
