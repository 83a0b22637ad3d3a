//! Dropped cells, over many seeds: the bias of the fill rule (a cluster's mean over its present
//! samples, the cluster counted where at least a fraction f of its cells hold one) at
//! f = 0.5 ([`gyrolab::core::segments::MIN_FILL`]) plain, with the white-noise correction, and
//! with it and complete clusters where the noise is angle noise (gyrolab's default,
//! [`gyrolab::core::segments::FillRule`]), at f = 1 (every cell present: a dropped cell then acts
//! as a time gap), and of the samples joined end to end (bridged), with the τ each reaches and
//! the coverage of the default rule's 68.3 % intervals beside the complete log's.
//!
//! For white PM (Q), white FM (N), flicker FM (B) and random-walk FM (K) logs at 10 Hz, 2·10⁵ samples, with
//! 1.2 % of the samples dropped one by one (the MTi-G log's 3σ outliers) and with 10 % dropped
//! in bursts of 1–20: at each octave τ, the mean of σ̂² over the seeds against the exact Allan
//! variance of the simulated discrete process (as `gap_study`), in standard errors.
//!
//! `cargo run --release --example fill_study [SEEDS]` (default 200).
#![allow(clippy::unwrap_used)]
use gyrolab::core::allan::{self, AllanOptions};
use gyrolab::core::segments::{FillRule, Segments};
use gyrolab::core::simulate::{Rng, SimSpec, bias_instability_bank, simulate};
use gyrolab::core::units::{Term, Terms, Unit};

/// The exact Allan variance at m of the simulator's discrete process (see `gap_study`).
fn exact_avar(spec: &SimSpec, m: usize) -> f64 {
    let tau0 = 1.0 / spec.rate_hz;
    let mf = m as f64;
    // Q: y = Δθ/τ₀ with θ white of σ Q: 3Q²/(mτ₀)²
    let mut v = 3.0 * (spec.terms[Term::Q] / (mf * tau0)).powi(2);
    v += spec.terms[Term::N].powi(2) * spec.rate_hz / mf;
    let q = spec.terms[Term::K].powi(2) * tau0;
    v += q * (2.0 * mf * mf + 1.0) / (6.0 * mf);
    if spec.terms[Term::B] > 0.0 {
        let (times, var) = bias_instability_bank(spec);
        for t in times {
            let phi = (-tau0 / t).exp();
            let r = |k: usize| var * phi.powi(k as i32);
            let mut s1 = mf * r(0);
            for k in 1..m {
                s1 += 2.0 * (mf - k as f64) * r(k);
            }
            let mut c = 0.0;
            for d in 1..2 * m {
                c += d.min(2 * m - d) as f64 * r(d);
            }
            v += (s1 - c) / (mf * mf);
        }
    }
    v
}

/// Which cells are dropped: each with probability `p` one by one (`burst` = 1), or bursts of
/// 1–`burst` cells until `p` of them are; the first and last cell kept.
fn dropped(rng: &mut Rng, n: usize, p: f64, burst: usize) -> Vec<bool> {
    let mut d = vec![false; n];
    if burst == 1 {
        d.iter_mut().for_each(|v| *v = rng.uniform() < p);
    } else {
        let target = (p * n as f64) as usize;
        let mut count = 0;
        while count < target {
            let len = 1 + (rng.uniform() * burst as f64) as usize;
            let a = (rng.uniform() * (n - len) as f64) as usize;
            for v in &mut d[a..a + len] {
                count += usize::from(!*v);
                *v = true;
            }
        }
    }
    d[0] = false;
    d[n - 1] = false;
    d
}

/// The kept samples and their segments (one run, the dropped cells its holes).
fn kept(y: &[f64], drop: &[bool]) -> (Vec<f64>, Segments) {
    let mut out = Vec::with_capacity(y.len());
    let mut holes: Vec<[usize; 2]> = Vec::new();
    let mut pending = 0usize;
    for (&v, &d) in y.iter().zip(drop) {
        if d {
            pending += 1;
            continue;
        }
        if pending > 0 {
            holes.push([out.len(), pending]);
            pending = 0;
        }
        out.push(v);
    }
    let n = out.len();
    (out, Segments::with_gaps_and_holes(n, &[], &holes))
}

#[derive(Default, Clone)]
struct Acc {
    sum: f64,
    sum2: f64,
    count: usize,
    covered: usize,
    rated: usize,
}

impl Acc {
    fn add(&mut self, v: f64, lo: Option<f64>, hi: Option<f64>, truth: f64) {
        self.sum += v;
        self.sum2 += v * v;
        self.count += 1;
        if let (Some(l), Some(h)) = (lo, hi) {
            self.rated += 1;
            self.covered += usize::from(l <= truth && truth <= h);
        }
    }
    fn mean(&self) -> f64 {
        self.sum / self.count as f64
    }
    fn se(&self) -> f64 {
        let m = self.mean();
        ((self.sum2 / self.count as f64 - m * m).max(0.0) / self.count as f64).sqrt()
    }
}

/// The rules compared: (minimum fill, white correction, complete clusters for angle noise);
/// the third is gyrolab's default.
const FILLS: [(f64, bool, bool); 4] = [
    (0.5, false, false),
    (0.5, true, false),
    (0.5, true, true),
    (1.0, false, false),
];

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let base = SimSpec {
        rate_hz: 10.0,
        duration_s: 20_000.0,
        ..SimSpec::default()
    };
    let cases = [
        ("white PM (Q)", Terms::default().with(Term::Q, 0.0005)),
        ("white FM (N)", Terms::default().with(Term::N, 0.01)),
        ("flicker FM (B)", Terms::default().with(Term::B, 0.005)),
        ("random-walk FM (K)", Terms::default().with(Term::K, 1e-4)),
        (
            "Q + N + B + K (an ADIS16405-like mix)",
            Terms::default()
                .with(Term::Q, 2e-4)
                .with(Term::N, 0.01)
                .with(Term::B, 0.002)
                .with(Term::K, 5e-5),
        ),
    ];
    let patterns = [
        ("1.2 % one by one", 0.012, 1),
        ("10 % in bursts of 1-20", 0.1, 20),
    ];
    let opts = AllanOptions::default();
    println!(
        "fill study: {seeds} seeds, 10 Hz, 2e5 samples, octave τ; ratio = mean σ̂² / exact, z in standard errors"
    );
    for (name, terms) in cases {
        for (pname, p, burst) in patterns {
            let n = base.samples();
            let ms = allan::tau_grid(allan::TauGrid::Octave, n, allan::Estimator::Overlapping);
            // per τ: f = 0.5, 0.75, 1, bridged, complete
            let mut acc = vec![vec![Acc::default(); ms.len()]; FILLS.len() + 2];
            let spec0 = SimSpec {
                terms,
                ..base.clone()
            };
            let truth: Vec<f64> = ms.iter().map(|&m| exact_avar(&spec0, m)).collect();
            for seed in 0..seeds {
                let spec = SimSpec {
                    seed: 5000 + seed,
                    ..spec0.clone()
                };
                let y = simulate(&spec).unwrap().samples;
                let mut rng = Rng::new(91 + seed);
                let (yk, seg) = kept(&y, &dropped(&mut rng, n, p, burst));
                let mut curves: Vec<allan::AllanCurve> = FILLS
                    .iter()
                    .map(|&(min_fill, white_correction, complete_for_angle_noise)| {
                        let rule = FillRule {
                            min_fill,
                            white_correction,
                            complete_for_angle_noise,
                        };
                        allan::allan_deviation_filled(&yk, &seg, rule, 10.0, Unit::DegPerS, &opts)
                            .unwrap()
                    })
                    .collect();
                curves.push(allan::allan_deviation(&yk, 10.0, Unit::DegPerS, &opts).unwrap());
                curves.push(allan::allan_deviation(&y, 10.0, Unit::DegPerS, &opts).unwrap());
                for (c, a) in curves.iter().zip(&mut acc) {
                    for (j, &m) in ms.iter().enumerate() {
                        if let Some(pt) = c.points.iter().find(|pt| pt.m == m) {
                            a[j].add(pt.adev * pt.adev, pt.adev_lo, pt.adev_hi, truth[j].sqrt());
                        }
                    }
                }
            }
            println!("\n{name}, {pname}");
            print!("{:>8} {:>11}", "tau_s", "exact");
            for h in ["f=.5", "f=.5+w", "default", "f=1", "bridged"] {
                print!(" {h:>8} {:>6}", "z");
            }
            println!(" {:>6} {:>6}", "cov", "cov_0");
            let (mut ca, mut ra, mut c0, mut r0) = (0, 0, 0, 0);
            for (j, &m) in ms.iter().enumerate() {
                let exact = truth[j];
                print!("{:>8.1} {:>11.4e}", m as f64 / 10.0, exact);
                for a in &acc[..FILLS.len() + 1] {
                    let x = &a[j];
                    if x.count < seeds as usize {
                        print!(" {:>8} {:>6}", "-", "-");
                    } else {
                        print!(
                            " {:>8.4} {:>6.2}",
                            x.mean() / exact,
                            (x.mean() - exact) / x.se()
                        );
                    }
                }
                let (a, f) = (&acc[2][j], &acc[FILLS.len() + 1][j]);
                let cov = |x: &Acc| 100.0 * x.covered as f64 / x.rated.max(1) as f64;
                println!(" {:>6.1} {:>6.1}", cov(a), cov(f));
                // τ with at least 8 independent clusters (n/m ≥ 8)
                if n / m >= 8 {
                    ca += a.covered;
                    ra += a.rated;
                    c0 += f.covered;
                    r0 += f.rated;
                }
            }
            println!(
                "pooled coverage (τ with ≥ 8 clusters): default rule {:.1} % of {ra}, complete log {:.1} % of {r0}",
                100.0 * ca as f64 / ra.max(1) as f64,
                100.0 * c0 as f64 / r0.max(1) as f64
            );
        }
    }
}
