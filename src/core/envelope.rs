//! The estimator's scatter (issue 16, item 2): M simulated logs of the same terms, each with its
//! Allan deviation and 68.3 % intervals, and at each τ the 5–95 % and 16–84 % bands of the
//! estimate, its median, and the fraction of runs whose interval covers the truth.
//!
//! The truth is the simulator's own exact Allan variance ([`simulate::theoretical_avar`]): its B
//! is a bank of Gauss–Markov processes, flat only from about 10τ₀ to a tenth of the record, so the
//! ideal flicker curve ([`crate::core::theory`]) is reported beside it (`ideal`) but not judged
//! against. Runs are seeded `seed`, `seed + 1`, …, computed on rayon's threads in chunks (so a
//! caller can show the envelope filling in and cancel it), and combined in run order: the result
//! does not depend on the thread count.

use crate::core::allan::{self, AllanOptions, Estimator, TauGrid};
use crate::core::cancel::Cancel;
use crate::core::simulate::{self, SimSpec};
use crate::core::units::Term;

/// The envelope of M runs at each τ of the octave grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Envelope {
    pub taus: Vec<f64>,
    /// the simulator's exact Allan deviation of the terms (what coverage is judged against)
    pub theory: Vec<f64>,
    /// the closed-form deviation of the same terms with ideal flicker ([`crate::core::theory`])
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

/// The envelope of `runs` simulations of `spec` (its seed the first run's); `progress` is told
/// how many runs are done after each chunk. Errors: a spec the simulator refuses, fewer than 2
/// runs, a record too short for an Allan deviation, or cancellation.
pub fn envelope(
    spec: &SimSpec,
    runs: usize,
    estimator: Estimator,
    cancel: Option<&Cancel>,
    mut progress: impl FnMut(usize),
) -> Result<Envelope, String> {
    use rayon::prelude::*;
    spec.validate().map_err(|e| e.to_string())?;
    if runs < 2 {
        return Err(format!("an envelope needs at least 2 runs, got {runs}"));
    }
    let n = spec.samples();
    if n < 8 {
        return Err(format!(
            "{n} samples: too few for an Allan deviation (need at least 8)"
        ));
    }
    let opts = AllanOptions {
        estimator,
        grid: TauGrid::Octave,
        ..Default::default()
    };
    let ms = allan::tau_grid(TauGrid::Octave, n, estimator);
    let one = |i: usize| -> Result<Run, String> {
        let s = SimSpec {
            seed: spec.seed.wrapping_add(i as u64),
            ..spec.clone()
        };
        let y = simulate::simulate(&s).map_err(|e| e.to_string())?.samples;
        let c = allan::allan_deviation_owned(y, spec.rate_hz, spec.units, &opts)
            .map_err(|e| e.to_string())?;
        Ok(c.points
            .iter()
            .map(|p| (p.adev, p.adev_lo, p.adev_hi))
            .collect())
    };
    let mut all: Vec<Run> = Vec::with_capacity(runs);
    let mut start = 0;
    while start < runs {
        if crate::core::cancel::cancelled(cancel) {
            return Err("cancelled".into());
        }
        let end = (start + CHUNK).min(runs);
        let chunk: Result<Vec<Run>, String> = (start..end).into_par_iter().map(one).collect();
        all.extend(chunk?);
        start = end;
        progress(start);
    }
    let tau0 = 1.0 / spec.rate_hz;
    let taus: Vec<f64> = ms.iter().map(|&m| m as f64 * tau0).collect();
    let theory: Vec<f64> = taus
        .iter()
        .map(|&t| simulate::theoretical_avar(spec, t).sqrt())
        .collect();
    let ideal_spec = crate::core::theory::TheorySpec {
        q: spec.term(Term::Q),
        n: spec.term(Term::N),
        b: spec.term(Term::B),
        k: spec.term(Term::K),
        r: spec.term(Term::R),
        rate_hz: spec.rate_hz,
        duration_s: spec.duration_s,
        ..Default::default()
    };
    let ideal: Vec<f64> = taus.iter().map(|&t| ideal_spec.avar(t).sqrt()).collect();
    let mut p = [vec![], vec![], vec![], vec![], vec![]];
    let mut coverage68 = vec![];
    let (mut pooled_hit, mut pooled_n) = (0usize, 0usize);
    let clusters: Vec<usize> = ms.iter().map(|&m| n / m).collect();
    for j in 0..taus.len() {
        let mut v: Vec<f64> = all.iter().map(|r| r[j].0).collect();
        v.sort_by(f64::total_cmp);
        for (k, q) in [0.05, 0.16, 0.5, 0.84, 0.95].into_iter().enumerate() {
            p[k].push(quantile(&v, q));
        }
        let (mut hit, mut with) = (0usize, 0usize);
        for r in &all {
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
    Ok(Envelope {
        taus,
        theory,
        ideal,
        p05,
        p16,
        p50,
        p84,
        p95,
        coverage68,
        clusters,
        coverage68_pooled: (pooled_n > 0).then(|| pooled_hit as f64 / pooled_n as f64),
        runs,
        estimator,
    })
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
