#![allow(clippy::unwrap_used)]
//! Welch's PSD against scipy.signal.welch (values made by tests/data/welch_reference.py, which
//! names its scipy version), and the white-noise level and band on a simulated log.

use gyrolab::core::spectrum::{Detrend, WelchOptions, Window, welch};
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
