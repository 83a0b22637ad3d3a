//! A lot of units ([`crate::core::session::lot`]) as figure models: each axis's Allan curves overlaid,
//! one colour per unit (failing units red, on top), with the curve the datasheet implies
//! dashed; and each term's strip plot, a dot per unit and axis with its 68 % interval, failing
//! units and outliers ringed, the datasheet's maximum as a dashed line.

use super::model::{Axis, Figure, Item, Marker, Scale, Shape, linear_range};
use super::{ALERT_COLOR, Corner, Rgb};
use crate::core::noise::spec::{Spec, Verdict};
use crate::core::session::lot::{FileResult, LotStat, LotTerm, lot_terms};

/// The units' colours: Tableau's ten without its red, kept for failing units.
pub const UNIT_COLORS: [Rgb; 9] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// Up to this many units get a legend entry each; more share one ("units").
pub const LEGEND_UNITS: usize = 9;

/// The colour of the lot's `i`-th file.
pub fn unit_color(i: usize) -> Rgb {
    UNIT_COLORS[i % UNIT_COLORS.len()]
}

/// A file's short name (the last path component).
pub fn short_name(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

fn file_stem_safe(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// Every unit's Allan curve of `axis`, the failing ones red and on top, with the spec's
/// implied curve when a spec is given. None when no unit has a curve on that axis.
pub fn lot_curves(results: &[FileResult], axis: &str, spec: Option<&Spec>) -> Option<Figure> {
    let many = results.iter().filter(|r| r.error.is_none()).count() > LEGEND_UNITS;
    let mut items = vec![];
    let mut failing = vec![];
    let mut unit = None;
    let (mut xs, mut ys) = (vec![], vec![]);
    for (i, r) in results.iter().enumerate() {
        let Some(a) = r.axes.iter().find(|a| a.axis == axis) else {
            continue;
        };
        let points: Vec<[f64; 2]> = a
            .curve
            .iter()
            .filter(|p| p.tau > 0.0 && p.adev > 0.0 && p.tau.is_finite() && p.adev.is_finite())
            .map(|p| [p.tau.log10(), p.adev.log10()])
            .collect();
        if points.len() < 2 {
            continue;
        }
        unit.get_or_insert(a.units);
        xs.extend(points.iter().map(|p| p[0]));
        ys.extend(points.iter().map(|p| p[1]));
        let fails = a.check.as_ref().is_some_and(|c| c.verdict == Verdict::Fail);
        if fails {
            failing.push(Item::new(
                Some(&format!("fails: {}", short_name(&r.path))),
                ALERT_COLOR,
                Shape::Line {
                    points,
                    width: 2.5,
                    dashed: false,
                },
            ));
        } else {
            let label = if many {
                "units".to_string()
            } else {
                short_name(&r.path).to_string()
            };
            items.push(Item::new(
                Some(&label),
                unit_color(i),
                Shape::Line {
                    points,
                    width: 1.5,
                    dashed: false,
                },
            ));
        }
    }
    let unit = unit?;
    items.extend(failing);
    let x = linear_range(xs, 0.0);
    let y = linear_range(ys, 0.0);
    let mut fig = Figure {
        name: format!("lot_allan_{}", file_stem_safe(axis)),
        title: format!("Allan deviation of {axis} across the lot"),
        x: Axis {
            label: "τ [s]".into(),
            scale: Scale::Log10,
        },
        y: Axis {
            label: format!("σ(τ) [{unit}]"),
            scale: Scale::Log10,
        },
        view: ([x[0] - 0.2, x[1] + 0.2], [y[0] - 0.4, y[1] + 0.4]),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    };
    if let Some(sp) = spec {
        super::allan::overlay_spec(&mut fig, sp, unit);
    }
    fig.place_legend();
    Some(fig)
}

/// One term's strip plot: x the unit's row in the lot (1, 2, …; the axes side by side within
/// it), y the value with its 68 % interval as a bar.
pub fn lot_strip(t: &LotTerm) -> Figure {
    let k = t.axes.len().max(1) as f64;
    let spread = 0.5 / k;
    let mut items = vec![];
    let mut rings_fail = vec![];
    let mut rings_out = vec![];
    let mut ys = vec![];
    let mut files = 0usize;
    for (ai, axis) in t.axes.iter().enumerate() {
        let dx = (ai as f64 - (k - 1.0) / 2.0) * spread;
        // not the axes' usual palette: its red is the failing units'
        let col = unit_color(ai);
        let mut dots = vec![];
        for p in t.points.iter().filter(|p| &p.axis == axis) {
            let x = (p.file + 1) as f64 + dx;
            files = files.max(p.file + 1);
            ys.push(p.value);
            if let (Some(lo), Some(hi)) = (p.lo, p.hi)
                && lo.is_finite()
                && hi.is_finite()
            {
                ys.extend([lo, hi]);
                items.push(Item::new(
                    None,
                    col,
                    Shape::Line {
                        points: vec![[x, lo], [x, hi]],
                        width: 1.0,
                        dashed: false,
                    },
                ));
            }
            if p.fails {
                rings_fail.push([x, p.value]);
            } else if p.outlier {
                rings_out.push([x, p.value]);
            }
            dots.push([x, p.value]);
        }
        items.push(Item::new(
            Some(axis),
            col,
            Shape::Markers {
                points: dots,
                marker: Marker::Circle,
                radius: 3.5,
            },
        ));
    }
    let mut under = vec![];
    if !rings_fail.is_empty() {
        under.push(Item::new(
            Some("fails the spec"),
            ALERT_COLOR,
            Shape::Markers {
                points: rings_fail,
                marker: Marker::Circle,
                radius: 7.0,
            },
        ));
    }
    if !rings_out.is_empty() {
        under.push(Item::new(
            Some("outlier (t prediction, 5 %)"),
            Rgb(255, 193, 7),
            Shape::Markers {
                points: rings_out,
                marker: Marker::Diamond,
                radius: 8.0,
            },
        ));
    }
    // the rings under the dots
    under.extend(items);
    let mut items = under;
    let x = [0.3, files.max(1) as f64 + 0.7];
    if let Some(l) = t.limit {
        ys.push(l);
        items.push(Item::new(
            Some(&format!("datasheet max {}", crate::core::units::sig(l, 3))),
            ALERT_COLOR,
            Shape::Line {
                points: vec![[x[0], l], [x[1], l]],
                width: 1.5,
                dashed: true,
            },
        ));
    }
    let what = t.name.replace('_', " ");
    if let Some(l) = t.typ {
        ys.push(l);
        items.push(Item::new(
            Some(&format!("datasheet typ {}", crate::core::units::sig(l, 3))),
            super::REFERENCE_COLOR,
            Shape::Line {
                points: vec![[x[0], l], [x[1], l]],
                width: 1.0,
                dashed: true,
            },
        ));
    }
    let mut fig = Figure {
        name: format!("lot_{}", file_stem_safe(&format!("{}_{}", t.name, t.unit))),
        title: format!("{what} across the lot"),
        x: Axis {
            label: "unit (row of the lot table)".into(),
            scale: Scale::Linear,
        },
        y: Axis {
            label: format!("{what} [{}]", t.unit),
            scale: Scale::Linear,
        },
        view: (x, linear_range(ys, 0.08)),
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    };
    fig.place_legend();
    fig
}

/// The lot's figures: each axis's curves (in the lot's axis order), then each term's strip.
pub fn lot_figures(results: &[FileResult], stats: &[LotStat], spec: Option<&Spec>) -> Vec<Figure> {
    let mut axes: Vec<&str> = vec![];
    for r in results {
        for a in &r.axes {
            if !axes.contains(&a.axis.as_str()) {
                axes.push(&a.axis);
            }
        }
    }
    let mut out: Vec<Figure> = axes
        .iter()
        .filter_map(|a| lot_curves(results, a, spec))
        .collect();
    out.extend(lot_terms(results, stats).iter().map(lot_strip));
    out
}
