//! The static-log guard: simulated logs at rest (every noise term, 20 seeds) raise no alarm and
//! simulated motion does; the real static logs (ADIS16405 six axes, XSens MTi-G) raise none; the
//! Husky robot driving and PX4's flight are flagged, Kalibr refuses them without --allow-motion,
//! and a datasheet check calls them unresolved.
#![allow(clippy::unwrap_used)]
mod common;
use gyrolab::core::log::{ChannelSel, load_channels};
use gyrolab::core::preprocess::motion::{MOTION_RATIO, static_check};
use gyrolab::core::simulate::{Motion, SimSpec, simulate};
use gyrolab::core::units::Unit;
use gyrolab::core::units::{Term, Terms};

#[test]
fn simulated_rest_and_motion() {
    let mut worst: f64 = 0.0;
    for seed in 0..20 {
        // the sample's five terms, 2 h at 100 Hz, and a slow bias ramp
        let y = simulate(&SimSpec {
            seed: 40 + seed,
            ..gyrolab::core::simulate::sample_spec()
        })
        .unwrap()
        .samples;
        let m = static_check(&y).unwrap();
        worst = worst.max(m.ratio);
        assert!(!m.moving, "seed {seed}: {m:?}");
    }
    eprintln!("at rest: largest ratio {worst:.2} (threshold {MOTION_RATIO})");
    for (motion, what) in [
        (
            Motion::Sine { amp: 5.0, hz: 0.2 },
            "a 5 deg/s sine at 0.2 Hz",
        ),
        (
            Motion::Steps(vec![(30.0, 0.0), (30.0, 20.0), (30.0, -20.0)]),
            "turntable steps of ±20 deg/s",
        ),
    ] {
        let y = simulate(&SimSpec {
            rate_hz: 100.0,
            duration_s: 600.0,
            units: Unit::DegPerS,
            terms: Terms::default().with(Term::N, 0.005),
            motion: Some(motion),
            ..Default::default()
        })
        .unwrap()
        .samples;
        let m = static_check(&y).unwrap();
        eprintln!("{what}: ratio {:.1}", m.ratio);
        assert!(m.moving, "{what}: {m:?}");
    }
}

#[test]
fn real_logs_at_rest_and_moving() {
    for (rel, moving) in [
        ("eval-data/real/adis16405_imu1.csv.gz", false),
        ("eval-data/real/mtig_cont_imu1_gyroX.csv.gz", false),
        (
            "formats/rosbag1/cra-ros-pkg-robot_localization/test1.bag",
            true,
        ),
        ("formats/ulog/PX4-pyulog/sample.ulg", true),
    ] {
        let Some(p) = common::shared(rel) else {
            continue;
        };
        let series = load_channels(&p, &Default::default(), &ChannelSel::All).unwrap();
        let ratios: Vec<f64> = series
            .iter()
            .filter_map(|s| static_check(&s.samples).map(|m| m.ratio))
            .collect();
        eprintln!("{rel}: {ratios:.2?}");
        let any = ratios.iter().any(|r| *r > MOTION_RATIO);
        assert_eq!(any, moving, "{rel}: {ratios:?}");
    }
    let Some(bag) = common::shared("formats/rosbag1/cra-ros-pkg-robot_localization/test1.bag")
    else {
        return;
    };
    let r = common::bin().arg("kalibr").arg(&bag).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("seems to move") && e.contains("--allow-motion"),
        "{e}"
    );
    let r = common::bin()
        .arg("kalibr")
        .arg(&bag)
        .arg("--allow-motion")
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(0));
    let spec =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/specs/adis16405.toml");
    let r = common::bin()
        .arg("check")
        .arg(&bag)
        .arg("--spec")
        .arg(&spec)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(3));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["verdict"], "unresolved");
    assert!(j["warnings"][0].as_str().unwrap().contains("seems to move"));
}
