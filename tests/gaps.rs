//! Logs with holes: time gaps found in the time column and never bridged, ranges excluded, and
//! the Allan family counting only the differences whose clusters lie within one kept run —
//! each checked against a direct enumeration of the valid terms.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use gyrolab::core::allan::Estimator;
use gyrolab::core::allan::family::FamilyEstimator;
use gyrolab::core::log::{LoadOptions, load};
use gyrolab::core::noise::settings::AllanSettings;
use gyrolab::core::noise::{allan_report, fit::TermSet};
use gyrolab::core::segments::Run;
use gyrolab::core::simulate::{Rng, SimSpec, simulate};
use gyrolab::core::units::{Term, Terms};
use std::io::Write;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gyrolab-gaps-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A CSV `t,gyro` at `rate` Hz of `y`, the rows of grid positions in `holes` (half-open, in
/// samples) absent; returns the path and the runs the holes leave (the oracle's, made here
/// from the holes, not by gyrolab's gap rule).
fn csv_with_holes(path: &Path, y: &[f64], rate: f64, holes: &[(u64, u64)]) -> Vec<Run> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(f, "t,gyro").unwrap();
    let mut runs: Vec<Run> = Vec::new();
    let mut g = 0u64;
    for (k, &v) in y.iter().enumerate() {
        while let Some(&(a, b)) = holes.iter().find(|h| h.0 <= g && g < h.1) {
            debug_assert!(a <= g);
            g = b;
        }
        match runs.last_mut() {
            Some(r) if r.end_at() == g => r.len += 1,
            _ => runs.push(Run::new(k, 1, g)),
        }
        writeln!(f, "{:.6},{v:e}", g as f64 / rate).unwrap();
        g += 1;
    }
    runs
}

/// White noise with a random walk: the long τ matter.
fn noise(seed: u64, n: usize) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    let mut w = 0.0;
    (0..n)
        .map(|_| {
            w += 0.03 * rng.normal();
            0.2 + rng.normal() + w
        })
        .collect()
}

/// The direct sums of a family member over the runs: every term enumerated, each lying within
/// one run's phase (x of run r: r.len + 1 points), as (Σ, count).
fn family_oracle(y: &[f64], runs: &[Run], tau0: f64, est: FamilyEstimator, m: usize) -> f64 {
    let tau = m as f64 * tau0;
    let (mut s, mut c) = (0.0, 0usize);
    for r in runs {
        let mut x = vec![0.0];
        for v in &y[r.range()] {
            let last = *x.last().unwrap();
            x.push(last + v * tau0);
        }
        let n = x.len();
        match est {
            FamilyEstimator::Mdev | FamilyEstimator::Tdev => {
                for j in 0..(n + 1).saturating_sub(3 * m) {
                    let inner: f64 = (j..j + m)
                        .map(|i| x[i + 2 * m] - 2.0 * x[i + m] + x[i])
                        .sum();
                    s += inner * inner;
                    c += 1;
                }
            }
            FamilyEstimator::Ohdev | FamilyEstimator::Hdev => {
                let stride = if est == FamilyEstimator::Hdev { m } else { 1 };
                for i in (0..n.saturating_sub(3 * m)).step_by(stride) {
                    s += (x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i]).powi(2);
                    c += 1;
                }
            }
            _ => unreachable!(),
        }
    }
    match est {
        FamilyEstimator::Mdev => (s / (2.0 * (m * m) as f64 * tau * tau * c as f64)).sqrt(),
        FamilyEstimator::Tdev => {
            tau * (s / (2.0 * (m * m) as f64 * tau * tau * c as f64)).sqrt() / 3f64.sqrt()
        }
        _ => (s / (6.0 * tau * tau * c as f64)).sqrt(),
    }
}

#[test]
fn a_csv_with_holes_is_read_in_runs_and_every_estimator_counts_only_the_terms_within_them() {
    let d = dir();
    let rate = 50.0;
    let y = noise(5, 20_000);
    // several short holes (1, 2 and 7 samples) and one long one (30 s)
    let holes = [(900, 901), (4000, 4002), (7777, 7784), (12_000, 13_500)];
    let path = d.join("holes.csv");
    let runs = csv_with_holes(&path, &y, rate, &holes);
    assert_eq!(runs.len(), 5);
    let s = load(&path, &LoadOptions::default()).unwrap();
    assert_eq!(s.samples.len(), y.len());
    assert!((s.rate_hz - rate).abs() < 1e-6, "{}", s.rate_hz);
    assert_eq!(s.runs(), runs, "the gap rule finds the holes written");
    let mut settings = AllanSettings::default();
    settings.allan.grid = gyrolab::core::allan::TauGrid::Log(6);
    settings.deviations = vec![
        FamilyEstimator::Mdev,
        FamilyEstimator::Tdev,
        FamilyEstimator::Hdev,
        FamilyEstimator::Ohdev,
    ];
    for est in [Estimator::Overlapping, Estimator::NonOverlapping] {
        settings.allan.estimator = est;
        let rep = allan_report(&s, &settings).unwrap();
        // the report says what was kept
        let seg = &rep.allan.segments;
        assert_eq!(seg.gaps.len(), 4);
        assert!((seg.kept_s - y.len() as f64 / rate).abs() < 1e-6);
        assert!(
            (seg.gaps[3][0] - 12_000.0 / rate).abs() < 1e-6,
            "{:?}",
            seg.gaps
        );
        assert!(
            (seg.gaps[3][1] - 13_500.0 / rate).abs() < 1e-6,
            "{:?}",
            seg.gaps
        );
        assert!(rep.allan.points.len() > 12);
        for p in &rep.allan.points {
            let want = gyrolab::core::allan::reference_avar_runs(&y, &runs, p.m, est).unwrap();
            let got = p.adev * p.adev;
            assert!(
                ((got - want) / want).abs() < 1e-12,
                "{est:?} m {}: {got} vs {want}",
                p.m
            );
        }
        for dev in &rep.deviations {
            assert!(!dev.points.is_empty(), "{:?}", dev.estimator);
            for p in &dev.points {
                let want = family_oracle(&y, &runs, 1.0 / rate, dev.estimator, p.m);
                assert!(
                    ((p.value - want) / want).abs() < 1e-9,
                    "{:?} m {}: {} vs {want}",
                    dev.estimator,
                    p.m,
                    p.value
                );
                assert!(
                    p.edf.is_some_and(|e| e > 0.0),
                    "{:?} m {}",
                    dev.estimator,
                    p.m
                );
            }
        }
    }
    // the bridged estimate (the same samples read without their time column) differs: the
    // random walk across the 30 s hole makes a step
    let bridged = gyrolab::core::allan::allan_deviation(
        &y,
        rate,
        gyrolab::core::units::Unit::DegPerS,
        &gyrolab::core::allan::AllanOptions::default(),
    )
    .unwrap();
    let aware = allan_report(&s, &AllanSettings::default()).unwrap();
    let m = aware.allan.points.last().unwrap().m;
    let b = bridged.points.iter().find(|p| p.m == m).unwrap();
    let a = aware.allan.points.iter().find(|p| p.m == m).unwrap();
    assert_ne!(a.adev, b.adev);
}

#[test]
fn stamp_jitter_is_not_a_gap_and_a_dropped_cell_is_not_one_either() {
    let d = dir();
    let mut rng = Rng::new(8);
    let n = 5000;
    // 100 Hz stamps with 15 % jitter (a stamp taken on receipt), one sample missing at 2000
    let path = d.join("jitter.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    writeln!(f, "t,gyro").unwrap();
    for k in (0..n).filter(|&k| k != 2000) {
        let t = k as f64 * 0.01 + 0.0015 * rng.normal();
        let v = if k == 3000 {
            "nan".to_string()
        } else {
            format!("{}", rng.normal())
        };
        writeln!(f, "{t:.6},{v}").unwrap();
    }
    drop(f);
    let s = load(&path, &LoadOptions::default()).unwrap();
    let runs = s.runs();
    assert_eq!(runs.len(), 2, "{runs:?}");
    assert_eq!(runs[1].at, 2001, "{runs:?}");
    let rep = s.segments.report(s.samples.len(), s.rate_hz);
    assert_eq!(rep.dropped_cells, 1);
    assert_eq!(rep.gaps.len(), 1);
}

/// The fill rule straight from its definition, on runs laid on the grid (None: a dropped cell):
/// cluster means over the present samples, a cluster counted where at least ⌈m/2⌉ of its m
/// cells hold one, each squared difference less the white variance its partial clusters add
/// (ŵ Σ w_j²(1/p_j − 1/m), ŵ half the mean squared step between adjacent present samples);
/// order 1 is the Allan variance (pairs), order 2 the Hadamard (triples), with starts every
/// `stride` cells. Where the noise at m is angle noise (`alpha` ≥ 1), complete clusters only and
/// no correction.
fn fill_oracle(
    runs: &[Vec<Option<f64>>],
    m: usize,
    order: usize,
    stride: usize,
    alpha: i32,
) -> f64 {
    let angle_noise = alpha >= 1;
    let need = if angle_noise { m } else { m.div_ceil(2).max(1) };
    let steps: Vec<f64> = runs
        .iter()
        .flat_map(|g| g.windows(2).filter_map(|w| Some(w[1]? - w[0]?)))
        .collect();
    let white = if angle_noise {
        0.0
    } else {
        steps.iter().map(|d| d * d).sum::<f64>() / (2.0 * steps.len() as f64)
    };
    let weights: &[f64] = if order == 1 {
        &[-1.0, 1.0]
    } else {
        &[1.0, -2.0, 1.0]
    };
    let (mut s, mut c) = (0.0, 0usize);
    for g in runs {
        let mean = |k: usize| {
            let p: Vec<f64> = g[k..k + m].iter().flatten().copied().collect();
            (p.len() >= need).then(|| (p.iter().sum::<f64>() / p.len() as f64, p.len()))
        };
        let mut k = 0;
        while k + (order + 1) * m <= g.len() {
            let v: Option<Vec<(f64, usize)>> = (0..=order).map(|j| mean(k + j * m)).collect();
            if let Some(v) = v {
                let d: f64 = v.iter().zip(weights).map(|(x, w)| w * x.0).sum();
                let extra: f64 = v
                    .iter()
                    .zip(weights)
                    .map(|(x, w)| w * w * (1.0 / x.1 as f64 - 1.0 / m as f64))
                    .sum();
                s += d * d - white * extra;
                c += 1;
            }
            k += stride;
        }
    }
    let norm = if order == 1 { 2.0 } else { 6.0 };
    s / (norm * c as f64)
}

#[test]
fn dropped_cells_keep_their_place_in_time_and_clusters_follow_the_fill_rule() {
    let d = dir();
    let mut rng = Rng::new(31);
    let rate = 10.0;
    let n_grid = 24_000usize;
    let y = noise(12, n_grid);
    // rows absent (time gaps) at grid [5000, 5040) and [15000, 15003); NaN cells: about 2 %
    // isolated, and a burst of 40 at 9000
    let absent = |g: usize| (5000..5040).contains(&g) || (15000..15003).contains(&g);
    let nan: Vec<bool> = (0..n_grid)
        .map(|g| rng.uniform() < 0.02 || (9000..9040).contains(&g))
        .collect();
    let path = d.join("dropped.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    writeln!(f, "t,gyro").unwrap();
    // the oracle's runs on the grid, split at the time gaps only
    let mut runs: Vec<Vec<Option<f64>>> = vec![vec![]];
    for g in 0..n_grid {
        if absent(g) {
            if !runs.last().unwrap().is_empty() {
                runs.push(vec![]);
            }
            continue;
        }
        let t = g as f64 / rate;
        if nan[g] {
            writeln!(f, "{t:.6},nan").unwrap();
            runs.last_mut().unwrap().push(None);
        } else {
            writeln!(f, "{t:.6},{:e}", y[g]).unwrap();
            runs.last_mut().unwrap().push(Some(y[g]));
        }
    }
    drop(f);
    let s = load(&path, &LoadOptions::default()).unwrap();
    let kept = s.runs();
    assert_eq!(
        kept.len(),
        3,
        "two time gaps, and no run cut at a NaN: {kept:?}"
    );
    for (r, g) in kept.iter().zip(&runs) {
        assert_eq!(r.span(), g.len(), "a run's holes keep their cells");
        assert_eq!(r.len, g.iter().flatten().count());
    }
    assert_eq!(kept[1].at, 5040);
    let mut settings = AllanSettings {
        deviations: vec![FamilyEstimator::Ohdev, FamilyEstimator::Hdev],
        ..AllanSettings::default()
    };
    for est in [Estimator::Overlapping, Estimator::NonOverlapping] {
        settings.allan.estimator = est;
        let rep = allan_report(&s, &settings).unwrap();
        let seg = &rep.allan.segments;
        assert_eq!(seg.dropped_cells, nan.iter().filter(|v| **v).count());
        assert!(
            (seg.kept[1][0] - 504.0).abs() < 1e-9 && (seg.kept[1][1] - 1500.0).abs() < 1e-9,
            "{:?}",
            seg.kept
        );
        assert!(rep.allan.points.len() > 10);
        let stride = |m: usize| if est == Estimator::Overlapping { 1 } else { m };
        for p in &rep.allan.points {
            let want = fill_oracle(&runs, p.m, 1, stride(p.m), p.alpha);
            let got = p.adev * p.adev;
            assert!(
                ((got - want) / want).abs() < 1e-12,
                "{est:?} m {}: {got} vs {want}",
                p.m
            );
            assert!(p.edf.is_some_and(|e| e > 0.0));
        }
        for dev in &rep.deviations {
            assert!(dev.points.len() > 8, "{:?}", dev.estimator);
            for p in &dev.points {
                let stride = if dev.estimator == FamilyEstimator::Hdev {
                    p.m
                } else {
                    1
                };
                let want = fill_oracle(&runs, p.m, 2, stride, p.alpha.unwrap()).sqrt();
                assert!(
                    ((p.value - want) / want).abs() < 1e-12,
                    "{:?} m {}: {} vs {want}",
                    dev.estimator,
                    p.m,
                    p.value
                );
            }
        }
        assert!(
            rep.allan
                .warnings
                .iter()
                .any(|w| w.contains("at least 50 %")),
            "{:?}",
            rep.allan.warnings
        );
    }
    // angle noise (white PM: rates that are differences of white angles) with dropped cells:
    // where the noise is identified as such, complete clusters only
    let theta: Vec<f64> = (0..=8000).map(|_| rng.normal()).collect();
    let path = d.join("white_pm.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    writeln!(f, "t,gyro").unwrap();
    let mut pm: Vec<Option<f64>> = Vec::new();
    for k in 0..8000 {
        let v = (theta[k + 1] - theta[k]) * rate + 0.3 * rng.normal();
        let drop = k > 0 && k < 7999 && rng.uniform() < 0.02;
        writeln!(
            f,
            "{:.6},{}",
            k as f64 / rate,
            if drop { "nan".into() } else { format!("{v:e}") }
        )
        .unwrap();
        pm.push((!drop).then_some(v));
    }
    drop(f);
    let s = load(&path, &LoadOptions::default()).unwrap();
    let rep = allan_report(&s, &AllanSettings::default()).unwrap();
    assert!(
        rep.allan.points.iter().any(|p| p.alpha >= 1),
        "white PM identified at short τ"
    );
    for p in &rep.allan.points {
        let want = fill_oracle(std::slice::from_ref(&pm), p.m, 1, 1, p.alpha);
        let got = p.adev * p.adev;
        assert!(
            ((got - want) / want).abs() < 1e-12,
            "white PM m {}: {got} vs {want}",
            p.m
        );
    }
    // outliers removed before the analysis are dropped cells too, at their own places
    let mut z = noise(13, 6000);
    z[3000] += 500.0;
    z[3001] += 500.0;
    let (_, out) = gyrolab::core::preprocess::remove_outliers(&z);
    assert!(out.contains(&3000) && out.contains(&3001));
    let path = d.join("spikes.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    writeln!(f, "t,gyro").unwrap();
    for (k, v) in z.iter().enumerate() {
        writeln!(f, "{:.6},{v:e}", k as f64 / rate).unwrap();
    }
    drop(f);
    let series = load(&path, &LoadOptions::default()).unwrap();
    let settings = AllanSettings {
        input: gyrolab::core::noise::settings::AllanInput::OutliersRemoved,
        ..AllanSettings::default()
    };
    let rep = allan_report(&series, &settings).unwrap();
    let mut grid: Vec<Option<f64>> = z.iter().map(|v| Some(*v)).collect();
    for &k in &out {
        grid[k] = None;
    }
    // a removed first or last sample shortens the run instead
    while grid.last() == Some(&None) {
        grid.pop();
    }
    let lead = grid.iter().take_while(|v| v.is_none()).count();
    let grid = vec![grid[lead..].to_vec()];
    for p in &rep.allan.points {
        let want = fill_oracle(&grid, p.m, 1, 1, p.alpha);
        let got = p.adev * p.adev;
        assert!(
            ((got - want) / want).abs() < 1e-12,
            "m {}: {got} vs {want}",
            p.m
        );
    }
}

/// The five-term fit of a series.
fn fit_of(s: &gyrolab::core::log::Series) -> (TermSet, f64) {
    let rep = allan_report(s, &AllanSettings::default()).unwrap();
    (rep.noise.fit.unwrap(), rep.allan.segments.kept_s)
}

#[test]
fn excluding_a_bias_step_brings_the_terms_back_to_the_clean_log() {
    let spec = SimSpec {
        rate_hz: 100.0,
        duration_s: 3600.0,
        terms: Terms::default()
            .with(Term::N, 0.005)
            .with(Term::B, 0.001)
            .with(Term::K, 2e-5),
        seed: 21,
        ..SimSpec::default()
    };
    let clean = common::series_of(&spec);
    let mut stepped = clean.clone();
    // someone touched the bench from 1500 s to 1700 s: a 0.05 deg/s bias step
    for v in &mut stepped.samples[150_000..170_000] {
        *v += 0.05;
    }
    let mut excluded = stepped.clone();
    excluded.exclude(&"1500:1700".parse().unwrap()).unwrap();
    let (fc, _) = fit_of(&clean);
    let (fs, _) = fit_of(&stepped);
    let (fe, kept) = fit_of(&excluded);
    assert!((kept - 3400.0).abs() < 1e-9, "{kept}");
    let within = |t: Term, f: &TermSet| {
        let (c, e) = (fc.get(t).unwrap(), f.get(t).unwrap());
        let (cv, ev) = (c.value.unwrap(), e.value.unwrap_or(0.0));
        // the two estimates' intervals overlap
        let (clo, chi) = (c.lo.unwrap_or(cv), c.hi.unwrap_or(cv));
        let (elo, ehi) = (e.lo.unwrap_or(ev), e.hi.unwrap_or(ev));
        elo <= chi && clo <= ehi
    };
    for t in [Term::N, Term::B, Term::K] {
        assert!(
            within(t, &fe),
            "{t:?}: clean {:?}, excluded {:?}",
            fc.get(t),
            fe.get(t)
        );
    }
    // and the step, kept, is what moved them: the test can fail
    assert!(
        [Term::B, Term::K, Term::R]
            .iter()
            .any(|&t| fs.get(t).is_some() && !within(t, &fs)),
        "the stepped log's terms should differ from the clean one's"
    );
    let _ = simulate(&spec).unwrap();
}

#[test]
fn exclude_on_the_command_line_and_from_a_file() {
    let d = dir();
    let log = common::simulated_log(
        &d,
        "ex.csv",
        &[
            "--duration",
            "600",
            "--rate",
            "50",
            "--n",
            "0.01",
            "--seed",
            "3",
        ],
    );
    let v = common::json_of(&[
        "allan",
        log.to_str().unwrap(),
        "--exclude",
        "0:60,300:330",
        "--json",
    ]);
    let seg = &v["allan"]["segments"];
    assert_eq!(seg["excluded"].as_array().unwrap().len(), 2, "{seg}");
    assert!(
        (seg["kept_s"].as_f64().unwrap() - 510.0).abs() < 1e-6,
        "{seg}"
    );
    assert_eq!(seg["kept"][0][0].as_f64().unwrap(), 60.0);
    let file = d.join("ex.txt");
    std::fs::write(&file, "# warm-up\n0:60\n300:330  # the door\n").unwrap();
    let w = common::json_of(&[
        "allan",
        log.to_str().unwrap(),
        "--exclude-file",
        file.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(w["allan"]["segments"], v["allan"]["segments"]);
    assert_eq!(w["allan"]["points"], v["allan"]["points"]);
    // bad exclusions: a clear error, never a panic
    for bad in ["60:0", "x:5", "0:1e9"] {
        let out = common::bin()
            .args(["allan", log.to_str().unwrap(), "--exclude", bad])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("exclu"), "{bad}: {err}");
    }
    // leaving fewer samples than the shortest τ needs
    let out = common::bin()
        .args(["allan", log.to_str().unwrap(), "--exclude", "0:599.9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("too few samples"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn angle_input_with_gaps_matches_allantools_gradev() {
    // tests/data/gaps/make_gradev.py wrote the phase (rows of missing points absent) and
    // allantools' gradev of it
    let here = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gaps");
    let refs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(here.join("gradev.json")).unwrap()).unwrap();
    let s = load(
        &here.join("phase_gaps.csv"),
        &LoadOptions {
            quantity: gyrolab::core::log::Quantity::Angle,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.runs().len(), 6, "{:?}", s.runs());
    assert!(s.segments.phase_starts().is_some());
    let rep = allan_report(&s, &AllanSettings::default()).unwrap();
    assert!(
        rep.allan.warnings.iter().any(|w| w.contains("gradev")),
        "{:?}",
        rep.allan.warnings
    );
    let mut compared = 0;
    for r in refs["points"].as_array().unwrap() {
        let m = r["m"].as_u64().unwrap() as usize;
        let Some(p) = rep.allan.points.iter().find(|p| p.m == m) else {
            continue;
        };
        let want = r["dev"].as_f64().unwrap();
        assert!(
            ((p.adev - want) / want).abs() < 1e-9,
            "m {m}: {} vs gradev {want}",
            p.adev
        );
        assert_eq!(p.terms as u64, r["n"].as_u64().unwrap(), "m {m}");
        compared += 1;
    }
    assert!(compared >= 8, "{compared} τ compared");
    // each run alone (rates differenced within runs, pooled) is a smaller set of terms: fewer
    // at every τ past the first, where a difference spans points a hole may hold
    let per_run = gyrolab::core::allan::allan_deviation_runs(
        &s.samples,
        &s.runs(),
        1.0,
        s.units,
        &Default::default(),
    )
    .unwrap();
    for p in per_run.points.iter().filter(|p| p.m > 1) {
        let q = rep.allan.points.iter().find(|q| q.m == p.m).unwrap();
        assert!(p.terms < q.terms, "m {}: {} vs {}", p.m, p.terms, q.terms);
    }
}

/// `gyrolab inspect` on a file: (exit code, its JSON).
fn inspect_json(args: &[&str]) -> (Option<i32>, serde_json::Value) {
    let out = common::bin()
        .arg("inspect")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code(), v)
}

fn kinds(v: &serde_json::Value) -> Vec<String> {
    v["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["kind"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn inspect_names_every_finding_of_a_damaged_log_and_none_of_a_clean_one() {
    let d = dir();
    let mut rng = Rng::new(12);
    let n = 20_000;
    let path = d.join("damaged.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    writeln!(f, "t,gyro_x_dps").unwrap();
    for k in (0..n).filter(|k| !(10_000..10_003).contains(k)) {
        let t = match k {
            12_000 => 119.99, // repeated: the stamp of sample 11 999
            15_000 => 149.5,  // backward
            _ => k as f64 * 0.01,
        };
        let v = match k {
            7000 => "nan".to_string(),
            5000..5050 => "300".to_string(), // at the rail
            _ => format!("{}", (0.3 * rng.normal() / 0.05).round() * 0.05),
        };
        writeln!(f, "{t:.2},{v}").unwrap();
    }
    drop(f);
    let (code, v) = inspect_json(&[path.to_str().unwrap()]);
    assert_eq!(code, Some(3), "{v}");
    let k = kinds(&v);
    for want in [
        "gap",
        "backward_stamp",
        "repeated_stamp",
        "dropped_cells",
        "saturation",
        "quantisation",
    ] {
        assert!(k.contains(&want.to_string()), "{want} missing from {k:?}");
    }
    let gap = &v["findings"].as_array().unwrap()[k.iter().position(|k| k == "gap").unwrap()];
    assert_eq!(gap["count"], 1);
    // (on the sample grid: the dropped cell at 70 s keeps its place, so the gap lies at 100 s)
    assert!(
        (gap["at_s"].as_f64().unwrap() - 100.0).abs() < 1e-9,
        "{gap}"
    );
    let sat = &v["findings"].as_array().unwrap()[k.iter().position(|k| k == "saturation").unwrap()];
    assert_eq!(sat["count"], 50);
    assert!((v["channels"][0]["quantisation"].as_f64().unwrap() - 0.05).abs() < 1e-9);
    assert_eq!(v["clock"]["repeated"], 1);
    assert_eq!(v["clock"]["backward"], 1);

    // a clean log of white noise: nothing to read, exit 0
    let clean = common::simulated_log(
        &d,
        "clean.csv",
        &[
            "--duration",
            "600",
            "--rate",
            "50",
            "--n",
            "0.01",
            "--seed",
            "4",
        ],
    );
    let (code, v) = inspect_json(&[clean.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{v}");
    assert!(v["findings"].as_array().unwrap().is_empty(), "{v}");
    assert_eq!(v["usable"], true);

    // a plain column of numbers (no header, no time column) with its rate
    let plain = d.join("plain.txt");
    let text: String = (0..2000).map(|_| format!("{}\n", rng.normal())).collect();
    std::fs::write(&plain, text).unwrap();
    let (code, v) = inspect_json(&[plain.to_str().unwrap(), "--rate", "10"]);
    assert_eq!(code, Some(0), "{v}");
    assert_eq!(v["channels"][0]["samples"], 2000);

    // a log too short for its terms: information only, still exit 0
    let short = common::simulated_log(
        &d,
        "short-k.csv",
        &[
            "--duration",
            "300",
            "--rate",
            "50",
            "--n",
            "0.01",
            "--k",
            "2e-4",
            "--seed",
            "5",
        ],
    );
    let (code, v) = inspect_json(&[short.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{v}");
    assert_eq!(kinds(&v), vec!["short_for_term"], "{v}");
    assert!(
        v["findings"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("K is not resolved"),
        "{v}"
    );

    // the wrong topic of a bag: it cannot be read (exit 2), and the message lists the topics
    let bag = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/imu/rosbags_lz4.bag");
    let out = common::bin()
        .args(["inspect", bag.to_str().unwrap(), "--topic", "/nope"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nope") && err.contains("/imu"), "{err}");
}

#[test]
fn saturation_raises_no_false_alarm_on_simulated_noise() {
    // 24 channels of 1 h at 100 Hz (four lots of six), white plus a little random walk,
    // quantised from 0.05 σ to 2 σ: the rule (a run of 10 at the extreme, 6 robust σ out)
    // never fires (examples/inspect_false_alarms.rs runs 600)
    let mut alarms = 0;
    for c in 0..24u64 {
        let mut rng = Rng::new(900 + c);
        let q = 0.05 * 40f64.powf((c % 12) as f64 / 11.0);
        let mut w = 0.0;
        let y: Vec<f64> = (0..360_000)
            .map(|_| {
                w += 1e-3 * rng.normal();
                ((rng.normal() + w) / q).round() * q
            })
            .collect();
        alarms += usize::from(gyrolab::core::session::inspect::saturation(&y).is_some());
    }
    assert_eq!(alarms, 0);
}

#[test]
fn the_window_and_the_command_line_inspect_alike() {
    // the window shows core's session's inspection; `gyrolab inspect` prints the same call's
    let d = dir();
    let log = common::simulated_log(
        &d,
        "both.csv",
        &[
            "--duration",
            "300",
            "--rate",
            "50",
            "--n",
            "0.01",
            "--seed",
            "6",
        ],
    );
    let opts = LoadOptions {
        exclude: "10:20".parse().unwrap(),
        ..Default::default()
    };
    let s = gyrolab::core::session::Session::open(
        gyrolab::core::session::Source::File(log.clone()),
        gyrolab::core::session::SessionSettings {
            load: opts,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    assert!(s.inspect_ready().is_none(), "made on request");
    let rep = s.inspect();
    let rep = rep.as_ref().as_ref().unwrap();
    let (code, mut cli) = inspect_json(&[log.to_str().unwrap(), "--exclude", "10:20"]);
    assert_eq!(
        code,
        Some(0),
        "an exclusion is the user's choice, not a finding"
    );
    cli.as_object_mut().unwrap().remove("schema_version");
    assert_eq!(serde_json::to_value(rep).unwrap(), cli);
    assert_eq!(rep.channels[0].segments.excluded.len(), 1);
    assert!(s.inspect_ready().is_some());
}

/// Issue 32: the modelling branch of a log with a time gap works on its two kept runs — the
/// ARMA likelihood the sum over the runs (each from its own stationary start), the ACF from the
/// lag products within them, the run test without the segments that straddle the gap, Welch's
/// segments inside the runs, the filters restarted after the gap — each against the same
/// quantity computed here from the runs the CSV was written with.
#[test]
fn the_modelling_branch_of_a_log_with_a_gap_works_on_its_kept_runs() {
    use gyrolab::core::session::analyze::analyze;
    use gyrolab::core::session::settings::{Decimate, Settings};
    use gyrolab::core::timeseries::arma::{Order, loglik, loglik_ranges};
    let rate = 10.0;
    let n = 6000;
    let mut rng = Rng::new(77);
    let mut prev = (0.0, 0.0);
    let y: Vec<f64> = (0..n)
        .map(|_| {
            let e = rng.normal();
            let v = 0.8 * prev.0 + e + 0.3 * prev.1;
            prev = (v, e);
            v
        })
        .collect();
    let path = dir().join("arma_gap.csv");
    // 600 samples (60 s) missing after 2500
    let runs = csv_with_holes(&path, &y, rate, &[(2500, 3100)]);
    assert_eq!(runs.len(), 2);
    let series = load(&path, &LoadOptions::default()).unwrap();
    let mut settings = Settings::default();
    settings.model.preprocess = false;
    settings.model.decimate = Decimate::By(1);
    settings.model.arma_max = Order::new(1, 1);
    let a = analyze(&series, &settings, None, None).unwrap();
    assert_eq!(a.modelling.ranges, 2);
    // mean only: z = y − mean, in the two runs
    let x = &series.samples;
    let mu = x.iter().sum::<f64>() / n as f64;
    let z: Vec<f64> = x.iter().map(|v| v - mu).collect();
    let close = |a: &[f64], b: &[f64], what: &str| {
        assert_eq!(a.len(), b.len(), "{what}");
        for (i, (u, v)) in a.iter().zip(b).enumerate() {
            assert!(
                (u - v).abs() <= 1e-10 * v.abs().max(1e-3),
                "{what} {i}: {u} vs {v}"
            );
        }
    };
    let parts: Vec<&[f64]> = runs.iter().map(|r| &z[r.range()]).collect();
    let fit = a
        .arma
        .fits
        .iter()
        .find(|f| f.order() == Order::new(1, 1))
        .unwrap();
    let want = loglik_ranges(&parts, &fit.ar, &fit.ma, false).unwrap();
    assert!(
        (fit.loglik - want.loglik).abs() < 1e-8,
        "{} vs {}",
        fit.loglik,
        want.loglik
    );
    let bridged = loglik(&z, &fit.ar, &fit.ma, false).unwrap();
    assert!((fit.loglik - bridged.loglik).abs() > 1e-6);
    // the ACF at lag 1 from the products within the runs
    let (mut s0, mut s1) = (0.0, 0.0);
    for p in &parts {
        s0 += p.iter().map(|v| v * v).sum::<f64>();
        s1 += p.windows(2).map(|w| w[0] * w[1]).sum::<f64>();
    }
    assert!(
        (a.acf[1] - s1 / s0).abs() < 1e-12,
        "{} vs {}",
        a.acf[1],
        s1 / s0
    );
    // 20 segments of 330 cells on the 6600-cell grid: 7 (2310–2640), 8 and 9 (–3300) straddle
    assert_eq!((a.stationarity.segments, a.stationarity.dropped), (17, 3));
    // Welch inside the runs
    let psd = a.psd_modelling.as_ref().unwrap();
    let direct = gyrolab::core::spectrum::welch_ranges(
        &z,
        &runs.iter().map(|r| r.range()).collect::<Vec<_>>(),
        rate,
        series.units,
        &Default::default(),
    )
    .unwrap();
    close(&psd.psd, &direct.psd, "PSD");
    assert_eq!(psd.ranges, 2);
    // the Kalman filter starts afresh after the gap: its output there is the filter's on the
    // second run alone
    let t = a.traces.as_ref().unwrap();
    let sel = a
        .arma
        .fits
        .iter()
        .find(|f| f.order() == a.arma.selected)
        .unwrap();
    let ks = gyrolab::core::filter::kalman::KalmanSettings {
        form: a.kalman.form,
        r: a.kalman.r,
        q_scale: a.kalman.q_scale,
        init: gyrolab::core::filter::kalman::KalmanInit::Paper,
    };
    let second = gyrolab::core::filter::kalman::kalman_filter(parts[1], &sel.model(), &ks).unwrap();
    close(
        &t.kalman[runs[1].start..runs[1].start + 50],
        &second.filtered[..50],
        "Kalman after the gap",
    );
}
