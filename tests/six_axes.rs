#![allow(clippy::unwrap_used)]
//! Six axes at once: a simulated six-column log with known per-axis noise (gyro in deg/s,
//! accelerometer in g), analysed together through core and the command line; results that do
//! not depend on the thread count; Kalibr's file from them; and the six axes of the real ADIS16405
//! log against its datasheet (skipped where ../shared is absent).

use gyrolab::core::log::{self, ChannelSel, LoadOptions};
use gyrolab::core::noise::AllanSettings;
use gyrolab::core::noise::MultiReport;
use gyrolab::core::noise::kalibr::{self, KalibrFrom};
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::Term;
use gyrolab::core::units::Terms;
use gyrolab::core::units::{Sensor, Unit};
use std::io::Write;
use std::path::PathBuf;
use std::process::Command;

const RATE: f64 = 100.0;
const DURATION: f64 = 1200.0;
/// white-noise N of each axis: deg/√s for the gyro, g·√s for the accelerometer
const N: [f64; 6] = [0.010, 0.015, 0.020, 1.0e-4, 2.0e-4, 3.0e-4];
const K: [f64; 6] = [1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6];
const NAMES: [&str; 6] = [
    "gyro_x_dps",
    "gyro_y_dps",
    "gyro_z_dps",
    "acc_x_g",
    "acc_y_g",
    "acc_z_g",
];

fn six_axis_csv() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gyrolab-six-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("six.csv");
    if p.exists() {
        return p;
    }
    let cols: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            simulate(&SimSpec {
                rate_hz: RATE,
                duration_s: DURATION,
                terms: Terms::default().with(Term::N, N[k]).with(Term::K, K[k]),
                bias: if k == 5 { -1.0 } else { 0.0 },
                seed: 100 + k as u64,
                ..Default::default()
            })
            .unwrap()
            .samples
        })
        .collect();
    // each test thread writes its own copy and renames it into place: the tests run in parallel
    let tmp = dir.join(format!("six.csv.{:?}", std::thread::current().id()));
    let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp).unwrap());
    writeln!(w, "t_s,{}", NAMES.join(",")).unwrap();
    for i in 0..cols[0].len() {
        write!(w, "{}", i as f64 / RATE).unwrap();
        for c in &cols {
            write!(w, ",{}", c[i]).unwrap();
        }
        writeln!(w).unwrap();
    }
    drop(w);
    std::fs::rename(&tmp, &p).unwrap();
    p
}

fn opts() -> LoadOptions {
    LoadOptions {
        units: Some(Unit::DegPerS),
        accel_units: Some(Unit::G),
        ..Default::default()
    }
}

fn analyse(threads: usize) -> MultiReport {
    let p = six_axis_csv();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let s = log::load_channels(&p, &opts(), &ChannelSel::All).unwrap();
        gyrolab::core::noise::channels_report(s, &AllanSettings::default()).unwrap()
    })
}

#[test]
fn every_axis_recovers_its_own_noise() {
    let r = analyse(2);
    assert_eq!(r.channels.len(), 6);
    for (k, c) in r.channels.iter().enumerate() {
        assert_eq!(c.name, NAMES[k]);
        assert_eq!(c.samples, (RATE * DURATION) as usize);
        assert_eq!(c.sensor, if k < 3 { Sensor::Gyro } else { Sensor::Accel });
        assert_eq!(c.units.symbol(), if k < 3 { "deg/s" } else { "g" });
        let n = c.noise.slopes.terms[Term::N].value.unwrap();
        assert!(
            (n / N[k] - 1.0).abs() < 0.05,
            "{}: N {n} vs {}",
            c.name,
            N[k]
        );
        let fit = c.noise.fit.as_ref().unwrap()[Term::N].value.unwrap();
        assert!((fit / N[k] - 1.0).abs() < 0.05, "{}: fit N {fit}", c.name);
        if k >= 3 {
            // velocity random walk: (g·√s) · g₀ · 60 = m/s/√h; no paper units for accelerometers
            let vrw = &c.noise.slopes.terms[Term::N].customary[0];
            assert_eq!(vrw.unit, "m/s/√h");
            assert!((vrw.value.unwrap() / (n * 9.80665 * 60.0) - 1.0).abs() < 1e-12);
            assert!(c.noise.slopes.terms[Term::N].paper.is_none());
            assert_eq!(
                c.noise.slopes.terms[Term::B].customary[0].unit,
                "mg",
                "bias instability in mg"
            );
        } else {
            assert!(c.noise.slopes.terms[Term::N].paper.is_some());
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let a = serde_json::to_string(&analyse(1)).unwrap();
    let b = serde_json::to_string(&analyse(2)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn kalibr_takes_the_worst_axis_in_si() {
    let r = analyse(2);
    let imu = kalibr::kalibr_imu(&r, None, KalibrFrom::Slopes, None, Default::default()).unwrap();
    let get = |k: &str| imu.values.iter().find(|v| v.key == k).unwrap();
    let g = get("gyroscope_noise_density");
    assert!(g.axis.starts_with("gyro_z_dps"), "{}", g.axis);
    let want = N[2] * std::f64::consts::PI / 180.0;
    assert!((g.value / want - 1.0).abs() < 0.05, "{} vs {want}", g.value);
    let a = get("accelerometer_noise_density");
    assert!(a.axis.starts_with("acc_z_g"));
    assert!((a.value / (N[5] * 9.80665) - 1.0).abs() < 0.05);
    assert_eq!(imu.update_rate, RATE);
    // a named axis
    let x = kalibr::kalibr_imu(
        &r,
        Some("/imu"),
        KalibrFrom::Fit,
        Some("x"),
        Default::default(),
    )
    .unwrap();
    assert!(x.values.iter().all(|v| v.axis.contains("_x")));
    assert_eq!(x.rostopic, "/imu");
    assert!(imu.notes.iter().any(|n| n.contains("placeholder")));
    let yaml = imu.to_yaml("six.csv");
    for key in [
        "rostopic: /imu0",
        "update_rate: 100",
        "gyroscope_noise_density: ",
        "gyroscope_random_walk: ",
        "accelerometer_noise_density: ",
        "accelerometer_random_walk: ",
    ] {
        assert!(yaml.lines().any(|l| l.starts_with(key)), "{key}\n{yaml}");
    }
    // every non-comment line is `key: value` with a number where Kalibr expects one
    for l in yaml.lines().filter(|l| !l.starts_with('#')) {
        let (k, v) = l.split_once(": ").unwrap();
        if k != "rostopic" {
            assert!(v.parse::<f64>().unwrap() > 0.0, "{l}");
        }
    }
    // provenance: each value's source, estimator, 68 % interval (or that it is a bound), the
    // log's length; not inflated
    assert!(
        yaml.contains(&format!(
            "from a static log of {} s (120000 samples at 100.000 Hz)",
            DURATION
        )),
        "{yaml}"
    );
    assert!(yaml.contains("not inflated"), "{yaml}");
    for v in &imu.values {
        let line = yaml
            .lines()
            .find(|l| l.starts_with(&format!("#   {}: measured ", v.key)))
            .unwrap_or_else(|| panic!("{}\n{yaml}", v.key));
        assert!(line.contains("OADEV"), "{line}");
        match (v.lo, v.hi) {
            (Some(lo), Some(hi)) => {
                assert!(lo <= v.measured && v.measured <= hi, "{v:?}");
                assert!(line.contains("at 68 %"), "{line}");
            }
            _ => assert!(
                line.contains("a bound") && line.contains("not resolved"),
                "{line}"
            ),
        }
        assert_eq!(v.value, v.measured);
    }
    // --inflate: every value × F, the factor and the measured values in the comments
    let f = kalibr::Inflate::new(10.0).unwrap();
    let big = kalibr::kalibr_imu(&r, None, KalibrFrom::Slopes, None, f).unwrap();
    for (a, b) in imu.values.iter().zip(&big.values) {
        assert_eq!(b.value, 10.0 * a.value);
        assert_eq!(b.measured, a.measured);
    }
    let yaml10 = big.to_yaml("six.csv");
    assert!(
        yaml10.contains("Every value below is 10 x the measured one (--inflate 10)"),
        "{yaml10}"
    );
    for bad in [0.5, f64::NAN, f64::INFINITY, 0.0, -2.0] {
        assert!(kalibr::Inflate::new(bad).is_err(), "{bad}");
    }
    // gyro channels only: a clear error
    let gyro_only = MultiReport {
        input: r.input.clone(),
        channels: r.channels[..3].to_vec(),
    };
    let e = kalibr::kalibr_imu(
        &gyro_only,
        None,
        KalibrFrom::Slopes,
        None,
        Default::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("needs accel channels"), "{e}");
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gyrolab"))
}

#[test]
fn command_line_channels_json_and_kalibr() {
    let p = six_axis_csv();
    let out = bin()
        .arg("allan")
        .arg(&p)
        .args([
            "--channels",
            "all",
            "--units",
            "gyro=deg/s,accel=g",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j.get("allan").is_none() && j.get("noise").is_none());
    assert!(j["input"]["path"].as_str().unwrap().ends_with("six.csv"));
    let ch = j["channels"].as_array().unwrap();
    assert_eq!(ch.len(), 6);
    for (k, c) in ch.iter().enumerate() {
        assert_eq!(c["name"], NAMES[k]);
        assert_eq!(c["samples"], 120_000);
        assert_eq!(c["rate_hz"], 100.0);
        assert_eq!(c["units"], if k < 3 { "deg/s" } else { "g" });
        assert!(c["allan"]["points"].as_array().unwrap().len() > 10);
        assert!(c["noise"]["slopes"]["N"]["value"].as_f64().unwrap() > 0.0);
    }
    // a list of columns, and per-group units
    let out = bin()
        .arg("allan")
        .arg(&p)
        .args([
            "--channels",
            "acc_y_g,gyro_x_dps",
            "--units",
            "accel=mg",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["channels"][0]["units"], "mg");
    assert_eq!(j["channels"][1]["units"], "deg/s");
    // --column and --channels are exclusive; a unit in the wrong group is refused
    for args in [
        vec!["--channels", "all", "--column", "gyro_x_dps"],
        vec!["--channels", "all", "--units", "gyro=g"],
    ] {
        let out = bin().arg("allan").arg(&p).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty());
    }
    // kalibr to a file, atomically; a missing directory is an error and leaves nothing
    let y = p.with_file_name("imu.yaml");
    let out = bin()
        .arg("kalibr")
        .arg(&p)
        .args(["--units", "gyro=deg/s,accel=g", "--out"])
        .arg(&y)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&y).unwrap();
    assert!(text.starts_with("# Kalibr IMU noise parameters"));
    // N and K from the OHDEV curve instead (--terms-from): other values, said in the header
    let out = bin()
        .arg("kalibr")
        .arg(&p)
        .args(["--units", "gyro=deg/s,accel=g", "--terms-from", "ohdev"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let oh = String::from_utf8_lossy(&out.stdout);
    assert!(oh.contains("the ohdev curve"), "{oh}");
    assert!(!text.contains("ohdev"));
    let value = |t: &str, key: &str| -> f64 {
        let l = t.lines().find(|l| l.starts_with(key)).unwrap();
        l.split(':').nth(1).unwrap().trim().parse().unwrap()
    };
    let (a, b) = (
        value(&text, "gyroscope_noise_density"),
        value(&oh, "gyroscope_noise_density"),
    );
    assert!(
        a != b && (a / b - 1.0).abs() < 0.1,
        "white noise agrees within 10 %: {a} vs {b}"
    );
    // and from ThêoH, fitted (--from fit): the worst gyro's white noise is the simulated truth's
    let out = bin()
        .arg("kalibr")
        .arg(&p)
        .args([
            "--units",
            "gyro=deg/s,accel=g",
            "--terms-from",
            "theoh",
            "--from",
            "fit",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let th = String::from_utf8_lossy(&out.stdout);
    assert!(th.contains("the theoh curve"), "{th}");
    let want = N[2] * std::f64::consts::PI / 180.0;
    let got = value(&th, "gyroscope_noise_density");
    assert!((got / want - 1.0).abs() < 0.05, "ThêoH: {got} vs {want}");
    let bad = p.with_file_name("no-such-dir").join("imu.yaml");
    let out = bin()
        .arg("kalibr")
        .arg(&p)
        .args(["--units", "gyro=deg/s,accel=g", "--out"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!bad.exists());
}

// ------------------------------------------------------------------------- the real ADIS16405

#[test]
fn adis16405_six_axes_against_the_datasheet() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/eval-data/real/adis16405_imu1.csv.gz");
    if !p.is_file() {
        eprintln!(
            "note: {} absent; six-axis real-log test skipped",
            p.display()
        );
        return;
    }
    let s = log::load_channels(&p, &opts(), &ChannelSel::All).unwrap();
    let r = gyrolab::core::noise::channels_report(s, &AllanSettings::default()).unwrap();
    assert_eq!(r.channels.len(), 6);
    for c in &r.channels {
        let sl = &c.noise.slopes;
        let alt = |e: &gyrolab::core::noise::fit::TermEstimate| e.alt().unwrap().value.unwrap();
        match c.sensor {
            Sensor::Gyro => {
                // datasheet: ARW 2 °/√h, in-run bias stability 0.007 °/s (the Allan minimum)
                let arw = alt(&sl.terms[Term::N]);
                let smin = sl.sigma_min.unwrap();
                eprintln!("{}: ARW {arw:.3} deg/√h, σ_min {smin:.5} deg/s", c.name);
                assert!((1.5..3.5).contains(&arw), "{}: {arw}", c.name);
                assert!((0.002..0.02).contains(&smin), "{}: {smin}", c.name);
            }
            Sensor::Accel => {
                // datasheet: VRW 0.2 m/s/√h, bias stability 0.2 mg (the Allan minimum)
                let vrw = alt(&sl.terms[Term::N]);
                let smin_mg = sl.sigma_min.unwrap() * 1000.0;
                eprintln!("{}: VRW {vrw:.3} m/s/√h, σ_min {smin_mg:.3} mg", c.name);
                assert!((0.1..0.5).contains(&vrw), "{}: {vrw}", c.name);
                assert!((0.05..0.6).contains(&smin_mg), "{}: {smin_mg}", c.name);
            }
        }
    }
}
