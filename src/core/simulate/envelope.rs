//! The estimator's scatter: M simulated logs of the same terms, each with its
//! Allan deviation and 68.3 % intervals, and at each τ the 5–95 % and 16–84 % bands of the
//! estimate, its median, and the fraction of runs whose interval covers the truth.
//!
//! The truth is the simulator's own exact Allan variance ([`simulate::theoretical_avar`]): its B
//! is a bank of Gauss–Markov processes, flat only from about 10τ₀ to a tenth of the record, so the
//! ideal flicker curve ([`crate::core::noise::theory`]) is reported beside it (`ideal`) but not judged
//! against. Runs are seeded `seed`, `seed + 1`, …, computed on rayon's threads in chunks (so a
//! caller can show the envelope filling in and cancel it), and combined in run order: the result
//! does not depend on the thread count.

use crate::core::allan::{self, AllanOptions, Estimator, TauGrid};
use crate::core::cancel::Cancel;
use crate::core::simulate::SimError;
use crate::core::simulate::{self, Normals, SimSpec};
use crate::core::units::Term;

/// The envelope of M runs at each τ of the octave grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Envelope {
    pub taus: Vec<f64>,
    /// the simulator's exact Allan deviation of the terms (what coverage is judged against)
    pub theory: Vec<f64>,
    /// the closed-form deviation of the same terms with ideal flicker ([`crate::core::noise::theory`])
    pub ideal: Vec<f64>,
    pub p05: Vec<f64>,
    pub p16: Vec<f64>,
    pub p50: Vec<f64>,
    pub p84: Vec<f64>,
    pub p95: Vec<f64>,
    /// the fraction of runs whose 68.3 % interval holds the theory (None: no run had an
    /// interval there)
    pub coverage68: Vec<Option<f64>>,
    /// clusters (τ-averages) of the record at each τ: N/m
    pub clusters: Vec<usize>,
    /// the coverage pooled over the τ with at least [`POOLED_MIN_CLUSTERS`] clusters
    pub coverage68_pooled: Option<f64>,
    pub runs: usize,
    pub estimator: Estimator,
}

/// The fewest clusters a τ needs to join the pooled coverage (below it the intervals rest on a
/// handful of differences and the noise identification is carried over).
pub const POOLED_MIN_CLUSTERS: usize = 8;

/// Runs computed between two progress reports (and cancellation checks).
const CHUNK: usize = 8;

/// One run's deviation and interval at each τ of the grid.
type Run = Vec<(f64, Option<f64>, Option<f64>)>;

/// Why there is no envelope or draw.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum EnvelopeError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Allan(#[from] crate::core::allan::AllanError),
    #[error("an envelope needs at least 2 runs, got {0}")]
    Runs(usize),
    #[error("{0} samples: too few for an Allan deviation (need at least 8)")]
    TooShort(usize),
    #[error("{0} samples: a draw holds at most {max} (shorten the record or lower the rate)", max = DRAW_MAX_SAMPLES)]
    TooLong(usize),
    #[error("cancelled")]
    Cancelled,
}

/// The envelope of `runs` simulations of `spec` (its seed the first run's). After each chunk of
/// runs `progress` is handed the envelope of the runs done so far (its `runs` says how many), so
/// a window can draw it filling in; the last call is the result. Errors: a spec the simulator
/// refuses, fewer than 2 runs, a record too short for an Allan deviation, or cancellation.
pub fn envelope(
    spec: &SimSpec,
    runs: usize,
    estimator: Estimator,
    cancel: Option<&Cancel>,
    mut progress: impl FnMut(&Envelope),
) -> Result<Envelope, EnvelopeError> {
    use rayon::prelude::*;
    spec.validate()?;
    if runs < 2 {
        return Err(EnvelopeError::Runs(runs));
    }
    let n = spec.samples();
    if n < 8 {
        return Err(EnvelopeError::TooShort(n));
    }
    let opts = AllanOptions {
        estimator,
        grid: TauGrid::Octave,
        ..Default::default()
    };
    let ms = allan::tau_grid(TauGrid::Octave, n, estimator);
    let one = |i: usize| -> Result<Run, EnvelopeError> {
        let s = SimSpec {
            seed: spec.seed.wrapping_add(i as u64),
            ..spec.clone()
        };
        // the ziggurat's normals: the same noise as `simulate`, 5× cheaper (the B bank draws
        // about 20 per sample)
        let y = simulate::simulate_with(&s, Normals::Ziggurat)?.samples;
        let c = allan::allan_deviation_owned(y, spec.rate_hz, spec.units, &opts)?;
        Ok(c.points
            .iter()
            .map(|p| (p.adev, p.adev_lo, p.adev_hi))
            .collect())
    };
    let truth = Truth::new(spec, &ms);
    let mut all: Vec<Run> = Vec::with_capacity(runs);
    let mut start = 0;
    let mut last = None;
    while start < runs {
        if crate::core::cancel::cancelled(cancel) {
            return Err(EnvelopeError::Cancelled);
        }
        let end = (start + CHUNK).min(runs);
        let chunk: Result<Vec<Run>, EnvelopeError> =
            (start..end).into_par_iter().map(one).collect();
        all.extend(chunk?);
        start = end;
        let e = summarise(&truth, &all, estimator);
        progress(&e);
        last = Some(e);
    }
    last.ok_or(EnvelopeError::Runs(runs))
}

/// What the runs are judged against, at each τ of the grid.
struct Truth {
    taus: Vec<f64>,
    theory: Vec<f64>,
    ideal: Vec<f64>,
    clusters: Vec<usize>,
}

impl Truth {
    fn new(spec: &SimSpec, ms: &[usize]) -> Truth {
        let n = spec.samples();
        let tau0 = 1.0 / spec.rate_hz;
        let taus: Vec<f64> = ms.iter().map(|&m| m as f64 * tau0).collect();
        let theory: Vec<f64> = taus
            .iter()
            .map(|&t| simulate::theoretical_avar(spec, t).sqrt())
            .collect();
        let ideal_spec = crate::core::noise::theory::TheorySpec::of_sim(spec);
        let ideal: Vec<f64> = taus.iter().map(|&t| ideal_spec.avar(t).sqrt()).collect();
        Truth {
            taus,
            theory,
            ideal,
            clusters: ms.iter().map(|&m| n / m).collect(),
        }
    }
}

/// The envelope of the runs so far.
fn summarise(truth: &Truth, all: &[Run], estimator: Estimator) -> Envelope {
    let Truth {
        taus,
        theory,
        ideal,
        clusters,
    } = truth;
    let mut p = [vec![], vec![], vec![], vec![], vec![]];
    let mut coverage68 = vec![];
    let (mut pooled_hit, mut pooled_n) = (0usize, 0usize);
    for j in 0..taus.len() {
        let mut v: Vec<f64> = all.iter().map(|r| r[j].0).collect();
        v.sort_by(f64::total_cmp);
        for (k, q) in [0.05, 0.16, 0.5, 0.84, 0.95].into_iter().enumerate() {
            p[k].push(quantile(&v, q));
        }
        let (mut hit, mut with) = (0usize, 0usize);
        for r in all {
            if let (Some(lo), Some(hi)) = (r[j].1, r[j].2) {
                with += 1;
                if lo <= theory[j] && theory[j] <= hi {
                    hit += 1;
                }
            }
        }
        coverage68.push((with > 0).then(|| hit as f64 / with as f64));
        if clusters[j] >= POOLED_MIN_CLUSTERS {
            pooled_hit += hit;
            pooled_n += with;
        }
    }
    let [p05, p16, p50, p84, p95] = p;
    Envelope {
        taus: taus.clone(),
        theory: theory.clone(),
        ideal: ideal.clone(),
        p05,
        p16,
        p50,
        p84,
        p95,
        coverage68,
        clusters: clusters.clone(),
        coverage68_pooled: (pooled_n > 0).then(|| pooled_hit as f64 / pooled_n as f64),
        runs: all.len(),
        estimator,
    }
}

/// The q-quantile of sorted values, linear between order statistics (numpy's default, type 7).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
            let (i, f) = (h.floor() as usize, h - h.floor());
            if i + 1 < n {
                sorted[i] + f * (sorted[i + 1] - sorted[i])
            } else {
                sorted[n - 1]
            }
        }
    }
}

/// One seeded simulation of each of the five terms at unit amplitude, kept as the overlapping
/// Allan sums of every pair (the estimate follows the sliders without simulating
/// again). The terms are independent and each amplitude scales one of them, so the log of
/// amplitudes a is Σ aᵢyᵢ and its Allan variance at τ is exactly the quadratic form
/// Σᵢⱼ aᵢaⱼCᵢⱼ(τ), Cᵢⱼ = Σₖ Dᵢ(k)Dⱼ(k) / (2τ²(N − 2m + 1)) with D the second differences of the
/// phase at m: 15 sums per τ, made once per draw, then a few hundred operations a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    pub rate_hz: f64,
    pub duration_s: f64,
    pub seed: u64,
    pub taus: Vec<f64>,
    ms: Vec<usize>,
    n: usize,
    /// per τ, the pairs' sums in Term order (Q N B K R)
    c: Vec<[[f64; 5]; 5]>,
}

/// The most samples a draw holds (five unit series of them are simulated).
pub const DRAW_MAX_SAMPLES: usize = 4_000_000;

/// The five terms, in the order of a draw's amplitudes.
const TERMS: [Term; 5] = Term::ALL;

/// The spec of term `t`'s unit draw (amplitude 1, seed `seed`·5 + i) on `base`'s rate and length.
fn unit_spec(base: &SimSpec, seed: u64, i: usize, t: Term) -> SimSpec {
    SimSpec {
        seed: seed.wrapping_mul(5).wrapping_add(i as u64),
        terms: base.terms.with(t, 1.0),
        ..base.clone()
    }
}

impl Draw {
    /// Simulates each term at amplitude 1 (Q in U·s, N in U·√s, …; seeds `seed`·5 + i) over
    /// `duration_s` at `rate_hz`, and sums every pair on the octave grid.
    pub fn new(rate_hz: f64, duration_s: f64, seed: u64) -> Result<Draw, EnvelopeError> {
        use rayon::prelude::*;
        let base = SimSpec {
            rate_hz,
            duration_s,
            ..Default::default()
        };
        base.validate()?;
        let n = base.samples();
        if n < 8 {
            return Err(EnvelopeError::TooShort(n));
        }
        if n > DRAW_MAX_SAMPLES {
            return Err(EnvelopeError::TooLong(n));
        }
        let tau0 = 1.0 / rate_hz;
        let phases: Vec<Vec<f64>> = TERMS
            .par_iter()
            .enumerate()
            .map(|(i, &t)| {
                let s = unit_spec(&base, seed, i, t);
                let y = simulate::simulate(&s)?.samples;
                let mut x = allan::phase(&y);
                x.iter_mut().for_each(|v| *v *= tau0);
                Ok(x)
            })
            .collect::<Result<_, EnvelopeError>>()?;
        let ms = allan::tau_grid(TauGrid::Octave, n, Estimator::Overlapping);
        let c: Vec<[[f64; 5]; 5]> = ms
            .par_iter()
            .map(|&m| {
                let count = n + 1 - 2 * m;
                let mut acc = [[0.0f64; 5]; 5];
                for k in 0..count {
                    let d: [f64; 5] = std::array::from_fn(|i| {
                        phases[i][k + 2 * m] - 2.0 * phases[i][k + m] + phases[i][k]
                    });
                    for i in 0..5 {
                        for j in i..5 {
                            acc[i][j] += d[i] * d[j];
                        }
                    }
                }
                let tau = m as f64 * tau0;
                let scale = 1.0 / (2.0 * tau * tau * count as f64);
                for i in 0..5 {
                    for j in i..5 {
                        acc[i][j] *= scale;
                        acc[j][i] = acc[i][j];
                    }
                }
                acc
            })
            .collect();
        Ok(Draw {
            rate_hz,
            duration_s,
            seed,
            taus: ms.iter().map(|&m| m as f64 * tau0).collect(),
            ms,
            n,
            c,
        })
    }

    /// The overlapping Allan deviation of the log with amplitudes `a` (Q N B K R) at each τ, with
    /// its 68.3 % interval: EDF by Greenhall & Riley for the noise type of the term that
    /// dominates `a`'s theory at that τ (Q: white angle, α = 2; N: 0; B: −1; K and R: −2).
    pub fn estimate(
        &self,
        terms: &crate::core::units::Terms<f64>,
    ) -> Vec<(f64, f64, Option<f64>, Option<f64>)> {
        let a = terms.0;
        let terms_off = SimSpec {
            rate_hz: self.rate_hz,
            duration_s: self.duration_s,
            ..Default::default()
        };
        let alpha_of = [2, 0, -1, -2, -2];
        self.taus
            .iter()
            .zip(&self.ms)
            .zip(&self.c)
            .map(|((&tau, &m), c)| {
                let mut v = 0.0;
                for i in 0..5 {
                    for j in 0..5 {
                        v += a[i] * a[j] * c[i][j];
                    }
                }
                let dev = v.max(0.0).sqrt();
                // the dominant term of the simulator's own curve at τ
                let share: Vec<f64> = (0..5)
                    .map(|k| {
                        let one = SimSpec {
                            terms: terms_off.terms.with(TERMS[k], a[k]),
                            ..terms_off.clone()
                        };
                        simulate::theoretical_avar(&one, tau)
                    })
                    .collect();
                let top = (0..5)
                    .max_by(|&i, &j| share[i].total_cmp(&share[j]))
                    .unwrap_or(1);
                let edf = allan::edf::edf_greenhall_d(alpha_of[top], 2, m, self.n + 1, false, true);
                match edf {
                    Some(e) if dev > 0.0 => {
                        let (lo, hi) = allan::edf::chi2_interval(dev, e, allan::edf::ONE_SIGMA);
                        (tau, dev, Some(lo), Some(hi))
                    }
                    _ => (tau, dev, None, None),
                }
            })
            .collect()
    }

    /// The unit series of this draw (Q N B K R at amplitude 1), simulated again from its seeds:
    /// what the tests sum to check the quadratic form.
    pub fn unit_series(&self) -> Result<Vec<Vec<f64>>, SimError> {
        let base = SimSpec {
            rate_hz: self.rate_hz,
            duration_s: self.duration_s,
            ..Default::default()
        };
        TERMS
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                simulate::simulate(&unit_spec(&base, self.seed, i, t)).map(|r| r.samples)
            })
            .collect()
    }
}
