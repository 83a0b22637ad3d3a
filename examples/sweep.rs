//! Times the stages of the Allan analysis on a 5·10⁷-sample series (`cargo run --release --example sweep`).
#![allow(clippy::unwrap_used)]
use gyrolab::core::allan;
use std::time::Instant;
fn main() {
    let n = 50_000_000;
    let mut rng = gyrolab::core::simulate::Rng::new(1);
    let mut x: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let t = Instant::now();
    allan::phase_in_place(&mut x);
    println!("phase {:.3} s", t.elapsed().as_secs_f64());
    let ms = allan::tau_grid(allan::TauGrid::Octave, n, allan::Estimator::Overlapping);
    for _ in 0..3 {
        let t = Instant::now();
        let v = allan::overlapping_avar(&x, &ms);
        println!(
            "sweep {:.3} s ({} taus, {:.6})",
            t.elapsed().as_secs_f64(),
            ms.len(),
            v[0]
        );
    }
    let t = Instant::now();
    for &m in &ms {
        let _ = allan::noise_id(&x, m);
    }
    println!("noise id {:.3} s", t.elapsed().as_secs_f64());
}
