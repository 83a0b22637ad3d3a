//! False alarms of `gyrolab inspect`'s saturation rule on simulated static logs with no rail:
//! 600 channels of 1 h at 100 Hz (100 lots of six), white noise plus a little random walk,
//! quantised at 20 steps from 0.05 σ to 2 σ. `cargo run --release --example inspect_false_alarms`
#![allow(clippy::unwrap_used)]
use gyrolab::core::session::inspect::{quantisation_step, saturation};
use gyrolab::core::simulate::Rng;

fn main() {
    let (mut alarms, mut quantised) = (0, 0);
    let channels = 600u64;
    for c in 0..channels {
        let mut rng = Rng::new(900 + c);
        let q = 0.05 * 40f64.powf((c % 20) as f64 / 19.0);
        let mut w = 0.0;
        let y: Vec<f64> = (0..360_000)
            .map(|_| {
                w += 1e-3 * rng.normal();
                ((rng.normal() + w) / q).round() * q
            })
            .collect();
        alarms += usize::from(saturation(&y).is_some());
        quantised += usize::from(quantisation_step(&y).is_some_and(|s| (s / q - 1.0).abs() < 1e-6));
    }
    println!(
        "saturation: {alarms} alarm(s) in {channels} rail-free channels of 1 h at 100 Hz; quantisation step found exactly in {quantised} of {channels}"
    );
}
