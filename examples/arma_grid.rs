//! Fits the ARMA grid p 0..3, q 0..2 to a one-column log and prints AIC per model with timing:
//! `cargo run --release --example arma_grid FILE [RATE]`.
#![allow(clippy::unwrap_used)]
use gyrolab::core::{arma, log};
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rate: f64 = args.get(2).map(|r| r.parse().unwrap()).unwrap_or(10.0);
    let s = log::load(
        std::path::Path::new(&args[1]),
        &log::LoadOptions {
            rate_hz: Some(rate),
            ..Default::default()
        },
    )
    .unwrap();
    let t = Instant::now();
    let g = arma::arma_grid(&s.samples, 0..=3, 0..=2).unwrap();
    for f in &g.fits {
        println!(
            "{} {} aic {:.4} ll {:.4} ar {:?} ma {:?} s2 {:.6e} conv {} evals {} lb_p {:?}",
            f.p,
            f.q,
            f.aic,
            f.loglik,
            f.ar,
            f.ma,
            f.sigma2,
            f.converged,
            f.evaluations,
            f.ljung_box_p
        );
    }
    println!(
        "grid {:.3} s; best aic {:?} bic {:?}",
        t.elapsed().as_secs_f64(),
        g.best_aic,
        g.best_bic
    );
}
