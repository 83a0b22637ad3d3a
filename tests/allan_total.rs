#![allow(clippy::unwrap_used)]
//! The total and Thêo estimators (issue 14) against Stable32 1.60's printed values for
//! PHASE.DAT (../shared/eval-data/stable32/phasedat, read with `--quantity angle`) and the OCXO
//! set, and against slow direct implementations of their definitions on random series.
//! Values to the printed five digits (6e-5 relative) unless said otherwise; rows Stable32
//! commented out are not compared (the parser skips `#` lines).

mod common;
use gyrolab::core::allan::family::{FamilyEstimator as F, FamilyPoint, family_deviation};
use gyrolab::core::allan::total;
use gyrolab::core::units::Terms;

/// (AF, terms, alpha, min, value, max) of each printed row.
fn rows(text: &str) -> Vec<(usize, f64, i32, f64, f64, f64)> {
    common::stable32_columns(text)
        .iter()
        .map(|c| {
            let v: Vec<f64> = c[4..7].iter().map(|x| x.parse().unwrap()).collect();
            (
                c[0].parse().unwrap(),
                c[2].parse().unwrap(),
                c[3].parse().unwrap(),
                v[0],
                v[1],
                v[2],
            )
        })
        .collect()
}

fn at(points: &[FamilyPoint], m: usize) -> &FamilyPoint {
    points
        .iter()
        .find(|p| p.m == m)
        .unwrap_or_else(|| panic!("m = {m} not computed"))
}

/// Every printed value of TOTDEV, MTOTDEV, TTOTDEV, HTOTDEV (bias-corrected and not) and Thêo1
/// (raw) on PHASE.DAT, with the counts of terms; TOTDEV's bounds too, within 5e-4: NIST SP 1065
/// table 7's EDF b·N/m equals the EDF Stable32's bounds imply from m = 16 on, and is 1 % below it
/// at m ≤ 8 (1501 against 1519 at m = 1), 2e-4 in the bounds. Stable32's α = 1 Thêo1 file is the
/// raw value times one constant at every m, 0.77640 — close to Howe & Peppler's fixed factor
/// √0.6 = 0.77460 (within 0.3 %, checked here), not the m-dependent bias of Howe & Tasset 2004
/// that gyrolab applies (0.771 at m = 10, 0.50 at m = 998), so gyrolab's corrected Thêo1 is not
/// compared with that file.
#[test]
fn each_total_estimator_equals_stable32_on_phase_dat() {
    let Some(dir) = common::stable32_phasedat() else {
        return;
    };
    let y = common::phase_dat_rates(&dir).samples;
    let mut compared = 0;
    for (file, est, raw, tol) in [
        ("phase_dat_totdev_octave.txt", F::Totdev, false, 6e-5),
        ("phase_dat_totdev.txt", F::Totdev, false, 6e-5),
        ("phase_dat_mtotdev_octave.txt", F::Mtotdev, false, 6e-5),
        (
            "phase_dat_mtotdev_octave_alpha0.txt",
            F::Mtotdev,
            false,
            6e-5,
        ),
        // not phase_dat_mtotdev.txt: Stable32 1.53's, whose MTOTDEV differs from 1.60's (2.4185e-1
        // against 2.0664e-1 at m = 1); 1.60 and allantools agree with gyrolab
        ("phase_dat_mtotdev_decade.txt", F::Mtotdev, false, 6e-5),
        ("phase_dat_ttotdev_octave.txt", F::Ttotdev, false, 6e-5),
        ("phase_dat_htotdev_octave.txt", F::Htotdev, false, 6e-5),
        (
            "phase_dat_htotdev_octave_nobias.txt",
            F::Htotdev,
            true,
            6e-5,
        ),
        ("phase_dat_theo1_alpha0.txt", F::Theo1, true, 6e-5),
        ("phase_dat_theo1_alpha0_decade.txt", F::Theo1, true, 6e-5),
        ("phase_dat_theo1.txt", F::Theo1, true, 3e-3),
    ] {
        let Ok(text) = std::fs::read_to_string(dir.join(file)) else {
            eprintln!("note: {file} absent");
            continue;
        };
        let r = rows(&text);
        assert!(!r.is_empty(), "{file}");
        let ms: Vec<usize> = r.iter().map(|x| x.0).collect();
        let got = family_deviation(&y, 1.0, est, &ms);
        let alpha1 = file == "phase_dat_theo1.txt";
        for &(m, terms, _alpha, lo, want, hi) in &r {
            let p = at(&got, m);
            let mut v = if raw {
                p.raw.unwrap_or(p.value)
            } else {
                p.value
            };
            if alpha1 {
                v *= total::theo1_bias_fixed(1).sqrt();
            }
            assert!(
                (v / want - 1.0).abs() < tol,
                "{file} m={m}: {v} vs {want} ({:+.1e})",
                v / want - 1.0
            );
            // Thêo1's count is printed to five digits (1.0050e+05)
            assert!(
                (p.n as f64 / terms - 1.0).abs() < 6e-5,
                "{file} m={m}: terms {} vs {terms}",
                p.n
            );
            if est == F::Totdev && lo > 0.0 {
                let (l, h) = (p.lo.unwrap(), p.hi.unwrap());
                assert!((l / lo - 1.0).abs() < 5e-4, "{file} m={m}: lo {l} vs {lo}");
                assert!((h / hi - 1.0).abs() < 5e-4, "{file} m={m}: hi {h} vs {hi}");
            }
            compared += 1;
        }
    }
    eprintln!("{compared} total/Thêo values compared with Stable32");
    assert!(compared > 300, "{compared}");
}

/// Stable32's MTOTDEV, TTOTDEV and HTOTDEV bounds do not follow the published EDF tables (NIST
/// SP 1065 table 8 for MTOT: at m = 1, 2, 4, 8, 16 on PHASE.DAT (white FM) the EDF its bounds
/// imply is 789, 485, 243, 120, 81, where table 8 gives 1100, 549, 274, 136, 68). gyrolab
/// keeps the published tables; this test pins the difference so that a change shows.
#[test]
fn stable32s_mtot_bounds_differ_from_the_published_edf() {
    let Some(dir) = common::stable32_phasedat() else {
        return;
    };
    let y = common::phase_dat_rates(&dir).samples;
    let text = std::fs::read_to_string(dir.join("phase_dat_mtotdev_octave.txt")).unwrap();
    let r = rows(&text);
    let got = family_deviation(&y, 1.0, F::Mtotdev, &[1, 2, 4, 8, 16]);
    for &(m, _, _, lo, want, _) in r.iter().take(5) {
        let p = at(&got, m);
        let ours = 1.0 - p.lo.unwrap() / p.value;
        let theirs = 1.0 - lo / want;
        // ours narrower at m ≤ 8 (more EDF), wider at 16
        eprintln!(
            "m={m}: lower bound −{:.2} % (gyrolab) vs −{:.2} % (Stable32)",
            100.0 * ours,
            100.0 * theirs
        );
        if m <= 8 {
            assert!(ours < theirs, "m={m}");
        } else {
            assert!(ours > theirs, "m={m}");
        }
    }
}

/// The OCXO set's TOTDEV at every τ of `stable32_totdev_alltau.txt` (from the fractional
/// frequency; the octave file was made from values near 1 and lost digits, as the family's
/// other OCXO octave files).
#[test]
fn totdev_equals_stable32_on_the_ocxo_set() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/eval-data/stable32/ocxo");
    let (Ok(t), Ok(text)) = (
        std::fs::read_to_string(dir.join("ocxo_frequency.txt")),
        std::fs::read_to_string(dir.join("stable32_totdev_alltau.txt")),
    ) else {
        eprintln!(
            "note: {} absent; Stable32 comparison skipped",
            dir.display()
        );
        return;
    };
    let y: Vec<f64> = t
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.trim().parse::<f64>().unwrap() / 1e7 - 1.0)
        .collect();
    let r = rows(&text);
    let ms: Vec<usize> = r.iter().map(|x| x.0).collect();
    let got = family_deviation(&y, 1.0, F::Totdev, &ms);
    let mut compared = 0;
    for &(m, terms, alpha, _, want, _) in &r {
        let p = at(&got, m);
        // Stable32's alltau file is raw (its alpha column 0 throughout)
        let v = p.raw.unwrap_or(p.value);
        assert_eq!(alpha, 0);
        assert!((v / want - 1.0).abs() < 6e-5, "m={m}: {v} vs {want}");
        assert_eq!(p.n as f64, terms);
        compared += 1;
    }
    eprintln!("{compared} OCXO TOTDEV values compared with Stable32");
    assert!(compared > 100);
}

/// Slow direct implementations of the definitions: the reflected series built in full, each
/// 9m-point extension built in full with its means summed afresh, Thêo1's double sum.
mod slow {
    pub fn totvar(x: &[f64], m: usize, tau0: f64) -> f64 {
        let n = x.len();
        let mut ext = vec![];
        for j in (1..=n - 2).rev() {
            ext.push(2.0 * x[0] - x[j]);
        }
        ext.extend_from_slice(x);
        for j in 1..=n - 2 {
            ext.push(2.0 * x[n - 1] - x[n - 1 - j]);
        }
        let off = n - 2;
        let s: f64 = (1..n - 1)
            .map(|i| (ext[off + i - m] - 2.0 * ext[off + i] + ext[off + i + m]).powi(2))
            .sum();
        let tau = m as f64 * tau0;
        s / (2.0 * tau * tau * (n - 2) as f64)
    }

    /// Σ over 3m-runs of the mean over 6m windows of (mean₁ − 2mean₂ + mean₃)², and the runs.
    fn runs(v: &[f64], m: usize) -> (f64, usize) {
        let count = v.len() + 1 - 3 * m;
        let mut total = 0.0;
        for i in 0..count {
            let xs = &v[i..i + 3 * m];
            let len = 3 * m;
            let a: f64 = xs[..len / 2].iter().sum::<f64>() / (len / 2) as f64;
            let b: f64 = xs[len.div_ceil(2)..].iter().sum::<f64>() / (len / 2) as f64;
            let dist = if len % 2 == 1 {
                (len as f64 - 1.0) / 2.0 + 1.0
            } else {
                len as f64 / 2.0
            };
            let x0: Vec<f64> = (0..len)
                .map(|k| xs[k] - (b - a) / dist * k as f64)
                .collect();
            let mut ext: Vec<f64> = x0.iter().rev().copied().collect();
            ext.extend_from_slice(&x0);
            ext.extend(x0.iter().rev());
            let mean = |s: usize| ext[s..s + m].iter().sum::<f64>() / m as f64;
            let mut acc = 0.0;
            for j in 0..6 * m {
                acc += (mean(j) - 2.0 * mean(j + m) + mean(j + 2 * m)).powi(2);
            }
            total += acc / (6 * m) as f64;
        }
        (total, count)
    }

    pub fn mtotvar(x: &[f64], m: usize, tau0: f64) -> f64 {
        let (s, c) = runs(x, m);
        let tau = m as f64 * tau0;
        s / (2.0 * tau * tau * c as f64)
    }

    pub fn htotvar(y: &[f64], m: usize) -> f64 {
        let (s, c) = runs(y, m);
        s / (6.0 * c as f64)
    }
}

fn random_phase(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = gyrolab::core::simulate::Rng::new(seed);
    let mut acc = 0.0;
    (0..n)
        .map(|_| {
            acc += rng.normal();
            acc + 3.0 * rng.normal()
        })
        .collect()
}

#[test]
fn each_total_estimator_equals_its_definition() {
    for (n, seed) in [(13usize, 1u64), (100, 2), (997, 3), (10_000, 4)] {
        let x = random_phase(n, seed);
        let tau0 = 0.1;
        for m in [1usize, 2, 3, 4, 7, 16, 33, 128, 1000, 4999] {
            if m <= n / 2 {
                let got = total::totvar(&x, m, tau0).unwrap();
                let want = slow::totvar(&x, m, tau0);
                assert!((got / want - 1.0).abs() < 1e-10, "totvar n={n} m={m}");
            }
            // the direct run sums are O(N·m²) in the slow form: small m and N only
            if m <= n / 3 && n * m * m <= 2_000_000 {
                let (got, runs) = total::mtotvar(&x, m, tau0).unwrap();
                assert_eq!(runs, n + 1 - 3 * m);
                let want = slow::mtotvar(&x, m, tau0);
                assert!((got / want - 1.0).abs() < 1e-9, "mtotvar n={n} m={m}");
                let (got, _) = total::htotvar(&x, m).unwrap();
                let want = slow::htotvar(&x, m);
                assert!((got / want - 1.0).abs() < 1e-9, "htotvar n={n} m={m}");
            }
        }
    }
}

/// The fast Thêo1 against the direct double sum on random series up to 10⁴ samples, every even
/// m of an octave-and-between grid, to 1e-10 relative (the largest difference seen: printed).
#[test]
fn the_fast_theo1_equals_the_direct_sum_on_random_series() {
    let mut worst = 0.0f64;
    for (n, seed) in [(12usize, 5u64), (101, 6), (1000, 7), (4097, 8), (10_000, 9)] {
        let x = random_phase(n, seed);
        let ms: Vec<usize> = (1..=14)
            .flat_map(|k| [1usize << k, 3 << (k - 1)])
            .map(|m| m + m % 2)
            .filter(|&m| m >= 2 && m < n)
            .collect();
        let fast = total::theo1_sums(&x, &ms);
        for (&m, f) in ms.iter().zip(&fast) {
            let want = total::theo1_direct(&x, m).unwrap();
            let rel = (f.unwrap() / want - 1.0).abs();
            worst = worst.max(rel);
            assert!(rel < 1e-10, "n={n} m={m}: {rel:e}");
        }
    }
    eprintln!("fast Thêo1 against the direct sum: largest relative difference {worst:.1e}");
}

/// 1 and 2 threads give the same bits.
#[test]
fn the_total_estimators_do_not_depend_on_the_thread_count() {
    let x = random_phase(3000, 11);
    let y: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let ms = [1usize, 2, 4, 8, 16, 32, 64, 128, 256, 512];
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                [F::Totdev, F::Mtotdev, F::Htotdev, F::Theo1, F::Theoh]
                    .map(|e| family_deviation(&y, 10.0, e, &ms))
            })
    };
    assert_eq!(run(1), run(2));
}

/// ThêoH by construction: the overlapping Allan deviation up to the crossover, the corrected
/// Thêo1 beyond it, each at its own τ.
#[test]
fn theoh_is_allan_then_corrected_theo1() {
    let x = random_phase(5000, 12);
    let y: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let rate = 4.0;
    let ms: Vec<usize> = (0..11).map(|k| 1usize << k).collect();
    let h = family_deviation(&y, 1.0 / rate, F::Theoh, &ms);
    let t1 = family_deviation(&y, 1.0 / rate, F::Theo1, &ms);
    let curve =
        gyrolab::core::allan::allan_deviation(&y, rate, Default::default(), &Default::default())
            .unwrap();
    // the last octave with ≥ 10 cluster means of N = 5000 phase points: m = 256
    let cross = 256;
    let mut allan_part = 0;
    let mut theo_part = 0;
    for p in &h {
        if p.m <= cross && (p.tau_s - p.m as f64 / rate).abs() < 1e-12 {
            let a = curve.points.iter().find(|q| q.m == p.m).unwrap();
            assert!((p.value / a.adev - 1.0).abs() < 1e-9, "m={}", p.m);
            allan_part += 1;
        } else {
            assert!(p.tau_s > cross as f64 / rate, "m={} τ={}", p.m, p.tau_s);
            let t = t1.iter().find(|q| q.m == p.m).unwrap();
            assert_eq!(p.value, t.value);
            assert_eq!(p.bias, t.bias);
            theo_part += 1;
        }
    }
    assert!(
        allan_part >= 8 && theo_part >= 3,
        "{allan_part} {theo_part}"
    );
}

/// Too short for an estimator: an empty curve with a warning, never a panic.
#[test]
fn too_short_series_give_empty_curves() {
    for n in 0..14 {
        let y: Vec<f64> = (0..n).map(|k| (k as f64).sin()).collect();
        for est in [
            F::Totdev,
            F::Mtotdev,
            F::Ttotdev,
            F::Htotdev,
            F::Theo1,
            F::Theoh,
        ] {
            let d = gyrolab::core::noise::family::deviation(
                &y,
                1.0,
                gyrolab::core::units::Unit::DegPerS,
                est,
                &[1, 2, 4, 8],
            );
            if d.points.is_empty() {
                assert!(!d.warnings.is_empty(), "{est:?} n={n}");
            }
            assert!(
                d.points.iter().all(|p| p.value.is_finite()),
                "{est:?} n={n}"
            );
        }
    }
}

/// K from OADEV and from ThêoH on 20 simulated 2 h logs of N + K (10 Hz; N = 0.005 deg/√s,
/// K = 2e-5 deg/s/√s, whose line crosses N's at √3·N/K ≈ 430 s; `K_SIM=3e-5` etc. to try
/// others): the median error and 16–84 % spread of K from each five-term fit, and how often each
/// resolves K (its 68 % interval excludes 0 and its half-width is under 50 % of the value).
/// Measured (one-pass fits, ThêoH's Thêo1 points fitted raw with Thêo1's own relations):
///
/// | K | OADEV: resolved, median error | ThêoH: resolved, median error |
/// |---|---|---|
/// | 1e-5 | 1/20, 100 % | 0/20, 100 % |
/// | 2e-5 | 6/20, 53.4 % | 4/20, 75.9 % |
/// | 3e-5 | 12/20, 36.7 % | 11/20, 53.8 % |
/// | 1e-4 | 19/20, 14.6 % | 19/20, 15.6 % |
///
/// The issue asks ThêoH to resolve K more often with a smaller median error; on these logs it
/// does not: its K is biased low (16–84 % of the error −100 … −51 % at 2e-5, against −100 … −19 %
/// for OADEV). This test records the comparison: the K is one the Allan fit leaves unresolved on
/// most seeds, and the two resolve it on counts within 4 of each other — a change in either
/// shows here.
#[test]
fn theoh_and_oadev_resolve_k_of_n_plus_k_logs() {
    use gyrolab::core::allan::{AllanOptions, TauGrid, allan_deviation};
    use gyrolab::core::noise::family::deviation;
    use gyrolab::core::noise::fit::{FitWeights, fit_terms};
    use gyrolab::core::simulate::{SimSpec, simulate};
    use gyrolab::core::units::{Term, Unit};
    let k_sim: f64 = std::env::var("K_SIM")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2e-5);
    let resolved = |v: f64, lo: Option<f64>, hi: Option<f64>| match (lo, hi) {
        (Some(l), Some(h)) => v > 0.0 && l > 0.0 && (h - l) / 2.0 < 0.5 * v,
        _ => false,
    };
    let (mut ea, mut et) = (vec![], vec![]);
    let (mut ra, mut rt) = (0, 0);
    // how often the 68 % interval holds the truth
    let covers = |lo: Option<f64>, hi: Option<f64>| {
        lo.zip(hi).is_some_and(|(l, h)| l <= k_sim && k_sim <= h)
    };
    let (mut ca, mut ct) = (0, 0);
    for seed in 0..20 {
        let spec = SimSpec {
            rate_hz: 10.0,
            duration_s: 7200.0,
            units: Unit::DegPerS,
            terms: Terms::default().with(Term::N, 0.005).with(Term::K, k_sim),
            seed: 300 + seed,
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
        let fit = fit_terms(&curve, FitWeights::Edf).unwrap();
        let ka = &fit.terms[Term::K];
        let kav = ka.value.unwrap_or(0.0);
        ra += usize::from(resolved(kav, ka.lo, ka.hi));
        ca += usize::from(covers(ka.lo, ka.hi));
        ea.push(kav / k_sim - 1.0);
        let ms: Vec<usize> = curve.points.iter().map(|p| p.m).collect();
        let d = deviation(&y, 10.0, Unit::DegPerS, F::Theoh, &ms);
        let terms = d.terms.unwrap();
        let kt = terms.iter().find(|t| t.term == Term::K).unwrap();
        let ktv = kt.value.unwrap_or(0.0);
        rt += usize::from(resolved(ktv, kt.lo, kt.hi));
        ct += usize::from(covers(kt.lo, kt.hi));
        et.push(ktv / k_sim - 1.0);
    }
    let summary = |v: &mut Vec<f64>| {
        let mut abs: Vec<f64> = v.iter().map(|e| e.abs()).collect();
        abs.sort_by(f64::total_cmp);
        v.sort_by(f64::total_cmp);
        ((abs[9] + abs[10]) / 2.0, v[3], v[16])
    };
    let (ma, a16, a84) = summary(&mut ea);
    let (mt, t16, t84) = summary(&mut et);
    eprintln!(
        "K from OADEV: median |error| {:.1} %, 16–84 % of the error {:+.0} … {:+.0} %, resolved on {ra}/20, interval holds K on {ca}/20",
        100.0 * ma,
        100.0 * a16,
        100.0 * a84
    );
    eprintln!(
        "K from ThêoH: median |error| {:.1} %, 16–84 % of the error {:+.0} … {:+.0} %, resolved on {rt}/20, interval holds K on {ct}/20",
        100.0 * mt,
        100.0 * t16,
        100.0 * t84
    );
    assert!(
        ra <= 10,
        "the Allan fit resolves K on {ra}/20: K is too large for this test"
    );
    assert!(
        rt.abs_diff(ra) <= 4,
        "ThêoH resolves K on {rt}/20, OADEV on {ra}/20"
    );
    assert!(mt.is_finite() && ma.is_finite());
}
