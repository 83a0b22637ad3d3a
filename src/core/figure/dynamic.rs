//! The dynamic Allan deviation's figures ([`crate::core::noise::dynamic`], issue 33): the heat
//! map, one window's curve against the whole log's, and the N and B tracks.
//!
//! - [`heat_map_figure`] (`dynamic`): time on x (s from the first sample), τ on a log10 y axis,
//!   each cell coloured by σ(t, τ)/σ_whole(τ) in the bins of [`RATIO_BINS`] (a diverging scale,
//!   even in log: a halving is as blue as a doubling is red), so a change shows rather than the
//!   τ slope every Allan curve has. The legend is the colour bar: every bin, in order, in a
//!   margin the view leaves free on the right. The chosen window, the warm-up's end and the
//!   changes found are marked.
//! - [`window_figure`] (`dynamic_window`): the chosen window's σ(τ) with its 68 % band over the
//!   whole log's.
//! - [`track_figure`] (`dynamic_n`, `dynamic_b`): a term read off each window, with its band,
//!   the windows where it is only a bound, the reference the change detection compares with,
//!   and each change found shaded.

use super::model::{Axis, Figure, Item, Marker, Scale, Shape, linear_range};
use super::{ALERT_COLOR, Corner, DATA_COLOR, FOREGROUND, REFERENCE_COLOR, Rgb};
use crate::core::noise::dynamic::{DynamicAllan, TrackPoint, track_reference};
use crate::core::units::{Term, sig};

/// The heat map's bins of σ/σ_whole: (upper edge, colour, legend label), from the lowest. A
/// ratio within 10 % of 1 (the change detection's smallest relevant change) is white.
pub const RATIO_BINS: [(f64, Rgb, &str); 7] = [
    (0.5, Rgb(33, 102, 172), "σ/σ_whole < 0.5"),
    (0.7, Rgb(103, 169, 207), "0.5 – 0.7"),
    (0.9, Rgb(209, 229, 240), "0.7 – 0.9"),
    (1.1, Rgb(247, 247, 247), "0.9 – 1.1"),
    (1.4, Rgb(253, 219, 199), "1.1 – 1.4"),
    (2.0, Rgb(239, 138, 98), "1.4 – 2"),
    (f64::INFINITY, Rgb(178, 24, 43), "> 2"),
];

/// The bin of a ratio ([`RATIO_BINS`]); None for a ratio that is not positive and finite.
pub fn ratio_bin(r: f64) -> Option<usize> {
    if !(r.is_finite() && r > 0.0) {
        return None;
    }
    RATIO_BINS.iter().position(|(edge, _, _)| r < *edge)
}

/// The part of the time axis the legend (the colour bar) takes, right of the data.
const LEGEND_MARGIN: f64 = 0.5;

/// The time range the figures share: the windows' extent, and the margin on the right.
fn time_view(d: &DynamicAllan) -> [f64; 2] {
    let (t0, t1) = match (d.t_center_s.first(), d.t_center_s.last()) {
        (Some(a), Some(b)) => (a - d.window_s / 2.0, b + d.window_s / 2.0),
        _ => (0.0, d.window_s.max(1.0)),
    };
    let span = (t1 - t0).max(1e-9);
    [t0, t1 + LEGEND_MARGIN * span]
}

fn time_axis() -> Axis {
    Axis {
        label: "t [s] (window centre)".into(),
        scale: Scale::Linear,
    }
}

/// The heat map (`dynamic`); `cursor`: the window to mark.
pub fn heat_map_figure(name: &str, d: &DynamicAllan, cursor: Option<usize>) -> Figure {
    let half = 0.5 * 2f64.log10();
    let width = d.step_s.min(d.window_s);
    // the legend first, every bin in order (zero-area bands carry the entries)
    let ly = d.taus.first().map_or(0.0, |t| t.log10());
    let t0 = d.t_center_s.first().copied().unwrap_or(0.0);
    let mut items: Vec<Item> = RATIO_BINS
        .iter()
        .map(|(_, c, label)| {
            Item::new(
                Some(label),
                *c,
                Shape::Band {
                    x: vec![t0, t0],
                    lo: vec![ly, ly],
                    hi: vec![ly, ly],
                    opacity: 1.0,
                },
            )
        })
        .collect();
    for (bin, (_, color, label)) in RATIO_BINS.iter().enumerate() {
        for (j, t) in d.t_center_s.iter().enumerate() {
            for (c, tau) in d.taus.iter().enumerate() {
                let ratio = match (d.values[j][c], d.whole.get(c).copied().flatten()) {
                    (Some(v), Some(w)) if w > 0.0 => v / w,
                    _ => continue,
                };
                if ratio_bin(ratio) != Some(bin) {
                    continue;
                }
                let y = tau.log10();
                items.push(Item::new(
                    Some(label),
                    *color,
                    Shape::Band {
                        x: vec![t - width / 2.0, t + width / 2.0],
                        lo: vec![y - half; 2],
                        hi: vec![y + half; 2],
                        opacity: 1.0,
                    },
                ));
            }
        }
    }
    let (y0, y1) = match (d.taus.first(), d.taus.last()) {
        (Some(a), Some(b)) => (a.log10() - half, b.log10() + half),
        _ => (-1.0, 1.0),
    };
    // the changes found, one row per term above the map
    for (k, term) in ["N", "B"].iter().enumerate() {
        let y = y1 + (0.25 + 0.3 * k as f64) * (2.0 * half);
        for ch in d.changes.iter().filter(|c| c.term == *term) {
            items.push(Item::new(
                Some("change found (N, B)"),
                ALERT_COLOR,
                Shape::Line {
                    points: vec![[ch.from_s, y], [ch.to_s, y]],
                    width: 4.0,
                    dashed: false,
                },
            ));
            items.push(Item::new(
                None,
                ALERT_COLOR,
                Shape::Text {
                    at: [ch.from_s, y],
                    text: format!("{term} ×{}", sig(ch.ratio, 2)),
                },
            ));
        }
    }
    let top = y1 + 0.9 * (2.0 * half);
    if let Some(w) = &d.warmup {
        items.push(Item::new(
            Some(&format!("warm-up ends ({} s)", sig(w.end_s, 4))),
            ALERT_COLOR,
            Shape::Line {
                points: vec![[w.end_s, y0], [w.end_s, top]],
                width: 2.0,
                dashed: true,
            },
        ));
    }
    if let Some(j) = cursor.filter(|j| *j < d.t_center_s.len()) {
        let t = d.t_center_s[j];
        items.push(Item::new(
            Some("window shown"),
            FOREGROUND,
            Shape::Line {
                points: vec![[t, y0], [t, top]],
                width: 1.5,
                dashed: false,
            },
        ));
    }
    Figure {
        name: "dynamic".into(),
        title: format!(
            "{name}: dynamic {} σ(t, τ)/σ_whole(τ), windows of {} s every {} s",
            d.estimator.to_string().to_uppercase(),
            sig(d.window_s, 4),
            sig(d.step_s, 4)
        ),
        x: time_axis(),
        y: Axis {
            label: "τ [s]".into(),
            scale: Scale::Log10,
        },
        view: (time_view(d), [y0, top + 0.1]),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    }
}

/// Window `j`'s curve with its 68 % band over the whole log's (`dynamic_window`); None for a
/// window that is not there or holds no value.
pub fn window_figure(name: &str, d: &DynamicAllan, j: usize) -> Option<Figure> {
    let row = d.values.get(j)?;
    let mut x = Vec::new();
    let (mut v, mut lo, mut hi) = (Vec::new(), Vec::new(), Vec::new());
    for (c, val) in row.iter().enumerate() {
        let Some(val) = val.filter(|v| *v > 0.0) else {
            continue;
        };
        x.push(d.taus[c].log10());
        v.push(val.log10());
        lo.push(d.lo[j][c].filter(|l| *l > 0.0).unwrap_or(val).log10());
        hi.push(d.hi[j][c].filter(|h| *h > 0.0).unwrap_or(val).log10());
    }
    if x.is_empty() {
        return None;
    }
    let whole: Vec<[f64; 2]> = d
        .taus
        .iter()
        .zip(&d.whole)
        .filter_map(|(t, w)| w.filter(|w| *w > 0.0).map(|w| [t.log10(), w.log10()]))
        .collect();
    let label = format!("window at {} s, 68 % band", sig(d.t_center_s[j], 5));
    let mut items = vec![
        Item::new(
            Some(&label),
            DATA_COLOR,
            Shape::Band {
                x: x.clone(),
                lo: lo.clone(),
                hi: hi.clone(),
                opacity: 0.25,
            },
        ),
        Item::new(
            Some(&label),
            DATA_COLOR,
            Shape::Line {
                points: x.iter().zip(&v).map(|(a, b)| [*a, *b]).collect(),
                width: 2.0,
                dashed: false,
            },
        ),
    ];
    items.push(Item::new(
        Some("whole log"),
        FOREGROUND,
        Shape::Line {
            points: whole.clone(),
            width: 1.5,
            dashed: true,
        },
    ));
    let ys = lo
        .iter()
        .chain(&hi)
        .copied()
        .chain(whole.iter().map(|p| p[1]));
    let y = ys.fold([f64::INFINITY, f64::NEG_INFINITY], |r, v| {
        [r[0].min(v), r[1].max(v)]
    });
    let xs = x.iter().copied().chain(whole.iter().map(|p| p[0]));
    let xr = xs.fold([f64::INFINITY, f64::NEG_INFINITY], |r, v| {
        [r[0].min(v), r[1].max(v)]
    });
    let mut fig = Figure {
        name: "dynamic_window".into(),
        title: format!(
            "{name}: the window {}–{} s against the whole log",
            sig(d.t_center_s[j] - d.window_s / 2.0, 5),
            sig(d.t_center_s[j] + d.window_s / 2.0, 5)
        ),
        x: Axis {
            label: "τ [s]".into(),
            scale: Scale::Log10,
        },
        y: Axis {
            label: format!("σ(τ) [{}]", d.unit),
            scale: Scale::Log10,
        },
        view: ([xr[0] - 0.15, xr[1] + 0.15], [y[0] - 0.3, y[1] + 0.3]),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    };
    fig.place_legend();
    Some(fig)
}

/// A term's track over the windows (`dynamic_n`, `dynamic_b`): the resolved values with their
/// band (broken where a window does not resolve it), the bounds as crosses, the reference, and
/// the changes found for the term shaded. Its x view is the heat map's, so the two line up.
pub fn track_figure(name: &str, d: &DynamicAllan, term: Term) -> Figure {
    let (track, unit): (&[TrackPoint], &str) = match term {
        Term::B => (&d.b_track, &d.b_unit),
        _ => (&d.n_track, &d.n_unit),
    };
    let tname = term.name();
    let resolved = |p: &TrackPoint| !p.bound && p.value.is_some() && p.lo.is_some();
    let mut items = Vec::new();
    let band_label = format!("{tname} per window, 68 % band");
    // runs of consecutive resolved windows
    let mut j = 0;
    while j < track.len() {
        if !resolved(&track[j]) {
            j += 1;
            continue;
        }
        let start = j;
        while j < track.len() && resolved(&track[j]) {
            j += 1;
        }
        let idx: Vec<usize> = (start..j).collect();
        let x: Vec<f64> = idx.iter().map(|&i| d.t_center_s[i]).collect();
        let val = |i: usize| track[i].value.unwrap_or(f64::NAN);
        items.push(Item::new(
            Some(&band_label),
            DATA_COLOR,
            Shape::Band {
                x: x.clone(),
                lo: idx.iter().map(|&i| track[i].lo.unwrap_or(val(i))).collect(),
                hi: idx.iter().map(|&i| track[i].hi.unwrap_or(val(i))).collect(),
                opacity: 0.25,
            },
        ));
        items.push(Item::new(
            Some(&band_label),
            DATA_COLOR,
            Shape::Line {
                points: idx.iter().map(|&i| [d.t_center_s[i], val(i)]).collect(),
                width: 1.5,
                dashed: false,
            },
        ));
        items.push(Item::new(
            Some(&band_label),
            DATA_COLOR,
            Shape::Markers {
                points: idx.iter().map(|&i| [d.t_center_s[i], val(i)]).collect(),
                marker: Marker::Circle,
                radius: 2.0,
            },
        ));
    }
    let bounds: Vec<[f64; 2]> = track
        .iter()
        .enumerate()
        .filter(|(_, p)| p.bound)
        .filter_map(|(i, p)| p.value.map(|v| [d.t_center_s[i], v]))
        .collect();
    if !bounds.is_empty() {
        items.push(Item::new(
            Some(&format!("{tname} bound (not resolved in the window)")),
            REFERENCE_COLOR,
            Shape::Markers {
                points: bounds,
                marker: Marker::Cross,
                radius: 3.0,
            },
        ));
    }
    let values = track
        .iter()
        .flat_map(|p| [p.value, p.lo, p.hi])
        .flatten()
        .filter(|v| v.is_finite());
    let mut y = linear_range(values, 0.12);
    let view_x = time_view(d);
    if let Some(r) = track_reference(track) {
        y = [y[0].min(r), y[1].max(r)];
        items.push(Item::new(
            Some(&format!("reference (median window) {}", sig(r, 3))),
            FOREGROUND,
            Shape::Line {
                points: vec![
                    [view_x[0], r],
                    [d.t_center_s.last().copied().unwrap_or(r), r],
                ],
                width: 1.0,
                dashed: true,
            },
        ));
    }
    for ch in d.changes.iter().filter(|c| c.term == tname) {
        items.insert(
            0,
            Item::new(
                Some("change found"),
                ALERT_COLOR,
                Shape::Band {
                    x: vec![ch.from_s, ch.to_s],
                    lo: vec![y[0]; 2],
                    hi: vec![y[1]; 2],
                    opacity: 0.15,
                },
            ),
        );
    }
    Figure {
        name: format!("dynamic_{}", tname.to_lowercase()),
        title: format!("{name}: {tname} read off each window"),
        x: time_axis(),
        y: Axis {
            label: format!("{tname} [{unit}]"),
            scale: Scale::Linear,
        },
        view: (view_x, y),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    }
}

/// The heat map and both tracks, as `gyrolab dynamic --plot` writes them.
pub fn dynamic_figures(name: &str, d: &DynamicAllan) -> Vec<Figure> {
    vec![
        heat_map_figure(name, d, None),
        track_figure(name, d, Term::N),
        track_figure(name, d, Term::B),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::log::Series;
    use crate::core::noise::dynamic::{DynamicOptions, dynamic_allan};
    use crate::core::units::Unit;

    fn doubled() -> DynamicAllan {
        let mut rng = crate::core::simulate::Rng::new(9);
        let y: Vec<f64> = (0..40_000)
            .map(|i| rng.normal() * if i >= 20_000 { 2.0 } else { 1.0 })
            .collect();
        let s = Series::from_samples(y, 10.0, Unit::DegPerS, "t");
        dynamic_allan(
            &s,
            &DynamicOptions {
                window_s: Some(400.0),
                step_s: Some(200.0),
                ..Default::default()
            },
        )
        .unwrap()
    }

    #[test]
    fn the_bins_cover_every_positive_ratio_in_order() {
        assert_eq!(ratio_bin(1.0), Some(3));
        assert_eq!(ratio_bin(0.3), Some(0));
        assert_eq!(ratio_bin(1e9), Some(6));
        assert_eq!(ratio_bin(0.0), None);
        assert_eq!(ratio_bin(f64::NAN), None);
        assert!(RATIO_BINS.windows(2).all(|w| w[0].0 < w[1].0));
    }

    /// A white noise that doubles halfway: the cells of the first half are below the whole
    /// log's level and those of the second above it (the whole log's σ is √((1 + 4)/2) ≈ 1.58
    /// times the first half's), and every cell is drawn once, in its window's column.
    #[test]
    fn the_heat_map_colours_each_cell_by_its_ratio() {
        let d = doubled();
        let f = heat_map_figure("t", &d, Some(2));
        let cells: Vec<&Item> = f
            .items
            .iter()
            .skip(RATIO_BINS.len())
            .filter(|i| matches!(&i.shape, Shape::Band { x, .. } if x[1] > x[0]))
            .collect();
        let filled = d.values.iter().flatten().filter(|v| v.is_some()).count();
        assert_eq!(cells.len(), filled);
        for it in &cells {
            let Shape::Band { x, lo, .. } = &it.shape else {
                unreachable!()
            };
            let t = 0.5 * (x[0] + x[1]);
            let j = d
                .t_center_s
                .iter()
                .position(|c| (c - t).abs() < 1e-9)
                .unwrap();
            let c = d
                .taus
                .iter()
                .position(|tau| (tau.log10() - (lo[0] + 0.5 * 2f64.log10())).abs() < 1e-9)
                .unwrap();
            let r = d.values[j][c].unwrap() / d.whole[c].unwrap();
            assert_eq!(it.color, RATIO_BINS[ratio_bin(r).unwrap()].1);
            // windows wholly in one half: below or above the whole log's level
            if t + d.window_s / 2.0 <= 2000.0 && c < 4 {
                assert!(r < 0.9, "{t} {c} {r}");
            }
            if t - d.window_s / 2.0 >= 2000.0 && c < 4 {
                assert!(r > 1.1, "{t} {c} {r}");
            }
        }
        // the colour bar lists every bin, in order, and the cursor is drawn at window 2
        let legend: Vec<String> = f.legend().into_iter().map(|e| e.label).collect();
        let bins: Vec<&str> = RATIO_BINS.iter().map(|b| b.2).collect();
        assert_eq!(&legend[..bins.len()], &bins[..]);
        assert!(
            f.items
                .iter()
                .any(|i| i.label.as_deref() == Some("window shown")
                    && i.points()[0][0] == d.t_center_s[2])
        );
        // the data leave the legend's margin free
        let t_max = d.t_center_s.last().unwrap() + d.window_s / 2.0;
        assert!(f.view.0[1] > t_max + 0.2 * (t_max - f.view.0[0]));
    }

    #[test]
    fn the_tracks_and_the_window_curve_show_the_report() {
        let d = doubled();
        let n = track_figure("t", &d, Term::N);
        let pts: Vec<[f64; 2]> = n
            .items
            .iter()
            .filter(|i| matches!(i.shape, Shape::Markers { .. }))
            .flat_map(|i| i.points())
            .collect();
        let resolved = d.n_track.iter().filter(|p| p.value.is_some()).count();
        assert_eq!(pts.len(), resolved);
        for p in &pts {
            let j = d.t_center_s.iter().position(|t| *t == p[0]).unwrap();
            assert_eq!(Some(p[1]), d.n_track[j].value);
        }
        // the doubling is flagged and shaded
        assert!(d.changes.iter().any(|c| c.term == "N"), "{:?}", d.changes);
        assert!(
            n.items
                .iter()
                .any(|i| i.label.as_deref() == Some("change found"))
        );
        let w = window_figure("t", &d, 1).unwrap();
        let line = w
            .items
            .iter()
            .find(|i| matches!(i.shape, Shape::Line { dashed: false, .. }))
            .unwrap();
        let expect: Vec<f64> = d.values[1].iter().flatten().map(|v| v.log10()).collect();
        assert_eq!(
            line.points().iter().map(|p| p[1]).collect::<Vec<_>>(),
            expect
        );
        assert!(window_figure("t", &d, 999).is_none());
    }
}
