//! The one figure model every drawer reads: axes (linear or log10), the default view, and items
//! in drawing order (bands, lines, stems, markers, text), each with its legend label and colour.
//! The window draws it with egui_plot, [`super::svg::figure_svg`] as SVG and
//! [`super::png::figure_png`] as PNG; the builders of each plot (Allan, traces, ACF/PACF, run
//! test) decide everything a drawer would otherwise decide.

use super::{Corner, Rgb};

/// How an axis maps data to the page. `Log10`: the data are already log10 values; drawers put
/// decade grid lines (minor lines at 2 and 5) and label them 10^k.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log10,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// the label with its unit, e.g. "τ [s]"
    pub label: String,
    pub scale: Scale,
}

/// A marker's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Diamond,
    Cross,
}

/// What one item draws, in data coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// a polyline
    Line {
        points: Vec<[f64; 2]>,
        width: f32,
        dashed: bool,
    },
    /// the region between `lo` and `hi` over the same `x`, filled with `opacity`
    Band {
        x: Vec<f64>,
        lo: Vec<f64>,
        hi: Vec<f64>,
        opacity: f32,
    },
    /// a vertical line from `base` to each point, with a dot at the point
    Stems {
        points: Vec<[f64; 2]>,
        base: f64,
        width: f32,
    },
    Markers {
        points: Vec<[f64; 2]>,
        marker: Marker,
        /// radius in pixels
        radius: f32,
    },
    /// a label whose lower left corner is at `at`
    Text { at: [f64; 2], text: String },
}

/// One thing drawn. Items sharing a label share one legend entry (the first one's colour).
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// the legend label; None: not in the legend
    pub label: Option<String>,
    pub color: Rgb,
    pub shape: Shape,
}

/// One legend entry: a label and the colour of its first item.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub color: Rgb,
}

/// A whole figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// the file stem of its export (`allan`, `acf`, …)
    pub name: String,
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    /// the default view ([x0, x1], [y0, y1]) in data coordinates
    pub view: ([f64; 2], [f64; 2]),
    /// in drawing order
    pub items: Vec<Item>,
    pub legend_corner: Corner,
    /// one data unit is as long on x as on y (drawers widen the view's shorter side)
    pub equal_aspect: bool,
}

impl Item {
    pub fn new(label: Option<&str>, color: Rgb, shape: Shape) -> Self {
        Item {
            label: label.map(str::to_string),
            color,
            shape,
        }
    }

    /// The item's points (a band's both edges), for framing and the legend's corner.
    pub fn points(&self) -> Vec<[f64; 2]> {
        match &self.shape {
            Shape::Line { points, .. }
            | Shape::Stems { points, .. }
            | Shape::Markers { points, .. } => points.clone(),
            Shape::Band { x, lo, hi, .. } => x
                .iter()
                .zip(lo)
                .map(|(x, y)| [*x, *y])
                .chain(x.iter().zip(hi).map(|(x, y)| [*x, *y]))
                .collect(),
            Shape::Text { at, .. } => vec![*at],
        }
    }
}

impl Figure {
    /// The legend: one entry per distinct label, in the order of the items, in the colour of
    /// its first line, stem or marker (a band only where the label has nothing else).
    pub fn legend(&self) -> Vec<LegendEntry> {
        let mut out: Vec<LegendEntry> = Vec::new();
        for it in &self.items {
            let Some(l) = &it.label else { continue };
            let band = matches!(it.shape, Shape::Band { .. });
            match out.iter().position(|e| &e.label == l) {
                None => out.push(LegendEntry {
                    label: l.clone(),
                    color: it.color,
                }),
                Some(i) if !band && self.first_is_band(l) && !self.colored_before(l, it) => {
                    out[i].color = it.color
                }
                _ => {}
            }
        }
        out
    }

    fn first_is_band(&self, label: &str) -> bool {
        self.items
            .iter()
            .find(|i| i.label.as_deref() == Some(label))
            .is_some_and(|i| matches!(i.shape, Shape::Band { .. }))
    }

    /// Whether a non-band item of `label` comes before `it`.
    fn colored_before(&self, label: &str, it: &Item) -> bool {
        self.items
            .iter()
            .take_while(|i| !std::ptr::eq(*i, it))
            .any(|i| i.label.as_deref() == Some(label) && !matches!(i.shape, Shape::Band { .. }))
    }

    /// The points a legend box would hide: every item's points, stems sampled from their base
    /// to their tip, lines sampled between their vertices.
    fn covered_points(&self) -> Vec<[f64; 2]> {
        let mut pts = Vec::new();
        for it in &self.items {
            match &it.shape {
                Shape::Stems { points, base, .. } => {
                    for p in points {
                        pts.extend((0..=4).map(|k| [p[0], base + (p[1] - base) * k as f64 / 4.0]));
                    }
                }
                Shape::Line { points, .. } => {
                    for w in points.windows(2) {
                        pts.extend((0..4).map(|k| {
                            let f = k as f64 / 4.0;
                            [
                                w[0][0] + (w[1][0] - w[0][0]) * f,
                                w[0][1] + (w[1][1] - w[0][1]) * f,
                            ]
                        }));
                    }
                    pts.extend(points.last());
                }
                _ => pts.extend(it.points()),
            }
        }
        pts
    }

    /// Puts the legend in the corner where a box of its size covers the fewest drawn points.
    /// The box is estimated from its rows and its longest label on a 960×600 page and enlarged
    /// by half, since a window's plot may be shorter than the page; ties go to the corner whose
    /// quarter of the view holds the fewest points.
    pub fn place_legend(&mut self) {
        let legend = self.legend();
        let chars = legend
            .iter()
            .map(|e| e.label.chars().count())
            .max()
            .unwrap_or(0);
        let wf = (1.2 * (30.0 + 6.6 * chars as f64) / 850.0).min(0.6);
        let hf = (1.5 * (8.0 + 18.0 * legend.len() as f64) / 500.0).min(0.9);
        let pts = self.covered_points();
        let (vx, vy) = self.view;
        let (dx, dy) = (vx[1] - vx[0], vy[1] - vy[0]);
        let (xm, ym) = (0.5 * (vx[0] + vx[1]), 0.5 * (vy[0] + vy[1]));
        let score = |c: Corner| {
            let left = matches!(c, Corner::LeftTop | Corner::LeftBottom);
            let top = matches!(c, Corner::LeftTop | Corner::RightTop);
            let (x0, x1) = if left {
                (vx[0], vx[0] + wf * dx)
            } else {
                (vx[1] - wf * dx, vx[1])
            };
            let (y0, y1) = if top {
                (vy[1] - hf * dy, vy[1])
            } else {
                (vy[0], vy[0] + hf * dy)
            };
            let inside = pts
                .iter()
                .filter(|p| p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1)
                .count();
            let quarter = pts
                .iter()
                .filter(|p| (p[0] < xm) == left && (p[1] > ym) == top)
                .count();
            (inside, quarter)
        };
        self.legend_corner = [
            Corner::RightTop,
            Corner::LeftTop,
            Corner::RightBottom,
            Corner::LeftBottom,
        ]
        .into_iter()
        .min_by_key(|c| score(*c))
        .unwrap_or(Corner::RightTop);
    }
}

/// A linear range [lo, hi] covering `values` with `margin` of its span on each side (a unit
/// range about a constant; [0, 1] for no finite value).
pub fn linear_range(values: impl IntoIterator<Item = f64>, margin: f64) -> [f64; 2] {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return [0.0, 1.0];
    }
    let span = hi - lo;
    if span <= 0.0 {
        let d = if lo == 0.0 { 1.0 } else { 0.5 * lo.abs() };
        return [lo - d, hi + d];
    }
    [lo - margin * span, hi + margin * span]
}

/// Tick positions of a linear axis over [lo, hi]: a 1-2-5 step giving about `target` ticks.
pub fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) || target == 0 {
        return vec![];
    }
    let raw = span / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|f| f * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil();
    let last = (hi / step).floor();
    // a step too small for the values' precision gives no ticks rather than millions
    if !(first.is_finite() && last.is_finite()) || last - first > 100.0 * target as f64 {
        return vec![];
    }
    ((first as i64)..=(last as i64))
        .map(|k| k as f64 * step)
        .collect()
}

/// Decade and minor (2, 5 per decade) tick positions of a log10 axis over [lo, hi]:
/// (major, minor).
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    if !(lo.is_finite() && hi.is_finite()) || hi - lo > 200.0 {
        return (vec![], vec![]);
    }
    let (mut major, mut minor) = (Vec::new(), Vec::new());
    for k in (lo.floor() as i64)..=(hi.ceil() as i64) {
        let k = k as f64;
        if k >= lo && k <= hi {
            major.push(k);
        }
        for m in [2f64.log10(), 5f64.log10()] {
            if k + m >= lo && k + m <= hi {
                minor.push(k + m);
            }
        }
    }
    (major, minor)
}

/// The label of a linear tick: as few digits as tell neighbouring ticks apart.
pub fn tick_label(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    // at most 17 significant digits (all an f64 has): a zero or subnormal step asks for more
    // than a format can give (a fuzzer finding: "Formatting argument out of range")
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let digits = (a.log10().floor() - step.abs().log10().floor()).clamp(0.0, 17.0) as usize;
        return format!("{v:.digits$e}");
    }
    let decimals = (-step.abs().log10().floor()).clamp(0.0, 17.0) as usize;
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_round_and_inside() {
        let t = linear_ticks(0.0, 1e-5, 6);
        assert!(t.len() >= 4 && t.len() <= 12, "{t:?}");
        assert!(t.iter().all(|v| *v >= 0.0 && *v <= 1e-5));
        // a 1-2-5 step
        let step = t[1] - t[0];
        let m = step / 10f64.powf(step.log10().floor());
        assert!(
            [1.0, 2.0, 5.0].iter().any(|f| (m - f).abs() < 1e-9),
            "{step}"
        );
        assert_eq!(tick_label(2e-6, 2e-6), "2e-6");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(150.0, 50.0), "150");
        // degenerate steps (a fuzzer finding) label without panicking
        assert!(tick_label(1e-300, 0.0).starts_with("1.0000000000000000"));
        assert_eq!(tick_label(0.5, 0.0), "0.50000000000000000");
        assert!(linear_ticks(1e300, 1e300 * (1.0 + 1e-15), 6).len() <= 600);
    }

    #[test]
    fn log_ticks_have_decades_and_2_5() {
        let (maj, min) = log_ticks(-3.2, -0.5);
        assert_eq!(maj, vec![-3.0, -2.0, -1.0]);
        // 2 and 5 × 10^-3, 10^-2, and 2 × 10^-1 (5 × 10^-1 lies past −0.5)
        assert_eq!(min.len(), 5);
        assert!(min.iter().all(|v| *v >= -3.2 && *v <= -0.5));
    }

    #[test]
    fn legend_has_one_entry_per_label() {
        let line = |l: &str| {
            Item::new(
                Some(l),
                Rgb(1, 2, 3),
                Shape::Line {
                    points: vec![[0.0, 0.0], [1.0, 1.0]],
                    width: 1.0,
                    dashed: false,
                },
            )
        };
        let f = Figure {
            name: "t".into(),
            title: "t".into(),
            x: Axis {
                label: "x".into(),
                scale: Scale::Linear,
            },
            y: Axis {
                label: "y".into(),
                scale: Scale::Linear,
            },
            view: ([0.0, 1.0], [0.0, 1.0]),
            items: vec![line("a"), line("b"), line("a")],
            legend_corner: Corner::RightTop,
            equal_aspect: false,
        };
        let l: Vec<String> = f.legend().into_iter().map(|e| e.label).collect();
        assert_eq!(l, vec!["a", "b"]);
    }
}
