#![allow(clippy::unwrap_used)]
//! The envelope's honesty (issue 16): on white rate noise and on N + K, the fraction of M = 200
//! simulated runs whose 68.3 % interval covers the simulator's exact Allan deviation, pooled over
//! the τ with at least 8 clusters, lies in 64–72 %; per τ it is printed. The bands are ordered and
//! hold the median, and the result does not depend on the thread count.

use gyrolab::core::allan::Estimator;
use gyrolab::core::envelope::{Envelope, envelope};
use gyrolab::core::simulate::SimSpec;

fn run(spec: &SimSpec, runs: usize) -> Envelope {
    envelope(spec, runs, Estimator::Overlapping, None, |_| {}).unwrap()
}

fn report(name: &str, e: &Envelope) {
    eprintln!("{name}: pooled coverage {:?}", e.coverage68_pooled);
    for j in 0..e.taus.len() {
        eprintln!(
            "  τ = {:9.2} s  clusters {:6}  coverage {:?}  p50/theory {:.3}",
            e.taus[j],
            e.clusters[j],
            e.coverage68[j],
            e.p50[j] / e.theory[j]
        );
    }
}

#[test]
fn the_intervals_cover_the_truth_two_times_in_three() {
    for (name, spec) in [
        (
            "white",
            SimSpec {
                rate_hz: 10.0,
                duration_s: 2000.0,
                n: 0.01,
                seed: 1000,
                ..Default::default()
            },
        ),
        (
            "N + K",
            SimSpec {
                rate_hz: 10.0,
                duration_s: 2000.0,
                n: 0.01,
                k: 1e-3,
                seed: 5000,
                ..Default::default()
            },
        ),
    ] {
        let e = run(&spec, 200);
        report(name, &e);
        let c = e.coverage68_pooled.unwrap();
        assert!((0.64..=0.72).contains(&c), "{name}: pooled coverage {c}");
        for j in 0..e.taus.len() {
            assert!(e.p05[j] <= e.p16[j] && e.p16[j] <= e.p50[j]);
            assert!(e.p50[j] <= e.p84[j] && e.p84[j] <= e.p95[j]);
        }
        // the median of the estimates sits on the truth where there are many clusters
        assert!((e.p50[0] / e.theory[0] - 1.0).abs() < 0.01);
    }
}

#[test]
fn the_envelope_does_not_depend_on_the_thread_count() {
    let spec = SimSpec {
        rate_hz: 10.0,
        duration_s: 500.0,
        n: 0.01,
        b: 1e-3,
        seed: 7,
        ..Default::default()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(&spec, 20));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| run(&spec, 20));
    assert_eq!(one, two);
    // progress comes in chunks and cancellation stops it
    let mut seen = vec![];
    envelope(&spec, 20, Estimator::Overlapping, None, |k| seen.push(k)).unwrap();
    assert_eq!(seen.last(), Some(&20));
    let c = gyrolab::core::cancel::Cancel::new();
    c.cancel();
    assert!(envelope(&spec, 20, Estimator::Overlapping, Some(&c), |_| {}).is_err());
    assert!(envelope(&spec, 1, Estimator::Overlapping, None, |_| {}).is_err());
}
