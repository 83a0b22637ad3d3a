#![allow(clippy::unwrap_used)]
//! Issue 33, part 1 (begun): the dynamic Allan deviation through the parallel path on 2²⁰
//! samples — each window the estimator on its slice, one thread and two alike — and
//! `gyrolab dynamic`'s JSON against its schema, its bad windows refused.

mod common;

use gyrolab::core::allan;
use gyrolab::core::log::Series;
use gyrolab::core::noise::dynamic::{DynamicOptions, dynamic_allan};
use gyrolab::core::units::Unit;

fn series(n: usize) -> Series {
    let mut rng = gyrolab::core::simulate::Rng::new(12);
    let mut w = 0.0;
    Series::from_samples(
        (0..n)
            .map(|_| {
                w += 1e-3 * rng.normal();
                rng.normal() + w
            })
            .collect(),
        100.0,
        Unit::DegPerS,
        "sim",
    )
}

#[test]
fn the_dynamic_deviation_of_a_long_log_is_each_slices_and_thread_count_free() {
    let s = series(1 << 20);
    let opts = DynamicOptions {
        window_s: Some((1 << 17) as f64 / 100.0),
        step_s: Some((1 << 16) as f64 / 100.0),
        ..Default::default()
    };
    let pool = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| dynamic_allan(&s, &opts).unwrap());
    let two = pool(2).install(|| dynamic_allan(&s, &opts).unwrap());
    assert_eq!(one, two);
    assert_eq!(one.t_center_s.len(), 15);
    let w = 1 << 17;
    for j in [0, 7, 14] {
        let a = j * (1 << 16);
        let c = allan::allan_deviation(
            &s.samples[a..a + w],
            100.0,
            Unit::DegPerS,
            &Default::default(),
        )
        .unwrap();
        for (k, tau) in one.taus.iter().enumerate() {
            let p = c
                .points
                .iter()
                .find(|p| (p.tau - tau).abs() < 1e-12)
                .unwrap();
            let v = one.values[j][k].unwrap();
            assert!(
                (v - p.adev).abs() <= 1e-12 * p.adev,
                "window {j} τ {tau}: {v} vs {}",
                p.adev
            );
        }
    }
}

#[test]
fn gyrolab_dynamic_prints_json_of_its_schema_and_refuses_bad_windows() {
    let dir = std::env::temp_dir().join(format!("gyrolab-dynamic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = common::simulated_log(
        &dir,
        "d.csv",
        &["--duration", "600", "--n", "0.005", "--seed", "5"],
    );
    let log = log.to_str().unwrap();
    let r = common::gyrolab()
        .args(["dynamic", log, "--window", "60", "--step", "30", "--json"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let schema = gyrolab::core::export::schema("dynamic").unwrap();
    let val = jsonschema::validator_for(&schema).unwrap();
    assert!(
        val.is_valid(&v),
        "{:?}",
        val.iter_errors(&v).next().map(|e| e.to_string())
    );
    let d = &v["dynamic"];
    assert_eq!(d["t_center_s"].as_array().unwrap().len(), 19);
    assert_eq!(
        d["values"][0].as_array().unwrap().len(),
        d["taus"].as_array().unwrap().len()
    );
    // N in every window near the simulated 0.005 (deg/s)/√Hz
    for p in d["n_track"].as_array().unwrap() {
        let n = p["value"].as_f64().unwrap();
        assert!((n / 0.005 - 1.0).abs() < 0.15, "{n}");
    }
    // a mutated output fails the schema, so the check can fail
    let mut bad = v.clone();
    bad["dynamic"]["taus"] = serde_json::json!("x");
    assert!(!val.is_valid(&bad));
    for (args, expect) in [
        (vec!["--window", "6000"], "longer than the log"),
        (vec!["--window", "0.01"], "at least 8"),
        (
            vec!["--window", "60", "--step", "0"],
            "step must be a positive",
        ),
        (
            vec!["--window", "60", "--step", "6000"],
            "longer than the log",
        ),
    ] {
        let mut a = vec!["dynamic", log];
        a.extend(args.iter());
        let r = common::gyrolab().args(&a).output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{a:?}: {err}");
        assert!(
            err.contains(expect) && err.contains("d.csv") && !err.contains("panicked"),
            "{a:?}: {err}"
        );
    }
}

/// The log: 2 h at 100 Hz, N = 0.005 °/s/√Hz, K = 2·10⁻⁵ °/s/√s, the white noise doubled
/// after 80 min; W = 600 s, S = 60 s: the N track doubles, and the one change flagged is N's,
/// half made within two windows of 80 min; the same log without the doubling flags nothing.
#[test]
fn a_doubling_of_the_white_noise_is_flagged_where_it_happens() {
    let (fs, n) = (100.0, 720_000);
    let make = |double: bool| {
        let mut rng = gyrolab::core::simulate::Rng::new(31);
        let mut rw = 0.0;
        let mut s = series(0);
        s.samples = (0..n)
            .map(|i| {
                rw += 2e-5 * (1.0f64 / fs).sqrt() * rng.normal();
                let white = 0.005 * fs.sqrt() * rng.normal();
                white
                    * if double && i as f64 / fs >= 4800.0 {
                        2.0
                    } else {
                        1.0
                    }
                    + rw
            })
            .collect();
        s
    };
    let opts = DynamicOptions {
        window_s: Some(600.0),
        step_s: Some(60.0),
        ..Default::default()
    };
    let d = dynamic_allan(&make(true), &opts).unwrap();
    let n_changes: Vec<_> = d.changes.iter().filter(|c| c.term == "N").collect();
    assert_eq!(n_changes.len(), 1, "{:?}", d.changes);
    let c = n_changes[0];
    assert!((c.from_s - 4800.0).abs() <= 120.0, "{c:?}");
    assert!((c.ratio - 2.0).abs() < 0.1 && c.to_s == 7200.0, "{c:?}");
    assert!(
        d.changes.iter().all(|c| c.term == "N" || c.from_s > 4200.0),
        "{:?}",
        d.changes
    );
    let still = dynamic_allan(&make(false), &opts).unwrap();
    assert!(
        still.changes.iter().all(|c| c.term != "N"),
        "{:?}",
        still.changes
    );
}

/// The warm-up: the bias 0.05·e^(−t/120 s) °/s on the same 2 h log; W = 120 s, S = 30 s.
/// The moment the bias settles is defined by the detector's own yardstick: the first boundary b
/// where the warm-up's difference between the means of the windows either side of it,
/// A·e^(−b/τ)(τ/W)(e^(W/τ) − 1)(1 − e^(−W/τ)), falls below z·√2·σ_A(W), with σ_A(W) the noise's
/// (N²/W + K²W/3)^½ and z the detector's; the end found lies within ±60 s of it. Without the warm-up, none is found.
#[test]
fn a_warm_up_is_found_where_its_drift_sinks_into_the_noise() {
    let (fs, n, a, tc) = (100.0, 720_000, 0.05, 120.0);
    let make = |warm: bool| {
        let mut rng = gyrolab::core::simulate::Rng::new(41);
        let mut rw = 0.0;
        let mut s = series(0);
        s.samples = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                rw += 2e-5 * (1.0f64 / fs).sqrt() * rng.normal();
                0.005 * fs.sqrt() * rng.normal() + rw + if warm { a * (-t / tc).exp() } else { 0.0 }
            })
            .collect();
        s
    };
    let opts = DynamicOptions {
        window_s: Some(120.0),
        step_s: Some(30.0),
        warmup_window_s: Some(120.0),
        ..Default::default()
    };
    let d = dynamic_allan(&make(true), &opts).unwrap();
    let wu = d.warmup.clone().expect("a warm-up");
    let w = 120.0;
    let sigma = (0.005f64.powi(2) / w + 4e-10 * w / 3.0).sqrt();
    let gap = (tc / w) * ((w / tc).exp() - 1.0) * (1.0 - (-w / tc).exp());
    let settle = tc * (a * gap / (wu.z * 2f64.sqrt() * sigma)).ln();
    assert!(
        (wu.end_s - settle).abs() <= 60.0,
        "end {} s, settles at {settle:.0} s: {wu:?}",
        wu.end_s
    );
    assert!(
        (wu.sigma_w / sigma - 1.0).abs() < 0.35,
        "{} vs {sigma}",
        wu.sigma_w
    );
    assert!(wu.suggested_exclusion.starts_with("0:"));
    assert!(dynamic_allan(&make(false), &opts).unwrap().warmup.is_none());
}

/// `--plot` writes the heat map and both tracks; the table names the warm-up; `--exclude-warmup`
/// leaves out what `--exclude 0:END` would, and says so; a log without one keeps every second.
#[test]
fn the_warm_up_is_printed_plotted_and_left_out_on_request() {
    let dir = std::env::temp_dir().join(format!("gyrolab-dynamic-wu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = common::warming_csv(&dir);
    let plot = dir.join("heat.svg");
    let r = common::gyrolab()
        .arg("dynamic")
        .arg(&log)
        .arg("--plot")
        .arg(&plot)
        .arg("--report")
        .arg(dir.join("dynamic.html"))
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    let line = text
        .lines()
        .find(|l| l.starts_with("warm-up: the bias settles at "))
        .unwrap_or_else(|| panic!("{text}"));
    let end: f64 = line["warm-up: the bias settles at ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(end > 200.0 && end < 900.0, "{line}");
    for (f, kind) in [
        ("heat.svg", "band"),
        ("heat_n.svg", "markers"),
        ("heat_b.svg", "line"),
    ] {
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(svg.contains(&format!("data-kind=\"{kind}\"")), "{f}");
    }
    // the HTML page: the warm-up's sentence with the same end, the three figures inline
    let html = std::fs::read_to_string(dir.join("dynamic.html")).unwrap();
    let at = html.find("The bias settles at ").unwrap() + "The bias settles at ".len();
    let said: f64 = html[at..].split(' ').next().unwrap().parse().unwrap();
    assert_eq!(said, end);
    assert_eq!(html.matches("<svg").count(), 3);
    // the same changes as the table (the warm-up moves B in the first windows)
    let changes = text.lines().filter(|l| l.starts_with("change: ")).count();
    if changes == 0 {
        assert!(html.contains("No change found."));
    } else {
        assert_eq!(html.matches("<tr>").count(), changes + 1, "{text}");
    }
    let allan = |extra: &[&str]| {
        let r = common::gyrolab()
            .arg("allan")
            .arg(&log)
            .args(extra)
            .arg("--json")
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        serde_json::from_slice::<serde_json::Value>(&r.stdout).unwrap()
    };
    let auto = allan(&["--exclude-warmup"]);
    let by_hand = allan(&["--exclude", &format!("0:{end}")]);
    let kept = |v: &serde_json::Value| v["allan"]["segments"]["kept_s"].as_f64().unwrap();
    assert!(
        (kept(&auto) - (2400.0 - end)).abs() < 0.1,
        "{}",
        kept(&auto)
    );
    assert_eq!(kept(&auto), kept(&by_hand));
    assert_eq!(auto["noise"]["fit"], by_hand["noise"]["fit"]);
    assert!(
        auto.to_string()
            .contains("--exclude-warmup: the bias settles at")
    );
    let whole = allan(&[]);
    assert!(kept(&whole) > kept(&auto));
    // a stationary log: nothing left out, and it says so
    let still = common::simulated_log(
        &dir,
        "still.csv",
        &[
            "--duration",
            "2400",
            "--rate",
            "20",
            "--n",
            "0.005",
            "--seed",
            "8",
        ],
    );
    let r = common::gyrolab()
        .arg("allan")
        .arg(&still)
        .args(["--exclude-warmup", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!((kept(&v) - 2400.0).abs() < 0.1, "{}", kept(&v));
    assert!(v.to_string().contains("no warm-up found"));
}
