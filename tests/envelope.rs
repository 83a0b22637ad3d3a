#![allow(clippy::unwrap_used)]
//! The envelope's honesty (issue 16): on white rate noise and on N + K, the fraction of M = 200
//! simulated runs whose 68.3 % interval covers the simulator's exact Allan deviation, pooled over
//! the τ with at least 8 clusters, lies in 64–72 %, and over the last pooled octaves (8–40
//! clusters) above 63 %; per τ it is printed. The bands are ordered and
//! hold the median, and the result does not depend on the thread count.

use gyrolab::core::allan::Estimator;
use gyrolab::core::simulate::SimSpec;
use gyrolab::core::simulate::envelope::{Envelope, envelope};
use gyrolab::core::units::{Term, Terms};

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
                terms: Terms::default().with(Term::N, 0.01),
                seed: 1000,
                ..Default::default()
            },
        ),
        (
            "N + K",
            SimSpec {
                rate_hz: 10.0,
                duration_s: 2000.0,
                terms: Terms::default().with(Term::N, 0.01).with(Term::K, 1e-3),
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
        // and the last pooled octaves (8–40 clusters) cover too: before the noise type was
        // kept from turning more phase-like with τ, white noise covered 56.7 % there (one run
        // in six read as flicker PM from 30–40 cluster means, its EDF three times too high)
        let (mut hit, mut n) = (0.0, 0);
        for j in 0..e.taus.len() {
            if (8..40).contains(&e.clusters[j]) {
                hit += e.coverage68[j].unwrap();
                n += 1;
            }
        }
        let last = hit / n as f64;
        eprintln!("{name}: coverage at 8–40 clusters {last:.3} over {n} τ");
        assert!(last > 0.63, "{name}: {last}");
    }
}

#[test]
fn the_envelope_does_not_depend_on_the_thread_count() {
    let spec = SimSpec {
        rate_hz: 10.0,
        duration_s: 500.0,
        terms: Terms::default().with(Term::N, 0.01).with(Term::B, 1e-3),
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
    // the envelope fills in chunk by chunk: each partial one is the envelope of the first runs
    // alone (the same seeds), and the last is the result
    let mut seen = vec![];
    let whole = envelope(&spec, 20, Estimator::Overlapping, None, |e| {
        seen.push(e.clone())
    })
    .unwrap();
    assert_eq!(
        seen.iter().map(|e| e.runs).collect::<Vec<_>>(),
        vec![8, 16, 20]
    );
    assert_eq!(seen.last(), Some(&whole));
    assert_eq!(seen[0], run(&spec, 8));
    assert_eq!(seen[1], run(&spec, 16));
    assert_ne!(seen[0].p50, whole.p50);
    let c = gyrolab::core::cancel::Cancel::new();
    c.cancel();
    assert!(envelope(&spec, 20, Estimator::Overlapping, Some(&c), |_| {}).is_err());
    assert!(envelope(&spec, 1, Estimator::Overlapping, None, |_| {}).is_err());
}

/// The draw's quadratic form is the Allan variance of the summed log: for amplitudes set after
/// the draw, Σ aᵢaⱼCᵢⱼ equals the overlapping Allan deviation of Σ aᵢyᵢ computed from scratch,
/// to 1e-9, at every τ; its intervals hold the estimate.
#[test]
fn the_draw_follows_the_amplitudes_without_simulating_again() {
    use gyrolab::core::allan::{AllanOptions, TauGrid, allan_deviation};
    use gyrolab::core::simulate::envelope::Draw;
    let d = Draw::new(50.0, 2000.0, 3).unwrap();
    let units = d.unit_series().unwrap();
    for a in [
        [5e-4, 5e-3, 2e-3, 3e-5, 3e-6],
        [0.0, 1e-2, 0.0, 1e-4, 0.0],
        [1e-3, 0.0, 5e-3, 0.0, 1e-5],
    ] {
        let y: Vec<f64> = (0..units[0].len())
            .map(|k| (0..5).map(|i| a[i] * units[i][k]).sum())
            .collect();
        let c = allan_deviation(
            &y,
            50.0,
            gyrolab::core::units::Unit::DegPerS,
            &AllanOptions {
                grid: TauGrid::Octave,
                ..Default::default()
            },
        )
        .unwrap();
        let est = d.estimate(&gyrolab::core::units::Terms(a));
        assert_eq!(est.len(), c.points.len());
        for (e, p) in est.iter().zip(&c.points) {
            assert!((e.0 - p.tau).abs() < 1e-12);
            assert!(
                (e.1 / p.adev - 1.0).abs() < 1e-9,
                "τ {}: {} vs {}",
                p.tau,
                e.1,
                p.adev
            );
            if let (Some(lo), Some(hi)) = (e.2, e.3) {
                assert!(lo < e.1 && e.1 < hi);
            }
        }
    }
    assert!(
        Draw::new(1e4, 1e6, 0).is_err(),
        "too many samples for a draw"
    );
}
