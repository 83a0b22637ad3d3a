//! The Allan plot of one series as a figure model, in log10 coordinates.
//!
//! Framing: the default view is the curve with its 68 % band plus half a decade above and below
//! (and a fifth of a decade left and right), never the extent of the term lines. A term's line
//! (σ of the five-term fit's Q, N, B, K or R alone) is drawn only over the τ where it lies
//! between a decade below the curve and the top of the view — where it explains a part of the
//! curve — and is labelled at its end. The slope read-off values of N and K are marked on short
//! segments of their own ±1/2 lines through the read-off τ, so no mark floats on its own; B's
//! mark is the curve's minimum. A mark outside the band's view widens it, to at most a decade
//! past the band.

use super::model::{Axis, Figure, Item, Marker, Scale, Shape};
use super::{Corner, FILTER_COLORS, FOREGROUND, Rgb, emptiest_corner};
use crate::core::allan::AllanPoint;
use crate::core::filter::compare::FilterAllan;
use crate::core::noise::NoiseSection;
use crate::core::units::Term;

/// Legend groups, in the legend's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    Data,
    Fit,
    Terms,
    Filters,
}

/// A polyline (log10 τ, log10 σ).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub label: String,
    pub group: Group,
    pub color: Rgb,
    pub width: f32,
    pub dashed: bool,
    /// draw a marker at each point
    pub markers: bool,
    pub points: Vec<[f64; 2]>,
}

/// A filled band between two edges over the same x.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// the legend label it shares with its curve
    pub label: String,
    pub color: Rgb,
    pub x: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// A read-off marker (legend entry "slope read-off", group [`Group::Fit`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub at: [f64; 2],
    pub color: Rgb,
}

/// One entry of the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub group: Group,
    pub label: String,
    pub color: Rgb,
}

/// The Allan figure.
#[derive(Debug, Clone, PartialEq)]
pub struct AllanFigure {
    pub unit: String,
    pub bands: Vec<Band>,
    pub curves: Vec<Curve>,
    /// each term's segment; its label sits at the segment's last point
    pub terms: Vec<(Term, Curve)>,
    pub marks: Vec<Mark>,
    /// default view: ([x0, x1], [y0, y1]) in log10
    pub view: ([f64; 2], [f64; 2]),
    pub legend: Vec<LegendEntry>,
    pub legend_corner: Corner,
}

/// Margins of the default view in decades.
pub const Y_MARGIN_DECADES: f64 = 0.5;
pub const X_MARGIN_DECADES: f64 = 0.2;
/// Room around a read-off mark that lies outside the band's view.
pub const MARK_MARGIN_DECADES: f64 = 0.1;
/// How far below the curve a term's line is still drawn (a factor of 10: one decade).
pub const TERM_DEPTH_DECADES: f64 = 1.0;

fn log_points(points: &[AllanPoint]) -> Vec<[f64; 2]> {
    points
        .iter()
        .filter(|p| p.adev > 0.0 && p.tau > 0.0)
        .map(|p| [p.tau.log10(), p.adev.log10()])
        .collect()
}

/// The curve's log10 σ at log10 τ = x, interpolated linearly in log-log between its points
/// (None outside its τ range).
fn curve_at(c: &[[f64; 2]], x: f64) -> Option<f64> {
    let i = c.windows(2).position(|w| w[0][0] <= x && x <= w[1][0])?;
    let (a, b) = (c[i], c[i + 1]);
    if b[0] == a[0] {
        return Some(a[1]);
    }
    Some(a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]))
}

/// What to draw besides the data.
#[derive(Debug, Clone, Copy)]
pub struct AllanLayers {
    /// per term, in slope order
    pub terms: [bool; 5],
    pub sum: bool,
}

impl Default for AllanLayers {
    fn default() -> Self {
        AllanLayers {
            terms: [true; 5],
            sum: true,
        }
    }
}

/// The figure of one series' Allan deviation with its noise terms, and the Allan deviations of
/// the filter outputs where given.
/// Draws a member of the Allan family in the rate's units (MDEV, HDEV, OHDEV) over an Allan
/// figure, in its own colour ([`super::family_color`]): its 68 % band where it has one and its
/// curve, one legend group, and widens the view to hold them. Returns whether anything was drawn.
pub fn overlay_deviation(fig: &mut Figure, d: &crate::core::noise::family::Deviation) -> bool {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let pts: Vec<&crate::core::allan::family::FamilyPoint> = d
        .points
        .iter()
        .filter(|p| ok(p.value) && ok(p.tau_s))
        .collect();
    if pts.len() < 2 {
        return false;
    }
    let color = super::family_color(d.estimator);
    let label = format!("{}, 68 % band", d.estimator.display_name());
    let x: Vec<f64> = pts.iter().map(|p| p.tau_s.log10()).collect();
    let lo: Vec<f64> = pts
        .iter()
        .map(|p| p.lo.filter(|v| ok(*v)).unwrap_or(p.value).log10())
        .collect();
    let hi: Vec<f64> = pts
        .iter()
        .map(|p| p.hi.filter(|v| ok(*v)).unwrap_or(p.value).log10())
        .collect();
    let (y0, y1) = lo
        .iter()
        .chain(&hi)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    fig.view.1 = [fig.view.1[0].min(y0 - 0.1), fig.view.1[1].max(y1 + 0.1)];
    // the total and Thêo curves reach past the Allan curve's last τ: frame them too
    let (x0, x1) = (x[0], x[x.len() - 1]);
    fig.view.0 = [
        fig.view.0[0].min(x0 - X_MARGIN_DECADES),
        fig.view.0[1].max(x1 + X_MARGIN_DECADES),
    ];
    // the curve first: the window's legend takes an entry's colour from its first item
    fig.items.push(Item::new(
        Some(&label),
        color,
        Shape::Line {
            points: x
                .iter()
                .zip(&pts)
                .map(|(a, p)| [*a, p.value.log10()])
                .collect(),
            width: 2.0,
            dashed: false,
        },
    ));
    fig.items.push(Item::new(
        Some(&label),
        color,
        Shape::Band {
            x: x.clone(),
            lo,
            hi,
            opacity: 0.2,
        },
    ));
    true
}

/// Every member of `deviations` in the rate's units drawn over the figure
/// ([`overlay_deviation`]), the legend placed again if any was.
pub fn overlay_deviations(fig: &mut Figure, deviations: &[crate::core::noise::family::Deviation]) {
    let mut overlaid = false;
    for d in deviations.iter().filter(|d| !d.estimator.is_angle()) {
        overlaid |= overlay_deviation(fig, d);
    }
    if overlaid {
        fig.place_legend();
    }
}

pub fn allan_figure(
    points: &[AllanPoint],
    unit: &str,
    noise: &NoiseSection,
    layers: AllanLayers,
    filters: Option<&FilterAllan>,
) -> AllanFigure {
    let curve = log_points(points);
    let valid: Vec<&AllanPoint> = points
        .iter()
        .filter(|p| p.adev > 0.0 && p.tau > 0.0)
        .collect();
    let band_x: Vec<f64> = valid.iter().map(|p| p.tau.log10()).collect();
    let lo = |p: &AllanPoint| p.adev_lo.filter(|v| *v > 0.0).unwrap_or(p.adev).log10();
    let hi = |p: &AllanPoint| p.adev_hi.filter(|v| *v > 0.0).unwrap_or(p.adev).log10();
    let band_lo: Vec<f64> = valid.iter().map(|p| lo(p)).collect();
    let band_hi: Vec<f64> = valid.iter().map(|p| hi(p)).collect();
    // the default view frames the data and its band
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for i in 0..band_x.len() {
        x0 = x0.min(band_x[i]);
        x1 = x1.max(band_x[i]);
        y0 = y0.min(band_lo[i]);
        y1 = y1.max(band_hi[i]);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
    }
    if x1 - x0 < 1e-9 {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    }
    let mut view = (
        [x0 - X_MARGIN_DECADES, x1 + X_MARGIN_DECADES],
        [y0 - Y_MARGIN_DECADES, y1 + Y_MARGIN_DECADES],
    );
    let data_label = "Allan deviation, 68 % band".to_string();
    let fg = FOREGROUND;
    let mut legend = vec![LegendEntry {
        group: Group::Data,
        label: data_label.clone(),
        color: fg,
    }];
    let bands = vec![Band {
        label: data_label.clone(),
        color: Rgb(100, 100, 100),
        x: band_x.clone(),
        lo: band_lo,
        hi: band_hi,
    }];
    let mut curves = vec![Curve {
        label: data_label,
        group: Group::Data,
        color: fg,
        width: 2.0,
        dashed: false,
        markers: true,
        points: curve.clone(),
    }];
    // the τ grid of the lines: 61 points per the curve's τ range
    let grid: Vec<f64> = (0..=60).map(|i| x0 + (x1 - x0) * i as f64 / 60.0).collect();
    let mut terms = Vec::new();
    if let Some(fit) = &noise.fit {
        for e in fit {
            let i = e.term as usize;
            let Some(v) = e.value.filter(|v| *v > 0.0) else {
                continue;
            };
            if !layers.terms[i] {
                continue;
            }
            // the longest run of grid points where the line lies in the drawn depth
            let line: Vec<[f64; 2]> = grid
                .iter()
                .map(|&x| [x, e.term.adev_line(v, 10f64.powf(x)).log10()])
                .collect();
            let best = longest_run(&line, |[x, y]| {
                curve_at(&curve, x).is_some_and(|c| y >= c - TERM_DEPTH_DECADES && y <= view.1[1])
            });
            if best.len() < 2 {
                continue;
            }
            let label = format!("{} ({})", e.term.name(), slope_text(e.term));
            legend.push(LegendEntry {
                group: Group::Terms,
                label: label.clone(),
                color: super::term_color(e.term),
            });
            terms.push((
                e.term,
                Curve {
                    label,
                    group: Group::Terms,
                    color: super::term_color(e.term),
                    width: 1.5,
                    dashed: true,
                    markers: false,
                    points: best.to_vec(),
                },
            ));
        }
    }
    if layers.sum && noise.coefficients.is_some() {
        let pts: Vec<[f64; 2]> = grid
            .iter()
            .filter_map(|&x| {
                noise
                    .model_adev(10f64.powf(x))
                    .filter(|v| *v > 0.0)
                    .map(|v| [x, v.log10()])
            })
            .collect();
        // terms from another curve (--terms-from) are drawn as the Allan variance they imply
        let label = match noise.terms_from {
            Some(e) => format!("{} terms' Allan curve", e.display_name()),
            None => "five-term fit".to_string(),
        };
        legend.push(LegendEntry {
            group: Group::Fit,
            label: label.clone(),
            color: Rgb(120, 120, 120),
        });
        curves.push(Curve {
            label,
            group: Group::Fit,
            color: Rgb(120, 120, 120),
            width: 1.5,
            dashed: false,
            markers: false,
            points: pts,
        });
    }
    // slope read-off: N and K on a short segment of their line through the read-off τ
    let mut marks = Vec::new();
    let readoff = "slope read-off".to_string();
    let mut any_readoff = false;
    for e in &noise.slopes.terms {
        let Some(v) = e.value.filter(|v| *v > 0.0) else {
            continue;
        };
        let color = super::term_color(e.term);
        if e.term == Term::B {
            if let (Some(m), Some(t)) = (noise.slopes.sigma_min, noise.slopes.tau_at_min_s)
                && m > 0.0
                && t > 0.0
            {
                marks.push(Mark {
                    at: [t.log10(), m.log10()],
                    color,
                });
                any_readoff = true;
            }
            continue;
        }
        let read = e.read_tau_s;
        let (a, b) = e.tau_range_s.unwrap_or((read, read));
        let (a, b) = (a.min(read).log10() - 0.15, b.max(read).log10() + 0.15);
        let seg: Vec<[f64; 2]> = (0..=8)
            .map(|i| {
                let x = a + (b - a) * i as f64 / 8.0;
                [x, e.term.adev_line(v, 10f64.powf(x)).log10()]
            })
            .collect();
        curves.push(Curve {
            label: readoff.clone(),
            group: Group::Fit,
            color,
            width: 1.0,
            dashed: false,
            markers: false,
            points: seg,
        });
        // on the drawn (Allan) line at the read-off τ: the value itself for the Allan curve's
        // read-off, and a point of the line for another estimator's
        marks.push(Mark {
            at: [read.log10(), e.term.adev_line(v, read).log10()],
            color,
        });
        any_readoff = true;
    }
    if any_readoff {
        legend.push(LegendEntry {
            group: Group::Fit,
            label: readoff,
            color: Rgb(80, 80, 80),
        });
    }
    if let Some(f) = filters {
        for ((name, pts), color) in [
            ("modelling series", &f.raw),
            ("low-pass output", &f.lowpass),
            ("Kalman output", &f.kalman),
        ]
        .into_iter()
        .zip(FILTER_COLORS)
        {
            let p = log_points(pts);
            if p.is_empty() {
                continue;
            }
            legend.push(LegendEntry {
                group: Group::Filters,
                label: name.into(),
                color,
            });
            curves.push(Curve {
                label: name.into(),
                group: Group::Filters,
                color,
                width: 1.5,
                dashed: false,
                markers: false,
                points: p,
            });
        }
    }
    // a read-off mark extrapolated off the band (K read at τ = 3 s far from its +1/2 region)
    // widens the view to show it, but never beyond a decade past the band
    let (floor, ceil) = (y0 - TERM_DEPTH_DECADES, y1 + TERM_DEPTH_DECADES);
    for m in &marks {
        view.1[0] = view.1[0].min((m.at[1] - MARK_MARGIN_DECADES).max(floor));
        view.1[1] = view.1[1].max((m.at[1] + MARK_MARGIN_DECADES).min(ceil));
    }
    legend.sort_by_key(|e| e.group);
    let legend_corner = emptiest_corner(view, &curve);
    AllanFigure {
        unit: unit.into(),
        bands,
        curves,
        terms,
        marks,
        view,
        legend,
        legend_corner,
    }
}

/// The longest contiguous run of `pts` that satisfies `keep`.
fn longest_run(pts: &[[f64; 2]], keep: impl Fn([f64; 2]) -> bool) -> &[[f64; 2]] {
    let (mut best, mut start) = (0..0, None);
    for i in 0..=pts.len() {
        match (i < pts.len() && keep(pts[i]), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if i - s > best.len() {
                    best = s..i;
                }
                start = None;
            }
            _ => {}
        }
    }
    &pts[best]
}

fn slope_text(t: Term) -> &'static str {
    match t {
        Term::Q => "slope −1",
        Term::N => "slope −½",
        Term::B => "slope 0",
        Term::K => "slope +½",
        Term::R => "slope +1",
    }
}

impl AllanFigure {
    /// The generic figure every drawer reads: the groups in the legend's order (data with its
    /// band, the fit with the read-off lines and marks, the term lines labelled at their ends,
    /// the filter outputs).
    pub fn figure(&self, name: &str, title: &str) -> Figure {
        let mut items = Vec::new();
        for group in [Group::Data, Group::Fit, Group::Terms, Group::Filters] {
            if group == Group::Data {
                for b in &self.bands {
                    items.push(Item::new(
                        Some(&b.label),
                        b.color,
                        Shape::Band {
                            x: b.x.clone(),
                            lo: b.lo.clone(),
                            hi: b.hi.clone(),
                            opacity: 0.25,
                        },
                    ));
                }
            }
            for c in self.curves.iter().filter(|c| c.group == group) {
                items.push(curve_item(c));
                if c.markers {
                    items.push(Item::new(
                        Some(&c.label),
                        c.color,
                        Shape::Markers {
                            points: c.points.clone(),
                            marker: Marker::Circle,
                            radius: 2.5,
                        },
                    ));
                }
            }
            if group == Group::Fit {
                for m in &self.marks {
                    items.push(Item::new(
                        Some("slope read-off"),
                        m.color,
                        Shape::Markers {
                            points: vec![m.at],
                            marker: Marker::Diamond,
                            radius: 6.0,
                        },
                    ));
                }
            }
            if group == Group::Terms {
                for (t, c) in &self.terms {
                    items.push(curve_item(c));
                    // at the line's last point inside the default view (a line that leaves
                    // the frame is labelled where it leaves, not off the plot)
                    let (vx, vy) = self.view;
                    let inside = |p: &&[f64; 2]| {
                        (vx[0]..=vx[1]).contains(&p[0]) && (vy[0]..=vy[1]).contains(&p[1])
                    };
                    if let Some(end) = c.points.iter().rev().find(inside).or(c.points.last()) {
                        items.push(Item::new(
                            None,
                            c.color,
                            Shape::Text {
                                at: *end,
                                text: t.name().into(),
                            },
                        ));
                    }
                }
            }
        }
        let mut fig = Figure {
            name: name.into(),
            title: title.into(),
            x: Axis {
                label: "τ [s]".into(),
                scale: Scale::Log10,
            },
            y: Axis {
                label: format!("Allan deviation [{}]", self.unit),
                scale: Scale::Log10,
            },
            view: self.view,
            items,
            legend_corner: self.legend_corner,
            equal_aspect: false,
        };
        fig.place_legend();
        fig
    }
}

fn curve_item(c: &Curve) -> Item {
    Item::new(
        Some(&c.label),
        c.color,
        Shape::Line {
            points: c.points.clone(),
            width: c.width,
            dashed: c.dashed,
        },
    )
}

/// One axis of a multi-axis log for [`axes_figure`].
pub struct AxisCurve<'a> {
    pub name: &'a str,
    pub points: &'a [AllanPoint],
    pub unit: &'a str,
    pub noise: &'a NoiseSection,
}

/// Every axis of one sensor kind on one Allan plot: each axis's curve, band and read-off marks
/// on their lines in the axis's colour, under one legend entry per axis; the view frames every
/// axis's figure.
pub fn axes_figure(axes: &[AxisCurve<'_>], title: &str) -> Figure {
    let bare = AllanLayers {
        terms: [false; 5],
        sum: false,
    };
    let same_units = axes.windows(2).all(|w| w[0].unit == w[1].unit);
    let mut view = (
        [f64::INFINITY, f64::NEG_INFINITY],
        [f64::INFINITY, f64::NEG_INFINITY],
    );
    let mut items = Vec::new();
    for (i, a) in axes.iter().enumerate() {
        let f = allan_figure(a.points, a.unit, a.noise, bare, None);
        view = (
            [view.0[0].min(f.view.0[0]), view.0[1].max(f.view.0[1])],
            [view.1[0].min(f.view.1[0]), view.1[1].max(f.view.1[1])],
        );
        let col = super::axis_color(a.name, i);
        let label = Some(a.name);
        for c in f.curves.iter().filter(|c| c.group == Group::Data) {
            items.push(Item::new(
                label,
                col,
                Shape::Line {
                    points: c.points.clone(),
                    width: 2.0,
                    dashed: false,
                },
            ));
        }
        for b in &f.bands {
            items.push(Item::new(
                label,
                col,
                Shape::Band {
                    x: b.x.clone(),
                    lo: b.lo.clone(),
                    hi: b.hi.clone(),
                    opacity: 0.16,
                },
            ));
        }
        for c in f.curves.iter().filter(|c| c.group == Group::Fit) {
            items.push(Item::new(
                label,
                col,
                Shape::Line {
                    points: c.points.clone(),
                    width: 1.0,
                    dashed: false,
                },
            ));
        }
        items.push(Item::new(
            label,
            col,
            Shape::Markers {
                points: f.marks.iter().map(|m| m.at).collect(),
                marker: Marker::Diamond,
                radius: 5.0,
            },
        ));
    }
    if !view.0[0].is_finite() {
        view = ([-1.0, 1.0], [-1.0, 1.0]);
    }
    let mut fig = Figure {
        name: "allan_axes".into(),
        title: title.into(),
        x: Axis {
            label: "τ [s]".into(),
            scale: Scale::Log10,
        },
        y: Axis {
            label: match axes.first() {
                Some(a) if same_units => format!("Allan deviation [{}]", a.unit),
                _ => "Allan deviation [each axis in its own unit]".into(),
            },
            scale: Scale::Log10,
        },
        view,
        items,
        legend_corner: Corner::LeftBottom,
        equal_aspect: false,
    };
    fig.place_legend();
    fig
}

/// The Allan deviation a datasheet implies ([`crate::core::noise::spec::Spec::implied_adev`], its
/// typical values where given, else its maxima) over the figure's τ range, as a dashed line in
/// the figure's units; false where the spec has no N line for the sensor of `unit`.
pub fn overlay_spec(
    fig: &mut Figure,
    spec: &crate::core::noise::spec::Spec,
    unit: crate::core::units::Unit,
) -> bool {
    let Some(f) = spec.implied_adev(unit) else {
        return false;
    };
    let (x0, x1) = (fig.view.0[0], fig.view.0[1]);
    let points: Vec<[f64; 2]> = (0..=60)
        .map(|i| x0 + (x1 - x0) * i as f64 / 60.0)
        .filter_map(|x| {
            let v = f(10f64.powf(x));
            (v.is_finite() && v > 0.0).then(|| [x, v.log10()])
        })
        .collect();
    if points.len() < 2 {
        return false;
    }
    let label = format!("{} datasheet", spec.part);
    fig.items.push(Item::new(
        Some(&label),
        Rgb(230, 160, 40),
        Shape::Line {
            points,
            width: 2.0,
            dashed: true,
        },
    ));
    fig.place_legend();
    true
}

/// The guided reading on an Allan figure ([`crate::core::noise::explain`]): each slope region shaded
/// in its term's colour under the data and named along the top, each read-off point labelled
/// with how it was read, and the last octaves with few clusters shaded grey and marked "few
/// clusters: wide interval". None of it joins the legend.
pub fn overlay_reading(fig: &mut Figure, r: &crate::core::noise::explain::Reading) {
    use super::REFERENCE_COLOR;
    let ([x0, x1], [y0, y1]) = fig.view;
    let mut under = vec![];
    let mut over = vec![];
    let band = |a: f64, b: f64, color: Rgb, opacity: f32| {
        Item::new(
            None,
            color,
            Shape::Band {
                x: vec![a, b],
                lo: vec![y0, y0],
                hi: vec![y1, y1],
                opacity,
            },
        )
    };
    // a label's width in data units, about 120 characters to the view's width (the drawers'
    // text size on a plot about 1200 px wide), so labels near the right edge are pulled in
    let char_w = (x1 - x0) / 120.0;
    let inside = |at: [f64; 2], text: &str| -> [f64; 2] {
        let w = text.chars().count() as f64 * char_w;
        [
            at[0].min(x1 - w - char_w).max(x0 + char_w),
            at[1].clamp(y0 + 0.05, y1 - 0.12),
        ]
    };
    // the curve's height at log τ x (its nearest point), to name a region just above it
    let curve_at = |x: f64| -> Option<f64> {
        fig.items
            .iter()
            .find_map(|i| match &i.shape {
                Shape::Line { points, .. } if i.color == FOREGROUND && points.len() > 2 => {
                    Some(points)
                }
                _ => None,
            })
            .and_then(|pts| {
                pts.iter()
                    .min_by(|a, b| (a[0] - x).abs().total_cmp(&(b[0] - x).abs()))
                    .map(|p| p[1])
            })
    };
    for reg in &r.regions {
        let (a, b) = (reg.tau_from_s.log10().max(x0), reg.tau_to_s.log10().min(x1));
        if b <= a {
            continue;
        }
        let color = super::term_color(reg.term);
        under.push(band(a, b, color, 0.12));
        let text = format!("{} ({})", reg.term.name(), reg.term.slope_text());
        let mid = (a + b) / 2.0;
        let y = curve_at(mid).map_or(y1 - 0.25, |v| v + 0.2);
        over.push(Item::new(
            None,
            color,
            Shape::Text {
                at: inside([mid - 0.05, y], &text),
                text,
            },
        ));
    }
    if let Some(f) = &r.few_clusters {
        let a = f.tau_from_s.log10() - 0.15;
        if a < x1 {
            under.push(band(a.max(x0), x1, REFERENCE_COLOR, 0.18));
            let text = "few clusters: wide interval".to_string();
            over.push(Item::new(
                None,
                REFERENCE_COLOR,
                Shape::Text {
                    at: inside([x1, y0 + 0.12], &text),
                    text,
                },
            ));
        }
    }
    for p in &r.readoffs {
        let at = [p.tau_s.log10(), p.adev.log10()];
        over.push(Item::new(
            None,
            FOREGROUND,
            Shape::Markers {
                points: vec![at],
                marker: Marker::Diamond,
                radius: 6.0,
            },
        ));
        let how = match p.term {
            Term::B => "B: the minimum / 0.664".to_string(),
            t => format!(
                "{} read at τ = {} s",
                t.name(),
                crate::core::units::sig(p.tau_s, 2)
            ),
        };
        let below = at[1] - 0.18;
        let y = if below < y0 + 0.1 { at[1] + 0.1 } else { below };
        over.push(Item::new(
            None,
            FOREGROUND,
            Shape::Text {
                at: inside([at[0] + 0.06, y], &how),
                text: how,
            },
        ));
    }
    under.append(&mut fig.items);
    under.append(&mut over);
    fig.items = under;
}
