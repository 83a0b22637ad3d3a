#![allow(clippy::unwrap_used)]
//! The pipeline's decisions: the truth the filters are compared with, cancellation, and the
//! defaults shared by the command line and the window.

mod common;
use common::series_of;
use gyrolab::core::cancel::Cancel;
use gyrolab::core::session::AnalyzeError;
use gyrolab::core::session::Decimate;
use gyrolab::core::session::ModelSettings;
use gyrolab::core::session::Settings;
use gyrolab::core::simulate::{self, Motion, SimSpec};
use gyrolab::core::timeseries::arma::Order;
use gyrolab::core::units::{Term, Terms};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn quick() -> Settings {
    Settings {
        model: ModelSettings {
            arma_max: Order::new(1, 1),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Analyses a simulated log against its own truth (the deterministic signal).
fn against_truth(spec: &SimSpec) -> gyrolab::core::session::AnalyzeReport {
    let truth = simulate::true_signal(spec, spec.samples());
    gyrolab::core::session::analyze(&series_of(spec), &quick(), Some(&truth), None).unwrap()
}

/// On a log with no motion, what is left of the truth after preprocessing is the error of the
/// trend fit: there is nothing to lag behind, so no delay (with the reason), and the raw
/// series' RMSE against the truth is its noise: its standard deviation, to within the trend
/// fit's error.
fn assert_static(name: &str, r: &gyrolab::core::session::AnalyzeReport) {
    let f = &r.filters;
    for (filter, s) in [
        ("raw", &f.raw),
        ("low-pass", &f.lowpass),
        ("Kalman", &f.kalman),
        ("moving average", &f.moving_average),
    ] {
        assert!(
            s.delay_s.is_none(),
            "{name}, {filter}: delay {:?}",
            s.delay_s
        );
        assert!(
            s.delay_note.as_deref().unwrap().contains("no motion"),
            "{name}, {filter}"
        );
        assert!(s.rmse.unwrap().is_finite(), "{name}, {filter}");
    }
    let ratio = f.raw.rmse.unwrap() / f.raw.std;
    assert!(
        (ratio - 1.0).abs() < 1e-2,
        "{name}: raw RMSE {:.5e} against std {:.5e}",
        f.raw.rmse.unwrap(),
        f.raw.std
    );
}

#[test]
fn a_static_log_has_no_delay_and_its_rmse_is_the_noise() {
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005).with(Term::B, 0.002),
        duration_s: 1800.0,
        seed: 11,
        ..Default::default()
    };
    assert_static("static", &against_truth(&spec));
}

#[test]
fn a_bias_is_part_of_the_truth() {
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005),
        bias: 2.5,
        duration_s: 1800.0,
        seed: 12,
        ..Default::default()
    };
    assert_static("bias", &against_truth(&spec));
}

#[test]
fn a_rate_ramp_is_part_of_the_truth() {
    // a ramp of 1e-4 deg/s² is 0.18 deg/s over the log, 36 times the white noise's σ at 10 Hz:
    // left out of the truth, it made the old comparison report a delay of seconds
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005).with(Term::R, 1e-4),
        bias: 0.3,
        duration_s: 1800.0,
        seed: 13,
        ..Default::default()
    };
    let r = against_truth(&spec);
    assert_static("ramp", &r);
}

#[test]
fn a_moving_log_has_a_delay_the_zero_phase_low_pass_does_not_show() {
    for (name, motion) in [
        ("sine", Motion::Sine { amp: 0.5, hz: 0.05 }),
        (
            "steps",
            "steps:60=0,60=1,60=-0.5,60=0".parse::<Motion>().unwrap(),
        ),
    ] {
        let spec = SimSpec {
            terms: Terms::default().with(Term::N, 0.005).with(Term::R, 2e-5),
            bias: 0.4,
            duration_s: 1200.0,
            motion: Some(motion),
            seed: 14,
            ..Default::default()
        };
        let r = against_truth(&spec);
        let f = &r.filters;
        for s in [&f.raw, &f.lowpass, &f.kalman] {
            assert!(
                s.delay_s.is_some() && s.delay_note.is_none(),
                "{name}: {s:?}"
            );
        }
        // the raw series is the truth plus noise: no lag
        assert!(f.raw.delay_s.unwrap().abs() < 0.05, "{name}: {:?}", f.raw);
        assert!(
            f.lowpass.delay_s.unwrap().abs() < 0.05,
            "{name}: zero-phase low-pass {:?}",
            f.lowpass.delay_s
        );
        if name == "sine" {
            // (steps are not band-limited: a 1 Hz low-pass smears each edge, and its RMSE can
            // exceed the raw series')
            assert!(f.lowpass.rmse.unwrap() < f.raw.rmse.unwrap(), "{name}");
        }
        // against the truth, the raw RMSE is the white noise at the modelling rate: N·√fs
        let expect = 0.005 * r.modelling.rate_hz.sqrt();
        let got = f.raw.rmse.unwrap();
        assert!(
            (got / expect - 1.0).abs() < 0.05,
            "{name}: {got} vs {expect}"
        );
    }
}

#[test]
fn the_bundled_sample_against_its_truth_has_no_delay() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let series = gyrolab::core::log::load(&path, &Default::default()).unwrap();
    let truth = gyrolab::core::simulate::truth::read_truth(
        &simulate::truth_path(&path),
        series.samples.len(),
        series.rate_hz,
    )
    .unwrap();
    let r = gyrolab::core::session::analyze(&series, &quick(), Some(&truth), None).unwrap();
    assert_static("sample", &r);
}

#[test]
fn decimate_auto_models_at_about_ten_hertz() {
    assert_eq!(Decimate::Auto.factor(100.0), 10);
    assert_eq!(Decimate::Auto.factor(200.0), 20);
    assert_eq!(Decimate::Auto.factor(10.0), 1);
    assert_eq!(Decimate::Auto.factor(1.0), 1);
    assert_eq!(Decimate::Auto.factor(f64::NAN), 1);
    assert_eq!(Decimate::By(3).factor(100.0), 3);
    assert_eq!("auto".parse::<Decimate>().unwrap(), Decimate::Auto);
    assert_eq!("7".parse::<Decimate>().unwrap(), Decimate::By(7));
    assert!("0".parse::<Decimate>().is_err());
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005),
        duration_s: 600.0,
        seed: 15,
        ..Default::default()
    };
    let r = gyrolab::core::session::analyze(&series_of(&spec), &quick(), None, None).unwrap();
    assert_eq!(r.modelling.decimate, 10);
    assert_eq!(r.modelling.rate_hz, 10.0);
    // 6000 blocks of 10, less the blocks the deleted 3σ outliers (0.27 %) take
    assert!(
        (5970..=6000).contains(&r.modelling.samples),
        "{}",
        r.modelling.samples
    );
}

#[test]
fn a_cancelled_analysis_stops_within_a_second() {
    // a grid that takes many seconds in this build: 5×5 orders on 72 000 samples at 10 Hz
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005).with(Term::B, 0.002),
        duration_s: 7200.0,
        seed: 16,
        ..Default::default()
    };
    let series = series_of(&spec);
    let settings = Settings {
        model: ModelSettings {
            arma_max: Order::new(4, 4),
            ..Default::default()
        },
        ..Default::default()
    };
    let cancel = Cancel::new();
    let c2 = cancel.clone();
    let t0 = Instant::now();
    let h = std::thread::spawn(move || {
        let r = gyrolab::core::session::analyze(&series, &settings, None, Some(&c2));
        (r, Instant::now())
    });
    std::thread::sleep(Duration::from_millis(500));
    let asked = Instant::now();
    cancel.cancel();
    let (r, done) = h.join().unwrap();
    assert!(
        matches!(r, Err(AnalyzeError::Cancelled)),
        "finished before the cancel ({:?} after the start)",
        done - t0
    );
    let took = done - asked;
    eprintln!("stopped {took:?} after the cancel");
    assert!(took < Duration::from_secs(1), "{took:?}");
}

#[test]
fn a_token_never_cancelled_changes_nothing() {
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005).with(Term::B, 0.002),
        duration_s: 600.0,
        seed: 17,
        ..Default::default()
    };
    let s = series_of(&spec);
    let a = gyrolab::core::session::analyze(&s, &quick(), None, None).unwrap();
    let b = gyrolab::core::session::analyze(&s, &quick(), None, Some(&Cancel::new())).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}
