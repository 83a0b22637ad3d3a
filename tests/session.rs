#![allow(clippy::unwrap_used)]
//! Core's analysis session, headless: each product made once and shared, a cancelled request
//! caching nothing, new settings keeping the products they do not touch, and the session's
//! analysis (which reuses its Allan report and PSD) equal to `gyrolab::core::session::analyze` run from scratch.

use gyrolab::core::cancel::Cancel;
use gyrolab::core::session::Settings;
use gyrolab::core::session::{Session, SessionError, SessionSettings, Source};
use gyrolab::core::simulate::SimSpec;
use gyrolab::core::timeseries::arma::Order;
use gyrolab::core::units::{Term, Terms};
use std::sync::Arc;

fn spec() -> SimSpec {
    SimSpec {
        duration_s: 300.0,
        terms: Terms::default().with(Term::N, 0.005).with(Term::B, 0.002),
        bias: 0.1,
        seed: 11,
        ..Default::default()
    }
}

fn settings() -> SessionSettings {
    SessionSettings {
        analysis: Settings {
            model: gyrolab::core::session::ModelSettings {
                arma_max: Order::new(1, 1),
                ..Default::default()
            },
            ..Default::default()
        },
        ..Default::default()
    }
}

fn session() -> Session {
    Session::open(
        Source::Simulated {
            spec: spec(),
            name: "sim".into(),
        },
        settings(),
        None,
    )
    .unwrap()
}

#[test]
fn each_product_is_made_once_and_shared() {
    let s = session();
    assert!(s.allan_ready().is_none());
    let a = s.allan().unwrap();
    assert!(Arc::ptr_eq(&a, &s.allan().unwrap()));
    let m = s.multi(None).unwrap();
    assert!(Arc::ptr_eq(&m, &s.multi(None).unwrap()));
    // the one series as a one-channel report, with the session's own Allan curve
    assert_eq!(m.channels.len(), 1);
    assert_eq!(m.channels[0].allan.points, a.allan.points);
    let x = s.analysis(None).unwrap();
    assert!(Arc::ptr_eq(&x, &s.analysis(None).unwrap()));
    assert!(s.spectrum_ready().is_some());
}

#[test]
fn a_cancelled_request_caches_nothing() {
    let s = session();
    let c = Cancel::new();
    c.cancel();
    assert!(matches!(s.analysis(Some(&c)), Err(SessionError::Cancelled)));
    assert!(s.analysis_ready().is_none());
    assert!(s.analysis(None).is_ok());
}

#[test]
fn new_settings_keep_the_products_they_do_not_touch() {
    let s = session();
    let a = s.allan().unwrap();
    let _ = s.spectrum();
    // another ARMA grid: the Allan report and the spectrum are kept
    let mut other = settings();
    other.analysis.model.arma_max = Order::new(2, 1);
    let t = s.with_settings(other);
    assert!(Arc::ptr_eq(&a, &t.allan().unwrap()));
    assert!(t.spectrum_ready().is_some());
    // another τ grid: the Allan report is made anew
    let mut other = settings();
    other.analysis.allan.allan.grid = gyrolab::core::allan::TauGrid::Decade;
    let u = s.with_settings(other);
    assert!(u.allan_ready().is_none());
    assert_ne!(u.allan().unwrap().allan.points.len(), a.allan.points.len());
}

#[test]
fn the_sessions_analysis_is_analyze_from_scratch() {
    let s = session();
    let truth = gyrolab::core::simulate::true_signal(&spec(), s.series().samples.len());
    assert_eq!(
        s.truth(),
        Some(&truth[..]),
        "a simulation's truth comes with it"
    );
    let direct =
        gyrolab::core::session::analyze(s.series(), &settings().analysis, Some(&truth), None)
            .unwrap();
    let via = s.analysis(None).unwrap();
    assert_eq!(
        serde_json::to_value(&*via).unwrap(),
        serde_json::to_value(&direct).unwrap()
    );
}

#[test]
fn kalibr_needs_both_sensors_and_says_so() {
    let e = session().kalibr(None, None).unwrap_err();
    assert!(e.setting().is_none(), "not a refusal a setting lifts: {e}");
    assert!(e.to_string().contains("needs accel channels"), "{e}");
}

/// The window's analysis session is made while the axes are still being analysed on another
/// worker: what the first session makes afterwards, the second one has (its check and Kalibr's
/// file read it without computing again).
#[test]
fn a_session_with_new_settings_sees_what_the_first_makes_later() {
    let s = session();
    let mut other = settings();
    other.analysis.model.arma_max = Order::new(2, 1);
    let t = s.with_settings(other);
    assert!(t.multi_ready().is_none());
    let m = s.multi(None).unwrap();
    assert!(Arc::ptr_eq(&m, &t.multi_ready().unwrap()));
    assert!(Arc::ptr_eq(&s.allan().unwrap(), &t.allan_ready().unwrap()));
}
