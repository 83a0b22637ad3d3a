//! K from OADEV and from ThêoH on simulated 2 h logs of N + K (10 Hz, N = 0.005 deg/√s): how
//! often each fit's 68 % interval holds the simulated K, its median K/K and mean K²/K², and
//! ThêoH's again with its jackknife replicates removed (the sandwich interval).
//! `cargo run --release --example theoh_coverage -- [K] [seeds]` (defaults 1e-4 and 100).
#![allow(clippy::unwrap_used)]
use gyrolab::core::allan::family::FamilyEstimator;
use gyrolab::core::allan::{AllanOptions, TauGrid, allan_deviation};
use gyrolab::core::noise::family::{deviation, family_terms};
use gyrolab::core::noise::fit::{FitWeights, TermEstimate, fit_terms};
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::Terms;
use gyrolab::core::units::{Term, Unit};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let k: f64 = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(1e-4);
    let seeds: u64 = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(100);
    let holds = |e: &TermEstimate| e.lo.zip(e.hi).is_some_and(|(l, h)| l <= k && k <= h);
    let k_of = |terms: &[TermEstimate]| terms.iter().find(|t| t.term == Term::K).unwrap().clone();
    // (label, K/K per seed, intervals holding K)
    let mut rows: Vec<(&str, Vec<f64>, usize)> = vec![
        ("OADEV fit (jackknife)", vec![], 0),
        ("ThêoH fit (jackknife)", vec![], 0),
        ("ThêoH fit (sandwich)", vec![], 0),
    ];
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
        let opts = AllanOptions {
            grid: TauGrid::Octave,
            ..Default::default()
        };
        let curve = allan_deviation(&y, 10.0, Unit::DegPerS, &opts).unwrap();
        let oadev = fit_terms(&curve, FitWeights::Edf).unwrap().terms[Term::K].clone();
        let ms: Vec<usize> = curve.points.iter().map(|p| p.m).collect();
        let mut d = deviation(&y, 10.0, Unit::DegPerS, FamilyEstimator::Theoh, &ms);
        let theoh = k_of(d.terms.as_ref().unwrap());
        for p in &mut d.points {
            p.jackknife.clear();
        }
        let sandwich = k_of(&family_terms(&d, Unit::DegPerS).unwrap().0);
        for (row, e) in rows.iter_mut().zip([oadev, theoh, sandwich]) {
            row.1.push(e.value.unwrap_or(0.0) / k);
            row.2 += usize::from(holds(&e));
        }
    }
    println!("K = {k:e} deg/s/√s, {seeds} seeds");
    for (label, mut r, held) in rows {
        let mean2 = r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64;
        r.sort_by(f64::total_cmp);
        println!(
            "{label}: interval holds K on {held}/{seeds}, median K/K {:.3}, mean K²/K² {mean2:.3}",
            r[r.len() / 2]
        );
    }
}
