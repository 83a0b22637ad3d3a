//! Criterion benches of the modelling branch: `cargo bench --bench modelling`.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gyrolab::core::filter::kalman::{self, KalmanForm, KalmanInit, KalmanSettings};
use gyrolab::core::simulate::Rng;
use gyrolab::core::timeseries::arma::{self, ArmaModel};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let n = 10_000_000;
    let mut rng = Rng::new(1);
    let y: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let model = ArmaModel {
        ar: vec![0.0424, 0.0664],
        ma: vec![0.2441],
        sigma2: 0.0029,
    };
    let mut g = c.benchmark_group("kalman");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("ARMA(2,1) Harvey filter, 1e7 samples", |b| {
        b.iter(|| {
            kalman::kalman_filter(
                black_box(&y),
                &model,
                &KalmanSettings {
                    form: KalmanForm::Harvey,
                    r: 0.01,
                    q_scale: 1.0,
                    init: KalmanInit::Paper,
                },
            )
        })
    });
    g.finish();
    let short: Vec<f64> = y[..100_000].to_vec();
    let mut g = c.benchmark_group("arma");
    g.sample_size(10);
    g.bench_function("exact log-likelihood ARMA(2,1), 1e5 samples", |b| {
        b.iter(|| arma::loglik(black_box(&short), &model.ar, &model.ma, false))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
