//! Logs with holes, over many seeds: the bias of the gap-aware Allan variance and of the bridged
//! one (the kept samples joined end to end), and the coverage of the gap-aware 68.3 % intervals
//! beside the gap-free coverage of the same runs.
//!
//! For white FM (N), flicker FM (B) and random-walk FM (K) logs at 10 Hz, 2·10⁵ samples, and
//! 10 % and 30 % of the samples missing (one long block holding half the missing samples, the
//! rest in random stretches of 1–200 samples): at each octave τ, the mean of σ̂² over the seeds
//! against the exact Allan variance of the simulated discrete process ([`exact_avar`], from its
//! autocovariance: the continuous lines of `theoretical_avar` are off by up to 2× at τ₀ for
//! flicker and random walk), in standard errors; the coverage pooled over the τ with at least 8 independent clusters (non-overlapping
//! clusters lying wholly within a run, Σ_r ⌊len_r/m⌋).
//!
//! `cargo run --release --example gap_study [SEEDS]` (default 200).
#![allow(clippy::unwrap_used)]
use gyrolab::core::allan::{self, AllanOptions};
use gyrolab::core::segments::Run;
use gyrolab::core::simulate::{Rng, SimSpec, bias_instability_bank, simulate};
use gyrolab::core::units::{Term, Terms, Unit};

/// The exact Allan variance at cluster size m of the simulator's discrete process: white noise
/// of variance N²·fs; random walk of increment variance q = K²τ₀, (2m² + 1) q/(6m); the flicker
/// bank's AR(1) processes (φ = e^{−τ₀/T}, variance v) from their autocovariance R(k):
/// [Σ_{|k|<m} (m − |k|) R(k) − Σ_{d=1}^{2m−1} min(d, 2m − d) R(d)] / m².
fn exact_avar(spec: &SimSpec, m: usize) -> f64 {
    let tau0 = 1.0 / spec.rate_hz;
    let mf = m as f64;
    let mut v = spec.terms[Term::N].powi(2) * spec.rate_hz / mf;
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

/// A missing-sample mask: `frac` of `n` missing, half in one block, the rest in stretches.
fn holes(rng: &mut Rng, n: usize, frac: f64) -> Vec<bool> {
    let mut present = vec![true; n];
    if frac == 0.0 {
        return present;
    }
    let target = (frac * n as f64) as usize;
    let block = target / 2;
    let a = (rng.uniform() * (n - block) as f64) as usize;
    present[a..a + block].iter_mut().for_each(|p| *p = false);
    let mut missing = block;
    while missing < target {
        let len = 1 + (rng.uniform() * 200.0) as usize;
        let a = (rng.uniform() * (n - len) as f64) as usize;
        for p in &mut present[a..a + len] {
            if *p {
                *p = false;
                missing += 1;
            }
        }
    }
    present
}

/// The kept samples and their runs.
fn kept(y: &[f64], present: &[bool]) -> (Vec<f64>, Vec<Run>) {
    let mut out = Vec::with_capacity(y.len());
    let mut runs: Vec<Run> = Vec::new();
    for (g, (&v, &p)) in y.iter().zip(present).enumerate() {
        if !p {
            continue;
        }
        match runs.last_mut() {
            Some(r) if r.end_at() == g as u64 => r.len += 1,
            _ => runs.push(Run::new(out.len(), 1, g as u64)),
        }
        out.push(v);
    }
    (out, runs)
}

#[derive(Default, Clone)]
struct Acc {
    sum: f64,
    sum2: f64,
    count: usize,
    covered: usize,
    rated: usize,
    clusters_ok: bool,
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
        ("white FM (N)", Terms::default().with(Term::N, 0.01)),
        ("flicker FM (B)", Terms::default().with(Term::B, 0.005)),
        ("random-walk FM (K)", Terms::default().with(Term::K, 1e-4)),
    ];
    let opts = AllanOptions::default();
    println!("gap study: {seeds} seeds, 10 Hz, 2e5 samples, octave τ");
    for (name, terms) in cases {
        for frac in [0.1, 0.3] {
            let n = base.samples();
            let ms = allan::tau_grid(allan::TauGrid::Octave, n, allan::Estimator::Overlapping);
            let mut aware = vec![Acc::default(); ms.len()];
            let mut bridged = vec![Acc::default(); ms.len()];
            let mut full = vec![Acc::default(); ms.len()];
            let truth: Vec<f64> = ms
                .iter()
                .map(|&m| {
                    exact_avar(
                        &SimSpec {
                            terms,
                            ..base.clone()
                        },
                        m,
                    )
                })
                .collect();
            for seed in 0..seeds {
                let spec = SimSpec {
                    terms,
                    seed: 1000 + seed,
                    ..base.clone()
                };
                let y = simulate(&spec).unwrap().samples;
                let mut rng = Rng::new(77 + seed);
                let present = holes(&mut rng, n, frac);
                let (yk, runs) = kept(&y, &present);
                let a =
                    allan::allan_deviation_runs(&yk, &runs, 10.0, Unit::DegPerS, &opts).unwrap();
                let b = allan::allan_deviation(&yk, 10.0, Unit::DegPerS, &opts).unwrap();
                let f = allan::allan_deviation(&y, 10.0, Unit::DegPerS, &opts).unwrap();
                for (j, &m) in ms.iter().enumerate() {
                    let t = truth[j].sqrt();
                    if let Some(p) = a.points.iter().find(|p| p.m == m) {
                        aware[j].add(p.adev * p.adev, p.adev_lo, p.adev_hi, t);
                        let clusters: usize = runs.iter().map(|r| r.len / m).sum();
                        aware[j].clusters_ok = clusters >= 8;
                    }
                    if let Some(p) = b.points.iter().find(|p| p.m == m) {
                        bridged[j].add(p.adev * p.adev, p.adev_lo, p.adev_hi, t);
                    }
                    if let Some(p) = f.points.iter().find(|p| p.m == m) {
                        full[j].add(p.adev * p.adev, p.adev_lo, p.adev_hi, t);
                    }
                }
            }
            println!(
                "\n{name}, {:.0} % missing\n{:>8} {:>11} {:>9} {:>7} {:>9} {:>7} {:>6} {:>6}",
                frac * 100.0,
                "tau_s",
                "exact",
                "aware/ex",
                "z",
                "bridg/ex",
                "z",
                "cov_a",
                "cov_0"
            );
            let (mut ca, mut ra, mut c0, mut r0) = (0, 0, 0, 0);
            for (j, &m) in ms.iter().enumerate() {
                let exact = truth[j];
                let (a, b, f) = (&aware[j], &bridged[j], &full[j]);
                if a.count < seeds as usize {
                    continue;
                }
                let z = |x: &Acc| (x.mean() - exact) / x.se();
                let cov = |x: &Acc| {
                    if x.rated == 0 {
                        f64::NAN
                    } else {
                        100.0 * x.covered as f64 / x.rated as f64
                    }
                };
                println!(
                    "{:>8.1} {:>11.4e} {:>9.4} {:>7.2} {:>9.4} {:>7.2} {:>6.1} {:>6.1}{}",
                    m as f64 / 10.0,
                    exact,
                    a.mean() / exact,
                    z(a),
                    b.mean() / exact,
                    z(b),
                    cov(a),
                    cov(f),
                    if a.clusters_ok {
                        ""
                    } else {
                        "  (< 8 clusters)"
                    }
                );
                if a.clusters_ok {
                    ca += a.covered;
                    ra += a.rated;
                    c0 += f.covered;
                    r0 += f.rated;
                }
            }
            println!(
                "pooled coverage (τ with ≥ 8 clusters): gap-aware {:.1} % of {ra}, gap-free {:.1} % of {r0}",
                100.0 * ca as f64 / ra.max(1) as f64,
                100.0 * c0 as f64 / r0.max(1) as f64
            );
        }
    }
}
