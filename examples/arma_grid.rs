//! Fits an ARMA grid to a one-column log and prints each fit with the time of the whole grid:
//! `cargo run --release --example arma_grid FILE [RATE] [PMIN] [PMAX] [QMAX]`
//! (used by benches/compare_statsmodels.sh).
#![allow(clippy::unwrap_used)]
use gyrolab::core::log;
use gyrolab::core::timeseries::arma;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: f64| args.get(i).map(|r| r.parse().unwrap()).unwrap_or(d);
    let rate = arg(2, 10.0);
    let (pmin, pmax, qmax) = (
        arg(3, 0.0) as usize,
        arg(4, 3.0) as usize,
        arg(5, 2.0) as usize,
    );
    let s = log::load(
        std::path::Path::new(&args[1]),
        &log::LoadOptions {
            rate_hz: Some(rate),
            ..Default::default()
        },
    )
    .unwrap();
    let t = Instant::now();
    let g = arma::arma_grid(&s.samples, pmin..=pmax, 0..=qmax).unwrap();
    let secs = t.elapsed().as_secs_f64();
    for f in &g.fits {
        println!(
            "({},{}) AIC {:.3} loglik {:.3} converged {} evaluations {}",
            f.p, f.q, f.aic, f.loglik, f.converged, f.evaluations
        );
    }
    println!(
        "grid {secs:.3} s; best AIC {:?}, best BIC {:?}",
        g.best_aic, g.best_bic
    );
}
