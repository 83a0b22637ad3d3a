//! Measures the five-term fit on simulated logs over 30 seeds: mean ratio to the truth, its
//! scatter, and how often the 68 % interval covers the truth. `cargo run --release --example coverage`
#![allow(clippy::unwrap_used)]
use gyrolab::core::allan::{self, AllanOptions};
use gyrolab::core::noise::fit;
use gyrolab::core::simulate::{self, SimSpec};
use gyrolab::core::units::Term;
use gyrolab::core::units::Terms;
fn main() {
    let base = SimSpec {
        rate_hz: 100.0,
        duration_s: 2000.0,
        ..Default::default()
    };
    let cases = vec![
        (
            Term::Q,
            SimSpec {
                terms: base.terms.with(Term::Q, 1e-3),
                ..base.clone()
            },
        ),
        (
            Term::N,
            SimSpec {
                terms: base.terms.with(Term::N, 0.01),
                ..base.clone()
            },
        ),
        (
            Term::B,
            SimSpec {
                terms: base.terms.with(Term::B, 0.005),
                rate_hz: 10.0,
                duration_s: 20000.0,
                ..base.clone()
            },
        ),
        (
            Term::K,
            SimSpec {
                terms: base.terms.with(Term::K, 1e-4),
                rate_hz: 10.0,
                duration_s: 20000.0,
                ..base.clone()
            },
        ),
        (
            Term::R,
            SimSpec {
                terms: base.terms.with(Term::R, 1e-5),
                ..base.clone()
            },
        ),
        (
            Term::N,
            SimSpec {
                terms: Terms::default().with(Term::N, 0.01).with(Term::K, 2e-4),
                rate_hz: 20.0,
                duration_s: 4000.0,
                ..Default::default()
            },
        ),
        (
            Term::K,
            SimSpec {
                terms: Terms::default().with(Term::N, 0.01).with(Term::K, 2e-4),
                rate_hz: 20.0,
                duration_s: 4000.0,
                ..Default::default()
            },
        ),
    ];
    for (t, spec) in cases {
        for w in [fit::FitWeights::Uniform, fit::FitWeights::Edf] {
            let (mut s, mut cover, mut ss) = (0.0, 0, 0.0);
            let seeds = 30;
            for seed in 0..seeds {
                let spec = SimSpec {
                    seed,
                    ..spec.clone()
                };
                let y = simulate::simulate(&spec).unwrap().samples;
                let c =
                    allan::allan_deviation(&y, spec.rate_hz, spec.units, &AllanOptions::default())
                        .unwrap();
                let f = fit::fit_terms(&c, w).unwrap();
                let e = f.get(t);
                let r = e.value.unwrap() / spec.terms[t];
                s += r;
                ss += r * r;
                cover += (e.lo.unwrap() <= spec.terms[t] && spec.terms[t] <= e.hi.unwrap()) as i32;
            }
            let m = s / seeds as f64;
            println!(
                "{t} weights={w:?}: mean ratio {m:.4} sd {:.4} cover {cover}/{seeds}",
                (ss / seeds as f64 - m * m).max(0.0).sqrt()
            );
        }
    }
}
