//! Criterion benches of the Allan engine: `cargo bench --bench allan`.
use criterion::{Criterion, criterion_group, criterion_main};
use gyrolab::core::allan::{self, AllanOptions};
use gyrolab::core::noise::fit::{self, FitWeights};
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::Unit;
use gyrolab::core::units::{Term, Terms};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let spec = SimSpec {
        terms: Terms::default()
            .with(Term::N, 0.01)
            .with(Term::B, 0.002)
            .with(Term::K, 1e-4),
        rate_hz: 100.0,
        duration_s: 1e5,
        ..Default::default()
    };
    let y = simulate(&spec).map(|s| s.samples).unwrap_or_default();
    let mut g = c.benchmark_group("allan");
    g.sample_size(10);
    g.bench_function("overlapping octave with intervals, 1e7 samples", |b| {
        b.iter(|| {
            allan::allan_deviation(
                black_box(&y),
                100.0,
                Unit::DegPerS,
                &AllanOptions::default(),
            )
        })
    });
    let curve = allan::allan_deviation(&y, 100.0, Unit::DegPerS, &AllanOptions::default());
    if let Ok(curve) = curve {
        g.bench_function("five-term fit with jackknife", |b| {
            b.iter(|| fit::fit_terms(black_box(&curve), FitWeights::Edf))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
