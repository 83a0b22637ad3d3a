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
    }
}
