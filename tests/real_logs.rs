#![allow(clippy::unwrap_used)]
//! Tried as a new user would: the real ADIS16405 static log in ../shared/eval-data/real (read
//! only, skipped with a note where absent). Datasheet (Analog Devices ADIS16405 rev. B): angular
//! random walk 2 °/√h, in-run bias stability 0.007 °/s (quoted as the minimum of the Allan
//! deviation).

use gyrolab::core::log::{self, ColumnSel, LoadOptions};
use gyrolab::core::noise::AllanSettings;
use gyrolab::core::units::Term;
use std::path::PathBuf;

fn adis() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/eval-data/real/adis16405_imu1.csv.gz");
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("note: {} absent; real-log test skipped", p.display());
        None
    }
}

#[test]
fn adis16405_gyro_x_against_its_datasheet() {
    let Some(p) = adis() else { return };
    let s = log::load(
        &p,
        &LoadOptions {
            column: Some(ColumnSel::Name("gyro_x_dps".into())),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.samples.len(), 1_000_000);
    assert!((s.rate_hz - 100.0).abs() < 1e-6, "{}", s.rate_hz);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let r = gyrolab::core::noise::allan_report_owned(s, &AllanSettings::default()).unwrap();
    let fit = r.noise.fit.as_ref().unwrap();
    let n_paper = fit[Term::N].paper.as_ref().unwrap().value.unwrap();
    let n_slope = r.noise.slopes.terms[Term::N]
        .paper
        .as_ref()
        .unwrap()
        .value
        .unwrap();
    let sigma_min = r.noise.slopes.sigma_min.unwrap();
    eprintln!(
        "ADIS16405 gyro X: N fit {n_paper:.3} °/√h, slope {n_slope:.3} °/√h; B fit {:.5} deg/s, slope {:.5} deg/s; σ_min {sigma_min:.5} deg/s",
        fit[Term::B].value.unwrap(),
        r.noise.slopes.terms[Term::B].value.unwrap()
    );
    // the same order as the datasheet's typical values (a unit varies from the typical one)
    assert!((1.5..3.0).contains(&n_paper), "N {n_paper}");
    assert!((1.5..3.0).contains(&n_slope), "N {n_slope}");
    assert!((0.0035..0.014).contains(&sigma_min), "σ_min {sigma_min}");
    // the two methods agree within their known biases
    assert!((n_paper / n_slope - 1.0).abs() < 0.15);
    let (bf, bs) = (
        fit[Term::B].value.unwrap(),
        r.noise.slopes.terms[Term::B].value.unwrap(),
    );
    assert!((bf / bs - 1.0).abs() < 0.5, "B fit {bf} vs slope {bs}");
}
