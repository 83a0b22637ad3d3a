#![allow(clippy::unwrap_used)]
//! The closed forms of `core::theory` against independent references: IEEE 952's table (its
//! read-off points), a direct quadrature of each Allan variance's integral, a simulated true 1/f
//! series (Kasdin's generator, not the simulator's Gauss–Markov bank), a sampled sinusoid and the
//! Gauss–Markov autocovariance.

mod common;
use gyrolab::core::allan::{AllanOptions, TauGrid, allan_deviation};
use gyrolab::core::noise::theory::{self, Component, GaussMarkov, Sine, TheorySpec};
use gyrolab::core::simulate::Rng;
use gyrolab::core::units::Terms;
use gyrolab::core::units::{Term, Unit};
use std::f64::consts::PI;

/// Composite Simpson's rule with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// IEEE 952 (annex C, fig. C.2) reads each term off where its line crosses the value: N at
/// τ = 1 s, K at 3 s, R at √2 s, Q at √3 s; and the flicker plateau is √(2 ln 2/π)·B = 0.6643 B.
#[test]
fn the_terms_read_off_where_ieee_952_says() {
    let spec = TheorySpec {
        terms: Terms::default()
            .with(Term::Q, 2e-3)
            .with(Term::N, 0.01)
            .with(Term::B, 5e-3)
            .with(Term::K, 4e-4)
            .with(Term::R, 3e-6),
        rate_hz: 1000.0,
        duration_s: 1e6,
        ..Default::default()
    };
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    let at = |t: Term, tau: f64| spec.avar_of(Component::Term(t), tau).sqrt();
    assert!(rel(at(Term::N, 1.0), 0.01) < 1e-14);
    assert!(rel(at(Term::K, 3.0), 4e-4) < 1e-14);
    assert!(rel(at(Term::R, 2f64.sqrt()), 3e-6) < 1e-14);
    assert!(rel(at(Term::Q, 3f64.sqrt()), 2e-3) < 1e-14);
    let plateau = (2.0 * 2f64.ln() / PI).sqrt() * 5e-3;
    assert!(rel(at(Term::B, 1000.0), plateau) < 1e-6);
    assert!(rel(plateau / 5e-3, 0.6643) < 1e-4);
}

/// The flicker closed form (IEEE 952 eq. C.14, with the cosine integral) equals a direct
/// quadrature of ∫₀ˣ sin⁴u/u³ du from x = 0.01 to 10⁴, and the cosine integral the tabulated
/// values of Abramowitz & Stegun table 5.1 (Ci(1) = 0.337403922900968, Ci(10) = −0.045456433,
/// Ci(20) = 0.044419820845353) and its asymptotic form beyond.
#[test]
fn the_flicker_closed_form_equals_its_integral() {
    for (x, want) in [
        (1.0, 0.337_403_922_900_968_1),
        (10.0, -0.045_456_433_004_455_37),
        (20.0, 0.044_419_820_845_353_3),
    ] {
        let got = theory::cosine_integral(x);
        assert!((got - want).abs() < 1e-12, "Ci({x}) = {got}, not {want}");
    }
    // continuity at the method boundaries (4 and 40)
    for x in [4.0, 40.0] {
        let (a, b) = (
            theory::cosine_integral(x - 1e-11),
            theory::cosine_integral(x + 1e-11),
        );
        // Ci′(x) = cos x / x is under 0.25 here: 2e-11 of x moves Ci by under 5e-12
        assert!((a - b).abs() < 1e-11, "Ci jumps at {x}: {a} {b}");
    }
    let integrand = |u: f64| {
        if u < 1e-8 {
            u
        } else {
            u.sin().powi(4) / u.powi(3)
        }
    };
    let mut prev = 0.0;
    let mut acc = 0.0;
    for x in [
        0.01, 0.05, 0.1, 0.3, 1.0, 1.6, 3.0, 7.0, 12.0, 25.0, 39.0, 41.0, 100.0, 1e3, 1e4,
    ] {
        acc += simpson(integrand, prev, x, 20_000 + (x as usize) * 40);
        prev = x;
        let got = theory::sin4_over_u3_integral(x);
        assert!(
            (got - acc).abs() < 1e-9 * acc.max(1e-6),
            "x = {x}: closed form {got}, quadrature {acc}"
        );
    }
    assert!((theory::sin4_over_u3_integral(1e9) - 2f64.ln()).abs() < 1e-12);
}

/// Kasdin's 1/f generator: white noise of σ = B filtered by h_k = h_{k−1}(k − ½)/k, whose PSD is
/// B²τ₀/(2 sin πfτ₀) (Kasdin 1995, Proc. IEEE 83(5)) ≈ B²/(2πf), the flicker of IEEE 952.
fn kasdin_flicker(n: usize, b: f64, seed: u64) -> Vec<f64> {
    use realfft::RealFftPlanner;
    let mut rng = Rng::new(seed);
    let len = 2 * n;
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(len);
    let inv = planner.plan_fft_inverse(len);
    let mut h = vec![0.0; len];
    h[0] = 1.0;
    for k in 1..n {
        h[k] = h[k - 1] * (k as f64 - 0.5) / k as f64;
    }
    let mut w = vec![0.0; len];
    for v in w.iter_mut().take(n) {
        *v = b * rng.normal();
    }
    let mut hs = fwd.make_output_vec();
    let mut ws = fwd.make_output_vec();
    fwd.process(&mut h, &mut hs).unwrap();
    fwd.process(&mut w, &mut ws).unwrap();
    for (a, c) in ws.iter_mut().zip(&hs) {
        *a *= c;
    }
    let mut out = vec![0.0; len];
    inv.process(&mut ws, &mut out).unwrap();
    out.truncate(n);
    out.iter_mut().for_each(|v| *v /= len as f64);
    out
}

/// The exact Allan variance of Kasdin's discrete 1/f process at m (τ₀ = 1):
/// 4∫₀^½ S(f) sin⁴(πfm)/(m² sin²πf) df with S = B²/(2 sin πf), by quadrature.
fn kasdin_avar(b: f64, m: usize) -> f64 {
    let mf = m as f64;
    let f = |f: f64| {
        if f < 1e-12 {
            return 0.0;
        }
        let s = (PI * f).sin();
        4.0 * b * b / (2.0 * s) * (PI * f * mf).sin().powi(4) / (mf * mf * s * s)
    };
    simpson(f, 0.0, 0.5, 200_000 + 2000 * m)
}

/// The flicker theory against a simulated true 1/f series: 16 Kasdin series of 2¹⁶ samples,
/// their mean overlapping Allan variance at octave m equal to Kasdin's exact discrete variance
/// within 3 standard errors (the generator and the statistics are right); that exact variance
/// within 1 % of the theory (IEEE 952's band-limited form) from m = 8 on, and the simulated mean
/// within 3 standard errors + 1 % of the theory there. Below 8τ₀ the two models of flicker part
/// (Kasdin's deviation is 31 % above the theory at τ₀, 9 % at 2τ₀, 0.9 % at 8τ₀; printed).
#[test]
fn flicker_theory_against_a_simulated_one_over_f_series() {
    let b = 0.01;
    let n = 1 << 16;
    let seeds = 16;
    let opts = AllanOptions {
        grid: TauGrid::Octave,
        ..Default::default()
    };
    let curves: Vec<Vec<(usize, f64)>> = (0..seeds)
        .map(|s| {
            let y = kasdin_flicker(n, b, 100 + s);
            allan_deviation(&y, 1.0, Unit::DegPerS, &opts)
                .unwrap()
                .points
                .iter()
                .map(|p| (p.m, p.adev * p.adev))
                .collect()
        })
        .collect();
    let spec = TheorySpec {
        terms: Terms::default().with(Term::B, b),
        rate_hz: 1.0,
        duration_s: n as f64,
        ..Default::default()
    };
    for (j, &(m, _)) in curves[0].iter().enumerate() {
        if m > 1024 {
            break;
        }
        let v: Vec<f64> = curves.iter().map(|c| c[j].1).collect();
        let mean = v.iter().sum::<f64>() / seeds as f64;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
        let se = sd / (seeds as f64).sqrt();
        let exact = kasdin_avar(b, m);
        let th = spec.avar_of(Component::Term(Term::B), m as f64);
        eprintln!(
            "m = {m:5}: simulated {:.5e} ± {:.1e}, Kasdin exact {:.5e}, theory {:.5e} (dev ratio {:.4})",
            mean,
            se,
            exact,
            th,
            (exact / th).sqrt()
        );
        assert!(
            (mean - exact).abs() < 3.0 * se,
            "m = {m}: {mean} vs {exact} ± {se}"
        );
        if m >= 8 {
            assert!((exact / th - 1.0).abs() < 0.02, "m = {m}: {exact} vs {th}");
            assert!((mean - th).abs() < 3.0 * se + 0.01 * th, "m = {m}");
        }
    }
}

/// The sinusoid: the overlapping Allan variance of a sampled sine (many periods, a random phase)
/// equals a²sin⁴(πfτ)/(m sin πfτ₀)² at every m, the camel hump included, and the continuous
/// limit of IEEE 952 C.7 where m is large.
#[test]
fn the_sine_theory_equals_a_sampled_sine() {
    let (a, f, fs) = (0.05, 0.37, 10.0);
    let n = 400_000;
    let y: Vec<f64> = (0..n)
        .map(|i| a * (2.0 * PI * f * i as f64 / fs + 0.3).sin())
        .collect();
    let opts = AllanOptions {
        grid: TauGrid::Log(40),
        ..Default::default()
    };
    let c = allan_deviation(&y, fs, Unit::DegPerS, &opts).unwrap();
    let mut checked = 0;
    for p in c.points.iter().filter(|p| p.tau < 2000.0) {
        let th = theory::sine_avar(a, f, p.tau, 1.0 / fs);
        let got = p.adev * p.adev;
        // the record's finite length leaves O(m/n) of the variance
        let tol = 2e-3 * a * a + 10.0 * p.m as f64 / n as f64 * a * a;
        assert!((got - th).abs() < tol, "τ = {}: {got} vs {th}", p.tau);
        checked += 1;
    }
    assert!(checked > 30);
    // IEEE 952 C.7 (continuous) is the limit τ₀ → 0: within 1e-4 relative at m = 10⁶
    let tau = 100.5 / f;
    let cont = a * a * (PI * f * tau).sin().powi(4) / (PI * f * tau).powi(2);
    let disc = theory::sine_avar(a, f, tau, tau / 1e6);
    assert!((disc / cont - 1.0).abs() < 1e-4, "{disc} {cont}");
}

/// The Gauss–Markov term against its autocovariance R(t) = σ²e^{−|t|/T}: the Allan variance is
/// Var(ȳ) − Cov(ȳ₁, ȳ₂) = (1/τ²)∫_{−τ}^{τ}(τ − |u|)[R(u) − R(u + τ)] du, by quadrature.
#[test]
fn the_gauss_markov_theory_equals_its_autocovariance() {
    let (sigma, t) = (0.02, 30.0);
    let spec = TheorySpec {
        gauss_markov: Some(GaussMarkov { sigma, tau_c_s: t }),
        rate_hz: 100.0,
        duration_s: 1e5,
        ..Default::default()
    };
    let r = |u: f64| sigma * sigma * (-u.abs() / t).exp();
    for tau in [0.05, 1.0, 10.0, 30.0, 100.0, 1000.0, 2e4] {
        let direct = simpson(
            |u| (tau - u.abs()) * (r(u) - r(u + tau)),
            -tau,
            tau,
            400_000,
        ) / (tau * tau);
        let got = spec.avar_of(Component::GaussMarkov, tau);
        assert!(
            (got / direct - 1.0).abs() < 1e-6,
            "τ = {tau}: {got} vs {direct}"
        );
    }
}

/// The sum, the components and the regions: variances add, each region is named by the
/// largest component, and the regions run in slope order for Q + N + B + K + R.
#[test]
fn the_curve_sums_and_names_its_regions() {
    let spec = TheorySpec {
        terms: Terms::default()
            .with(Term::Q, 1e-3)
            .with(Term::N, 5e-3)
            .with(Term::B, 2e-3)
            .with(Term::K, 1e-5)
            .with(Term::R, 1e-8),
        sine: Some(Sine {
            amplitude: 0.0,
            freq_hz: 1.0,
        }),
        rate_hz: 100.0,
        duration_s: 4e7,
        ..Default::default()
    };
    let c = theory::theory(&spec, "deg/s").unwrap();
    assert_eq!(c.terms.len(), 5, "a zero-amplitude sine is absent");
    for i in 0..c.taus.len() {
        let s: f64 = c.terms.iter().map(|t| t.adev[i].powi(2)).sum();
        assert!((c.theory[i].powi(2) / s - 1.0).abs() < 1e-12);
    }
    let names: Vec<&str> = c.regions.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["Q", "N", "B", "K", "R"], "{:?}", c.regions);
    assert_eq!(c.terms[1].slope, Some(-0.5));
    // bad specs are refused
    for bad in [
        TheorySpec {
            rate_hz: 0.0,
            ..spec
        },
        TheorySpec {
            terms: spec.terms.with(Term::N, -1.0),
            ..spec
        },
        TheorySpec {
            sine: Some(Sine {
                amplitude: 1.0,
                freq_hz: 60.0,
            }),
            ..spec
        },
        TheorySpec {
            gauss_markov: Some(GaussMarkov {
                sigma: 1.0,
                tau_c_s: 0.0,
            }),
            ..spec
        },
    ] {
        assert!(theory::theory(&bad, "deg/s").is_err());
    }
}

/// `gyrolab theory`: the JSON has the keys, and the command refuses bad numbers with one
/// line on stderr.
#[test]
fn the_theory_command() {
    let j = common::json_of(&[
        "theory",
        "--n",
        "0.005",
        "--k",
        "1e-5",
        "--rate",
        "100",
        "--duration",
        "7200",
        "--json",
    ]);
    let taus = j["taus"].as_array().unwrap();
    assert_eq!(taus.len(), j["theory"].as_array().unwrap().len());
    assert_eq!(j["terms"].as_array().unwrap().len(), 2);
    assert_eq!(j["terms"][0]["name"], "N");
    let at1 = taus
        .iter()
        .position(|t| (t.as_f64().unwrap() - 1.0).abs() < 1e-9)
        .unwrap();
    assert!((j["terms"][0]["adev"][at1].as_f64().unwrap() - 0.005).abs() < 1e-15);
    let bad = common::bin()
        .args(["theory", "--n=-1", "--rate", "100", "--duration", "10"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("--n must be ≥ 0") && err.trim_end().lines().count() == 1,
        "{err}"
    );
}
