#![allow(clippy::unwrap_used)]
//! The modelling branch: ARMA recovery on simulated series, the paper's ARMA(2,1), agreement with
//! statsmodels on the real preprocessed logs, nested log-likelihoods, and the filter comparison.

mod common;
use common::series_of;
use gyrolab::core::log::{self, LoadOptions};
use gyrolab::core::session::ModelSettings;
use gyrolab::core::simulate::{self, ArmaSpec, Motion, SimSpec};
use gyrolab::core::timeseries::arma::Order;
use gyrolab::core::timeseries::arma::{self, ArmaModel};
use gyrolab::core::timeseries::correlation;
use gyrolab::core::units::{Term, Terms};
use std::path::PathBuf;

fn arma_series(ar: &[f64], ma: &[f64], sigma2: f64, n: usize, seed: u64) -> Vec<f64> {
    let spec = SimSpec {
        rate_hz: 10.0,
        duration_s: n as f64 / 10.0,
        arma: Some(ArmaSpec {
            ar: ar.to_vec(),
            ma: ma.to_vec(),
            sigma2,
        }),
        seed,
        ..Default::default()
    };
    simulate::simulate(&spec).unwrap().samples
}

#[test]
fn recovers_a_well_identified_ar2() {
    let y = arma_series(&[1.5, -0.56], &[], 1.0, 20_000, 1);
    let f = arma::fit_arma(&y, 2, 0, &[]).unwrap();
    assert!(
        (f.ar[0] - 1.5).abs() < 0.02 && (f.ar[1] + 0.56).abs() < 0.02,
        "{:?}",
        f.ar
    );
    assert!((f.sigma2 - 1.0).abs() < 0.03, "{}", f.sigma2);
    assert!(f.converged);
}

#[test]
fn recovers_an_arma11() {
    let y = arma_series(&[0.9], &[-0.5], 0.5, 20_000, 2);
    let f = arma::fit_arma(&y, 1, 1, &[]).unwrap();
    assert!((f.ar[0] - 0.9).abs() < 0.02, "{:?}", f.ar);
    assert!((f.ma[0] + 0.5).abs() < 0.03, "{:?}", f.ma);
    assert!((f.sigma2 / 0.5 - 1.0).abs() < 0.03, "{}", f.sigma2);
}

#[test]
fn the_papers_arma21_nearly_unidentifiable() {
    // Eq. 14: AR 0.0424, 0.0664 (the paper's θ), MA 0.2441 (its φ), σ² = 0.0029. Its AR factor
    // (1 + 0.2374 L) almost cancels the MA factor (1 + 0.2441 L), so the coefficients themselves
    // are not recoverable; the implied autocovariances, σ² and the likelihood are.
    let truth = ArmaModel {
        ar: vec![0.0424, 0.0664],
        ma: vec![0.2441],
        sigma2: 0.0029,
    };
    let y = arma_series(&truth.ar, &truth.ma, truth.sigma2, 50_000, 3);
    let f = arma::fit_arma(&y, 2, 1, &[]).unwrap();
    let g_true = arma::autocovariances(&truth, 3).unwrap();
    let g_fit = arma::autocovariances(&f.model(), 3).unwrap();
    assert!(
        (g_fit[0] / g_true[0] - 1.0).abs() < 0.03,
        "γ0 {} vs {}",
        g_fit[0],
        g_true[0]
    );
    for k in 1..=3 {
        let (rf, rt) = (g_fit[k] / g_fit[0], g_true[k] / g_true[0]);
        assert!((rf - rt).abs() < 0.02, "ρ{k} {rf} vs {rt}");
    }
    assert!(
        (f.sigma2 / truth.sigma2 - 1.0).abs() < 0.03,
        "σ² {}",
        f.sigma2
    );
    let at_truth = arma::loglik(&y, &truth.ar, &truth.ma, false).unwrap();
    assert!(
        f.loglik >= at_truth.loglik - 1e-6,
        "{} < {}",
        f.loglik,
        at_truth.loglik
    );
}

#[test]
fn nested_loglik_never_decreases() {
    let y = arma_series(&[0.7, 0.1], &[0.3], 1.0, 10_000, 4);
    let g = arma::arma_grid(&y, 0..=3, 0..=2).unwrap();
    for f in &g.fits {
        for (np, nq) in [(f.p.wrapping_sub(1), f.q), (f.p, f.q.wrapping_sub(1))] {
            if let Some(n) = g.get(Order::new(np, nq)) {
                assert!(
                    f.loglik >= n.loglik - 1e-9,
                    "({},{}) {} < ({np},{nq}) {}",
                    f.p,
                    f.q,
                    f.loglik,
                    n.loglik
                );
            }
        }
    }
}

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("note: {} absent; comparison skipped", p.display());
        None
    }
}

/// A preprocessed 10 Hz series of ../shared (None, with a note, where absent).
fn series_10hz(rel: &str) -> Option<gyrolab::core::log::Series> {
    let path = shared(rel)?;
    Some(
        log::load(
            &path,
            &LoadOptions {
                rate_hz: Some(10.0),
                ..Default::default()
            },
        )
        .unwrap(),
    )
}

/// statsmodels 0.15.0 on the same preprocessed series (tests/data/statsmodels_*.json, made by
/// tests/data/statsmodels_reference.py): ACF/PACF to 1e-6; every fit's AIC within 0.1 or lower;
/// log-likelihood monotone over nested models.
fn against_statsmodels(reference: &str) {
    let refj: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data")
                .join(reference),
        )
        .unwrap(),
    )
    .unwrap();
    let Some(s) = series_10hz(refj["file"].as_str().unwrap()) else {
        return;
    };
    assert_eq!(s.samples.len() as u64, refj["n"].as_u64().unwrap());
    let c = correlation::correlogram(&s.samples, 40).unwrap();
    for k in 0..=40 {
        let a = refj["acf"][k].as_f64().unwrap();
        let p = refj["pacf"][k].as_f64().unwrap();
        assert!(
            (c.acf[k] - a).abs() < 1e-6,
            "{reference} acf[{k}] {} vs {a}",
            c.acf[k]
        );
        assert!(
            (c.pacf[k] - p).abs() < 1e-6,
            "{reference} pacf[{k}] {} vs {p}",
            c.pacf[k]
        );
    }
    let g = arma::arma_grid(&s.samples, 0..=3, 0..=2).unwrap();
    let mut better = Vec::new();
    for r in refj["fits"].as_array().unwrap() {
        let (p, q) = (
            r["p"].as_u64().unwrap() as usize,
            r["q"].as_u64().unwrap() as usize,
        );
        let ours = g.get(Order::new(p, q)).unwrap();
        let theirs = r["aic"].as_f64().unwrap();
        assert!(
            ours.aic <= theirs + 0.1,
            "{reference} ({p},{q}): AIC {} vs statsmodels {theirs}",
            ours.aic
        );
        if ours.aic < theirs - 1.0 {
            better.push(format!("({p},{q}) by {:.1}", theirs - ours.aic));
        }
    }
    eprintln!(
        "{reference}: gyrolab's AIC lower than statsmodels' at {}",
        better.join(", ")
    );
    for f in &g.fits {
        if f.p > 0 {
            assert!(f.loglik >= g.get(Order::new(f.p - 1, f.q)).unwrap().loglik - 1e-9);
        }
        if f.q > 0 {
            assert!(f.loglik >= g.get(Order::new(f.p, f.q - 1)).unwrap().loglik - 1e-9);
        }
    }
}

#[test]
fn agrees_with_statsmodels_on_adis16405_10hz() {
    against_statsmodels("statsmodels_adis16405_10hz.json");
}

#[test]
fn agrees_with_statsmodels_on_mtig_10hz() {
    against_statsmodels("statsmodels_mtig_deg_10hz.json");
}

#[test]
fn agrees_with_statsmodels_on_adis16405_1hz() {
    against_statsmodels("statsmodels_adis16405_1hz.json");
}

#[test]
fn filters_on_a_static_log() {
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005).with(Term::B, 0.003),
        duration_s: 3600.0,
        seed: 5,
        ..Default::default()
    };
    let ms = ModelSettings {
        decimate: gyrolab::core::session::Decimate::By(10),
        ..Default::default()
    };
    let r = gyrolab::core::session::analyze(
        &series_of(&spec),
        &gyrolab::core::session::Settings {
            model: ms.clone(),
            ..Default::default()
        },
        None,
        None,
    )
    .unwrap();
    let f = &r.filters;
    eprintln!(
        "static: std raw {:.4e}, low-pass {:.4e}, Kalman {:.4e}",
        f.raw.std, f.lowpass.std, f.kalman.std
    );
    // both filters reduce the scatter; with the defaults (R = N²·fs/K, Q = σ²) the Kalman filter
    // does not beat a fs/10 low-pass on std alone (README: "The filter comparison")
    assert!(f.kalman.std < f.raw.std && f.lowpass.std < f.raw.std);
    assert!(f.raw.rmse.is_none());
    assert!(r.stationarity.stationary);
}

#[test]
fn filters_against_the_truth_of_a_moving_log() {
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005).with(Term::B, 0.002),
        duration_s: 1800.0,
        motion: Some(Motion::Sine { amp: 0.5, hz: 0.05 }),
        seed: 6,
        ..Default::default()
    };
    let truth = simulate::true_signal(&spec, spec.samples());
    let ms = ModelSettings {
        decimate: gyrolab::core::session::Decimate::By(10),
        ..Default::default()
    };
    let r = gyrolab::core::session::analyze(
        &series_of(&spec),
        &gyrolab::core::session::Settings {
            model: ms.clone(),
            ..Default::default()
        },
        Some(&truth),
        None,
    )
    .unwrap();
    let f = &r.filters;
    for (name, s) in [
        ("raw", &f.raw),
        ("low-pass", &f.lowpass),
        ("Kalman", &f.kalman),
    ] {
        eprintln!(
            "moving: {name} RMSE {:.4e} delay {:?} s",
            s.rmse.unwrap(),
            s.delay_s
        );
        assert!(s.rmse.unwrap().is_finite());
    }
    // the zero-phase low-pass has no delay; both filters beat the raw series against the truth
    assert!(
        f.lowpass.delay_s.unwrap().abs() < 0.01,
        "{:?}",
        f.lowpass.delay_s
    );
    assert!(f.lowpass.rmse.unwrap() < f.raw.rmse.unwrap());
    assert!(f.kalman.rmse.unwrap() < f.raw.rmse.unwrap());
}

#[test]
fn model_acf_and_pacf_equal_statsmodels_arma_process() {
    use gyrolab::core::timeseries::arma::{ArmaModel, model_acf, model_pacf};
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/arma_acf_reference.json");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let models = r["models"].as_array().unwrap();
    assert_eq!(models.len(), 12);
    for m in models {
        let model = ArmaModel {
            ar: serde_json::from_value(m["ar"].clone()).unwrap(),
            ma: serde_json::from_value(m["ma"].clone()).unwrap(),
            sigma2: 1.0,
        };
        let want_acf: Vec<f64> = serde_json::from_value(m["acf"].clone()).unwrap();
        let want_pacf: Vec<f64> = serde_json::from_value(m["pacf"].clone()).unwrap();
        let acf = model_acf(&model, 40).unwrap();
        let pacf = model_pacf(&model, 40).unwrap();
        for k in 0..=40 {
            assert!(
                (acf[k] - want_acf[k]).abs() < 1e-9,
                "ARMA({},{}) ACF lag {k}: {} vs {}",
                m["p"],
                m["q"],
                acf[k],
                want_acf[k]
            );
            assert!(
                (pacf[k] - want_pacf[k]).abs() < 1e-9,
                "ARMA({},{}) PACF lag {k}: {} vs {}",
                m["p"],
                m["q"],
                pacf[k],
                want_pacf[k]
            );
        }
    }
}

#[test]
fn the_arma_implied_allan_variance_is_exact_and_matches_a_simulation() {
    use gyrolab::core::allan::{AllanOptions, allan_deviation};
    use gyrolab::core::simulate::{ArmaSpec, SimSpec, simulate};
    use gyrolab::core::timeseries::arma::{ArmaModel, autocovariances, model_avar};
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    let m = ArmaModel {
        ar: vec![1.2, -0.3],
        ma: vec![-0.5],
        sigma2: 0.01,
    };
    // 1. the closed form equals the direct quadratic form ½ wᵀ Γ w over 2m samples
    let ms = [1usize, 2, 5, 13, 40];
    let closed = model_avar(&m, &ms).unwrap();
    for (mm, c) in ms.iter().zip(&closed) {
        let g = autocovariances(&m, 2 * mm).unwrap();
        let w: Vec<f64> = (0..2 * mm)
            .map(|i| if i < *mm { -1.0 } else { 1.0 } / *mm as f64)
            .collect();
        let mut q = 0.0;
        for i in 0..2 * mm {
            for k in 0..2 * mm {
                q += w[i] * w[k] * g[i.abs_diff(k)];
            }
        }
        let direct = 0.5 * q;
        assert!(
            (c - direct).abs() <= 1e-12 * direct.abs(),
            "m {mm}: {c} vs {direct}"
        );
    }
    // 2. it matches the overlapping Allan deviation of a long simulated series of the model
    let spec = SimSpec {
        rate_hz: 10.0,
        duration_s: 40_000.0,
        arma: Some(ArmaSpec {
            ar: m.ar.clone(),
            ma: m.ma.clone(),
            sigma2: m.sigma2,
        }),
        seed: 21,
        ..Default::default()
    };
    let y = simulate(&spec).unwrap().samples;
    let c = allan_deviation(
        &y,
        10.0,
        gyrolab::core::units::Unit::DegPerS,
        &AllanOptions::default(),
    )
    .unwrap();
    let mut inside = 0;
    let mut n = 0;
    for p in c.points.iter().filter(|p| p.edf.is_some()) {
        let model = model_avar(&m, &[p.m]).unwrap()[0].sqrt();
        let edf = p.edf.unwrap();
        let chi = ChiSquared::new(edf).unwrap();
        let lo = p.adev * (edf / chi.inverse_cdf(0.975)).sqrt();
        let hi = p.adev * (edf / chi.inverse_cdf(0.025)).sqrt();
        n += 1;
        if (lo..=hi).contains(&model) {
            inside += 1;
        }
    }
    eprintln!("ARMA-implied ADEV inside the 95 % interval at {inside} of {n} τ");
    assert!(n >= 10 && inside as f64 >= 0.9 * n as f64, "{inside}/{n}");
}

/// Residual diagnostics against statsmodels 0.15.0 and numpy.roots (tests/data/
/// diagnostics_reference.json, made by tests/data/diagnostics_reference.py): at statsmodels'
/// own coefficients for each model of its grid on the ADIS16405 10 Hz series, the innovations,
/// the standardised residuals, Ljung–Box Q and p at every lag 1…20 (p + q removed; none where
/// lag ≤ p + q) to 1e-6, Jarque–Bera, and the AR/MA roots to 1e-9.
#[test]
fn diagnostics_equal_statsmodels_and_numpy_roots() {
    use gyrolab::core::timeseries::arma::{ArmaFit, loglik};
    use gyrolab::core::timeseries::diagnostics::{diagnose, standardised_residuals};
    let r: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/diagnostics_reference.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let models = r["models"].as_array().unwrap();
    // the roots need no data
    for m in models {
        let ar: Vec<f64> = serde_json::from_value(m["ar"].clone()).unwrap();
        let ma: Vec<f64> = serde_json::from_value(m["ma"].clone()).unwrap();
        let (zar, zma) = gyrolab::core::timeseries::diagnostics::roots(&ar, &ma);
        for (got, want) in [(&zar, &m["ar_roots"]), (&zma, &m["ma_roots"])] {
            let want = want.as_array().unwrap();
            assert_eq!(got.len(), want.len(), "ARMA({},{})", m["p"], m["q"]);
            for (g, w) in got.iter().zip(want) {
                let (re, im) = (w["re"].as_f64().unwrap(), w["im"].as_f64().unwrap());
                let scale = 1.0f64.max(re.hypot(im));
                assert!(
                    (g.re - re).abs() < 1e-9 * scale && (g.im - im).abs() < 1e-9 * scale,
                    "ARMA({},{}) root {g:?} vs {re} {im}",
                    m["p"],
                    m["q"]
                );
            }
        }
    }
    let Some(s) =
        series_10hz("eval-data/real/preprocessed/adis16405_imu1_gyroX_preprocessed_10hz.csv.gz")
    else {
        return;
    };
    assert_eq!(s.samples.len() as u64, r["n"].as_u64().unwrap());
    let mut checked_p = 0;
    for m in models {
        let (p, q) = (
            m["p"].as_u64().unwrap() as usize,
            m["q"].as_u64().unwrap() as usize,
        );
        let ar: Vec<f64> = serde_json::from_value(m["ar"].clone()).unwrap();
        let ma: Vec<f64> = serde_json::from_value(m["ma"].clone()).unwrap();
        let l = loglik(&s.samples, &ar, &ma, true).unwrap();
        // statsmodels' σ² is its own estimate; the standardised residuals use it, as its filter does
        let fit = ArmaFit {
            p,
            q,
            ar: ar.clone(),
            ma: ma.clone(),
            sigma2: m["sigma2"].as_f64().unwrap(),
            loglik: l.loglik,
            aic: f64::NAN,
            bic: f64::NAN,
            aicc: f64::NAN,
            converged: true,
            evaluations: 0,
            ljung_box_q: None,
            ljung_box_p: None,
            cancelling_pairs: 0,
            residuals: l.innovations,
            residual_f: l.innovation_f,
            residual_starts: l.range_starts,
        };
        let std = standardised_residuals(&fit);
        for k in 0..5 {
            let (w, ws) = (
                m["resid_head"][k].as_f64().unwrap(),
                m["std_head"][k].as_f64().unwrap(),
            );
            assert!((fit.residuals[k] - w).abs() < 1e-9, "ARMA({p},{q}) v[{k}]");
            assert!(
                (std[k] - ws).abs() < 1e-6,
                "ARMA({p},{q}) e[{k}] {} vs {ws}",
                std[k]
            );
        }
        let d = diagnose(&fit, 20, &std);
        assert_eq!(d.ljung_box.len(), 20);
        for (k, lb) in d.ljung_box.iter().enumerate() {
            let wq = m["lb_q"][k].as_f64().unwrap();
            assert!(
                (lb.q - wq).abs() < 1e-6 * wq.max(1.0),
                "ARMA({p},{q}) Q({}) {} vs {wq}",
                lb.lag,
                lb.q
            );
            match (lb.p, m["lb_p"][k].as_f64()) {
                (Some(a), Some(b)) => {
                    assert!(
                        (a - b).abs() < 1e-6,
                        "ARMA({p},{q}) p({}) {a} vs {b}",
                        lb.lag
                    );
                    checked_p += 1;
                }
                (None, None) => assert!(lb.lag <= p + q),
                (a, b) => panic!("ARMA({p},{q}) lag {}: {a:?} vs {b:?}", lb.lag),
            }
        }
        let jb = d.jarque_bera.unwrap();
        let w = &m["jb"];
        let rel = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1e-3);
        assert!(
            rel(jb.stat, w["stat"].as_f64().unwrap()),
            "ARMA({p},{q}) JB {jb:?} vs {w}"
        );
        assert!((jb.p - w["p"].as_f64().unwrap()).abs() < 1e-6);
        assert!(rel(jb.skew, w["skew"].as_f64().unwrap()));
        assert!(rel(jb.kurtosis, w["kurtosis"].as_f64().unwrap()));
    }
    assert!(checked_p > 150, "{checked_p} p-values compared");
}
