//! Figure models of the traces, the ACF/PACF and the run test (the Allan plot is in
//! [`super::allan`]).
//!
//! - Traces: min/max-decimated to the pixel columns of the visible time range (so a 10⁶-sample
//!   log draws as two points a column and no spike is lost), the y axis in the rate's unit, the
//!   removed outliers as a marker layer thinned the same way over the whole visible range, their
//!   count in the legend.
//! - ACF/PACF: stems from zero at lags ≥ 1 (lag 0 is 1 by definition: neither drawn nor framed),
//!   the ±1.96/√n band shaded, lags outside it drawn in the alert colour, the y range from
//!   [`super::correlogram_range`].
//! - Run test: each segment's variance as a stem from the threshold (the median, or the mean),
//!   so a run is a row of stems on one side; the y range framed on the variances.

use super::model::{Axis, Figure, Item, Marker, Scale, Shape, linear_range};
use super::{
    ALERT_COLOR, Corner, DATA_COLOR, FILTER_COLORS, RAW_COLOR, REFERENCE_COLOR, correlogram_range,
};
use crate::core::figure::trace::{self, MinMaxPyramid};
use crate::core::session::Traces;
use crate::core::timeseries::stationarity::RunTest;

/// The modelling branch's traces for [`traces_figures`].
pub struct ModelTraces<'a> {
    pub traces: &'a Traces,
    /// the modelling series' rate (Hz)
    pub rate_hz: f64,
    /// the filter outputs shown (the sliders' run, or the analysis's own)
    pub lowpass: &'a [f64],
    pub kalman: &'a [f64],
}

/// What the traces figures draw.
pub struct TraceInput<'a> {
    pub name: &'a str,
    pub raw: &'a [f64],
    pub raw_rate_hz: f64,
    /// the raw series' min/max pyramid, for O(columns) decimation of long logs
    pub pyramid: Option<&'a MinMaxPyramid>,
    /// the rate's unit symbol
    pub unit: &'a str,
    pub model: Option<ModelTraces<'a>>,
    pub show_outliers: bool,
    /// where the raw samples lie in time (None: sample i at i / rate, nothing missing)
    pub mask: Option<&'a crate::core::segments::Segments>,
}

/// The traces over the time range [t0, t1] (s), decimated to `columns` pixel columns: one figure
/// (raw with the modelling series and the filter outputs) when `overlay`, else two (`raw`, then
/// `model`: preprocessed, low-pass, Kalman and the truth where there is one).
pub fn traces_figures(
    input: &TraceInput<'_>,
    overlay: bool,
    (t0, t1): (f64, f64),
    columns: usize,
) -> Vec<Figure> {
    let raw = input.raw;
    let fs = input.raw_rate_hz;
    let grid = input
        .mask
        .filter(|m| !m.is_contiguous())
        .map(|m| m.grid_map(raw.len()));
    let (i0, i1) = visible(grid.as_ref(), raw.len(), fs, t0, t1);
    let raw_pts = match input.pyramid {
        Some(p) => p.decimate(raw, fs, i0, i1, columns),
        None => trace::minmax(raw, fs, i0, i1, columns),
    };
    let mut raw_items = lines("raw", RAW_COLOR, grid.as_ref(), fs, raw_pts);
    if let Some(m) = &input.model
        && input.show_outliers
    {
        let idx = &m.traces.preprocessed.outlier_indices;
        let marks = on_grid(
            grid.as_ref(),
            fs,
            trace::thin_marks(idx, raw, fs, i0, i1, columns),
        );
        raw_items.push(Item::new(
            Some(&format!("removed outliers ({})", idx.len())),
            ALERT_COLOR,
            Shape::Markers {
                points: marks,
                marker: Marker::Circle,
                radius: 2.0,
            },
        ));
    }
    let model_items = input
        .model
        .as_ref()
        .map(|m| model_items(m, (t0, t1), columns))
        .unwrap_or_default();
    let full = (
        0.0,
        match input.mask {
            Some(m) => m.grid_len(raw.len()) as f64 / fs,
            None => raw.len() as f64 / fs,
        },
    );
    let spans = input
        .mask
        .map(|m| m.report(raw.len(), fs))
        .map(|r| (r.gaps, r.excluded))
        .unwrap_or_default();
    let y = |what: &str| Axis {
        label: format!("{what} [{}]", input.unit),
        scale: Scale::Linear,
    };
    let x = |what: &str| Axis {
        label: what.into(),
        scale: Scale::Linear,
    };
    let mut out = Vec::new();
    if overlay {
        raw_items.extend(model_items);
        out.push(framed(Figure {
            name: "traces".into(),
            title: format!("{}: traces", input.name),
            x: x("t [s]"),
            y: y("rate"),
            view: ([full.0, full.1], [0.0, 1.0]),
            items: raw_items,
            legend_corner: Corner::RightTop,
            equal_aspect: false,
        }));
    } else {
        out.push(framed(Figure {
            name: "traces_raw".into(),
            title: format!("{}: raw trace", input.name),
            x: x("t [s]"),
            y: y("rate"),
            view: ([full.0, full.1], [0.0, 1.0]),
            items: raw_items,
            legend_corner: Corner::RightTop,
            equal_aspect: false,
        }));
        if !model_items.is_empty() {
            out.push(framed(Figure {
                name: "traces_model".into(),
                title: format!("{}: modelling series and filter outputs", input.name),
                x: x("t [s] (modelling series: preprocessed, decimated)"),
                y: y("rate"),
                view: ([full.0, full.1], [0.0, 1.0]),
                items: model_items,
                legend_corner: Corner::RightTop,
                equal_aspect: false,
            }));
        }
    }
    if !(spans.0.is_empty() && spans.1.is_empty()) {
        out.iter_mut().for_each(|f| shade_spans(f, &spans));
    }
    out
}

/// The samples [i0, i1) of a series shown over [t0, t1] s: by index, or through its grid map.
fn visible(
    grid: Option<&crate::core::segments::GridMap>,
    n: usize,
    fs: f64,
    t0: f64,
    t1: f64,
) -> (usize, usize) {
    match grid {
        None => trace::visible_range(n, fs, t0, t1),
        Some(g) => {
            let cell = |t: f64| (t * fs).floor().max(0.0) as u64;
            let (a, b) = (
                g.index_at(cell(t0)).saturating_sub(1),
                (g.index_at(cell(t1)) + 2).min(n),
            );
            if a < b { (a, b) } else { (0, n) }
        }
    }
}

/// Points at x = i / fs moved to their sample's time on the grid.
fn on_grid(
    grid: Option<&crate::core::segments::GridMap>,
    fs: f64,
    mut pts: Vec<[f64; 2]>,
) -> Vec<[f64; 2]> {
    if let Some(g) = grid {
        for p in &mut pts {
            p[0] = g.position((p[0] * fs).round().max(0.0) as usize) as f64 / fs;
        }
    }
    pts
}

/// A trace's points (x = i / fs) as lines at their samples' times, one line a kept run (no line
/// drawn across a gap or an exclusion), all under one legend entry.
fn lines(
    label: &str,
    color: super::Rgb,
    grid: Option<&crate::core::segments::GridMap>,
    fs: f64,
    pts: Vec<[f64; 2]>,
) -> Vec<Item> {
    let item = |points| {
        Item::new(
            Some(label),
            color,
            Shape::Line {
                points,
                width: 1.0,
                dashed: false,
            },
        )
    };
    let Some(g) = grid else {
        return vec![item(pts)];
    };
    let index = |p: &[f64; 2]| (p[0] * fs).round().max(0.0) as usize;
    let mut out = Vec::new();
    let mut cur: Vec<[f64; 2]> = Vec::new();
    let mut run = None;
    for p in pts {
        let r = g.run_of(index(&p));
        if run.is_some_and(|q| q != r) && !cur.is_empty() {
            out.push(item(on_grid(Some(g), fs, std::mem::take(&mut cur))));
        }
        run = Some(r);
        cur.push(p);
    }
    if !cur.is_empty() || out.is_empty() {
        out.push(item(on_grid(Some(g), fs, cur)));
    }
    out
}

/// Shades the time gaps and the excluded ranges (s) over a framed figure's y range: gaps in the
/// gap colour, exclusions in their own, each kind one legend entry.
fn shade_spans(f: &mut Figure, (gaps, excluded): &(Vec<[f64; 2]>, Vec<[f64; 2]>)) {
    let (lo, hi) = (f.view.1[0], f.view.1[1]);
    let mut bands = Vec::new();
    for (spans, label, color) in [
        (gaps, "time gap", super::GAP_COLOR),
        (excluded, "excluded", super::EXCLUDED_COLOR),
    ] {
        for s in spans {
            bands.push(Item::new(
                Some(label),
                color,
                Shape::Band {
                    x: vec![s[0], s[1]],
                    lo: vec![lo, lo],
                    hi: vec![hi, hi],
                    opacity: 0.3,
                },
            ));
        }
    }
    // beneath the data
    bands.append(&mut f.items);
    f.items = bands;
    f.place_legend();
}

fn model_items(m: &ModelTraces<'_>, (t0, t1): (f64, f64), columns: usize) -> Vec<Item> {
    let t = m.traces;
    let fm = m.rate_hz;
    let grid = (!t.mask.is_contiguous()).then(|| t.mask.grid_map(t.modelling.len()));
    let (i0, i1) = visible(grid.as_ref(), t.modelling.len(), fm, t0, t1);
    let line = |label: &str, color, y: &[f64]| {
        lines(
            label,
            color,
            grid.as_ref(),
            fm,
            trace::minmax(y, fm, i0, i1, columns),
        )
    };
    let mut items = line("preprocessed", DATA_COLOR, &t.modelling);
    items.extend(line("low-pass", FILTER_COLORS[1], m.lowpass));
    items.extend(line("Kalman", FILTER_COLORS[2], m.kalman));
    if let Some(tr) = &t.truth {
        items.extend(line("truth", ALERT_COLOR, &tr.samples));
    }
    items
}

/// Frames a linear figure's y on its items (5 % margin) and places its legend.
fn framed(mut f: Figure) -> Figure {
    let ys = f.items.iter().flat_map(|i| i.points()).map(|p| p[1]);
    f.view.1 = linear_range(ys, 0.05);
    f.place_legend();
    f
}

/// The colour of a model's implied curves (theoretical ACF/PACF).
pub const MODEL_COLOR: super::Rgb = super::Rgb(255, 127, 14);

/// The correlogram data of one analysis for [`correlogram_figures`].
pub struct CorrelogramInput<'a> {
    pub name: &'a str,
    pub acf: &'a [f64],
    pub pacf: &'a [f64],
    /// 1.96/√n
    pub band: f64,
    /// Bartlett's band at each lag (lag 0 first)
    pub bartlett: &'a [f64],
    /// the selected model's residual ACF and PACF
    pub residual: Option<(&'a [f64], &'a [f64])>,
    /// the selected model's theoretical ACF and PACF, with its name ("ARMA(2,1)")
    pub model: Option<(String, Vec<f64>, Vec<f64>)>,
}

/// The ACF and the PACF figures (`acf`, `pacf`).
pub fn correlogram_figures(c: &CorrelogramInput<'_>) -> [Figure; 2] {
    [
        correlogram(
            "acf",
            "ACF",
            c,
            c.acf,
            c.residual.map(|r| r.0),
            c.model.as_ref().map(|m| (m.0.as_str(), &m.1[..])),
            true,
        ),
        correlogram(
            "pacf",
            "PACF (ywadjusted)",
            c,
            c.pacf,
            c.residual.map(|r| r.1),
            c.model.as_ref().map(|m| (m.0.as_str(), &m.2[..])),
            false,
        ),
    ]
}

fn correlogram(
    name: &str,
    what: &str,
    c: &CorrelogramInput<'_>,
    vals: &[f64],
    resid: Option<&[f64]>,
    model: Option<(&str, &[f64])>,
    bartlett: bool,
) -> Figure {
    let band = c.band;
    let lags = vals.len().saturating_sub(1) as f64;
    let mut bands = vec![band];
    if bartlett {
        bands.extend(c.bartlett.iter().skip(1).copied());
    }
    let mut shown: Vec<&[f64]> = vec![vals];
    shown.extend(resid);
    shown.extend(model.map(|m| m.1));
    let (ylo, yhi) = correlogram_range(&shown, &bands);
    let mut items = vec![Item::new(
        Some("±1.96/√n"),
        REFERENCE_COLOR,
        Shape::Band {
            x: vec![0.0, lags + 1.0],
            lo: vec![-band, -band],
            hi: vec![band, band],
            opacity: 0.18,
        },
    )];
    if bartlett && c.bartlett.len() > 1 {
        let b: Vec<[f64; 2]> = c
            .bartlett
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, v)| [k as f64, *v])
            .collect();
        let neg: Vec<[f64; 2]> = b.iter().map(|p| [p[0], -p[1]]).collect();
        for pts in [b, neg] {
            items.push(Item::new(
                Some("Bartlett"),
                FILTER_COLORS[0],
                Shape::Line {
                    points: pts,
                    width: 1.0,
                    dashed: true,
                },
            ));
        }
    }
    let stems = |v: &[f64]| -> Vec<[f64; 2]> {
        v.iter()
            .enumerate()
            .skip(1)
            .map(|(k, y)| [k as f64, y.clamp(-1.0, 1.0)])
            .collect()
    };
    let all = stems(vals);
    let (outside, inside): (Vec<[f64; 2]>, Vec<[f64; 2]>) =
        all.iter().partition(|p| p[1].abs() > band);
    let label = format!("{what} of the modelling series");
    items.push(Item::new(
        Some(&label),
        DATA_COLOR,
        Shape::Stems {
            points: inside,
            base: 0.0,
            width: 1.5,
        },
    ));
    if !outside.is_empty() {
        items.push(Item::new(
            Some(&format!("outside ±1.96/√n ({})", outside.len())),
            ALERT_COLOR,
            Shape::Stems {
                points: outside,
                base: 0.0,
                width: 2.0,
            },
        ));
    }
    let clipped: Vec<[f64; 2]> = vals
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, y)| y.abs() > 1.0)
        .map(|(k, y)| [k as f64, y.signum()])
        .collect();
    if !clipped.is_empty() {
        items.push(Item::new(
            Some("|value| > 1, clipped"),
            ALERT_COLOR,
            Shape::Markers {
                points: clipped,
                marker: Marker::Cross,
                radius: 6.0,
            },
        ));
    }
    if let Some(r) = resid {
        // offset a quarter lag so both stems of a lag show
        let pts: Vec<[f64; 2]> = stems(r).into_iter().map(|p| [p[0] + 0.25, p[1]]).collect();
        items.push(Item::new(
            Some("residuals of the selected model"),
            FILTER_COLORS[1],
            Shape::Stems {
                points: pts,
                base: 0.0,
                width: 1.5,
            },
        ));
    }
    if let Some((label, m)) = model {
        // the model's theoretical values at the same lags, as a line through dots
        let pts: Vec<[f64; 2]> = m
            .iter()
            .enumerate()
            .skip(1)
            .take(vals.len().saturating_sub(1))
            .map(|(k, y)| [k as f64, y.clamp(-1.0, 1.0)])
            .collect();
        let label = format!("{label} model");
        items.push(Item::new(
            Some(&label),
            MODEL_COLOR,
            Shape::Line {
                points: pts.clone(),
                width: 1.5,
                dashed: false,
            },
        ));
        items.push(Item::new(
            Some(&label),
            MODEL_COLOR,
            Shape::Markers {
                points: pts,
                marker: Marker::Circle,
                radius: 2.5,
            },
        ));
    }
    let mut f = Figure {
        name: name.into(),
        title: format!("{}: {what}", c.name),
        x: Axis {
            label: "lag".into(),
            scale: Scale::Linear,
        },
        y: Axis {
            label: what.split(' ').next().unwrap_or(what).to_string(),
            scale: Scale::Linear,
        },
        view: ([0.5, lags + 0.5], [ylo, yhi]),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    };
    f.place_legend();
    f
}

/// The run test's figure (`runtest`): each segment's variance as a stem from the threshold.
pub fn runtest_figure(name: &str, st: &RunTest, unit: &str) -> Figure {
    let pts: Vec<[f64; 2]> = st
        .variances
        .iter()
        .enumerate()
        .map(|(i, v)| [i as f64 + 1.0, *v])
        .collect();
    let n = st.variances.len() as f64;
    let (above, below): (Vec<[f64; 2]>, Vec<[f64; 2]>) =
        pts.iter().partition(|p| p[1] > st.threshold);
    let items = vec![
        Item::new(
            Some(&format!("above the threshold ({})", above.len())),
            DATA_COLOR,
            Shape::Stems {
                points: above,
                base: st.threshold,
                width: 2.0,
            },
        ),
        Item::new(
            Some(&format!("below ({})", below.len())),
            FILTER_COLORS[0],
            Shape::Stems {
                points: below,
                base: st.threshold,
                width: 2.0,
            },
        ),
        Item::new(
            Some(&format!("threshold ({})", st.threshold_kind)),
            ALERT_COLOR,
            Shape::Line {
                points: vec![[0.5, st.threshold], [n + 0.5, st.threshold]],
                width: 1.5,
                dashed: false,
            },
        ),
    ];
    let y = linear_range(pts.iter().map(|p| p[1]).chain([st.threshold]), 0.08);
    let mut f = Figure {
        name: "runtest".into(),
        title: format!(
            "{name}: run test, {} segments of {} samples, r = {} ({})",
            st.segments,
            st.segment_len,
            st.runs,
            if st.stationary {
                "stationary"
            } else {
                "not stationary"
            }
        ),
        x: Axis {
            label: "segment".into(),
            scale: Scale::Linear,
        },
        y: Axis {
            label: format!("segment variance [({unit})²]"),
            scale: Scale::Linear,
        },
        view: ([0.5, n + 0.5], y),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    };
    f.place_legend();
    f
}

/// What the spectrum figure draws.
pub struct PsdInput<'a> {
    pub name: &'a str,
    /// Welch's PSD of the raw series
    pub psd: &'a crate::core::spectrum::Psd,
    /// `psd` averaged in log frequency ([`PSD_PER_DECADE`]), where the caller keeps one (else
    /// it is made here: the chi-square band of each bin costs a few ms on a long log)
    pub psd_plot: Option<&'a crate::core::spectrum::Psd>,
    /// Welch's PSD of the modelling series (preprocessed, decimated), drawn over the raw one,
    /// averaged in log frequency
    pub modelling: Option<&'a crate::core::spectrum::Psd>,
    /// the five-term fit
    pub fit: Option<&'a crate::core::noise::fit::TermSet>,
    /// the selected ARMA model's PSD at the modelling rate
    pub arma: Option<&'a crate::core::session::PsdCurve>,
}

/// The spectrum figure (`psd`): Welch's PSD of the raw series averaged in log frequency with its
/// 68 % band; the modelling series' PSD over it; where a five-term fit is given, each fitted
/// term's PSD (dashed, labelled at its end, drawn only within a decade below the data) and their
/// sum — the five-term model against the data; the selected ARMA model's spectrum; and a fan of
/// slope guides f^−3 … f^+2 in the emptiest corner. Log-log; the view frames the band with half
/// a decade of margin.
pub fn psd_figure(input: &PsdInput<'_>) -> Figure {
    let (name, psd, fit) = (input.name, input.psd, input.fit);
    let owned;
    let p = match input.psd_plot {
        Some(p) => p,
        None => {
            owned = psd.log_averaged(crate::core::spectrum::PSD_PER_DECADE);
            &owned
        }
    };
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let idx: Vec<usize> = (0..p.freq_hz.len())
        .filter(|&i| ok(p.freq_hz[i]) && ok(p.psd[i]))
        .collect();
    let x: Vec<f64> = idx.iter().map(|&i| p.freq_hz[i].log10()).collect();
    let y: Vec<f64> = idx.iter().map(|&i| p.psd[i].log10()).collect();
    let lo: Vec<f64> = idx
        .iter()
        .map(|&i| if ok(p.lo[i]) { p.lo[i] } else { p.psd[i] }.log10())
        .collect();
    let hi: Vec<f64> = idx
        .iter()
        .map(|&i| if ok(p.hi[i]) { p.hi[i] } else { p.psd[i] }.log10())
        .collect();
    let fold = |v: &[f64], f: fn(f64, f64) -> f64, init: f64| v.iter().copied().fold(init, f);
    let (x0, x1) = (
        fold(&x, f64::min, f64::INFINITY),
        fold(&x, f64::max, f64::NEG_INFINITY),
    );
    let (y0, y1) = (
        fold(&lo, f64::min, f64::INFINITY),
        fold(&hi, f64::max, f64::NEG_INFINITY),
    );
    let view = if x0.is_finite() && y0.is_finite() {
        ([x0 - 0.1, x1 + 0.1], [y0 - 0.5, y1 + 0.5])
    } else {
        ([-1.0, 1.0], [-1.0, 1.0])
    };
    let label = "Welch PSD, 68 % band";
    let mut items = vec![
        Item::new(
            Some(label),
            super::REFERENCE_COLOR,
            Shape::Band {
                x: x.clone(),
                lo,
                hi,
                opacity: 0.3,
            },
        ),
        Item::new(
            Some(label),
            super::FOREGROUND,
            Shape::Line {
                points: x.iter().zip(&y).map(|(a, b)| [*a, *b]).collect(),
                width: 1.5,
                dashed: false,
            },
        ),
    ];
    if let Some(fit) = fit {
        let tau0 = 1.0 / psd.rate_hz;
        let mut sum = vec![0.0; x.len()];
        for e in fit {
            let Some(v) = e.value.filter(|v| *v > 0.0) else {
                continue;
            };
            let line: Vec<[f64; 2]> = x
                .iter()
                .zip(sum.iter_mut())
                .map(|(&lx, s)| {
                    let t = crate::core::spectrum::term_psd(e.term, v, 10f64.powf(lx), tau0);
                    *s += t;
                    [lx, t.log10()]
                })
                .collect();
            // only where the line is within a decade below the data, as on the Allan plot
            let keep: Vec<[f64; 2]> = line
                .iter()
                .zip(&y)
                .filter(|(p, d)| p[1] >= **d - 1.0 && p[1] <= view.1[1])
                .map(|(p, _)| *p)
                .collect();
            if keep.len() < 2 {
                continue;
            }
            let color = super::term_color(e.term);
            let end = *keep.last().unwrap_or(&keep[0]);
            items.push(Item::new(
                Some(&format!("{} (f^{})", e.term.name(), psd_slope(e.term))),
                color,
                Shape::Line {
                    points: keep,
                    width: 1.5,
                    dashed: true,
                },
            ));
            items.push(Item::new(
                None,
                color,
                Shape::Text {
                    at: end,
                    text: e.term.name().into(),
                },
            ));
        }
        let pts: Vec<[f64; 2]> = x
            .iter()
            .zip(&sum)
            .filter(|(_, s)| **s > 0.0)
            .map(|(a, s)| [*a, s.log10()])
            .collect();
        if pts.len() >= 2 {
            items.push(Item::new(
                Some("five-term model"),
                super::Rgb(120, 120, 120),
                Shape::Line {
                    points: pts,
                    width: 1.5,
                    dashed: false,
                },
            ));
        }
    }
    let logline = |f: &[f64], v: &[f64]| -> Vec<[f64; 2]> {
        f.iter()
            .zip(v)
            .filter(|(a, b)| ok(**a) && ok(**b))
            .map(|(a, b)| [a.log10(), b.log10()])
            .collect()
    };
    if let Some(m) = input.modelling {
        let pts = logline(&m.freq_hz, &m.psd);
        if pts.len() >= 2 {
            items.insert(
                2,
                Item::new(
                    Some(&format!(
                        "modelling series ({} Hz)",
                        short_number(m.rate_hz)
                    )),
                    super::MODELLING_COLOR,
                    Shape::Line {
                        points: pts,
                        width: 1.0,
                        dashed: false,
                    },
                ),
            );
        }
    }
    if let Some(c) = input.arma {
        let pts = logline(&c.freq_hz, &c.psd);
        if pts.len() >= 2 {
            items.push(Item::new(
                Some(&format!("{} model", c.model)),
                MODEL_COLOR,
                Shape::Line {
                    points: pts,
                    width: 2.0,
                    dashed: true,
                },
            ));
        }
    }
    let mut f = Figure {
        name: "psd".into(),
        title: format!(
            "{name}: PSD (Welch, {} window, segments of {}, {} averages)",
            psd.window, psd.segment, psd.averages
        ),
        x: Axis {
            label: "f [Hz]".into(),
            scale: Scale::Log10,
        },
        y: Axis {
            label: format!("PSD [{}]", psd.unit),
            scale: Scale::Log10,
        },
        view,
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    };
    f.place_legend();
    let guides = slope_guides(f.view, &f.items, f.legend_corner);
    f.items.extend(guides);
    f
}

/// A fan of short lines of slope −3 … +2 from one point, each labelled with its exponent: the
/// slopes of R, K, B, N and Q (and −3…+2 in between) to hold the data against. It goes where its
/// box covers the fewest of the figure's points, outside the legend's quarter of the view.
fn slope_guides(view: ([f64; 2], [f64; 2]), items: &[Item], legend: Corner) -> Vec<Item> {
    let pts: Vec<[f64; 2]> = items.iter().flat_map(|i| i.points()).collect();
    let (w, h) = (view.0[1] - view.0[0], view.1[1] - view.1[0]);
    // run in x (decades); the fan spans +2 run up and 3 run down
    let run = (0.07 * w).min(0.4 * h / 5.0);
    let (xm, ym) = (0.5 * (view.0[0] + view.0[1]), 0.5 * (view.1[0] + view.1[1]));
    let in_legend = |x: f64, y: f64| {
        let left = matches!(legend, Corner::LeftTop | Corner::LeftBottom);
        let top = matches!(legend, Corner::LeftTop | Corner::RightTop);
        (x < xm) == left && (y > ym) == top
    };
    let mut best: Option<(usize, [f64; 2])> = None;
    for i in 0..=12 {
        for j in 0..=10 {
            let x0 = view.0[0] + 0.04 * w + (0.88 * w - 1.5 * run) * i as f64 / 12.0;
            let y0 = view.1[0] + 3.0 * run + 0.04 * h + (0.92 * h - 5.0 * run) * j as f64 / 10.0;
            let (bx, by) = ([x0, x0 + 1.5 * run], [y0 - 3.2 * run, y0 + 2.2 * run]);
            if [bx[0], bx[1]]
                .iter()
                .any(|&x| [by[0], by[1]].iter().any(|&y| in_legend(x, y)))
            {
                continue;
            }
            let n = pts
                .iter()
                .filter(|p| p[0] >= bx[0] && p[0] <= bx[1] && p[1] >= by[0] && p[1] <= by[1])
                .count();
            if best.is_none_or(|(m, _)| n < m) {
                best = Some((n, [x0, y0]));
            }
        }
    }
    let Some((_, [x0, y0])) = best else {
        return vec![];
    };
    let mut out = vec![];
    for k in -3i32..=2 {
        let end = [x0 + run, y0 + k as f64 * run];
        out.push(Item::new(
            Some("slopes f^−3 … f^+2"),
            REFERENCE_COLOR,
            Shape::Line {
                points: vec![[x0, y0], end],
                width: 1.5,
                dashed: false,
            },
        ));
        let text = if k > 0 {
            format!("+{k}")
        } else {
            format!("{k}").replace('-', "−")
        };
        out.push(Item::new(
            None,
            REFERENCE_COLOR,
            Shape::Text {
                at: [end[0] + 0.1 * run, end[1] - 0.15 * run],
                text,
            },
        ));
    }
    out
}

/// A number in at most four decimals, without trailing zeros ("10", "3.3333").
fn short_number(v: f64) -> String {
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The exponent of f in a term's rate PSD.
fn psd_slope(t: crate::core::units::Term) -> &'static str {
    use crate::core::units::Term;
    match t {
        Term::Q => "+2",
        Term::N => "0",
        Term::B => "−1",
        Term::K => "−2",
        Term::R => "−3",
    }
}
