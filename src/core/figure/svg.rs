//! The SVG writer of the figure model ([`super::model::Figure`]): the same items the window
//! draws, in the same order, clipped to the plot area, with the grid (decades and 2, 5 minors on
//! log axes, 1-2-5 steps on linear ones), 10^k labels, the title and the legend in the model's
//! corner. Plain SVG text in the font [`FONT_FAMILY`] that the PNG writer embeds.
//!
//! Every item becomes one SVG group `<g class="item" data-kind="…" data-label="…">`, so a test
//! (or a user's script) can count what was drawn; the legend is `<g class="legend">`.

use super::model::{Figure, Item, Marker, Scale, Shape, linear_ticks, log_ticks, tick_label};
use super::{Corner, FOREGROUND, Rgb};
use std::fmt::Write as _;

/// The font family the SVG names; the PNG writer loads it (egui's own Ubuntu Light) from the
/// binary, so text renders the same everywhere.
pub const FONT_FAMILY: &str = "Ubuntu";

/// Page size and margins (px).
#[derive(Debug, Clone, Copy)]
pub struct Page {
    pub width: f64,
    pub height: f64,
}

impl Default for Page {
    fn default() -> Self {
        Page {
            width: 960.0,
            height: 600.0,
        }
    }
}

const ML: f64 = 88.0;
const MR: f64 = 24.0;
const MT: f64 = 40.0;
const MB: f64 = 58.0;

struct Frame {
    x: [f64; 2],
    y: [f64; 2],
    w: f64,
    h: f64,
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        ML + (x - self.x[0]) / (self.x[1] - self.x[0]) * (self.w - ML - MR)
    }
    fn py(&self, y: f64) -> f64 {
        self.h - MB - (y - self.y[0]) / (self.y[1] - self.y[0]) * (self.h - MT - MB)
    }
}

/// The page's frame of a figure: its view (an empty or non-finite range widened to a unit one)
/// on the plot area.
fn frame(fig: &Figure, page: Page) -> Frame {
    let mut view = fig.view;
    for r in [&mut view.0, &mut view.1] {
        if !(r[0].is_finite() && r[1].is_finite()) || r[1] <= r[0] {
            *r = [r[0].min(0.0), r[0].max(0.0) + 1.0];
            if !r[0].is_finite() {
                *r = [0.0, 1.0];
            }
        }
    }
    if fig.equal_aspect {
        // the same data units per pixel on both axes: widen the shorter side about its centre
        let (pw, ph) = (page.width - ML - MR, page.height - MT - MB);
        let per = ((view.0[1] - view.0[0]) / pw).max((view.1[1] - view.1[0]) / ph);
        for (r, len) in [(&mut view.0, pw), (&mut view.1, ph)] {
            let c = 0.5 * (r[0] + r[1]);
            *r = [c - 0.5 * per * len, c + 0.5 * per * len];
        }
    }
    Frame {
        x: view.0,
        y: view.1,
        w: page.width,
        h: page.height,
    }
}

/// Where a data point of `fig` lands on the page (px from the top left), as [`figure_svg`]
/// draws it.
pub fn page_point(fig: &Figure, page: Page, p: [f64; 2]) -> [f64; 2] {
    let fr = frame(fig, page);
    [fr.px(p[0]), fr.py(p[1])]
}

/// Text made safe inside XML or HTML elements and double-quoted attributes (the SVG writer's and
/// the HTML pages' one escape).
pub fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn hex(c: Rgb) -> String {
    c.hex()
}

/// A figure as SVG to inline in an HTML page beside others: the same drawing as [`figure_svg`]
/// with its clip path named `plot{index}`, since ids are shared by the whole page.
pub fn inline_svg(fig: &Figure, page: Page, index: usize) -> String {
    figure_svg(fig, page)
        .replace(
            r#"clipPath id="plot""#,
            &format!(r#"clipPath id="plot{index}""#),
        )
        .replace("url(#plot)", &format!("url(#plot{index})"))
}

/// The figure as an SVG document of `page`'s size.
pub fn figure_svg(fig: &Figure, page: Page) -> String {
    let (w, h) = (page.width, page.height);
    let fr = frame(fig, page);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT_FAMILY}" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let (x0, y0, pw, ph) = (ML, MT, w - ML - MR, h - MT - MB);
    let _ = writeln!(
        s,
        r#"<defs><clipPath id="plot"><rect x="{x0}" y="{y0}" width="{pw}" height="{ph}"/></clipPath></defs>"#
    );
    grid(&mut s, &fr, fig);
    let _ = writeln!(s, r#"<g clip-path="url(#plot)">"#);
    for it in &fig.items {
        item(&mut s, &fr, it);
    }
    s.push_str("</g>\n");
    let _ = writeln!(
        s,
        r##"<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>"##
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="24" text-anchor="middle" font-size="15">{}</text>"#,
        w / 2.0,
        escape(&fig.title)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        ML + pw / 2.0,
        h - 12.0,
        escape(&fig.x.label)
    );
    let yl = MT + ph / 2.0;
    let _ = writeln!(
        s,
        r#"<text x="18" y="{yl}" text-anchor="middle" transform="rotate(-90 18 {yl})">{}</text>"#,
        escape(&fig.y.label)
    );
    legend(&mut s, &fr, fig);
    s.push_str("</svg>\n");
    s
}

fn grid(s: &mut String, fr: &Frame, fig: &Figure) {
    let (left, right, top, bottom) = (ML, fr.w - MR, MT, fr.h - MB);
    s.push_str(r#"<g class="grid">"#);
    s.push('\n');
    for (axis, range, horizontal) in [(&fig.x, fr.x, false), (&fig.y, fr.y, true)] {
        let (major, minor, labels): (Vec<f64>, Vec<f64>, Vec<String>) = match axis.scale {
            Scale::Log10 => {
                let (maj, min) = log_ticks(range[0], range[1]);
                let l = maj.iter().map(|k| format!("{}", *k as i64)).collect();
                (maj, min, l)
            }
            Scale::Linear => {
                let t = linear_ticks(range[0], range[1], if horizontal { 6 } else { 8 });
                let step = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
                let l = t.iter().map(|v| tick_label(*v, step)).collect();
                (t, vec![], l)
            }
        };
        for v in &minor {
            let _ = if horizontal {
                let y = fr.py(*v);
                writeln!(
                    s,
                    r##"<line x1="{left}" x2="{right}" y1="{y:.2}" y2="{y:.2}" stroke="#eee"/>"##
                )
            } else {
                let x = fr.px(*v);
                writeln!(
                    s,
                    r##"<line x1="{x:.2}" x2="{x:.2}" y1="{top}" y2="{bottom}" stroke="#eee"/>"##
                )
            };
        }
        for (v, l) in major.iter().zip(&labels) {
            let text = match axis.scale {
                Scale::Log10 => format!(
                    r#"10<tspan dy="-6" font-size="10">{}</tspan>"#,
                    escape(&l.replace('-', "−"))
                ),
                Scale::Linear => escape(&l.replace('-', "−")),
            };
            let _ = if horizontal {
                let y = fr.py(*v);
                writeln!(
                    s,
                    r##"<line x1="{left}" x2="{right}" y1="{y:.2}" y2="{y:.2}" stroke="#ccc"/><text class="tick" x="{}" y="{:.2}" text-anchor="end">{text}</text>"##,
                    left - 6.0,
                    y + 4.0
                )
            } else {
                let x = fr.px(*v);
                writeln!(
                    s,
                    r##"<line x1="{x:.2}" x2="{x:.2}" y1="{top}" y2="{bottom}" stroke="#ccc"/><text class="tick" x="{x:.2}" y="{}" text-anchor="middle">{text}</text>"##,
                    bottom + 18.0
                )
            };
        }
    }
    s.push_str("</g>\n");
}

fn points_attr(fr: &Frame, pts: &[[f64; 2]]) -> String {
    pts.iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .map(|p| format!("{:.2},{:.2}", fr.px(p[0]), fr.py(p[1])))
        .collect::<Vec<_>>()
        .join(" ")
}

fn kind(shape: &Shape) -> &'static str {
    match shape {
        Shape::Line { .. } => "line",
        Shape::Band { .. } => "band",
        Shape::Stems { .. } => "stems",
        Shape::Markers { .. } => "markers",
        Shape::Text { .. } => "text",
    }
}

fn marker(s: &mut String, marker: Marker, x: f64, y: f64, r: f64, c: &str) {
    let _ = match marker {
        Marker::Circle => writeln!(s, r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r}" fill="{c}"/>"#),
        Marker::Diamond => writeln!(
            s,
            r#"<path d="M{x:.2} {:.2}L{:.2} {y:.2}L{x:.2} {:.2}L{:.2} {y:.2}Z" fill="{c}" stroke="white" stroke-width="0.8"/>"#,
            y - r,
            x + r,
            y + r,
            x - r
        ),
        Marker::Cross => writeln!(
            s,
            r#"<path d="M{:.2} {:.2}L{:.2} {:.2}M{:.2} {:.2}L{:.2} {:.2}" stroke="{c}" stroke-width="2"/>"#,
            x - r,
            y - r,
            x + r,
            y + r,
            x - r,
            y + r,
            x + r,
            y - r
        ),
    };
}

fn item(s: &mut String, fr: &Frame, it: &Item) {
    let c = hex(it.color);
    let _ = writeln!(
        s,
        r#"<g class="item" data-kind="{}" data-label="{}">"#,
        kind(&it.shape),
        escape(it.label.as_deref().unwrap_or(""))
    );
    match &it.shape {
        Shape::Line {
            points,
            width,
            dashed,
        } => {
            if points.len() >= 2 {
                let _ = writeln!(
                    s,
                    r#"<polyline fill="none" stroke="{c}" stroke-width="{width}" stroke-linejoin="round"{} points="{}"/>"#,
                    if *dashed {
                        r#" stroke-dasharray="7 4""#
                    } else {
                        ""
                    },
                    points_attr(fr, points)
                );
            }
        }
        Shape::Band { x, lo, hi, opacity } => {
            let mut pts: Vec<[f64; 2]> = x.iter().zip(hi).map(|(x, y)| [*x, *y]).collect();
            pts.extend(x.iter().zip(lo).rev().map(|(x, y)| [*x, *y]));
            if pts.len() >= 3 {
                let _ = writeln!(
                    s,
                    r#"<polygon fill="{c}" fill-opacity="{opacity}" stroke="none" points="{}"/>"#,
                    points_attr(fr, &pts)
                );
            }
        }
        Shape::Stems {
            points,
            base,
            width,
        } => {
            let yb = fr.py(*base);
            for p in points
                .iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
            {
                let (x, y) = (fr.px(p[0]), fr.py(p[1]));
                let _ = writeln!(
                    s,
                    r#"<line x1="{x:.2}" x2="{x:.2}" y1="{yb:.2}" y2="{y:.2}" stroke="{c}" stroke-width="{width}"/>"#
                );
                marker(s, Marker::Circle, x, y, 2.0 + *width as f64 * 0.5, &c);
            }
        }
        Shape::Markers {
            points,
            marker: m,
            radius,
        } => {
            for p in points
                .iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
            {
                marker(s, *m, fr.px(p[0]), fr.py(p[1]), *radius as f64, &c);
            }
        }
        Shape::Text { at, text } => {
            let _ = writeln!(
                s,
                r#"<text x="{:.2}" y="{:.2}" fill="{c}" font-weight="bold">{}</text>"#,
                fr.px(at[0]) + 3.0,
                fr.py(at[1]) - 3.0,
                escape(text)
            );
        }
    }
    s.push_str("</g>\n");
}

fn legend(s: &mut String, fr: &Frame, fig: &Figure) {
    let entries = fig.legend();
    if entries.is_empty() {
        return;
    }
    let row = 18.0;
    let width = 28.0
        + entries
            .iter()
            .map(|e| e.label.chars().count() as f64 * 6.6)
            .fold(0.0, f64::max);
    let height = 8.0 + row * entries.len() as f64;
    let (left, right, top, bottom) = (ML + 8.0, fr.w - MR - 8.0, MT + 8.0, fr.h - MB - 8.0);
    let (x, y) = match fig.legend_corner {
        Corner::LeftTop => (left, top),
        Corner::RightTop => (right - width, top),
        Corner::LeftBottom => (left, bottom - height),
        Corner::RightBottom => (right - width, bottom - height),
    };
    let _ = writeln!(
        s,
        r##"<g class="legend"><rect x="{x:.1}" y="{y:.1}" width="{width:.1}" height="{height:.1}" fill="white" fill-opacity="0.85" stroke="#999"/>"##
    );
    for (i, e) in entries.iter().enumerate() {
        let yy = y + 4.0 + row * (i as f64 + 0.5);
        let c = if e.color == FOREGROUND {
            "#000000".to_string()
        } else {
            hex(e.color)
        };
        let _ = writeln!(
            s,
            r#"<line x1="{:.1}" x2="{:.1}" y1="{yy:.1}" y2="{yy:.1}" stroke="{c}" stroke-width="3"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            x + 6.0,
            x + 20.0,
            x + 24.0,
            yy + 4.5,
            escape(&e.label)
        );
    }
    s.push_str("</g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::figure::model::{Axis, Item};

    #[test]
    fn every_item_is_one_group_and_text_is_escaped() {
        let f = Figure {
            name: "t".into(),
            title: "a < b & c".into(),
            x: Axis {
                label: "τ [s]".into(),
                scale: Scale::Log10,
            },
            y: Axis {
                label: "y".into(),
                scale: Scale::Linear,
            },
            view: ([-1.0, 2.0], [0.0, 1.0]),
            items: vec![
                Item::new(
                    Some("l"),
                    Rgb(1, 2, 3),
                    Shape::Line {
                        points: vec![[0.0, 0.0], [1.0, 1.0]],
                        width: 1.0,
                        dashed: false,
                    },
                ),
                Item::new(
                    None,
                    Rgb(1, 2, 3),
                    Shape::Stems {
                        points: vec![[0.0, 0.5], [1.0, 0.2]],
                        base: 0.0,
                        width: 1.0,
                    },
                ),
            ],
            legend_corner: Corner::RightTop,
            equal_aspect: false,
        };
        let svg = figure_svg(&f, Page::default());
        assert_eq!(svg.matches(r#"<g class="item""#).count(), 2);
        assert!(svg.contains("a &lt; b &amp; c"));
        // decades −1, 0, 1, 2 on the log x axis
        assert_eq!(svg.matches(r#"10<tspan"#).count(), 4);
        assert_eq!(
            svg.matches("<line x1").count()
                - svg.matches("stroke=\"#ccc\"").count()
                - svg.matches("stroke=\"#eee\"").count(),
            3
        );
    }
}
