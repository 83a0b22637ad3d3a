//! Autocorrelation and partial autocorrelation — the paper's section 4.1 (figs. 4–5), used to
//! identify the time-series model; and decimation by block means for modelling.
//!
//! Conventions, chosen to match statsmodels so results can be checked against it:
//! * ACF as `statsmodels.tsa.stattools.acf(x, nlags=L)`: mean removed, autocovariance with 1/n,
//!   r_k = c_k / c_0; index 0 is lag 0 (= 1).
//! * PACF as `pacf(x, nlags=L, method='ywadjusted')`: Durbin–Levinson on the autocovariance with
//!   1/(n − k). On short or non-stationary series it can exceed 1 in magnitude; it is reported as
//!   computed (the GUI clips the plot and marks the point).
//! * Bands: ±1.96/√n for both (white-noise null); Bartlett's band for the ACF,
//!   ±1.96 √((1 + 2 Σ_{j<k} r_j²)/n) at lag k (an MA(k−1) null, as statsmodels' `acf(alpha=0.05)`).

use serde::{Deserialize, Serialize};

/// ACF, PACF and their bands up to a lag count.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct Correlogram {
    pub acf: Vec<f64>,
    pub pacf: Vec<f64>,
    /// 1.96/√n
    pub band: f64,
    /// Bartlett's band for the ACF at each lag (0 at lag 0)
    pub bartlett: Vec<f64>,
    pub n: usize,
}

/// Errors of the correlation analysis.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CorrelationError {
    #[error("{n} samples are too few for {lags} lags (need more than twice the lags)")]
    TooShort { n: usize, lags: usize },
    #[error("the series is constant: its autocorrelation is undefined")]
    Constant,
}

fn demeaned(x: &[f64]) -> Vec<f64> {
    let m = crate::core::allan::mean(x);
    x.iter().map(|v| v - m).collect()
}

/// Autocovariances c_0..c_L of the demeaned series, Σ_t z_t z_{t+k} (not yet divided).
fn lagged_sums(z: &[f64], lags: usize) -> Vec<f64> {
    (0..=lags)
        .map(|k| {
            z[..z.len() - k]
                .iter()
                .zip(&z[k..])
                .map(|(a, b)| a * b)
                .sum()
        })
        .collect()
}

/// Σ_t z_t z_{t+k} of the demeaned series for k = 0..lags, after checking the length and that
/// the series is not constant.
fn checked_sums(x: &[f64], lags: usize) -> Result<Vec<f64>, CorrelationError> {
    let n = x.len();
    if n <= 2 * lags || n < 3 {
        return Err(CorrelationError::TooShort { n, lags });
    }
    let s = lagged_sums(&demeaned(x), lags);
    if s[0] <= 0.0 {
        return Err(CorrelationError::Constant);
    }
    Ok(s)
}

fn acf_from_sums(s: &[f64]) -> Vec<f64> {
    s.iter().map(|c| c / s[0]).collect()
}

/// PACF (ywadjusted) from the lagged sums of a series of length n.
fn pacf_from_sums(s: &[f64], n: usize) -> Vec<f64> {
    let c: Vec<f64> = s
        .iter()
        .enumerate()
        .map(|(k, v)| v / (n - k) as f64)
        .collect();
    let r: Vec<f64> = c.iter().map(|v| v / c[0]).collect();
    durbin_levinson(&r)
}

/// The ACF (1/n autocovariance) up to `lags`.
pub fn acf(x: &[f64], lags: usize) -> Result<Vec<f64>, CorrelationError> {
    Ok(acf_from_sums(&checked_sums(x, lags)?))
}

/// Levinson's recursion on autocorrelations r_0..r_L (r_0 = 1): the partial autocorrelations
/// (index 0 = 1) and the Yule–Walker AR(L) coefficients φ_1..φ_L.
pub fn levinson(r: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let lags = r.len() - 1;
    let mut pacf = vec![1.0; lags + 1];
    let mut phi = vec![0.0; lags + 1];
    let mut prev = vec![0.0; lags + 1];
    let mut v = 1.0;
    for k in 1..=lags {
        let num = r[k] - (1..k).map(|j| prev[j] * r[k - j]).sum::<f64>();
        let a = if v != 0.0 { num / v } else { 0.0 };
        phi[k] = a;
        for j in 1..k {
            phi[j] = prev[j] - a * prev[k - j];
        }
        v *= 1.0 - a * a;
        pacf[k] = a;
        prev[..=k].copy_from_slice(&phi[..=k]);
    }
    (pacf, phi[1..].to_vec())
}

/// Durbin–Levinson: partial autocorrelations from autocorrelations r_0..r_L (r_0 = 1).
pub fn durbin_levinson(r: &[f64]) -> Vec<f64> {
    levinson(r).0
}

/// The PACF as statsmodels' `ywadjusted`: Durbin–Levinson on the 1/(n − k) autocovariance.
pub fn pacf(x: &[f64], lags: usize) -> Result<Vec<f64>, CorrelationError> {
    Ok(pacf_from_sums(&checked_sums(x, lags)?, x.len()))
}

/// ACF, PACF and bands together.
pub fn correlogram(x: &[f64], lags: usize) -> Result<Correlogram, CorrelationError> {
    let sums = checked_sums(x, lags)?;
    let a = acf_from_sums(&sums);
    let p = pacf_from_sums(&sums, x.len());
    let n = x.len() as f64;
    let mut bartlett = vec![0.0; lags + 1];
    let mut cum = 0.0;
    for k in 1..=lags {
        bartlett[k] = 1.96 * ((1.0 + 2.0 * cum) / n).sqrt();
        cum += a[k] * a[k];
    }
    Ok(Correlogram {
        acf: a,
        pacf: p,
        band: 1.96 / n.sqrt(),
        bartlett,
        n: x.len(),
    })
}

/// Block means of `k` samples (an incomplete last block is dropped).
pub fn decimate(x: &[f64], k: usize) -> Vec<f64> {
    if k <= 1 {
        return x.to_vec();
    }
    x.chunks_exact(k)
        .map(|c| c.iter().sum::<f64>() / k as f64)
        .collect()
}

/// Block means of `k` grid cells of a series in kept runs, and the decimated series' mask. The
/// blocks lie on the whole log's grid (block b holds the cells bk … bk + k − 1), so every
/// decimated sample keeps its place in time and a gap stays a gap of whole blocks; a block is
/// used where it lies inside one run, and its mean is over its present samples where at least
/// half its cells hold one ([`crate::core::segments::MIN_FILL`], the Allan estimators' fill
/// rule), else it is a dropped cell of the decimated series. With a trivial mask it is
/// [`decimate`] (the first block at the first sample, an incomplete last block dropped).
pub fn decimate_kept(
    x: &[f64],
    mask: &crate::core::segments::Segments,
    k: usize,
) -> (Vec<f64>, crate::core::segments::Segments) {
    use crate::core::segments::{MIN_FILL, Run, Segments};
    if mask.is_contiguous() {
        return (decimate(x, k), Segments::default());
    }
    let k = k.max(1);
    let need = ((MIN_FILL * k as f64).ceil() as usize).max(1);
    let (mut out, mut runs, mut holes) = (Vec::new(), Vec::new(), Vec::new());
    for r in mask.runs(x.len()) {
        let g = mask.grid_of(x, &r);
        let first = r.at.div_ceil(k as u64);
        let last = r.end_at() / k as u64; // one past the last whole block
        let (start, mut len, mut inside, mut pending) = (out.len(), 0usize, 0u64, 0usize);
        let mut at = None;
        for b in first..last {
            let o = (b * k as u64 - r.at) as usize;
            let cells = &g[o..o + k];
            let present = cells.iter().filter(|v| v.is_finite()).count();
            if present >= need {
                if at.is_none() {
                    at = Some(b);
                } else if pending > 0 {
                    holes.push([out.len(), pending]);
                    inside += pending as u64;
                }
                pending = 0;
                out.push(cells.iter().filter(|v| v.is_finite()).sum::<f64>() / present as f64);
                len += 1;
            } else if at.is_some() {
                pending += 1;
            }
        }
        if let Some(at) = at {
            runs.push(Run {
                start,
                len,
                at,
                holes: inside,
            });
        }
    }
    (out, Segments::from_runs(runs, holes))
}

/// The correlogram of a series in kept ranges ([`crate::core::segments`]): every lag product
/// formed only between two present samples of one run at that grid lag — none across a time gap
/// or an exclusion, none with a dropped cell. The mean is the kept samples'; the ACF is
/// S_k / S_0 (S_k the sum of the lag-k products: statsmodels' `acf(missing='conservative')` on
/// the series with NaN where samples are missing, which is [`correlogram`]'s 1/n convention
/// when nothing is); the PACF is Durbin–Levinson on S_k / C_k (C_k the count of the lag-k
/// products: `ywadjusted` with the pair count for n − k); the bands use the kept sample count.
/// Refused where a lag up to `lags` has no product.
pub fn correlogram_kept(
    x: &[f64],
    segments: &crate::core::segments::Segments,
    lags: usize,
) -> Result<Correlogram, CorrelationError> {
    let n = x.len();
    if n <= 2 * lags || n < 3 {
        return Err(CorrelationError::TooShort { n, lags });
    }
    let mu = crate::core::allan::mean(x);
    let (mut sums, mut counts) = (vec![0.0f64; lags + 1], vec![0usize; lags + 1]);
    for r in segments.runs(n) {
        let g: Vec<f64> = segments.grid_of(x, &r).iter().map(|v| v - mu).collect();
        for k in 0..=lags.min(g.len().saturating_sub(1)) {
            for (a, b) in g[..g.len() - k].iter().zip(&g[k..]) {
                let p = a * b;
                if p.is_finite() {
                    sums[k] += p;
                    counts[k] += 1;
                }
            }
        }
    }
    if sums[0] <= 0.0 {
        return Err(CorrelationError::Constant);
    }
    if counts.contains(&0) {
        return Err(CorrelationError::TooShort { n, lags });
    }
    let acf = acf_from_sums(&sums);
    let c: Vec<f64> = sums
        .iter()
        .zip(&counts)
        .map(|(s, c)| s / *c as f64)
        .collect();
    let r: Vec<f64> = c.iter().map(|v| v / c[0]).collect();
    let pacf = durbin_levinson(&r);
    let nf = n as f64;
    let mut bartlett = vec![0.0; lags + 1];
    let mut cum = 0.0;
    for k in 1..=lags {
        bartlett[k] = 1.96 * ((1.0 + 2.0 * cum) / nf).sqrt();
        cum += acf[k] * acf[k];
    }
    Ok(Correlogram {
        acf,
        pacf,
        band: 1.96 / nf.sqrt(),
        bartlett,
        n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_correlogram_of_kept_ranges_counts_only_products_within_them() {
        use crate::core::segments::{Exclusions, Gap, Segments};
        let mut rng = crate::core::simulate::Rng::new(9);
        let n = 3000;
        let mut prev = 0.0;
        let y: Vec<f64> = (0..n)
            .map(|_| {
                prev = 0.7 * prev + rng.normal();
                prev
            })
            .collect();
        // one run: the gap-free correlogram
        let one = correlogram_kept(&y, &Segments::default(), 20).unwrap();
        let full = correlogram(&y, 20).unwrap();
        for k in 0..=20 {
            assert!((one.acf[k] - full.acf[k]).abs() < 1e-12);
            assert!((one.pacf[k] - full.pacf[k]).abs() < 1e-12);
        }
        // two time gaps, holes, an exclusion: against every product enumerated on the grid
        let gaps = [
            Gap {
                before: 700,
                missing: 50,
            },
            Gap {
                before: 2100,
                missing: 3,
            },
        ];
        let mut seg = Segments::with_gaps_and_holes(n, &gaps, &[[100, 2], [1500, 7], [2500, 1]]);
        let mut x = y.clone();
        seg.exclude(&mut x, &"4:5".parse::<Exclusions>().unwrap(), 100.0)
            .unwrap();
        let c = correlogram_kept(&x, &seg, 20).unwrap();
        let grids: Vec<Vec<f64>> = seg
            .runs(x.len())
            .iter()
            .map(|r| seg.grid_of(&x, r))
            .collect();
        assert!(grids.len() >= 4);
        let mu = x.iter().sum::<f64>() / x.len() as f64;
        let lag = |k: usize| {
            let (mut s, mut c) = (0.0, 0usize);
            for g in &grids {
                for i in 0..g.len().saturating_sub(k) {
                    if !g[i].is_nan() && !g[i + k].is_nan() {
                        s += (g[i] - mu) * (g[i + k] - mu);
                        c += 1;
                    }
                }
            }
            (s, c as f64)
        };
        let (s0, c0) = lag(0);
        assert_eq!(c0 as usize, x.len());
        let r: Vec<f64> = (0..=20).map(|k| lag(k).0 / lag(k).1 / (s0 / c0)).collect();
        let pacf = durbin_levinson(&r);
        for k in 0..=20 {
            let want = lag(k).0 / s0;
            assert!(
                (c.acf[k] - want).abs() < 1e-12,
                "acf {k}: {} vs {want}",
                c.acf[k]
            );
            assert!((c.pacf[k] - pacf[k]).abs() < 1e-12, "pacf {k}");
        }
        // no product bridges a gap: the bridged ACF differs
        assert!((c.acf[1] - correlogram(&x, 20).unwrap().acf[1]).abs() > 0.0);
    }

    #[test]
    fn ar1_acf_and_pacf() {
        let mut rng = crate::core::simulate::Rng::new(5);
        let mut x = vec![0.0; 50_000];
        for t in 1..x.len() {
            x[t] = 0.7 * x[t - 1] + rng.normal();
        }
        let c = correlogram(&x, 10).unwrap();
        assert!((c.acf[1] - 0.7).abs() < 0.02);
        assert!((c.acf[2] - 0.49).abs() < 0.03);
        assert!((c.pacf[1] - 0.7).abs() < 0.02);
        for k in 2..=10 {
            assert!(c.pacf[k].abs() < 3.0 * c.band, "lag {k}: {}", c.pacf[k]);
        }
        assert!(c.acf.iter().all(|v| v.abs() <= 1.0));
    }

    #[test]
    fn durbin_levinson_of_known_ar2() {
        // AR(2) φ = (0.5, 0.3): r1 = φ1/(1−φ2), r2 = φ1 r1 + φ2; PACF(2) = φ2, PACF(3) = 0
        let r1 = 0.5 / 0.7;
        let r2 = 0.5 * r1 + 0.3;
        let r3 = 0.5 * r2 + 0.3 * r1;
        let p = durbin_levinson(&[1.0, r1, r2, r3]);
        assert!((p[1] - r1).abs() < 1e-14);
        assert!((p[2] - 0.3).abs() < 1e-14);
        assert!(p[3].abs() < 1e-14);
    }

    #[test]
    fn errors() {
        assert!(matches!(
            acf(&[1.0; 100], 5),
            Err(CorrelationError::Constant)
        ));
        assert!(matches!(
            acf(&[1.0, 2.0], 5),
            Err(CorrelationError::TooShort { .. })
        ));
        assert_eq!(decimate(&[1.0, 2.0, 3.0, 4.0, 5.0], 2), vec![1.5, 3.5]);
    }

    /// Decimation of kept runs against the whole grid laid out cell by cell: each block of k
    /// cells on the log's grid that lies inside one run and has at least half its cells present
    /// is the mean of its present samples, at its own place in time.
    #[test]
    fn decimation_of_kept_runs_puts_each_block_at_its_place_in_time() {
        use crate::core::segments::{Exclusions, Gap, Segments};
        let n = 2000;
        let mut y: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1013) as f64 * 0.01).collect();
        let gaps = [Gap {
            before: 503,
            missing: 37,
        }];
        // holes: 2 cells (a block keeps ≥ half), 8 cells (blocks fall below half)
        let mut seg = Segments::with_gaps_and_holes(n, &gaps, &[[100, 2], [1201, 8]]);
        seg.exclude(&mut y, &"1700:1733".parse::<Exclusions>().unwrap(), 1.0)
            .unwrap();
        let n = y.len();
        let k = 10;
        // the oracle: every cell of the grid, with its run
        let runs = seg.runs(n);
        let end = runs.last().unwrap().end_at() as usize;
        let (mut cell, mut run_of) = (vec![f64::NAN; end], vec![usize::MAX; end]);
        for (ri, r) in runs.iter().enumerate() {
            for c in r.at as usize..r.end_at() as usize {
                run_of[c] = ri;
            }
        }
        for (i, p) in seg.positions(n).iter().enumerate() {
            cell[*p as usize] = y[i];
        }
        let mut want = Vec::new();
        for b in 0..end / k {
            let c = &cell[b * k..(b + 1) * k];
            let same = run_of[b * k..(b + 1) * k]
                .iter()
                .all(|r| *r == run_of[b * k] && *r != usize::MAX);
            let present: Vec<f64> = c.iter().copied().filter(|v| v.is_finite()).collect();
            if same && present.len() >= 5 {
                want.push((b as u64, present.iter().sum::<f64>() / present.len() as f64));
            }
        }
        let (z, zm) = decimate_kept(&y, &seg, k);
        let got: Vec<(u64, f64)> = zm
            .positions(z.len())
            .into_iter()
            .zip(z.iter().copied())
            .collect();
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(g.0, w.0);
            assert!((g.1 - w.1).abs() < 1e-12, "{g:?} vs {w:?}");
        }
        // the gap and the exclusion stay gaps; the 8-cell hole leaves a dropped block
        assert!(zm.runs(z.len()).len() >= 3 && zm.has_holes());
        // nothing missing: plain decimation
        assert_eq!(
            decimate_kept(&y, &Segments::default(), k).0,
            decimate(&y, k)
        );
    }
}
