//! Figure models of the selected ARMA model's residual diagnostics (see
//! [`crate::core::timeseries::diagnostics`]):
//!
//! - `resid`: the standardised residuals over time, min/max-decimated to the pixel columns, with
//!   the ±1.96 lines a N(0, 1) series crosses 5 % of the time;
//! - `resid_hist`: their histogram as a density, with the N(0, 1) density;
//! - `qq`: the normal Q–Q plot (sorted residuals against normal quantiles at Hazen's positions
//!   (i − ½)/n, thinned: [`crate::core::timeseries::diagnostics::qq_points`]), with the line y = x;
//! - `ljung_box`: the Ljung–Box p-value at each lag on a log axis (stems hang from p = 1), the
//!   0.05 line, lags under it in the alert colour;
//! - `roots`: the inverse AR and MA roots in the complex plane with the unit circle (inside:
//!   stationary, invertible), near-cancelling pairs joined in the alert colour. Equal aspect.

use super::model::{Axis, Figure, Item, Marker, Scale, Shape, linear_range};
use super::plots::MODEL_COLOR;
use super::{ALERT_COLOR, Corner, DATA_COLOR, REFERENCE_COLOR};
use crate::core::timeseries::diagnostics::{CANCEL_DISTANCE, Diagnostics};

/// Smallest p-value drawn (smaller ones at this floor).
pub const P_FLOOR: f64 = 1e-16;
/// Bin width of the histogram (in standard deviations).
pub const HIST_BIN: f64 = 0.2;

/// What the diagnostics figures draw.
pub struct DiagnosticsInput<'a> {
    /// the log's name, for titles
    pub name: &'a str,
    pub diagnostics: &'a Diagnostics,
    /// standardised residuals, at the modelling rate
    pub standardised: &'a [f64],
    /// their Q–Q points ([`crate::core::timeseries::diagnostics::qq_points`])
    pub qq: &'a [[f64; 2]],
    pub rate_hz: f64,
    /// where each kept run's residuals begin: marked, since the residuals are joined
    pub range_starts: &'a [usize],
}

fn axis(label: &str) -> Axis {
    Axis {
        label: label.into(),
        scale: Scale::Linear,
    }
}

fn line(label: Option<&str>, color: super::Rgb, points: Vec<[f64; 2]>, dashed: bool) -> Item {
    Item::new(
        label,
        color,
        Shape::Line {
            points,
            width: 1.5,
            dashed,
        },
    )
}

/// The five figures: `resid`, `resid_hist`, `qq`, `ljung_box`, `roots`; the residuals over
/// time at `columns` pixel columns.
pub fn diagnostics_figures(input: &DiagnosticsInput<'_>, columns: usize) -> Vec<Figure> {
    let d = input.diagnostics;
    let model = format!("ARMA({},{})", d.p, d.q);
    let e = input.standardised;
    let mut out = vec![
        residuals_figure(input, &model, columns),
        histogram_figure(input.name, &model, e),
        qq_figure(input.name, &model, input.qq),
        ljung_box_figure(input.name, d, &model),
        roots_figure(input.name, d, &model),
    ];
    for f in &mut out {
        f.place_legend();
    }
    out
}

fn residuals_figure(input: &DiagnosticsInput<'_>, model: &str, columns: usize) -> Figure {
    let e = input.standardised;
    let fs = input.rate_hz;
    let pts = crate::core::figure::trace::minmax(e, fs, 0, e.len(), columns);
    let t1 = e.len() as f64 / fs;
    let top = e
        .iter()
        .filter(|v| v.is_finite())
        .fold(2.5f64, |m, v| m.max(v.abs()))
        * 1.05;
    let z = 1.959_963_984_540_054;
    let band = "±1.96: 95 % of N(0, 1)";
    Figure {
        name: "resid".into(),
        title: format!("{}: standardised residuals of {model}", input.name),
        x: axis(if input.range_starts.len() > 1 {
            "t [s] (modelling series, its kept runs joined)"
        } else {
            "t [s] (modelling series)"
        }),
        y: axis("e_t = v_t / √(F_t σ²)"),
        view: ([0.0, t1], [-top, top]),
        items: {
            let mut items = vec![
                line(Some("standardised residual"), DATA_COLOR, pts, false),
                line(Some(band), ALERT_COLOR, vec![[0.0, z], [t1, z]], true),
                line(Some(band), ALERT_COLOR, vec![[0.0, -z], [t1, -z]], true),
            ];
            // the joins of the kept runs (the time between them is not drawn)
            for &i in input.range_starts.iter().filter(|i| **i > 0) {
                let t = i as f64 / fs;
                items.push(line(
                    Some("a kept run starts (the model restarts)"),
                    super::GAP_COLOR,
                    vec![[t, -top], [t, top]],
                    true,
                ));
            }
            items
        },
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    }
}

fn histogram_figure(name: &str, model: &str, e: &[f64]) -> Figure {
    let finite: Vec<f64> = e.iter().copied().filter(|v| v.is_finite()).collect();
    let reach = finite
        .iter()
        .fold(4.0f64, |m, v| m.max(v.abs()))
        .min(8.0)
        .ceil();
    let bins = (2.0 * reach / HIST_BIN).round() as usize;
    let mut counts = vec![0usize; bins];
    let mut beyond = 0;
    for v in &finite {
        let b = ((v + reach) / HIST_BIN).floor();
        if b >= 0.0 && (b as usize) < bins {
            counts[b as usize] += 1;
        } else {
            beyond += 1;
        }
    }
    let n = finite.len().max(1) as f64;
    // a stepped band: each bin's two edges at its density
    let (mut x, mut hi) = (vec![], vec![]);
    for (i, c) in counts.iter().enumerate() {
        let dens = *c as f64 / (n * HIST_BIN);
        let a = -reach + i as f64 * HIST_BIN;
        x.extend([a, a + HIST_BIN]);
        hi.extend([dens, dens]);
    }
    let lo = vec![0.0; x.len()];
    let top = hi.iter().fold(0.4f64, |m, v| m.max(*v)) * 1.1;
    let normal: Vec<[f64; 2]> = (0..=400)
        .map(|i| {
            let v = -reach + 2.0 * reach * i as f64 / 400.0;
            [
                v,
                (-0.5 * v * v).exp() / (2.0 * std::f64::consts::PI).sqrt(),
            ]
        })
        .collect();
    let label = if beyond > 0 {
        format!("residuals ({beyond} beyond ±{reach})")
    } else {
        "residuals".to_string()
    };
    Figure {
        name: "resid_hist".into(),
        title: format!("{name}: histogram of {model}'s standardised residuals"),
        x: axis("e"),
        y: axis("density"),
        view: ([-reach, reach], [0.0, top]),
        items: vec![
            Item::new(
                Some(&label),
                DATA_COLOR,
                Shape::Band {
                    x,
                    lo,
                    hi,
                    opacity: 0.5,
                },
            ),
            line(Some("N(0, 1)"), MODEL_COLOR, normal, false),
        ],
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    }
}

fn qq_figure(name: &str, model: &str, pts: &[[f64; 2]]) -> Figure {
    let pts = pts.to_vec();
    let r = linear_range(pts.iter().flat_map(|p| [p[0], p[1]]), 0.05);
    Figure {
        name: "qq".into(),
        title: format!("{name}: normal Q–Q plot of {model}'s standardised residuals"),
        x: axis("N(0, 1) quantile"),
        y: axis("residual quantile"),
        view: (r, r),
        items: vec![
            line(
                Some("y = x"),
                REFERENCE_COLOR,
                vec![[r[0], r[0]], [r[1], r[1]]],
                true,
            ),
            Item::new(
                Some("residuals"),
                DATA_COLOR,
                Shape::Markers {
                    points: pts,
                    marker: Marker::Circle,
                    radius: 2.0,
                },
            ),
        ],
        legend_corner: Corner::LeftTop,
        equal_aspect: false,
    }
}

fn ljung_box_figure(name: &str, d: &Diagnostics, model: &str) -> Figure {
    // log10 p, so that p = 1e-3 and 1e-9 are told apart; stems hang from p = 1
    let lp = |p: f64| p.max(P_FLOOR).log10();
    let (mut ok, mut low) = (vec![], vec![]);
    for l in &d.ljung_box {
        if let Some(p) = l.p {
            if p < 0.05 { &mut low } else { &mut ok }.push([l.lag as f64, lp(p)]);
        }
    }
    let last = d.ljung_box.len() as f64 + 1.0;
    let bottom = ok.iter().chain(&low).map(|p| p[1]).fold(lp(0.01), f64::min) - 0.3;
    let mut items = vec![line(
        Some("p = 0.05"),
        ALERT_COLOR,
        vec![[0.0, lp(0.05)], [last, lp(0.05)]],
        true,
    )];
    for (pts, label, color) in [
        (ok, "p ≥ 0.05 (white)", DATA_COLOR),
        (low, "p < 0.05 (not white)", ALERT_COLOR),
    ] {
        if !pts.is_empty() {
            items.push(Item::new(
                Some(label),
                color,
                Shape::Stems {
                    points: pts,
                    base: 0.0,
                    width: 1.5,
                },
            ));
        }
    }
    Figure {
        name: "ljung_box".into(),
        title: format!(
            "{name}: Ljung–Box p-values of {model}'s residuals ({} degrees of freedom removed)",
            d.p + d.q
        ),
        x: axis(&format!("lag (none at lags ≤ p + q = {})", d.p + d.q)),
        y: Axis {
            label: "p-value".into(),
            scale: Scale::Log10,
        },
        view: ([0.0, last], [bottom, 0.15]),
        items,
        legend_corner: Corner::RightBottom,
        equal_aspect: false,
    }
}

fn roots_figure(name: &str, d: &Diagnostics, model: &str) -> Figure {
    let circle: Vec<[f64; 2]> = (0..=240)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / 240.0;
            [a.cos(), a.sin()]
        })
        .collect();
    let inv = |r: &[crate::core::timeseries::diagnostics::Root]| -> Vec<[f64; 2]> {
        r.iter()
            .map(|z| {
                let l = z.inverse();
                [l.re, l.im]
            })
            .collect()
    };
    let mut items = vec![line(Some("unit circle"), REFERENCE_COLOR, circle, false)];
    for (pts, label, color, marker) in [
        (
            inv(&d.ar_roots),
            "AR inverse roots",
            DATA_COLOR,
            Marker::Cross,
        ),
        (
            inv(&d.ma_roots),
            "MA inverse roots",
            MODEL_COLOR,
            Marker::Circle,
        ),
    ] {
        if !pts.is_empty() {
            items.push(Item::new(
                Some(label),
                color,
                Shape::Markers {
                    points: pts,
                    marker,
                    radius: 5.0,
                },
            ));
        }
    }
    let reach = d
        .ar_roots
        .iter()
        .chain(&d.ma_roots)
        .map(|z| 1.0 / z.modulus())
        .fold(1.0f64, f64::max)
        * 1.15;
    // each nearly cancelling pair ringed (the two points often overlap)
    let cancel = format!("nearly cancelling pair (|Δ| < {CANCEL_DISTANCE})");
    for pair in &d.cancelling_pairs {
        let (a, m) = (pair.ar.inverse(), pair.ma.inverse());
        let (cx, cy) = (0.5 * (a.re + m.re), 0.5 * (a.im + m.im));
        let r = 0.5 * pair.distance + 0.06 * reach;
        let ring: Vec<[f64; 2]> = (0..=60)
            .map(|i| {
                let t = 2.0 * std::f64::consts::PI * i as f64 / 60.0;
                [cx + r * t.cos(), cy + r * t.sin()]
            })
            .collect();
        items.push(Item::new(
            Some(&cancel),
            ALERT_COLOR,
            Shape::Line {
                points: ring,
                width: 2.0,
                dashed: false,
            },
        ));
    }
    let verdict = match (d.stationary, d.invertible) {
        (true, true) => "stationary and invertible",
        (false, true) => "not stationary",
        (true, false) => "not invertible",
        (false, false) => "neither stationary nor invertible",
    };
    let pairs = match d.cancelling_pairs.len() {
        0 => String::new(),
        1 => "; one AR/MA pair nearly cancels".into(),
        k => format!("; {k} AR/MA pairs nearly cancel"),
    };
    Figure {
        name: "roots".into(),
        title: format!("{name}: {model} inverse roots ({verdict}{pairs})"),
        x: axis("Re"),
        y: axis("Im"),
        view: ([-reach, reach], [-reach, reach]),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: true,
    }
}
