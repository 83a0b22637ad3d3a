//! Helpers shared by the integration tests.
#![allow(dead_code)]
use gyrolab::core::units::{Term, Terms};

/// A minimal NumPy .npy file (format 1.0) with the given dtype, shape and raw data bytes.
pub fn npy(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut v = b"\x93NUMPY\x01\x00".to_vec();
    v.extend_from_slice(&(h.len() as u16).to_le_bytes());
    v.extend_from_slice(h.as_bytes());
    v.extend_from_slice(data);
    v
}

/// A simulated series as `load` would return it (source "simulated", column "rate").
#[allow(clippy::unwrap_used)]
pub fn series_of(spec: &gyrolab::core::simulate::SimSpec) -> gyrolab::core::log::Series {
    gyrolab::core::log::Series {
        samples: gyrolab::core::simulate::simulate(spec).unwrap().samples,
        rate_hz: spec.rate_hz,
        units: spec.units,
        source: std::path::PathBuf::from("simulated"),
        column: "rate".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
        segments: Default::default(),
        clock: None,
    }
}

/// Stable32's PHASE.DAT set in ../shared (None, with a printed note, where it is absent).
pub fn stable32_phasedat() -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/eval-data/stable32/phasedat");
    if p.join("PHASE.DAT").is_file() {
        Some(p)
    } else {
        eprintln!("note: {} absent; Stable32 comparison skipped", p.display());
        None
    }
}

/// PHASE.DAT read as `--quantity angle --rate 1` reads it: 1000 rates at τ₀ = 1 s.
#[allow(clippy::unwrap_used)]
pub fn phase_dat_rates(dir: &std::path::Path) -> gyrolab::core::log::Series {
    gyrolab::core::log::load(
        &dir.join("PHASE.DAT"),
        &gyrolab::core::log::LoadOptions {
            rate_hz: Some(1.0),
            quantity: gyrolab::core::log::Quantity::Angle,
            ..Default::default()
        },
    )
    .unwrap()
}

/// The printed rows of a Stable32 table, split into their whitespace-separated columns
/// (`#` lines, and so the rows Stable32 commented out, skipped).
pub fn stable32_columns(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect()
}

/// A file of ../shared (None, with a printed note, where it is absent).
pub fn shared(rel: &str) -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("note: {} absent; skipped", p.display());
        None
    }
}

/// The gyrolab binary of this build.
pub fn bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_gyrolab"))
}

/// Runs the gyrolab binary with `args`, checks that it succeeded (its stderr as the message), and
/// parses its standard output as JSON.
#[allow(dead_code)]
pub fn json_of(args: &[&str]) -> serde_json::Value {
    let out = bin().args(args).output().expect("the gyrolab binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("its output is JSON")
}

/// The gyrolab binary of this build.
pub fn gyrolab() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_gyrolab"))
}

/// A log written by `gyrolab simulate ARGS` as `dir/name` (its truth beside it), made once:
/// written under a per-thread name, then renamed, since the tests run in parallel.
#[allow(clippy::unwrap_used)]
pub fn simulated_log(dir: &std::path::Path, name: &str, args: &[&str]) -> std::path::PathBuf {
    use std::path::{Path, PathBuf};
    let p = dir.join(name);
    if !p.exists() {
        let part = dir.join(format!("part-{:?}-{name}", std::thread::current().id()));
        let st = gyrolab()
            .args(["simulate", "--out"])
            .arg(&part)
            .args(args)
            .status()
            .unwrap();
        assert!(st.success());
        let truth = |p: &Path| PathBuf::from(format!("{}.truth.json", p.display()));
        std::fs::rename(truth(&part), truth(&p)).unwrap();
        std::fs::rename(&part, &p).unwrap();
    }
    p
}

/// Six axes at 100 Hz for `duration_s` as a CSV with a time column (`t,gyro_x,…,accel_z`),
/// made once at `path`; gyro x turns (a 5 deg/s sine at 0.2 Hz) when `moving`.
#[allow(clippy::unwrap_used)]
pub fn six_axis_csv(path: &std::path::Path, duration_s: f64, moving: bool) -> std::path::PathBuf {
    use gyrolab::core::simulate::{Motion, SimSpec, simulate};
    if path.exists() {
        return path.to_path_buf();
    }
    let axes: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            simulate(&SimSpec {
                rate_hz: 100.0,
                duration_s,
                terms: Terms::default()
                    .with(Term::N, if k < 3 { 5e-3 } else { 2e-3 })
                    .with(Term::B, 5e-4),
                bias: if k == 5 { 9.8 } else { 0.0 },
                motion: (moving && k == 0).then_some(Motion::Sine { amp: 5.0, hz: 0.2 }),
                seed: 70 + k as u64,
                ..Default::default()
            })
            .unwrap()
            .samples
        })
        .collect();
    let mut text = String::from("t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n");
    for i in 0..axes[0].len() {
        text += &format!("{}", i as f64 / 100.0);
        for a in &axes {
            text += &format!(",{:.9e}", a[i]);
        }
        text.push('\n');
    }
    let part = path.with_extension(format!("part-{:?}", std::thread::current().id()));
    std::fs::write(&part, text).unwrap();
    std::fs::rename(&part, path).unwrap();
    path.to_path_buf()
}

/// A 40-minute 20 Hz log whose bias warms up (0.5·e^(−t/120 s) °/s, settling near 450 s) over
/// white noise (N = 0.005 °/s/√Hz), written at `dir/warming.csv` as `t,gyro` CSV (the Dynamic
/// tab's test and `--exclude-warmup`'s).
#[allow(clippy::unwrap_used)]
pub fn warming_csv(dir: &std::path::Path) -> std::path::PathBuf {
    let p = dir.join("warming.csv");
    if !p.exists() {
        let mut rng = gyrolab::core::simulate::Rng::new(5);
        let fs = 20.0;
        let mut text = String::from("t,gyro\n");
        for i in 0..48_000 {
            let t = i as f64 / fs;
            let y = 0.005 * fs.sqrt() * rng.normal() + 0.5 * (-t / 120.0).exp();
            text.push_str(&format!("{t:.2},{y:.6}\n"));
        }
        let part = dir.join(format!("warming-{:?}.part", std::thread::current().id()));
        std::fs::write(&part, text).unwrap();
        std::fs::rename(&part, &p).unwrap();
    }
    p
}
