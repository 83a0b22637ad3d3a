//! Decimation of long traces for drawing: for each pixel column, the minimum and maximum of the
//! samples it covers (rerun's min/max aggregation), so that a 10⁸-sample trace is drawn with at most
//! two points per pixel and no spike is lost. Pure and headless: the GUI only draws the result.

/// Min/max decimation of `y[i0..i1]` into at most `buckets` columns. Returns points (t, value)
/// with t = index / rate_hz, two per column (min then max, or max then min in time order), so a
/// polyline through them covers every sample's range.
pub fn minmax(y: &[f64], rate_hz: f64, i0: usize, i1: usize, buckets: usize) -> Vec<[f64; 2]> {
    let i1 = i1.min(y.len());
    if i0 >= i1 || buckets == 0 {
        return Vec::new();
    }
    let n = i1 - i0;
    if n <= 2 * buckets {
        return (i0..i1).map(|i| [i as f64 / rate_hz, y[i]]).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let lo = i0 + n * b / buckets;
        let hi = i0 + n * (b + 1) / buckets;
        if lo >= hi {
            continue;
        }
        let (mut imin, mut imax) = (lo, lo);
        for i in lo..hi {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        let (a, b) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push([a as f64 / rate_hz, y[a]]);
        out.push([b as f64 / rate_hz, y[b]]);
    }
    out
}

/// A min/max pyramid of a long trace: level j holds the (min, max) of blocks of 16·2^j samples.
/// Built once (O(n), about n/4 values of memory), it answers [`MinMaxPyramid::decimate`] for any
/// visible range in O(width), so panning a 10⁸-sample trace does not rescan it every frame.
#[derive(Debug, Clone, Default)]
pub struct MinMaxPyramid {
    levels: Vec<Vec<(f64, f64)>>,
    n: usize,
}

const BASE: usize = 16;

impl MinMaxPyramid {
    pub fn new(y: &[f64]) -> Self {
        let mut levels = Vec::new();
        let first: Vec<(f64, f64)> = y
            .chunks(BASE)
            .map(|c| {
                c.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                        (a.min(*v), b.max(*v))
                    })
            })
            .collect();
        let mut cur = first;
        while cur.len() > 1 {
            let next: Vec<(f64, f64)> = cur
                .chunks(2)
                .map(|c| {
                    c.iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                            (a.min(v.0), b.max(v.1))
                        })
                })
                .collect();
            levels.push(cur);
            cur = next;
        }
        levels.push(cur);
        MinMaxPyramid { levels, n: y.len() }
    }

    /// As [`minmax`] over `y[i0..i1]` (the same `y` the pyramid was built from), in O(buckets):
    /// bucket edges snap to the blocks of the level used, less than a pixel at that width.
    pub fn decimate(
        &self,
        y: &[f64],
        rate_hz: f64,
        i0: usize,
        i1: usize,
        buckets: usize,
    ) -> Vec<[f64; 2]> {
        let i1 = i1.min(self.n).min(y.len());
        if i0 >= i1 || buckets == 0 {
            return Vec::new();
        }
        let per = (i1 - i0) / buckets;
        if per < 2 * BASE || self.levels.is_empty() {
            return minmax(y, rate_hz, i0, i1, buckets);
        }
        let j = ((per / BASE) as f64).log2().floor().max(0.0) as usize;
        let j = j.min(self.levels.len() - 1);
        let b = BASE << j;
        let lvl = &self.levels[j];
        let (k0, k1) = (i0 / b, i1.div_ceil(b).min(lvl.len()));
        let nk = k1 - k0;
        let mut out = Vec::with_capacity(2 * buckets);
        for q in 0..buckets {
            let (a, c) = (k0 + nk * q / buckets, k0 + nk * (q + 1) / buckets);
            if a >= c {
                continue;
            }
            let (mn, mx) = lvl[a..c]
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(x, z), v| {
                    (x.min(v.0), z.max(v.1))
                });
            let t = (a * b) as f64 / rate_hz;
            out.push([t, mn]);
            out.push([t, mx]);
        }
        out
    }
}

/// The sample range [i0, i1) covering times [t0, t1] (s), clamped to the series.
pub fn visible_range(n: usize, rate_hz: f64, t0: f64, t1: f64) -> (usize, usize) {
    let f = |t: f64| ((t * rate_hz).floor().max(0.0) as usize).min(n);
    let (a, b) = (f(t0), (f(t1) + 2).min(n));
    if a < b { (a, b) } else { (0, n) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_every_extreme() {
        let mut y: Vec<f64> = (0..100_000).map(|i| (i as f64 * 0.001).sin()).collect();
        y[54_321] = 50.0;
        y[12_345] = -50.0;
        let d = minmax(&y, 100.0, 0, y.len(), 500);
        assert!(d.len() <= 1000);
        assert!(d.iter().any(|p| p[1] == 50.0) && d.iter().any(|p| p[1] == -50.0));
        // times ascend
        assert!(d.windows(2).all(|w| w[1][0] >= w[0][0]));
        // short ranges are returned whole
        assert_eq!(minmax(&y, 1.0, 10, 20, 500).len(), 10);
        assert_eq!(visible_range(1000, 10.0, 5.0, 10.0), (50, 102));
        // the pyramid keeps the same extremes, at the same cost for any range
        let p = MinMaxPyramid::new(&y);
        let d = p.decimate(&y, 100.0, 0, y.len(), 500);
        assert!(d.len() <= 1000);
        assert!(d.iter().any(|p| p[1] == 50.0) && d.iter().any(|p| p[1] == -50.0));
        let lo = d.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        assert_eq!(lo, -50.0);
        let part = p.decimate(&y, 100.0, 50_000, 60_000, 100);
        assert!(part.iter().any(|p| p[1] == 50.0));
        assert!(part.iter().all(|p| p[0] >= 499.0 && p[0] <= 600.0));
    }
}

/// Markers for a sparse subset of samples (removed outliers), thinned like the trace: within
/// the visible range [i0, i1), at most one marker per pixel column of `width` — the one farthest
/// from zero — over the whole range, never the first N. `indices` ascending; returns (t, value).
pub fn thin_marks(
    indices: &[usize],
    values: &[f64],
    fs: f64,
    i0: usize,
    i1: usize,
    width: usize,
) -> Vec<[f64; 2]> {
    let (i0, i1) = (i0.min(values.len()), i1.min(values.len()));
    if i1 <= i0 || width == 0 {
        return Vec::new();
    }
    let start = indices.partition_point(|&i| i < i0);
    let end = indices.partition_point(|&i| i < i1);
    let span = (i1 - i0) as f64;
    let mut out: Vec<[f64; 2]> = Vec::new();
    let mut col_of_last = usize::MAX;
    for &i in &indices[start..end] {
        let Some(&v) = values.get(i) else { continue };
        let col = (((i - i0) as f64 / span) * width as f64) as usize;
        let p = [i as f64 / fs, v];
        if col == col_of_last {
            if let Some(last) = out.last_mut()
                && v.abs() > last[1].abs()
            {
                *last = p;
            }
        } else {
            out.push(p);
            col_of_last = col;
        }
    }
    out
}

/// Whether the removed outliers are drawn by default: not when they are under 1 % of the samples
/// and only the 3σ rule removed them (a Gaussian log loses 0.27 % to it by construction, and
/// marking those says "alarm" on a healthy sensor).
pub fn outliers_shown_by_default(removed: usize, samples: usize) -> bool {
    samples > 0 && removed as f64 >= 0.01 * samples as f64
}

#[cfg(test)]
mod thin_tests {
    use super::*;

    #[test]
    fn marks_cover_the_whole_range_one_per_column() {
        let n = 100_000;
        let values: Vec<f64> = (0..n).map(|i| if i % 7 == 0 { 5.0 } else { 0.0 }).collect();
        let idx: Vec<usize> = (0..n).filter(|i| i % 7 == 0).collect();
        let m = thin_marks(&idx, &values, 100.0, 0, n, 500);
        assert!(m.len() <= 500 && m.len() >= 490, "{}", m.len());
        // the last marker is near the end of the log, not cut at the first N
        assert!(m.last().unwrap()[0] > 0.99 * n as f64 / 100.0);
        assert!(outliers_shown_by_default(2000, 100_000));
        assert!(!outliers_shown_by_default(270, 100_000));
    }
}
