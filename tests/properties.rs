#![allow(clippy::unwrap_used)]
//! Property tests of core invariants against independent computations.

use gyrolab::core::allan::{self, Estimator};
use gyrolab::core::filter::kalman::{self, KalmanForm, KalmanInit, KalmanSettings};
use gyrolab::core::timeseries::arma::ArmaModel;
use gyrolab::core::timeseries::correlation;
use gyrolab::core::timeseries::stationarity;
use proptest::prelude::*;

fn series() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1e3f64..1e3, 16..400)
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn scaling_and_offset(y in series(), c in -50.0f64..50.0, d in -1e4f64..1e4, mi in 0usize..6) {
        prop_assume!(c.abs() > 1e-3);
        let m = (1usize << mi).min((y.len() - 1) / 2).max(1);
        let a = allan::overlapping_avar(&allan::phase(&y), &[m])[0].sqrt();
        let scaled: Vec<f64> = y.iter().map(|v| c * v).collect();
        let b = allan::overlapping_avar(&allan::phase(&scaled), &[m])[0].sqrt();
        prop_assert!(rel(b, c.abs() * a) < 1e-9, "{b} vs {}", c.abs() * a);
        let shifted: Vec<f64> = y.iter().map(|v| v + d).collect();
        let s = allan::overlapping_avar(&allan::phase(&shifted), &[m])[0].sqrt();
        // the cumulative sum removes the mean first, so an offset changes only the rounding
        prop_assert!(rel(s, a) < 1e-9 || (a < 1e-9 && s < 1e-9), "{s} vs {a}");
    }

    #[test]
    fn cumulative_sum_equals_direct(y in series(), mf in 0.0f64..1.0) {
        let n = y.len();
        let m = 1 + ((n - 1) / 2 - 1).min(((n as f64) * mf * 0.5) as usize);
        let x = allan::phase(&y);
        let fast = allan::overlapping_avar(&x, &[m])[0];
        let slow = allan::reference_avar(&y, m, Estimator::Overlapping);
        prop_assert!(rel(fast, slow) < 1e-9, "m={m}: {fast} vs {slow}");
        if m <= n / 2 {
            let f = allan::non_overlapping_avar(&x, m);
            let s = allan::reference_avar(&y, m, Estimator::NonOverlapping);
            prop_assert!(rel(f, s) < 1e-9);
        }
    }

    #[test]
    fn estimators_agree_at_m1(y in series()) {
        let x = allan::phase(&y);
        let o = allan::overlapping_avar(&x, &[1])[0];
        let n = allan::non_overlapping_avar(&x, 1);
        prop_assert!(rel(o, n) < 1e-12);
    }

    #[test]
    fn acf_within_unit_interval(y in prop::collection::vec(-1e3f64..1e3, 50..400)) {
        if let Ok(a) = correlation::acf(&y, 20) {
            prop_assert!((a[0] - 1.0).abs() < 1e-12);
            prop_assert!(a.iter().all(|v| v.abs() <= 1.0 + 1e-12));
        }
    }

    #[test]
    fn run_test_region_is_symmetric(np in 1usize..40, nm in 1usize..40, alpha in 0.01f64..0.2) {
        prop_assert_eq!(
            stationarity::critical_values(np, nm, alpha),
            stationarity::critical_values(nm, np, alpha)
        );
        // the pmf sums to one
        let total: f64 = (0..=np + nm).map(|r| stationarity::runs_pmf(r, np, nm)).sum();
        prop_assert!((total - 1.0).abs() < 1e-9);
    }

    #[test]
    fn kalman_limits(y in prop::collection::vec(-10.0f64..10.0, 10..200), phi in -0.9f64..0.9, theta in -0.9f64..0.9) {
        let m = ArmaModel { ar: vec![phi], ma: vec![theta], sigma2: 1.0 };
        let run = |r: f64| kalman::kalman_filter(&y, &m, &KalmanSettings {
            form: KalmanForm::Harvey, r, q_scale: 1.0, init: KalmanInit::Paper,
        }).unwrap();
        // R → 0: the estimate is the measurement
        let f = run(1e-12);
        prop_assert!(f.filtered.iter().zip(&y).all(|(a, b)| (a - b).abs() < 1e-6));
        // R → ∞: the estimate is the prediction, which from X0 = 0 stays 0
        let f = run(1e15);
        prop_assert!(f.filtered.iter().all(|v| v.abs() < 1e-6));
    }
}
