//! The lot outlier rule's false-alarm rate and power, on values drawn directly (not simulated
//! logs): `cargo run --release --example lot_outliers [LOTS]` (default 10 000 lots per case).
//!
//! A unit's true level is the lot's median × exp(0.1·z) (a unit-to-unit spread of 10 %, as a
//! coefficient of variation), and its estimate that level × exp(e·z') with its own 68 %
//! interval of relative half-width e (2 % here: the N of a 1 h log at 100 Hz is about 1–2 %, its
//! K 30–50 %). Prints, per lot size, the share of clean lots with any flag on the statistic —
//! the rule's and the old median ± 3·1.4826·MAD's — and the share of lots of that size whose
//! one unit at 1.5× or 2× the median is flagged.
#![allow(clippy::unwrap_used)]
use gyrolab::core::session::lot::{UnitValue, outliers};
use gyrolab::core::simulate::Rng;

fn draw(rng: &mut Rng, n: usize, own: f64, bad: Option<f64>) -> Vec<UnitValue> {
    (0..n)
        .map(|i| {
            let level = (0.1 * rng.normal()).exp() * if i == 0 { bad.unwrap_or(1.0) } else { 1.0 };
            let value = level * (own * rng.normal()).exp();
            UnitValue {
                value,
                lo: Some(value * (-own).exp()),
                hi: Some(value * own.exp()),
            }
        })
        .collect()
}

fn mad_rule(v: &[UnitValue]) -> usize {
    let med = |mut x: Vec<f64>| {
        x.sort_by(f64::total_cmp);
        let k = x.len();
        if k % 2 == 1 {
            x[k / 2]
        } else {
            (x[k / 2 - 1] + x[k / 2]) / 2.0
        }
    };
    let m = med(v.iter().map(|u| u.value).collect());
    let r = 1.4826 * med(v.iter().map(|u| (u.value - m).abs()).collect());
    v.iter()
        .filter(|u| r > 0.0 && (u.value - m).abs() > 3.0 * r)
        .count()
}

fn main() {
    let lots: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(10_000);
    let own = 0.02;
    println!(
        "{lots} lots per case; unit-to-unit spread 10 %, each unit's own 68 % half-width {} %",
        own * 100.0
    );
    println!(
        "{:>5} {:>14} {:>16} {:>16} {:>14} {:>14}",
        "units", "clean: any flag", "old rule: any", "old: per value", "1.5x flagged", "2x flagged"
    );
    let mut rng = Rng::new(20261220);
    for n in [5usize, 6, 10, 24, 50] {
        let (mut any, mut old_any, mut old_values, mut p15, mut p2) = (0, 0, 0, 0, 0);
        for _ in 0..lots {
            let v = draw(&mut rng, n, own, None);
            any += !outliers(&v).is_empty() as usize;
            let o = mad_rule(&v);
            old_any += (o > 0) as usize;
            old_values += o;
            p15 += outliers(&draw(&mut rng, n, own, Some(1.5))).contains(&0) as usize;
            p2 += outliers(&draw(&mut rng, n, own, Some(2.0))).contains(&0) as usize;
        }
        let pct = |k: usize, of: usize| 100.0 * k as f64 / of as f64;
        println!(
            "{n:>5} {:>13.2}% {:>15.2}% {:>15.2}% {:>13.1}% {:>13.1}%",
            pct(any, lots),
            pct(old_any, lots),
            pct(old_values, lots * n),
            pct(p15, lots),
            pct(p2, lots)
        );
    }
}
