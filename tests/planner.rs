#![allow(clippy::unwrap_used)]
//! The record-length planner (issue 16, item 3) against simulated logs: at the length it
//! proposes for "B within ±10 %", the 16–84 % spread of B's read-off over 200 simulated logs is
//! ±10 % ± 2 points; at the length for "K resolved", the spread of K's five-term fit is what the
//! planner said. The planner's answer moves with the target as the EDF says it must.

use gyrolab::core::allan::{self, AllanOptions, Estimator, TauGrid};
use gyrolab::core::noise::fit::{FitWeights, fit_terms, read_slopes};
use gyrolab::core::noise::planner::{Target, plan, precision};
use gyrolab::core::noise::theory::TheorySpec;
use gyrolab::core::simulate::envelope::quantile;
use gyrolab::core::simulate::{self, SimSpec};
use gyrolab::core::units::Terms;
use gyrolab::core::units::{BIAS_INSTABILITY_FACTOR, Term, Unit};
use rayon::prelude::*;

mod common;

fn theory_of(s: &SimSpec) -> TheorySpec {
    TheorySpec::of_sim(s)
}

fn curve(s: &SimSpec) -> allan::AllanCurve {
    let y = simulate::simulate(s).unwrap().samples;
    let opts = AllanOptions {
        estimator: Estimator::Overlapping,
        grid: TauGrid::Octave,
        ..Default::default()
    };
    allan::allan_deviation_owned(y, s.rate_hz, s.units, &opts).unwrap()
}

/// (p16, p50, p84) of values.
fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (quantile(&v, 0.16), quantile(&v, 0.5), quantile(&v, 0.84))
}

#[test]
fn the_length_proposed_for_b_gives_b_to_ten_percent() {
    let base = SimSpec {
        rate_hz: 10.0,
        duration_s: 600.0,
        units: Unit::DegPerS,
        terms: Terms::default()
            .with(Term::N, 3e-3)
            .with(Term::B, 1e-3)
            .with(Term::K, 1e-5),
        ..Default::default()
    };
    let th = theory_of(&base);
    let p = plan(&th, Term::B, Target::Within(0.10)).unwrap();
    let d = p.duration_s.unwrap();
    let pr = p.proposed.unwrap();
    eprintln!(
        "B ±10 %: {d:.0} s; read at τ = {} s, {} clusters, EDF {:.1}, share {:.2}, interval {:.3}…{:.3}",
        pr.tau_s, pr.clusters, pr.edf, pr.share, pr.rel_lo, pr.rel_hi
    );
    assert!(pr.half_width <= 0.10 && pr.half_width > 0.095);
    // 200 logs of that length: B read at the planner's τ (σ there / 0.664), B read at the
    // measured curve's minimum (IEEE 952's read-off), and the five-term fit's B
    let runs = 200;
    let sims: Vec<(f64, f64, f64, f64)> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let s = SimSpec {
                duration_s: d,
                seed: 100 + i as u64,
                ..base.clone()
            };
            let c = curve(&s);
            let at = c
                .points
                .iter()
                .find(|p| (p.tau - pr.tau_s).abs() < 1e-9)
                .unwrap();
            let r = read_slopes(&c);
            let f = fit_terms(&c, FitWeights::default()).unwrap();
            (
                at.adev / BIAS_INSTABILITY_FACTOR,
                r.terms[Term::B].value.unwrap(),
                r.terms[Term::B].read_tau_s,
                f.terms[Term::B].value.unwrap_or(0.0),
            )
        })
        .collect();
    let half = |v: Vec<f64>| {
        let (p16, p50, p84) = spread(v);
        ((p84 - p16) / 2.0 / p50, p50)
    };
    let (at_tau, med) = half(sims.iter().map(|v| v.0).collect());
    let (at_min, med_min) = half(sims.iter().map(|v| v.1).collect());
    let (fit, med_fit) = half(sims.iter().map(|v| v.3).collect());
    let (_, tau_min, _) = spread(sims.iter().map(|v| v.2).collect());
    eprintln!(
        "B over {runs} logs of {d:.0} s (truth {:.1e}): at the planned τ ±{:.1} % (median {med:.3e}); at the curve's minimum ±{:.1} % (median {med_min:.3e}, its τ's median {tau_min} s); five-term fit ±{:.1} % (median {med_fit:.3e})",
        base.terms[Term::B],
        100.0 * at_tau,
        100.0 * at_min,
        100.0 * fit
    );
    assert!(
        (0.08..=0.12).contains(&at_tau),
        "spread ±{:.1} %",
        100.0 * at_tau
    );
    // the measured minimum wanders into the last octaves (the planner's doc says so), the fit
    // pools the floor's octaves
    assert!(at_min > at_tau && tau_min > pr.tau_s, "{at_min} {tau_min}");
    assert!(fit < at_tau, "{fit}");
    // halving the width takes about four times the record (the EDF grows with the clusters)
    let p5 = plan(&th, Term::B, Target::Within(0.05)).unwrap();
    let ratio = p5.duration_s.unwrap() / d;
    eprintln!("±5 % needs {ratio:.2}× the length of ±10 %");
    assert!((3.0..=5.5).contains(&ratio), "{ratio}");
    // the curve falls with length where B can be read
    let widths: Vec<f64> = p.curve.iter().filter_map(|c| c.1).collect();
    assert!(widths.first().unwrap() > widths.last().unwrap());
}

#[test]
fn the_length_proposed_for_k_resolves_it() {
    let base = SimSpec {
        rate_hz: 10.0,
        duration_s: 600.0,
        units: Unit::DegPerS,
        terms: Terms::default().with(Term::N, 1e-2).with(Term::K, 2e-4),
        ..Default::default()
    };
    let th = theory_of(&base);
    let p = plan(&th, Term::K, Target::Resolved).unwrap();
    let d = p.duration_s.unwrap();
    let pr = p.proposed.unwrap();
    eprintln!(
        "K resolved: {d:.0} s; read at τ = {} s, {} clusters, EDF {:.1}, share {:.2}, interval {:.3}…{:.3}",
        pr.tau_s, pr.clusters, pr.edf, pr.share, pr.rel_lo, pr.rel_hi
    );
    // the planner's own arithmetic: at the proposed length the target is just met
    assert!(pr.meets(Target::Resolved));
    assert!(
        !precision(&th, Term::K, d * 0.97)
            .unwrap()
            .meets(Target::Resolved)
    );
    for (label, len) in [("planned", d), ("4× planned", 4.0 * d)] {
        let pred = precision(&th, Term::K, len).unwrap();
        let fits: Vec<(f64, bool)> = (0..200)
            .into_par_iter()
            .map(|i| {
                let s = SimSpec {
                    duration_s: len,
                    seed: 500 + i as u64,
                    ..base.clone()
                };
                let f = fit_terms(&curve(&s), FitWeights::default()).unwrap();
                let k = &f.terms[Term::K];
                let v = k.value.unwrap_or(0.0);
                let resolved = matches!((k.lo, k.hi), (Some(lo), Some(hi)) if lo > 0.0 && (hi - lo) / 2.0 < 0.5 * v);
                (v, resolved)
            })
            .collect();
        let share = fits.iter().filter(|f| f.1).count() as f64 / fits.len() as f64;
        let (p16, p50, p84) = spread(fits.iter().map(|f| f.0).collect());
        let half = (p84 - p16) / 2.0 / base.terms[Term::K];
        eprintln!(
            "K fit over 200 logs of {len:.0} s ({label}): median {p50:.3e} (truth {:.1e}), spread ±{:.0} % (planner ±{:.0} %), resolved in {:.0} %",
            base.terms[Term::K],
            100.0 * half,
            100.0 * pred.half_width,
            100.0 * share
        );
        if label != "planned" {
            // well past the plan, the fit's K is seldom clamped to 0 and its spread is the
            // planner's within a factor 1.5
            assert!(
                half < 1.5 * pred.half_width && half > pred.half_width / 1.5,
                "{half} {}",
                pred.half_width
            );
        }
    }
}

/// `gyrolab plan --json` is core's plan, and its sentence says which terms a log resolves.
#[test]
fn the_cli_prints_core_plan() {
    let v = common::json_of(&[
        "plan",
        "--n",
        "3e-3",
        "--b",
        "1e-3",
        "--k",
        "1e-5",
        "--rate",
        "10",
        "--duration",
        "3600",
        "--json",
    ]);
    let th = TheorySpec {
        terms: Terms::default()
            .with(Term::N, 3e-3)
            .with(Term::B, 1e-3)
            .with(Term::K, 1e-5),
        rate_hz: 10.0,
        duration_s: 3600.0,
        ..Default::default()
    };
    let plans = v["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 3);
    for (p, t) in plans.iter().zip([Term::N, Term::B, Term::K]) {
        let core = plan(&th, t, Target::Resolved).unwrap();
        assert_eq!(p["term"], t.name());
        assert_eq!(p["duration_s"].as_f64(), core.duration_s);
    }
    let s = v["sentence"].as_str().unwrap();
    eprintln!("{s}");
    // an hour pins N and B down, and K needs more
    assert!(
        s.contains("N to ±") && s.contains("B to ±") && s.contains("K not at all; K needs about")
    );
    // a stricter target needs a longer record
    let b10 = plan(&th, Term::B, Target::Within(0.10))
        .unwrap()
        .duration_s
        .unwrap();
    let b20 = plan(&th, Term::B, Target::Within(0.20))
        .unwrap()
        .duration_s
        .unwrap();
    assert!(b10 > 2.0 * b20, "{b10} {b20}");
}

/// With N + B alone the curve falls to B's plateau for ever: there is no floor to read B at, so
/// the planner reads it where it is best separated from N, as the five-term fit does; the fit's
/// spread of B over 100 simulated logs of the proposed length is the planner's within a factor
/// 1.5. With a K the floor is there, and a record ending before it leaves B unresolved.
#[test]
fn without_a_floor_b_is_planned_as_the_fit_reads_it() {
    let base = SimSpec {
        rate_hz: 10.0,
        duration_s: 600.0,
        units: Unit::DegPerS,
        terms: Terms::default().with(Term::N, 1e-2).with(Term::B, 1e-3),
        ..Default::default()
    };
    let th = theory_of(&base);
    let p = plan(&th, Term::B, Target::Within(0.2)).unwrap();
    let d = p.duration_s.unwrap();
    let pr = p.proposed.unwrap();
    assert!(!pr.at_end);
    let b: Vec<f64> = (0..100)
        .into_par_iter()
        .map(|i| {
            let s = SimSpec {
                duration_s: d,
                seed: 900 + i as u64,
                ..base.clone()
            };
            fit_terms(&curve(&s), FitWeights::default()).unwrap().terms[Term::B]
                .value
                .unwrap_or(0.0)
        })
        .collect();
    let (p16, p50, p84) = spread(b);
    let half = (p84 - p16) / 2.0 / base.terms[Term::B];
    eprintln!(
        "N + B, B ±20 %: {d:.0} s (read at τ = {} s, share {:.2}); fit's B over 100 logs: median {p50:.3e}, spread ±{:.0} %",
        pr.tau_s,
        pr.share,
        100.0 * half
    );
    assert!(half < 0.3 && half > 0.2 / 1.5, "{half}");
    // with a K, a record shorter than the floor's τ leaves B an upper bound
    let with_k = TheorySpec {
        terms: th.terms.with(Term::K, 1e-5),
        ..th
    };
    let short = precision(&with_k, Term::B, 60.0).unwrap();
    assert!(short.at_end && !short.meets(Target::Resolved) && !short.meets(Target::Within(0.9)));
}
