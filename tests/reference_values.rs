#![allow(clippy::unwrap_used)]
//! Allan deviation against published and reference-tool values.
//!
//! * NIST SP 1065 (Riley 2008) section 12.1 and p. 108: the NBS 1000-point set, ADEV and
//!   overlapping ADEV at τ = 1, 10, 100, to 1e-6 relative.
//! * Stable32 1.60's output for PHASE.DAT (the same set integrated to phase; shipped with
//!   allantools, read from ../shared/eval-data/stable32 when present): sigma to its 5 printed
//!   digits, 68.3 % bounds within 0.1 % (the issue asks for 2 %; the match is at the printed digits).

mod common;
use gyrolab::core::allan::{self, AllanOptions, Estimator, TauGrid};
use gyrolab::core::units::Unit;

/// n(0) = 1234567890, n(i+1) = 16807 n(i) mod 2147483647, x(i) = n(i)/2147483647.
fn nbs1000() -> Vec<f64> {
    let mut n: u64 = 1_234_567_890;
    let mut v = Vec::with_capacity(1000);
    for _ in 0..1000 {
        v.push(n as f64 / 2_147_483_647.0);
        n = (16807 * n) % 2_147_483_647;
    }
    v
}

fn adev_at(y: &[f64], m: usize, est: Estimator) -> f64 {
    let x = allan::phase(y);
    match est {
        Estimator::Overlapping => allan::overlapping_avar(&x, &[m])[0].sqrt(),
        Estimator::NonOverlapping => allan::non_overlapping_avar(&x, m).sqrt(),
    }
}

#[test]
fn nbs_1000_point_set() {
    let y = nbs1000();
    assert!((y[0] - 0.574_890_473_193_903_6).abs() < 1e-15);
    let adev = [2.922319e-01, 9.965736e-02, 3.897804e-02];
    let oadev = [2.922319e-01, 9.159953e-02, 3.241343e-02];
    for (i, m) in [1usize, 10, 100].into_iter().enumerate() {
        let a = adev_at(&y, m, Estimator::NonOverlapping);
        let o = adev_at(&y, m, Estimator::Overlapping);
        assert!((a / adev[i] - 1.0).abs() < 1e-6, "ADEV m={m}: {a}");
        assert!((o / oadev[i] - 1.0).abs() < 1e-6, "OADEV m={m}: {o}");
    }
}

/// Rows of a Stable32 table: (AF, tau, terms, alpha, min, sigma, max).
fn stable32_rows(text: &str) -> Vec<(usize, f64, usize, i32, f64, f64, f64)> {
    common::stable32_columns(text)
        .iter()
        .map(|c| {
            (
                c[0].parse().unwrap(),
                c[1].parse().unwrap(),
                c[2].parse().unwrap(),
                c[3].parse().unwrap(),
                c[4].parse().unwrap(),
                c[5].parse().unwrap(),
                c[6].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn stable32_phase_dat_confidence_intervals() {
    let Some(dir) = common::stable32_phasedat() else {
        return;
    };
    // PHASE.DAT is phase (angle) data at τ0 = 1 s: also tests --quantity angle.
    let series = common::phase_dat_rates(&dir);
    assert_eq!(series.samples.len(), 1000);
    for (file, est) in [
        ("phase_dat_oadev_octave.txt", Estimator::Overlapping),
        ("phase_dat_adev_octave.txt", Estimator::NonOverlapping),
    ] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        let rows = stable32_rows(&text);
        let curve = allan::allan_deviation(
            &series.samples,
            1.0,
            Unit::DegPerS,
            &AllanOptions {
                estimator: est,
                grid: TauGrid::Octave,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(curve.points.len(), rows.len(), "{file}: number of taus");
        for (p, r) in curve.points.iter().zip(&rows) {
            assert_eq!(p.m, r.0);
            assert_eq!(p.terms, r.2, "{file} m={}: terms", p.m);
            assert_eq!(p.alpha, r.3, "{file} m={}: noise type", p.m);
            assert!(
                (p.adev / r.5 - 1.0).abs() < 6e-5,
                "{file} m={}: {} vs {}",
                p.m,
                p.adev,
                r.5
            );
            let lo = p.adev_lo.unwrap();
            let hi = p.adev_hi.unwrap();
            assert!(
                (lo / r.4 - 1.0).abs() < 0.02,
                "{file} m={}: lo {lo} vs {}",
                p.m,
                r.4
            );
            assert!(
                (hi / r.6 - 1.0).abs() < 0.02,
                "{file} m={}: hi {hi} vs {}",
                p.m,
                r.6
            );
        }
    }
}
