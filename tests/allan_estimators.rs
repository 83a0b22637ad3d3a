#![allow(clippy::unwrap_used)]
//! The cumulative-sum estimators against the direct O(N·m) reference from cluster means.

use gyrolab::core::allan::{self, Estimator};
use gyrolab::core::simulate::Rng;

fn check(y: &[f64], tol: f64) {
    let x = allan::phase(y);
    let n = y.len();
    let ms: Vec<usize> = vec![1, 2, 3, 5, 8, 13, 50, 128, n / 4, (n - 1) / 2];
    let fast = allan::overlapping_avar(&x, &ms);
    for (i, &m) in ms.iter().enumerate() {
        let slow = allan::reference_avar(y, m, Estimator::Overlapping);
        assert!(
            (fast[i] / slow - 1.0).abs() < tol,
            "overlapping m={m}: {} vs {slow}",
            fast[i]
        );
        if m <= n / 2 {
            let f = allan::non_overlapping_avar(&x, m);
            let s = allan::reference_avar(y, m, Estimator::NonOverlapping);
            assert!(
                (f / s - 1.0).abs() < tol,
                "non-overlapping m={m}: {f} vs {s}"
            );
        }
    }
}

#[test]
fn cumulative_sum_equals_direct_on_random_data() {
    let mut rng = Rng::new(11);
    let y: Vec<f64> = (0..5000).map(|_| rng.normal()).collect();
    check(&y, 1e-9);
}

#[test]
fn a_bias_100_times_the_noise_costs_no_digits() {
    // The direct reference subtracts nothing; its cluster means of (bias + noise) are accurate to
    // ~1e-16 relative to the bias, i.e. ~1e-14 of the noise: a fair oracle at 1e-9.
    let mut rng = Rng::new(12);
    let y: Vec<f64> = (0..5000).map(|_| 100.0 + rng.normal()).collect();
    check(&y, 1e-9);
    // and a large bias on a long series with a random walk on top
    let mut acc = 0.0;
    let y: Vec<f64> = (0..20_000)
        .map(|_| {
            acc += 0.01 * rng.normal();
            1e4 + acc + rng.normal()
        })
        .collect();
    check(&y, 1e-9);
}

#[test]
fn the_two_estimators_agree_at_m_1_and_scale() {
    let mut rng = Rng::new(13);
    let y: Vec<f64> = (0..3001).map(|_| rng.normal()).collect();
    let x = allan::phase(&y);
    let o = allan::overlapping_avar(&x, &[1])[0];
    let n = allan::non_overlapping_avar(&x, 1);
    assert!((o / n - 1.0).abs() < 1e-12);
    // AVAR(c·y + d) = c² AVAR(y)
    let z: Vec<f64> = y.iter().map(|v| -3.0 * v + 7.0).collect();
    let xz = allan::phase(&z);
    for m in [1, 4, 100] {
        let a = allan::overlapping_avar(&x, &[m])[0];
        let b = allan::overlapping_avar(&xz, &[m])[0];
        assert!((b / (9.0 * a) - 1.0).abs() < 1e-10);
    }
}

#[test]
fn long_series_threads_give_the_same_as_one_pass() {
    // Above 2^20 samples the sweep runs on two threads over jackknife groups; the result must
    // equal the direct reference too.
    let mut rng = Rng::new(14);
    let y: Vec<f64> = (0..(1 << 20) + 123).map(|_| 5.0 + rng.normal()).collect();
    let x = allan::phase(&y);
    for m in [1usize, 7, 300] {
        let fast = allan::overlapping_avar(&x, &[m])[0];
        let slow = allan::reference_avar(&y, m, Estimator::Overlapping);
        assert!((fast / slow - 1.0).abs() < 1e-9, "m={m}: {fast} vs {slow}");
    }
}
