#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used)]
//! The window and the command line agree, product by product, because both ask core's session:
//! Kalibr's file of a moving log is refused by both (and, allowed, is the same file); the
//! datasheet check with `from = fit` is `gyrolab check --from fit`'s; the τ grid `all` of a long
//! log is the CLI's capped grid and the window keeps its setting; the PSD is `gyrolab psd`'s,
//! raw bins and the table's averaging; the ARMA selection and its ΔIC support are `analyze`'s.

mod common;
use gyrolab::core::session::rules::{self, Criterion};
use gyrolab::core::timeseries::arma::Order;
use gyrolab::gui::{Command, GyrolabApp, Settings};
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gyrolab-front-ends-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

use common::gyrolab as bin;

fn app_with(path: &Path, settings: Settings) -> GyrolabApp {
    let mut app = GyrolabApp::new(settings);
    app.blocking = true;
    app.open(path.to_path_buf());
    for _ in 0..4 {
        app.poll();
    }
    assert!(app.error.is_none(), "{:?}", app.error);
    app
}

fn six_axis_csv(name: &str, duration_s: f64, moving: bool) -> PathBuf {
    common::six_axis_csv(&dir().join(name), duration_s, moving)
}

fn simulated(name: &str, args: &[&str]) -> PathBuf {
    common::simulated_log(&dir(), name, args)
}

/// The window's check of the open log against the loaded spec.
fn check_of(app: &GyrolabApp) -> serde_json::Value {
    let c = app
        .session
        .as_ref()
        .unwrap()
        .check
        .clone()
        .unwrap()
        .unwrap();
    serde_json::to_value(&c).unwrap()
}

#[test]
fn the_windows_kalibr_export_of_a_moving_log_is_refused_as_the_cli_refuses_it() {
    let log = six_axis_csv("moving6.csv", 300.0, true);
    let out = PathBuf::from(format!("{}.kalibr.yaml", log.display()));
    let _ = std::fs::remove_file(&out);
    // the command line refuses
    let r = bin().arg("kalibr").arg(&log).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    let cli_err = String::from_utf8_lossy(&r.stderr).to_string();
    assert!(
        cli_err.contains("seems to move") && cli_err.contains("--allow-motion"),
        "{cli_err}"
    );
    // and so does the window, naming its own control
    let mut app = app_with(&log, Settings::default());
    assert_eq!(
        app.session
            .as_ref()
            .unwrap()
            .channels
            .as_ref()
            .unwrap()
            .channels
            .len(),
        6
    );
    app.apply(Command::ExportKalibr);
    let e = app.error.clone().unwrap_or_default();
    assert!(
        e.contains("seems to move") && e.contains("write a moving log"),
        "{e}"
    );
    assert!(!out.exists(), "nothing is written");
    // allowed, both write the same file
    app.error = None;
    app.apply(Command::SetKalibrAllowMotion(true));
    app.apply(Command::ExportKalibr);
    assert!(app.error.is_none(), "{:?}", app.error);
    let window = std::fs::read_to_string(&out).unwrap();
    let r = bin()
        .arg("kalibr")
        .arg(&log)
        .arg("--allow-motion")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(window, String::from_utf8_lossy(&r.stdout));
    assert!(window.contains("gyroscope_noise_density"), "{window}");
    // --inflate below 1 or not a number: refused, one line, nothing written
    for bad in ["0.5", "nan", "x"] {
        let r = bin()
            .arg("kalibr")
            .arg(&log)
            .args(["--allow-motion", "--inflate", bad])
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2), "{bad}");
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(e.contains("inflation factor"), "{bad}: {e}");
        assert!(r.stdout.is_empty());
    }
}

#[test]
fn the_windows_datasheet_check_from_fit_equals_gyrolab_check_from_fit() {
    let log = simulated(
        "check.csv",
        &[
            "--duration",
            "1200",
            "--q",
            "5e-4",
            "--n",
            "0.005",
            "--b",
            "0.002",
            "--k",
            "3e-5",
            "--seed",
            "5",
        ],
    );
    let spec = dir().join("spec.toml");
    std::fs::write(
        &spec,
        "part = \"demo\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0.45\n[gyro.bias_stability]\nunit = \"deg/h\"\nmax = 20\n",
    )
    .unwrap();
    let cli = |from: &str| -> serde_json::Value {
        let r = bin()
            .arg("check")
            .arg(&log)
            .arg("--spec")
            .arg(&spec)
            .args(["--from", from, "--json"])
            .output()
            .unwrap();
        serde_json::from_slice(&r.stdout)
            .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&r.stderr)))
    };
    let mut app = app_with(&log, Settings::default());
    app.apply(Command::LoadSpec(spec.clone()));
    assert!(app.error.is_none(), "{:?}", app.error);
    app.apply(Command::SetCheckFrom(gyrolab::core::noise::spec::From::Fit));
    let window = check_of(&app);
    let (mut fit, mut slopes) = (cli("fit"), cli("slopes"));
    // the CLI's output is versioned; the report is the same
    for j in [&mut fit, &mut slopes] {
        assert_eq!(j["schema_version"], gyrolab::core::export::SCHEMA_VERSION);
        j.as_object_mut().unwrap().remove("schema_version");
    }
    assert_eq!(window, fit, "the window's check is `check --from fit`'s");
    // and the test could fail: the two sources measure differently
    let m = |j: &serde_json::Value| j["channels"][0]["checks"][0]["measured"].as_f64().unwrap();
    assert!(
        (m(&fit) / m(&slopes) - 1.0).abs() > 1e-6,
        "{} {}",
        m(&fit),
        m(&slopes)
    );
    app.apply(Command::SetCheckFrom(
        gyrolab::core::noise::spec::From::Slopes,
    ));
    assert_eq!(check_of(&app), slopes);
}

#[test]
fn the_windows_tau_grid_is_the_clis_and_keeps_its_setting() {
    // 30 000 samples: above the `all` grid's cap of 20 000
    let log = simulated(
        "grid.csv",
        &["--duration", "300", "--n", "0.005", "--seed", "6"],
    );
    let app = app_with(
        &log,
        Settings {
            grid: gyrolab::core::allan::TauGrid::All,
            arma_max: Order::new(1, 1),
            ..Default::default()
        },
    );
    assert_eq!(app.settings.grid, gyrolab::core::allan::TauGrid::All);
    let s = app.session.as_ref().unwrap();
    let window: Vec<f64> = s.allan.allan.points.iter().map(|p| p.tau).collect();
    let r = bin()
        .arg("allan")
        .arg(&log)
        .args(["--taus", "all", "--json"])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let cli: Vec<f64> = j["allan"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["tau_s"].as_f64().unwrap())
        .collect();
    assert_eq!(window, cli);
    // capped: far fewer than the 7 500 values of every m
    assert!(cli.len() < 400, "{}", cli.len());
    assert!(
        s.allan
            .allan
            .warnings
            .iter()
            .any(|w| w.contains("'all' is log:50")),
        "{:?}",
        s.allan.allan.warnings
    );
}

#[test]
fn the_windows_psd_is_gyrolab_psds() {
    let log = simulated(
        "psd.csv",
        &[
            "--duration",
            "600",
            "--n",
            "0.005",
            "--k",
            "1e-4",
            "--seed",
            "7",
        ],
    );
    let app = app_with(
        &log,
        Settings {
            arma_max: Order::new(1, 1),
            ..Default::default()
        },
    );
    let s = app.session.as_ref().unwrap();
    let r = bin().arg("psd").arg(&log).arg("--json").output().unwrap();
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let raw: Vec<f64> = serde_json::from_value(j["psd"]["psd"].clone()).unwrap();
    assert_eq!(s.psd().unwrap().psd, raw, "the raw Welch bins");
    // the table: the averaging the Spectrum tab draws
    let r = bin().arg("psd").arg(&log).output().unwrap();
    let text = String::from_utf8_lossy(&r.stdout);
    let rows: Vec<(f64, f64)> = text
        .lines()
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|x| x.parse::<f64>())
                .collect::<Result<_, _>>()
                .ok()?;
            (v.len() == 4).then(|| (v[0], v[1]))
        })
        .collect();
    let plot = s.psd_plot().unwrap();
    assert_eq!(rows.len(), plot.freq_hz.len());
    for (i, (f, p)) in rows.iter().enumerate() {
        assert!((f / plot.freq_hz[i] - 1.0).abs() < 1e-5, "{i}: {f}");
        assert!((p / plot.psd[i] - 1.0).abs() < 1e-5, "{i}: {p}");
    }
}

#[test]
fn the_windows_arma_selection_is_analyzes() {
    let log = simulated(
        "arma.csv",
        &[
            "--duration",
            "600",
            "--n",
            "0.005",
            "--b",
            "0.002",
            "--arma",
            "ar=0.6;sigma2=1e-4",
            "--seed",
            "8",
        ],
    );
    let app = app_with(
        &log,
        Settings {
            arma_max: Order::new(2, 1),
            ..Default::default()
        },
    );
    let a = app
        .session
        .as_ref()
        .unwrap()
        .analysis
        .clone()
        .expect("the analysis ran");
    let r = bin()
        .arg("analyze")
        .arg(&log)
        .args(["--arma-max", "2,1", "--json"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let cli: gyrolab::core::session::AnalyzeReport = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(a.arma.selected, cli.arma.selected);
    assert_eq!(a.arma.best_aic, cli.arma.best_aic);
    assert_eq!(a.arma.best_bic, cli.arma.best_bic);
    for c in [Criterion::Aic, Criterion::Bic] {
        let (w, p) = (
            rules::arma_table(&a.arma, c),
            rules::arma_table(&cli.arma, c),
        );
        assert_eq!(w, p, "{c:?}");
        assert_eq!(
            w.best_order(),
            Some(if c == Criterion::Aic {
                a.arma.best_aic
            } else {
                a.arma.best_bic
            })
        );
        // the support is the thresholds' on Δ
        for cell in &w.cells {
            assert_eq!(cell.support, rules::Support::of(cell.delta), "{cell:?}");
        }
    }
}

#[test]
fn the_windows_lot_with_fit_values_is_gyrolab_batch_from_fit() {
    let a = simulated(
        "lot_a.csv",
        &[
            "--duration",
            "600",
            "--n",
            "0.005",
            "--b",
            "0.002",
            "--seed",
            "21",
        ],
    );
    let b = simulated(
        "lot_b.csv",
        &[
            "--duration",
            "600",
            "--n",
            "0.006",
            "--b",
            "0.002",
            "--seed",
            "22",
        ],
    );
    let batch = |from: &str| -> serde_json::Value {
        let r = bin()
            .arg("batch")
            .arg(&a)
            .arg(&b)
            .args(["--from", from, "--json"])
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        serde_json::from_slice(&r.stdout).unwrap()
    };
    let mut app = GyrolabApp::new(Settings::default());
    app.blocking = true;
    app.apply(Command::SetCheckFrom(gyrolab::core::noise::spec::From::Fit));
    app.apply(Command::OpenLot(vec![a.clone(), b.clone()]));
    app.poll();
    let lot = app.lot.as_ref().expect("the lot ran");
    let window = serde_json::to_value(&lot.results).unwrap();
    let (fit, slopes) = (batch("fit"), batch("slopes"));
    assert_eq!(
        window, fit["results"],
        "the window's lot is `batch --from fit`'s"
    );
    let n = |j: &serde_json::Value| j[0]["axes"][0]["n"]["value"].as_f64().unwrap();
    assert!(
        (n(&fit["results"]) / n(&slopes["results"]) - 1.0).abs() > 1e-6,
        "the rows follow `from`"
    );
}
