#![allow(clippy::unwrap_used)]
//! The Allan family's other members (MDEV, TDEV, HDEV, OHDEV, MTIE, TIE rms) against Stable32
//! 1.60's printed values for PHASE.DAT (../shared/eval-data/stable32/phasedat, read with
//! `--quantity angle`): every τ printed, to the printed five digits (a half unit in the last of
//! them is 5e-5 relative; 6e-5 allowed), and the counts of terms Stable32 prints ("#").
//! Rows Stable32 commented out are not compared (the parser skips `#` lines).

mod common;
use gyrolab::core::allan::family::{FamilyEstimator, family_deviation};
use gyrolab::core::units::{Term, Terms};
use std::path::PathBuf;

/// (AF, terms, value) of each printed row: the value is the middle of (Min, Sigma, Max) for the
/// deviations, the last column for MTIE and TIE rms.
fn rows(text: &str, last: bool) -> Vec<(usize, usize, f64)> {
    common::stable32_columns(text)
        .iter()
        .map(|c| {
            let v = if last { &c[c.len() - 1] } else { &c[5] };
            (
                c[0].parse().unwrap(),
                c[2].parse().unwrap(),
                v.parse().unwrap(),
            )
        })
        .collect()
}

/// (AF, alpha, min/sigma, max/sigma) of each printed row with bounds.
fn bounds(text: &str) -> Vec<(usize, i32, f64, f64)> {
    common::stable32_columns(text)
        .iter()
        .map(|c| {
            let v: Vec<f64> = c[4..7].iter().map(|x| x.parse().unwrap()).collect();
            (
                c[0].parse().unwrap(),
                c[3].parse().unwrap(),
                v[0] / v[1],
                v[2] / v[1],
            )
        })
        .filter(|b| b.2 > 0.0)
        .collect()
}

/// Stable32's 68.3 % bounds of the octave tables (PHASE.DAT and the OCXO set), compared as
/// ratios to the deviation (a function of the EDF alone, so the OCXO tables' precision loss in
/// the values does not enter): the noise type printed equals ours, and each bound's ratio within
/// 0.2 % of Stable32's (its five printed digits on both sides give up to 1e-4; the largest
/// difference seen is 4e-4). Not compared: the τ with fewer than 30 clusters, where the noise
/// type is not identified by the lag-1 autocorrelation.
#[test]
fn the_intervals_equal_stable32s_bounds() {
    let base = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/eval-data/stable32");
    let Some(dir) = common::stable32_phasedat() else {
        return;
    };
    let phase = common::phase_dat_rates(&dir);
    let ocxo_text = std::fs::read_to_string(base.join("ocxo/ocxo_frequency.txt")).ok();
    let ocxo: Option<Vec<f64>> = ocxo_text.map(|t| {
        t.lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| l.trim().parse::<f64>().unwrap() / 1e7 - 1.0)
            .collect()
    });
    let (mut compared, mut skipped) = (0, 0);
    for (file, est) in [
        ("phasedat/phase_dat_mdev_octave.txt", FamilyEstimator::Mdev),
        ("phasedat/phase_dat_tdev_octave.txt", FamilyEstimator::Tdev),
        ("phasedat/phase_dat_hdev_octave.txt", FamilyEstimator::Hdev),
        (
            "phasedat/phase_dat_ohdev_octave.txt",
            FamilyEstimator::Ohdev,
        ),
        ("ocxo/mdev_octave.txt", FamilyEstimator::Mdev),
        ("ocxo/tdev_octave.txt", FamilyEstimator::Tdev),
        ("ocxo/hdev_octave.txt", FamilyEstimator::Hdev),
        ("ocxo/ohdev_octave.txt", FamilyEstimator::Ohdev),
    ] {
        let y = if file.starts_with("ocxo") {
            match &ocxo {
                Some(y) => y,
                None => continue,
            }
        } else {
            &phase.samples
        };
        let text = std::fs::read_to_string(base.join(file)).unwrap();
        let b = bounds(&text);
        let ms: Vec<usize> = b.iter().map(|x| x.0).collect();
        let got = family_deviation(y, 1.0, est, &ms);
        assert_eq!(got.len(), b.len(), "{file}");
        for (p, (m, alpha, lo, hi)) in got.iter().zip(&b) {
            // with fewer than 30 cluster means, Stable32 identifies the noise by the B1 or R(n)
            // ratio; gyrolab carries the last identified type over (as its Allan curve does)
            if y.len() / m < 30 {
                skipped += 1;
                continue;
            }
            let (l, h) = (p.lo.unwrap() / p.value, p.hi.unwrap() / p.value);
            assert_eq!(p.alpha, Some(*alpha), "{file} m={m}: noise type");
            assert!(
                (l / lo - 1.0).abs() < 2e-3 && (h / hi - 1.0).abs() < 2e-3,
                "{file} m={m}: ({l:.5}, {h:.5}) vs ({lo:.5}, {hi:.5}), edf {:?}",
                p.edf
            );
            compared += 1;
        }
    }
    eprintln!(
        "{compared} intervals compared with Stable32, {skipped} at τ with under 30 clusters not"
    );
    assert!(compared >= 30);
}

#[test]
fn each_member_equals_stable32_on_phase_dat() {
    let Some(dir) = common::stable32_phasedat() else {
        return;
    };
    let series = common::phase_dat_rates(&dir);
    let mut compared = 0;
    for (file, est) in [
        ("phase_dat_mdev.txt", FamilyEstimator::Mdev),
        ("phase_dat_mdev_octave.txt", FamilyEstimator::Mdev),
        ("phase_dat_tdev.txt", FamilyEstimator::Tdev),
        ("phase_dat_tdev_octave.txt", FamilyEstimator::Tdev),
        ("phase_dat_hdev.txt", FamilyEstimator::Hdev),
        ("phase_dat_hdev_octave.txt", FamilyEstimator::Hdev),
        ("phase_dat_ohdev.txt", FamilyEstimator::Ohdev),
        ("phase_dat_ohdev_octave.txt", FamilyEstimator::Ohdev),
        ("phase_dat_mtie.txt", FamilyEstimator::Mtie),
        ("phase_dat_tierms.txt", FamilyEstimator::Tierms),
    ] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        let r = rows(
            &text,
            matches!(est, FamilyEstimator::Mtie | FamilyEstimator::Tierms),
        );
        assert!(!r.is_empty(), "{file}");
        let ms: Vec<usize> = r.iter().map(|x| x.0).collect();
        let got = family_deviation(&series.samples, 1.0, est, &ms);
        assert_eq!(got.len(), r.len(), "{file}: every printed τ computed");
        for (p, (m, terms, want)) in got.iter().zip(&r) {
            assert_eq!(p.m, *m);
            assert_eq!(p.n, *terms, "{file} m={m}: terms");
            assert!(
                (p.value / want - 1.0).abs() < 6e-5,
                "{file} m={m}: {} vs {want}",
                p.value
            );
            compared += 1;
        }
    }
    eprintln!("{compared} values compared with Stable32");
    assert!(compared > 500);
}

/// The OCXO set (../shared/eval-data/stable32/ocxo, a 10 MHz OCXO against a maser, 19 982
/// one-second frequency readings): MDEV, TDEV, HDEV and OHDEV at every τ of Stable32's
/// `stable32_*_alltau.txt` (made from the fractional frequency, mean ≈ 2·10⁻¹³) to 6e-5.
/// Stable32's `*_octave.txt` of the same set were made from the frequency normalised to 1.0
/// (its header: average 1.000000e+00); their HDEV agrees with ours to the printed digits, their
/// MDEV, TDEV and OHDEV differ by up to 5e-4 (7.6143e-11 against the alltau file's and our
/// 7.6106e-11 at τ = 1 s) — the sums of phase built from values near 1 lose those digits — so
/// they are not compared.
#[test]
fn each_member_equals_stable32_on_the_ocxo_set() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/eval-data/stable32/ocxo");
    let Ok(t) = std::fs::read_to_string(dir.join("ocxo_frequency.txt")) else {
        eprintln!(
            "note: {} absent; Stable32 comparison skipped",
            dir.display()
        );
        return;
    };
    let f: Vec<f64> = t
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.trim().parse::<f64>().unwrap())
        .collect();
    assert_eq!(f.len(), 19_982);
    let y: Vec<f64> = f.iter().map(|v| v / 1e7 - 1.0).collect();
    let mut compared = 0;
    for (name, est) in [
        ("mdev", FamilyEstimator::Mdev),
        ("tdev", FamilyEstimator::Tdev),
        ("hdev", FamilyEstimator::Hdev),
        ("ohdev", FamilyEstimator::Ohdev),
    ] {
        let text =
            std::fs::read_to_string(dir.join(format!("stable32_{name}_alltau.txt"))).unwrap();
        let r = rows(&text, false);
        let ms: Vec<usize> = r.iter().map(|x| x.0).collect();
        let got = family_deviation(&y, 1.0, est, &ms);
        assert_eq!(got.len(), r.len(), "{name}: every printed τ computed");
        for (p, (m, terms, want)) in got.iter().zip(&r) {
            assert_eq!(p.n, *terms, "{name} m={m}: terms");
            assert!(
                (p.value / want - 1.0).abs() < 6e-5,
                "{name} m={m}: {} vs {want}",
                p.value
            );
            compared += 1;
        }
    }
    eprintln!("{compared} OCXO values compared with Stable32");
    assert!(compared > 100);
}

/// The Hadamard variance on simulated logs with N + K + R (20 seeds, 10 Hz, 50 000 s; N = 0.005,
/// K = 1e-4, R = 3e-5): the rate ramp dominates the Allan variance above 7 s and hides K; the
/// OHDEV fit, which has no R term (a ramp's third differences are zero), recovers K with a median
/// error under 10 % (3.7 % here), where the Allan five-term fit on the same logs does worse
/// (10.8 %; on 20 000 s logs: 10.9 % against 25 %).
#[test]
fn hadamard_recovers_k_under_a_rate_ramp() {
    use gyrolab::core::allan::{AllanOptions, TauGrid, allan_deviation};
    use gyrolab::core::noise::family::deviation;
    use gyrolab::core::noise::fit::{FitWeights, fit_terms};
    use gyrolab::core::simulate::{SimSpec, simulate};
    use gyrolab::core::units::{Term, Unit};
    let (n, k, r) = (0.005, 1e-4, 3e-5);
    let (mut had, mut al) = (vec![], vec![]);
    for seed in 0..20 {
        let spec = SimSpec {
            rate_hz: 10.0,
            duration_s: 50_000.0,
            units: Unit::DegPerS,
            terms: Terms::default()
                .with(Term::N, n)
                .with(Term::K, k)
                .with(Term::R, r),
            seed: 100 + seed,
            ..Default::default()
        };
        let y = simulate(&spec).unwrap().samples;
        let curve = allan_deviation(
            &y,
            10.0,
            Unit::DegPerS,
            &AllanOptions {
                grid: TauGrid::Octave,
                ..Default::default()
            },
        )
        .unwrap();
        let ms: Vec<usize> = curve.points.iter().map(|p| p.m).collect();
        let d = deviation(&y, 10.0, Unit::DegPerS, FamilyEstimator::Ohdev, &ms);
        let terms = d.terms.unwrap();
        let kh = terms
            .iter()
            .find(|t| t.term == Term::K)
            .unwrap()
            .value
            .unwrap();
        assert!(
            terms
                .iter()
                .find(|t| t.term == Term::R)
                .unwrap()
                .value
                .is_none()
        );
        let fit = fit_terms(&curve, FitWeights::Edf).unwrap();
        let ka = fit.terms[Term::K].value.unwrap_or(0.0);
        had.push((kh / k - 1.0).abs());
        al.push((ka / k - 1.0).abs());
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[9] + v[10]) / 2.0
    };
    let (mh, ma) = (median(&mut had), median(&mut al));
    eprintln!("K median relative error: OHDEV fit {mh:.3}, Allan five-term fit {ma:.3}");
    assert!(mh < 0.10, "OHDEV K median error {mh}");
    assert!(mh < ma, "the Hadamard fit is not better: {mh} vs {ma}");
}

/// ∫₀^∞ sin⁶x / xᵖ dx by the composite Simpson rule on [0, 4000] (the integrand is smooth,
/// ~x^(6−p) at 0) plus the tail beyond, where sin⁶ averages 5/16.
fn sin6_integral(p: i32) -> f64 {
    let (x_end, n) = (4000.0f64, 4_000_000usize);
    let h = x_end / n as f64;
    let f = |x: f64| {
        if x == 0.0 {
            if p == 6 { 1.0 } else { 0.0 }
        } else {
            x.sin().powi(6) / x.powi(p)
        }
    };
    let mut s = f(0.0) + f(x_end);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0 + 5.0 / 16.0 / ((p - 1) as f64 * x_end.powi(p - 1))
}

/// The constants of the Hadamard and modified Allan variances' term relations against a direct
/// quadrature of their transfer functions (NIST SP 1065 §5.2.5, §5.2.8) over the power-law rate
/// PSDs of B (h₋₁ = B²/π) and K (h₋₂ = K²/(2π²)), which the Allan variance defines
/// (IEEE 952 annex C: 2 ln 2·h₋₁ = 0.4413 B² … (2π²/3)h₋₂τ = K²τ/3).
#[test]
fn the_term_coefficients_equal_their_transfer_function_integrals() {
    use gyrolab::core::noise::family::{HADAMARD_COEFFICIENTS, MODIFIED_COEFFICIENTS};
    use std::f64::consts::PI;
    // Hadamard |H|² = (8/3) sin⁶x/x² with x = πfτ: flicker (8/3)h₋₁∫sin⁶/x³, RRW (8/3)h₋₂πτ∫sin⁶/x⁴
    let hb = 8.0 / 3.0 * sin6_integral(3) / PI;
    let hk = 8.0 / 3.0 * PI * sin6_integral(4) / (2.0 * PI * PI);
    // modified (large m) |H|² = 2 sin⁶x/x⁴: flicker 2h₋₁∫sin⁶/x⁵, RRW 2h₋₂πτ∫sin⁶/x⁶,
    // white rate 2h₀/(πτ)∫sin⁶/x⁴ against Allan's h₀/(2τ)
    let mb = 2.0 * sin6_integral(5) / PI;
    let mk = 2.0 * PI * sin6_integral(6) / (2.0 * PI * PI);
    let mn = 2.0 / PI * sin6_integral(4) * 2.0;
    for (name, got, want) in [
        ("Hadamard B", HADAMARD_COEFFICIENTS[2], hb),
        ("Hadamard K", HADAMARD_COEFFICIENTS[3], hk),
        ("modified B", MODIFIED_COEFFICIENTS[2], mb),
        ("modified K", MODIFIED_COEFFICIENTS[3], mk),
        ("modified N", MODIFIED_COEFFICIENTS[1], mn),
    ] {
        eprintln!("{name}: constant {got:.6}, quadrature {want:.6}");
        assert!((got / want - 1.0).abs() < 1e-5, "{name}: {got} vs {want}");
    }
}

/// The exact small-m relations of MDEV on white rate and white angle noise, against the
/// expectation of the estimator written out sample by sample: the inner sum of m second
/// differences is Σ w_k y_k (rates) or Σ v_k x_k (angles), E[S²] = σ² Σ w², Mod σ² = E[S²]/(2m²τ²)·τ₀²
/// for rates and E[S²]/(2m²τ²) for angles.
#[test]
fn mdev_white_noise_relations_are_exact_at_every_m() {
    use gyrolab::core::noise::family::term_basis;
    use gyrolab::core::units::Term;
    let tau0 = 0.01;
    for m in 1..=12usize {
        let tau = m as f64 * tau0;
        // angle weights: x_{i+2m} − 2x_{i+m} + x_i summed over i = 0..m
        let mut v = vec![0.0f64; 3 * m];
        for i in 0..m {
            v[i] += 1.0;
            v[i + m] -= 2.0;
            v[i + 2 * m] += 1.0;
        }
        // rate weights: x = τ₀ Σ y, so the phase weights' reversed cumulative sums
        let w: Vec<f64> = (0..3 * m).map(|k| v[k + 1..].iter().sum::<f64>()).collect();
        let s2 = |c: &[f64]| c.iter().map(|a| a * a).sum::<f64>();
        // white angle noise of σ = Q = 1
        let q = s2(&v) / (2.0 * (m * m) as f64 * tau * tau);
        // white rate noise of N = 1: σ_y² = N²/τ₀
        let n = s2(&w) * tau0 * tau0 / tau0 / (2.0 * (m * m) as f64 * tau * tau);
        let bq = term_basis(FamilyEstimator::Mdev, Term::Q, tau, m).unwrap();
        let bn = term_basis(FamilyEstimator::Mdev, Term::N, tau, m).unwrap();
        assert!((bq / q - 1.0).abs() < 1e-12, "m = {m}: Q {bq} vs {q}");
        assert!((bn / n - 1.0).abs() < 1e-12, "m = {m}: N {bn} vs {n}");
    }
}

/// The MDEV fit on simulated logs recovers the simulator's Q, N, K and R (10 seeds), with its
/// τ⁻³ quantization line and its own N, K and R coefficients.
#[test]
fn mdev_terms_recover_simulated_truth() {
    use gyrolab::core::allan::{Estimator, TauGrid, tau_grid};
    use gyrolab::core::noise::family::deviation;
    use gyrolab::core::simulate::{SimSpec, simulate};
    use gyrolab::core::units::{Term, Unit};
    let (q, n, k, r) = (2e-4, 0.005, 1e-4, 3e-5);
    let mut err: Vec<[f64; 4]> = vec![];
    for seed in 0..10 {
        let spec = SimSpec {
            rate_hz: 10.0,
            duration_s: 50_000.0,
            units: Unit::DegPerS,
            terms: Terms::default()
                .with(Term::Q, q)
                .with(Term::N, n)
                .with(Term::K, k)
                .with(Term::R, r),
            seed: 300 + seed,
            ..Default::default()
        };
        let y = simulate(&spec).unwrap().samples;
        let ms = tau_grid(TauGrid::Log(40), y.len(), Estimator::Overlapping);
        let d = deviation(&y, 10.0, Unit::DegPerS, FamilyEstimator::Mdev, &ms);
        let t = d.terms.unwrap();
        let get = |x: Term| t.iter().find(|e| e.term == x).unwrap().value.unwrap();
        err.push([
            get(Term::Q) / q - 1.0,
            get(Term::N) / n - 1.0,
            get(Term::K) / k - 1.0,
            get(Term::R) / r - 1.0,
        ]);
    }
    for (j, (name, tol)) in [("Q", 0.10), ("N", 0.03), ("K", 0.15), ("R", 0.15)]
        .iter()
        .enumerate()
    {
        let mut e: Vec<f64> = err.iter().map(|v| v[j].abs()).collect();
        e.sort_by(f64::total_cmp);
        let med = (e[4] + e[5]) / 2.0;
        eprintln!(
            "MDEV fit {name}: median relative error {med:.3} (max {:.3})",
            e[9]
        );
        assert!(med < *tol, "{name}: median error {med}");
    }
}

/// Every member on 2²⁰ + 7 simulated samples is bit-identical with one thread and with two
/// (each τ is its own task; the phase is made once, the same way, whatever the pool).
#[test]
fn the_family_does_not_depend_on_the_thread_count() {
    use gyrolab::core::allan::{Estimator, TauGrid, tau_grid};
    use gyrolab::core::noise::family::deviation;
    use gyrolab::core::simulate::{SimSpec, simulate};
    use gyrolab::core::units::Unit;
    let spec = SimSpec {
        rate_hz: 100.0,
        duration_s: ((1usize << 20) + 7) as f64 / 100.0,
        units: Unit::DegPerS,
        seed: 77,
        ..Default::default()
    };
    let y = simulate(&spec).unwrap().samples;
    assert!(y.len() >= 1 << 20);
    let ms = tau_grid(TauGrid::Octave, y.len(), Estimator::Overlapping);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            [
                FamilyEstimator::Mdev,
                FamilyEstimator::Tdev,
                FamilyEstimator::Hdev,
                FamilyEstimator::Ohdev,
                FamilyEstimator::Mtie,
                FamilyEstimator::Tierms,
            ]
            .map(|e| deviation(&y, 100.0, Unit::DegPerS, e, &ms))
        })
    };
    let (a, b) = (run(1), run(2));
    for (da, db) in a.iter().zip(&b) {
        assert!(da.points.len() > 15);
        assert_eq!(da, db, "{}", da.estimator.name());
    }
}

/// `--estimator ohdev` alone: no Allan curve (its points empty, and said so), the OHDEV curve
/// equal to the one computed beside the Allan curve, and the noise terms taken from it; a list
/// of members without noise terms (MTIE) says there are none.
#[test]
fn the_family_alone_skips_the_allan_curve() {
    use gyrolab::core::noise::AllanSettings;
    use gyrolab::core::noise::allan_report;
    use gyrolab::core::simulate::SimSpec;
    let spec = SimSpec {
        rate_hz: 10.0,
        duration_s: 2000.0,
        terms: Terms::default().with(Term::N, 0.01).with(Term::K, 1e-4),
        seed: 4,
        ..Default::default()
    };
    let series = common::series_of(&spec);
    let both: AllanSettings = {
        let mut s = AllanSettings::default();
        s.set_estimators(&"oadev,ohdev".parse().unwrap(), None);
        s
    };
    let alone: AllanSettings = {
        let mut s = AllanSettings::default();
        s.set_estimators(&"ohdev".parse().unwrap(), None);
        s
    };
    assert!(both.allan_curve && both.terms_from.is_none());
    assert!(!alone.allan_curve && alone.terms_from == Some(FamilyEstimator::Ohdev));
    let b = allan_report(&series, &both).unwrap();
    let a = allan_report(&series, &alone).unwrap();
    assert!(!b.allan.points.is_empty() && a.allan.points.is_empty());
    assert!(
        a.allan.warnings.iter().any(|w| w.contains("not asked for")),
        "{:?}",
        a.allan.warnings
    );
    assert_eq!(a.deviations, b.deviations);
    let fit = a.noise.fit.as_ref().unwrap();
    let want = gyrolab::core::noise::fit::TermSet::new(b.deviations[0].terms.clone().unwrap());
    assert_eq!(fit, &want);
    assert_eq!(a.noise.terms_from, Some(FamilyEstimator::Ohdev));

    let mut tie = AllanSettings::default();
    tie.set_estimators(&"mtie,tierms".parse().unwrap(), None);
    let t = allan_report(&series, &tie).unwrap();
    assert!(t.noise.fit.is_none() && t.deviations.len() == 2);
    assert!(
        t.noise
            .warnings
            .iter()
            .any(|w| w.contains("no noise terms"))
    );
    // the command line: the JSON has the same shape
    let dir = std::env::temp_dir().join("gyrolab_family_alone");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("log.npy");
    let mut bytes = vec![];
    gyrolab::core::log::npy::write_f64(&mut bytes, &series.samples).unwrap();
    std::fs::write(&f, bytes).unwrap();
    let j = common::json_of(&[
        "allan",
        f.to_str().unwrap(),
        "--rate",
        "10",
        "--estimator",
        "ohdev",
        "--json",
    ]);
    assert_eq!(j["allan"]["points"].as_array().unwrap().len(), 0);
    assert_eq!(j["noise"]["terms_from"], "ohdev");
    assert_eq!(j["deviations"][0]["estimator"], "ohdev");
}
