#![allow(clippy::unwrap_used)]
//! Welch's PSD against scipy.signal.welch (values made by tests/data/welch_reference.py, which
//! names its scipy version), and the white-noise level and band on a simulated log.

use gyrolab::core::spectrum::{Detrend, WelchOptions, Window, welch};
use gyrolab::core::units::Terms;
use gyrolab::core::units::Unit;
use std::path::PathBuf;

fn synthetic(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let i = i as f64;
            (0.3 * i).sin()
                + 0.5 * (1e-4 * i * i).cos()
                + 0.2 * (i * i * 0.7 + 0.1 * i).sin()
                + 1e-3 * i
        })
        .collect()
}

fn reference() -> serde_json::Value {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/welch_reference.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn compare(x: &[f64], series: &serde_json::Value) {
    let fs = series["rate_hz"].as_f64().unwrap();
    assert_eq!(series["n"].as_u64().unwrap() as usize, x.len());
    for case in series["cases"].as_array().unwrap() {
        let seg = case["segment"].as_u64().unwrap() as usize;
        let over = case["overlap"].as_u64().unwrap() as f64;
        let opts = WelchOptions {
            segment: Some(seg),
            overlap: over / seg as f64,
            window: case["window"].as_str().unwrap().parse::<Window>().unwrap(),
            detrend: case["detrend"]
                .as_str()
                .unwrap()
                .parse::<Detrend>()
                .unwrap(),
        };
        let p = welch(x, fs, Unit::DegPerS, &opts).unwrap();
        let f: Vec<f64> = serde_json::from_value(case["freq_hz"].clone()).unwrap();
        let want: Vec<f64> = serde_json::from_value(case["psd"].clone()).unwrap();
        assert_eq!(p.freq_hz.len(), f.len(), "{case:?}");
        let peak = want.iter().cloned().fold(0.0, f64::max);
        for i in 0..f.len() {
            assert!((p.freq_hz[i] - f[i]).abs() <= 1e-12 * f[i].abs().max(1.0));
            // 1e-9 relative, against the spectrum's peak where a bin is 1e-9 of it
            let tol = 1e-9 * want[i].abs().max(1e-6 * peak);
            assert!(
                (p.psd[i] - want[i]).abs() <= tol,
                "{} {} seg {seg}: bin {i}: {} vs scipy {}",
                series["name"],
                case["window"],
                p.psd[i],
                want[i]
            );
        }
    }
}

#[test]
fn welch_equals_scipy_on_a_synthetic_series() {
    let r = reference();
    let s = &r["series"][0];
    assert_eq!(s["name"], "synthetic");
    compare(&synthetic(20_000), s);
}

#[test]
fn welch_equals_scipy_on_the_adis16405_10hz_series() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(
        "../shared/eval-data/real/preprocessed/adis16405_imu1_gyroX_preprocessed_10hz.csv.gz",
    );
    if !p.exists() {
        eprintln!("skipped: {} is absent", p.display());
        return;
    }
    let opts = gyrolab::core::log::LoadOptions {
        rate_hz: Some(10.0),
        ..Default::default()
    };
    let x = gyrolab::core::log::load(&p, &opts).unwrap().samples;
    let r = reference();
    compare(&x, &r["series"][1]);
}

/// The five-term model's PSD built from the simulator's truth (`term_psd`, one-sided, IEEE 952
/// annex C doubled) against Welch's PSD of simulated logs with each term alone and all five
/// together: inside the Welch 95 % chi-square band at ≥ 90 % of the frequencies where that term
/// dominates (the sum of the others under a tenth of it). B's Gauss–Markov bank is flat only
/// between 10 τ₀ and a tenth of the duration, so B is compared at 1/(2π·T/10) ≤ f ≤ 1/(2π·10τ₀);
/// K below fs/10 (see below). The simulator's R is the deterministic ramp R·t (σ²(τ) = R²τ²/2,
/// the same Allan variance as a random f⁻³ process, whose PSD annex C gives): a ramp has no such
/// spectrum — Welch's linear detrend removes it entirely, which is checked instead.
#[test]
fn the_five_term_psd_of_the_truth_lies_in_the_welch_band() {
    use gyrolab::core::simulate::{SimSpec, simulate};
    use gyrolab::core::spectrum::{WelchOptions, term_psd, welch};
    use gyrolab::core::units::{Term, Unit};
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    let (fs, duration) = (100.0, 4000.0);
    let values = [
        (Term::Q, 0.0005),
        (Term::N, 0.005),
        (Term::B, 0.002),
        (Term::K, 3e-5),
        (Term::R, 3e-6),
    ];
    let spec = |only: Option<Term>, seed: u64| {
        let v = |t: Term| {
            let x = values.iter().find(|(u, _)| *u == t).unwrap().1;
            if only.is_none_or(|o| o == t) { x } else { 0.0 }
        };
        SimSpec {
            rate_hz: fs,
            duration_s: duration,
            units: Unit::DegPerS,
            terms: Terms([v(Term::Q), v(Term::N), v(Term::B), v(Term::K), v(Term::R)]),
            bias: 0.0,
            arma: None,
            outliers: 0.0,
            seed,
            motion: None,
        }
    };
    let tau0 = 1.0 / fs;
    let cases: Vec<(Option<Term>, u64)> = values
        .iter()
        .filter(|(t, _)| *t != Term::R)
        .map(|(t, _)| Some(*t))
        .zip(11..)
        .collect();
    for (only, seed) in cases {
        let sp = spec(only, seed);
        let x = simulate(&sp).unwrap().samples;
        let p = welch(&x, fs, Unit::DegPerS, &WelchOptions::default()).unwrap();
        let nu = p.edf.expect("a Welch PSD has its EDF");
        let chi = ChiSquared::new(nu).unwrap();
        let (lo, hi) = (nu / chi.inverse_cdf(0.975), nu / chi.inverse_cdf(0.025));
        let present: Vec<(Term, f64)> = values
            .iter()
            .filter(|(t, _)| *t != Term::R && only.is_none_or(|o| o == *t))
            .copied()
            .collect();
        for (term, v) in &present {
            let (mut n, mut inside) = (0, 0);
            for (i, &f) in p.freq_hz.iter().enumerate() {
                // the first bins carry the detrend's and the window's leakage; Nyquist is one-sided
                if i < 2 || i + 1 == p.freq_hz.len() {
                    continue;
                }
                if *term == Term::B
                    && !(f >= 1.0 / (2.0 * std::f64::consts::PI * duration / 10.0)
                        && f <= 1.0 / (2.0 * std::f64::consts::PI * 10.0 * tau0))
                {
                    continue;
                }
                // K in annex C's continuous form: a sampled random walk's PSD exceeds
                // 2K²/(2πf)² by (πfτ₀/sin πfτ₀)², 2.5× at Nyquist, so it is compared below
                // fs/10 (3 %), where it dominates any real log
                if *term == Term::K && f > 0.1 * fs {
                    continue;
                }
                let own = term_psd(*term, *v, f, tau0);
                let others: f64 = present
                    .iter()
                    .filter(|(t, _)| t != term)
                    .map(|(t, w)| term_psd(*t, *w, f, tau0))
                    .sum();
                if others > 0.1 * own {
                    continue;
                }
                n += 1;
                let model = own + others;
                if p.psd[i] * lo <= model && model <= p.psd[i] * hi {
                    inside += 1;
                }
            }
            let share = inside as f64 / n.max(1) as f64;
            eprintln!("{only:?}: {term:?} dominates {n} bins, {share:.3} inside the 95 % band");
            assert!(
                n >= 10,
                "{only:?} {term:?}: only {n} bins where it dominates"
            );
            assert!(
                share >= 0.9,
                "{only:?} {term:?}: {inside}/{n} inside the 95 % band"
            );
        }
    }
    // all five together, Welch with a linear detrend (which takes the ramp out): the sum of the
    // four random terms' PSDs at every frequency where B's bank is modelled (above 1/(2π·T/10))
    let lin = WelchOptions {
        detrend: gyrolab::core::spectrum::Detrend::Linear,
        ..Default::default()
    };
    let x = simulate(&spec(None, 21)).unwrap().samples;
    let p = welch(&x, fs, Unit::DegPerS, &lin).unwrap();
    let nu = p.edf.expect("a Welch PSD has its EDF");
    let chi = ChiSquared::new(nu).unwrap();
    let (lo, hi) = (nu / chi.inverse_cdf(0.975), nu / chi.inverse_cdf(0.025));
    let (mut n, mut inside) = (0, 0);
    for (i, &f) in p.freq_hz.iter().enumerate() {
        if i < 2 || i + 1 == p.freq_hz.len() || f < 10.0 / (2.0 * std::f64::consts::PI * duration) {
            continue;
        }
        let model: f64 = values[..4]
            .iter()
            .map(|(t, v)| term_psd(*t, *v, f, tau0))
            .sum();
        n += 1;
        if p.psd[i] * lo <= model && model <= p.psd[i] * hi {
            inside += 1;
        }
    }
    let share = inside as f64 / n as f64;
    eprintln!("all five: {n} bins, {share:.3} inside the 95 % band");
    assert!(n > 1000 && share >= 0.9, "all five: {inside}/{n}");
    // the ramp alone: nothing is left after a linear detrend of each segment
    let x = simulate(&spec(Some(Term::R), 99)).unwrap().samples;
    let p = welch(&x, fs, Unit::DegPerS, &lin).unwrap();
    let ramp_power = (values[4].1 * duration).powi(2) / fs;
    let top = p.psd.iter().fold(0.0f64, |m, v| m.max(*v));
    assert!(top < 1e-12 * ramp_power, "{top} vs {ramp_power}");
}

/// Welch over kept ranges (segments placed on each range alone, none across a gap) against
/// scipy.signal.welch run on each range and averaged with its segment count as the weight
/// (tests/data/welch_ranges_reference.py, which names its scipy version).
#[test]
fn welch_over_kept_ranges_equals_scipy_on_each_range_averaged_by_segment() {
    use gyrolab::core::spectrum::welch_ranges;
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/welch_ranges_reference.json");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let x = synthetic(r["n"].as_u64().unwrap() as usize);
    let fs = r["rate_hz"].as_f64().unwrap();
    let ranges: Vec<std::ops::Range<usize>> = r["ranges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v[0].as_u64().unwrap() as usize..v[1].as_u64().unwrap() as usize)
        .collect();
    for case in r["cases"].as_array().unwrap() {
        let seg = case["segment"].as_u64().unwrap() as usize;
        let over = case["overlap"].as_u64().unwrap() as f64;
        let opts = WelchOptions {
            segment: Some(seg),
            overlap: over / seg as f64,
            window: case["window"].as_str().unwrap().parse::<Window>().unwrap(),
            detrend: case["detrend"]
                .as_str()
                .unwrap()
                .parse::<Detrend>()
                .unwrap(),
        };
        let p = welch_ranges(&x, &ranges, fs, Unit::DegPerS, &opts).unwrap();
        let per: Vec<usize> = serde_json::from_value(case["segments_per_range"].clone()).unwrap();
        assert_eq!(p.averages, per.iter().sum::<usize>(), "{case:?}");
        assert_eq!(p.ranges, per.iter().filter(|k| **k > 0).count());
        let want: Vec<f64> = serde_json::from_value(case["psd"].clone()).unwrap();
        assert_eq!(p.psd.len(), want.len());
        let peak = want.iter().cloned().fold(0.0, f64::max);
        for (i, (a, b)) in p.psd.iter().zip(&want).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1e-6 * peak),
                "{} seg {seg}: bin {i}: {a} vs scipy {b}",
                case["window"]
            );
        }
        // the whole series as one range differs: its segments cross the gaps
        let joined = welch(&x, fs, Unit::DegPerS, &opts).unwrap();
        assert!(joined.averages > p.averages);
    }
}

/// Kept ranges all shorter than the segment: a clear error with a segment that fits; the EDF of
/// segments in separate ranges counts no overlap between them.
#[test]
fn welch_says_which_segment_fits_when_every_kept_range_is_shorter() {
    use gyrolab::core::spectrum::{SpectrumError, welch_edf, welch_edf_ranges, welch_ranges};
    let x = synthetic(3000);
    let ranges = [0..900, 1000..1700, 2000..3000];
    let opts = WelchOptions {
        segment: Some(2048),
        ..Default::default()
    };
    let e = welch_ranges(&x, &ranges, 10.0, Unit::DegPerS, &opts).unwrap_err();
    assert_eq!(
        e,
        SpectrumError::RangesTooShort {
            ranges: 3,
            longest: 1000,
            suggested: Some(512)
        }
    );
    assert!(e.to_string().contains("--segment 512"), "{e}");
    // the default segment fits, and the suggested one works
    let d = welch_ranges(&x, &ranges, 10.0, Unit::DegPerS, &Default::default()).unwrap();
    assert!(d.segment <= 1000 && d.averages >= 3, "{d:?}");
    let s = WelchOptions {
        segment: Some(512),
        ..Default::default()
    };
    assert_eq!(
        welch_ranges(&x, &ranges, 10.0, Unit::DegPerS, &s)
            .unwrap()
            .averages,
        2 + 1 + 2
    );
    let w = Window::Hann.coefficients(64);
    // one range: Percival & Walden's form; separate single segments: 2 degrees each
    assert!((welch_edf_ranges(&w, 32, &[7]) - welch_edf(&w, 32, 7)).abs() < 1e-12);
    assert!((welch_edf_ranges(&w, 32, &[1, 1, 1]) - 6.0).abs() < 1e-12);
    // three ranges of 3 hold fewer correlated pairs than one range of 9
    assert!(welch_edf_ranges(&w, 32, &[3, 3, 3]) > welch_edf(&w, 32, 9));
}
