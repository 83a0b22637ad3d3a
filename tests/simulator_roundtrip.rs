#![allow(clippy::unwrap_used)]
//! The simulator's known truth recovered by the analysis: each of Q, N, B, K, R set alone, by the
//! five-term fit and (N, K) by the slope read-off; intervals cover the truth in most seeds; the
//! fit agrees with the plot.

use gyrolab::core::allan::{self, AllanCurve, AllanOptions, Estimator, TauGrid, edf};
use gyrolab::core::noise::fit::{self, FitWeights, TermEstimate, TermFit};
use gyrolab::core::simulate::{self, SimSpec};
use gyrolab::core::units::Terms;
use gyrolab::core::units::{Term, Unit};

fn curve(spec: &SimSpec) -> AllanCurve {
    let y = simulate::simulate(spec).unwrap().samples;
    allan::allan_deviation_owned(
        y,
        spec.rate_hz,
        spec.units,
        &AllanOptions {
            estimator: Estimator::Overlapping,
            grid: TauGrid::Octave,
            ..Default::default()
        },
    )
    .unwrap()
}

fn fit(spec: &SimSpec) -> TermFit {
    fit::fit_terms(&curve(spec), FitWeights::Edf).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

fn inside(e: &TermEstimate, v: f64) -> bool {
    e.lo.unwrap() <= v && v <= e.hi.unwrap()
}

/// (term, spec, tolerance of the fit). Durations are chosen so that the term's slope region is
/// well sampled; tolerances are about 4× the seed-to-seed standard deviation measured over 30
/// seeds (`examples/coverage.rs`: Q 0.15 %, N 0.2 %, B 0.7 %, K 0.8 %, R 0).
fn single_term_cases() -> Vec<(Term, SimSpec, f64)> {
    let base = SimSpec {
        rate_hz: 100.0,
        duration_s: 2000.0,
        units: Unit::DegPerS,
        ..Default::default()
    };
    let slow = SimSpec {
        rate_hz: 10.0,
        duration_s: 20_000.0,
        ..base.clone()
    };
    vec![
        (
            Term::Q,
            SimSpec {
                terms: base.terms.with(Term::Q, 1e-3),
                ..base.clone()
            },
            0.006,
        ),
        (
            Term::N,
            SimSpec {
                terms: base.terms.with(Term::N, 0.01),
                ..base.clone()
            },
            0.008,
        ),
        (
            Term::B,
            SimSpec {
                terms: slow.terms.with(Term::B, 0.005),
                ..slow.clone()
            },
            0.03,
        ),
        (
            Term::K,
            SimSpec {
                terms: slow.terms.with(Term::K, 1e-4),
                ..slow.clone()
            },
            0.03,
        ),
        (
            Term::R,
            SimSpec {
                terms: base.terms.with(Term::R, 1e-5),
                ..base.clone()
            },
            1e-6,
        ),
    ]
}

#[test]
fn each_term_alone_is_recovered_by_the_fit() {
    for (term, spec, tol) in single_term_cases() {
        let f = fit(&spec);
        let got = f.get(term).value.unwrap();
        let want = spec.terms[term];
        assert!(rel(got, want) < tol, "{term}: fitted {got}, truth {want}");
        assert_eq!(f.interval_method, fit::IntervalMethod::Jackknife);
    }
}

#[test]
fn each_term_alone_is_inside_its_interval_in_most_seeds() {
    let seeds = 30;
    for (term, spec, _) in single_term_cases() {
        let mut covered = 0;
        for seed in 0..seeds {
            let spec = SimSpec {
                seed,
                ..spec.clone()
            };
            covered += inside(fit(&spec).get(term), spec.terms[term]) as u64;
        }
        eprintln!("{term}: truth inside the 68 % interval in {covered}/{seeds} seeds");
        assert!(covered > seeds / 2, "{term}: covered {covered}/{seeds}");
    }
}

#[test]
fn slope_readoff_recovers_n_and_k() {
    let mut covered = 0;
    for seed in 0..10 {
        let spec = SimSpec {
            terms: Terms::default().with(Term::N, 0.01),
            seed,
            ..Default::default()
        };
        let s = fit::read_slopes(&curve(&spec));
        assert!(
            rel(s.terms[Term::N].value.unwrap(), 0.01) < 0.02,
            "{:?}",
            s.terms[Term::N].value
        );
        assert!(
            s.terms[Term::N].warnings.is_empty(),
            "{:?}",
            s.terms[Term::N].warnings
        );
        covered += inside(&s.terms[Term::N], 0.01) as u32;
    }
    assert!(covered > 5, "slope N covered {covered}/10");
    let spec = SimSpec {
        terms: Terms::default().with(Term::K, 1e-4),
        rate_hz: 10.0,
        duration_s: 20_000.0,
        ..Default::default()
    };
    let s = fit::read_slopes(&curve(&spec));
    assert!(
        rel(s.terms[Term::K].value.unwrap(), 1e-4) < 0.05,
        "{:?}",
        s.terms[Term::K].value
    );
    assert!(
        s.terms[Term::K].warnings.is_empty(),
        "{:?}",
        s.terms[Term::K].warnings
    );
}

#[test]
fn the_fit_agrees_with_the_plot() {
    let (mut in68, mut in95, mut total) = (0, 0, 0);
    for seed in 0..5 {
        let spec = SimSpec {
            terms: Terms::default()
                .with(Term::Q, 2e-4)
                .with(Term::N, 0.005)
                .with(Term::K, 1e-4),
            rate_hz: 50.0,
            duration_s: 6000.0,
            seed,
            ..Default::default()
        };
        let c = curve(&spec);
        let f = fit::fit_terms(&c, FitWeights::Edf).unwrap();
        // each term's line, read where the term is read, is the reported value
        for t in Term::ALL {
            let e = f.get(t);
            let v = e.value.unwrap();
            if v > 0.0 {
                let read = e.line(e.read_tau_s).unwrap() * t.read_factor();
                assert!(rel(read, v) < 1e-12, "{t}: line reads {read}, value {v}");
            }
        }
        // the sum of the fitted terms against each point's confidence band
        for p in &c.points {
            let model = f.model_adev(p.tau);
            let (lo95, hi95) = edf::chi2_interval(p.adev, p.edf.unwrap(), 0.95);
            in95 += (lo95 <= model && model <= hi95) as usize;
            in68 += (p.adev_lo.unwrap() <= model && model <= p.adev_hi.unwrap()) as usize;
            total += 1;
        }
    }
    eprintln!(
        "fitted model inside the 68 % band at {in68}/{total} points, the 95 % band at {in95}/{total}"
    );
    // the model holds exactly here, so about 68 % and 95 % are expected
    assert!(in68 * 100 >= total * 55, "68 %: {in68}/{total}");
    assert!(in95 * 100 >= total * 88, "95 %: {in95}/{total}");
}

#[test]
fn slope_readoff_warns_when_extrapolating() {
    // pure rate random walk: no −1/2 region anywhere, so N at τ = 1 s must carry a warning
    let spec = SimSpec {
        terms: Terms::default().with(Term::K, 1e-4),
        rate_hz: 10.0,
        duration_s: 5000.0,
        ..Default::default()
    };
    let s = fit::read_slopes(&curve(&spec));
    assert!(!s.terms[Term::N].warnings.is_empty());
}

#[test]
fn the_sample_spec_is_the_bundled_files_spec() {
    use gyrolab::core::simulate::truth::TruthFile;
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data");
    let t: TruthFile = serde_json::from_str(
        &std::fs::read_to_string(dir.join("static_100hz_2h.csv.gz.truth.json")).unwrap(),
    )
    .unwrap();
    let spec = gyrolab::core::simulate::sample_spec();
    assert_eq!(
        serde_json::to_value(&spec).unwrap(),
        serde_json::to_value(&t.spec).unwrap()
    );
    let made = gyrolab::core::simulate::simulate(&spec).unwrap().samples;
    let file =
        gyrolab::core::log::load(&dir.join("static_100hz_2h.csv.gz"), &Default::default()).unwrap();
    assert_eq!(
        made, file.samples,
        "the in-memory sample equals the file bit for bit"
    );
}

/// On N + K logs the fit keeps the terms the data hold and leaves the others out: without the
/// term selection the non-negative fit gave R and B a share on most seeds and K² came out 23 %
/// low on average over these 200 seeds (0.77 of the truth); with it, 0.87.
#[test]
fn terms_absent_from_the_data_take_no_share_of_k() {
    let (n, k) = (0.005, 1e-4);
    let seeds = 200;
    let (mut k2, mut others) = (0.0, [0usize; 5]);
    for seed in 0..seeds {
        let spec = SimSpec {
            rate_hz: 10.0,
            duration_s: 7200.0,
            units: Unit::DegPerS,
            terms: Terms::default().with(Term::N, n).with(Term::K, k),
            seed: 300 + seed,
            ..Default::default()
        };
        let f = fit(&spec);
        k2 += (f.terms[Term::K].value.unwrap() / k).powi(2);
        for (j, c) in f.coefficients.iter().enumerate() {
            others[j] += usize::from(*c > 0.0);
        }
    }
    let k2 = k2 / seeds as f64;
    eprintln!("mean K²/K²: {k2:.3}; terms kept on Q, N, B, K, R: {others:?} of {seeds}");
    assert!((0.8..1.2).contains(&k2), "mean K²/K² = {k2:.3}");
    // Q, B and R are absent from the simulated noise: each kept on at most a quarter of seeds
    for j in [0, 2, 4] {
        assert!(others[j] <= seeds as usize / 4, "{others:?}");
    }
    assert_eq!(others[1], seeds as usize);
}

/// A log whose Allan deviation has a bump at the first octave (σ(2τ₀) above σ(τ₀)), as a
/// sensor's internal filter or a vibration makes one: N (and K where `k` > 0) from the
/// simulator, plus white noise through a 4-tap moving average (`sine` false) or a sinusoid at
/// fs/8 (`sine` true). One hour at 100 Hz.
fn bumped_curve(seed: u64, k: f64, sine: bool) -> AllanCurve {
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.01).with(Term::K, k),
        rate_hz: 100.0,
        duration_s: 3600.0,
        seed,
        ..Default::default()
    };
    let mut y = simulate::simulate(&spec).unwrap().samples;
    if sine {
        let phase = seed as f64 * 0.7;
        for (i, v) in y.iter_mut().enumerate() {
            *v += 0.3 * (2.0 * std::f64::consts::PI * i as f64 / 8.0 + phase).sin();
        }
    } else {
        let mut rng = simulate::Rng::new(seed + 1000);
        let w: Vec<f64> = (0..y.len() + 3).map(|_| 0.5 * rng.normal()).collect();
        for (i, v) in y.iter_mut().enumerate() {
            *v += (w[i] + w[i + 1] + w[i + 2] + w[i + 3]) / 4.0;
        }
    }
    allan::allan_deviation_owned(
        y,
        100.0,
        Unit::DegPerS,
        &AllanOptions {
            estimator: Estimator::Overlapping,
            grid: TauGrid::Octave,
            ..Default::default()
        },
    )
    .unwrap()
}

/// IEEE 952 reads K on the rate-random-walk region, on the long-τ side of the minimum: a bump at
/// the first octave is never taken for it (the old rule, "the closest +1/2 slope anywhere",
/// read K there and extrapolated it to τ = 3 s). With K in the log the read-off finds it on the
/// long-τ side (within a factor 2 of the truth in at least 90 % of the seeds: a one-segment
/// read-off scatters); without, K is unresolved, with the curve's bound above 0, or a small
/// value from the long-τ scatter. 50 seeds each of the two bumps.
#[test]
fn a_bump_at_the_first_octave_is_never_read_as_k() {
    let k_true = 3e-3;
    let mut resolved_with_k = [0u32; 2];
    let mut within_2x = 0;
    for (si, sine) in [false, true].into_iter().enumerate() {
        for seed in 0..50 {
            for k in [0.0, k_true] {
                let c = bumped_curve(seed, k, sine);
                let p = &c.points;
                assert!(
                    p[1].adev > p[0].adev,
                    "seed {seed}: no bump ({} then {})",
                    p[0].adev,
                    p[1].adev
                );
                let s = fit::read_slopes(&c);
                let tau_min = s.tau_at_min_s.unwrap();
                let e = &s.terms[Term::K];
                match e.value {
                    Some(v) => {
                        let (a, _) = e.tau_range_s.unwrap();
                        // the bump is at 0.01…0.04 s, N's white noise rules to ~30 s
                        assert!(
                            a >= 1.0,
                            "seed {seed} sine {sine} K {k}: K = {v} read at τ = {a} s, on the short-τ side (the lowest point is at {tau_min} s)"
                        );
                        if k > 0.0 {
                            within_2x += (0.5..=2.0).contains(&(v / k)) as u32;
                            resolved_with_k[si] += 1;
                        } else {
                            // a K found in a log without one can only be the long-τ scatter
                            assert!(
                                v < 3e-4,
                                "seed {seed} sine {sine}: K = {v} without K in the log"
                            );
                        }
                    }
                    None => {
                        assert!(e.hi.is_some_and(|h| h > 0.0), "no bound: {e:?}");
                        assert!(
                            e.warnings
                                .iter()
                                .any(|w| w.kind == fit::CaveatKind::NoSlope),
                            "{:?}",
                            e.warnings
                        );
                    }
                }
            }
        }
    }
    let resolved: u32 = resolved_with_k.iter().sum();
    eprintln!(
        "K resolved on the long-τ side in {resolved_with_k:?} of 50 seeds (moving average, sine), within a factor 2 of the truth in {within_2x}/{resolved}"
    );
    // measured: [48, 49] resolved, 96/97 within a factor 2 (a one-segment read-off scatters
    // from 0.40 to 1.42 of the truth)
    assert!(
        resolved_with_k.iter().all(|&r| r >= 45),
        "{resolved_with_k:?}"
    );
    assert!(within_2x * 100 >= resolved * 90, "{within_2x}/{resolved}");
}
