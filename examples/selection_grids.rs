//! The five-term fit's term selection on τ grids of different density: 100 simulated 2 h logs of
//! N + K (10 Hz, N = 0.005 deg/√s, K = 1e-4 deg/s/√s) on the octave, log:10 and log:50 grids;
//! mean K²/K², how often K's 68 % interval holds the truth, and how often each of Q, N, B, K, R
//! is kept. `cargo run --release --example selection_grids`
#![allow(clippy::unwrap_used)]
use gyrolab::core::allan::{AllanOptions, TauGrid, allan_deviation};
use gyrolab::core::noise::fit::{FitWeights, fit_terms};
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::Terms;
use gyrolab::core::units::{Term, Unit};
fn main() {
    let k = 1e-4;
    for grid in [TauGrid::Octave, TauGrid::Log(10), TauGrid::Log(50)] {
        let (mut k2, mut held, mut kept, mut npts) = (0.0, 0, [0usize; 5], 0);
        let seeds = 100;
        for seed in 0..seeds {
            let spec = SimSpec {
                rate_hz: 10.0,
                duration_s: 7200.0,
                units: Unit::DegPerS,
                terms: Terms::default().with(Term::N, 0.005).with(Term::K, k),
                seed: 300 + seed,
                ..Default::default()
            };
            let y = simulate(&spec).unwrap().samples;
            let c = allan_deviation(
                &y,
                10.0,
                Unit::DegPerS,
                &AllanOptions {
                    grid,
                    ..Default::default()
                },
            )
            .unwrap();
            npts = c.points.len();
            let f = fit_terms(&c, FitWeights::Edf).unwrap();
            let e = &f.terms[Term::K];
            k2 += (e.value.unwrap() / k).powi(2);
            held += usize::from(e.lo.zip(e.hi).is_some_and(|(l, h)| l <= k && k <= h));
            for j in 0..5 {
                kept[j] += usize::from(f.coefficients[j] > 0.0);
            }
        }
        println!(
            "{grid:?} ({npts} τ): mean K²/K² {:.3}, holds {held}/{seeds}, kept {kept:?}",
            k2 / seeds as f64
        );
    }
}
