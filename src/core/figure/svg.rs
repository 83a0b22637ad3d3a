//! The SVG writer of the figure models, drawn from core results (not screen grabs): the log-log Allan plot with its
//! band, the fitted term lines and their sum, and a min/max-decimated trace. Plain SVG text, no
//! fonts or GPU needed.

use crate::core::allan::AllanPoint;
use crate::core::noise_terms::TermEstimate;
use crate::core::trace;
use std::fmt::Write as _;

const W: f64 = 900.0;
const H: f64 = 600.0;
const ML: f64 = 80.0;
const MR: f64 = 20.0;
const MT: f64 = 30.0;
const MB: f64 = 60.0;
const COLORS: [&str; 5] = ["#9467bd", "#1f77b4", "#2ca02c", "#d62728", "#ff7f0e"];

struct Axes {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Axes {
    fn px(&self, x: f64) -> f64 {
        ML + (x - self.x0) / (self.x1 - self.x0) * (W - ML - MR)
    }
    fn py(&self, y: f64) -> f64 {
        H - MB - (y - self.y0) / (self.y1 - self.y0) * (H - MT - MB)
    }
}

fn polyline(out: &mut String, ax: &Axes, pts: &[[f64; 2]], color: &str, width: f64, dash: bool) {
    if pts.is_empty() {
        return;
    }
    let d: Vec<String> = pts
        .iter()
        .map(|p| format!("{:.2},{:.2}", ax.px(p[0]), ax.py(p[1])))
        .collect();
    let _ = writeln!(
        out,
        r#"<polyline fill="none" stroke="{color}" stroke-width="{width}"{} points="{}"/>"#,
        if dash {
            r#" stroke-dasharray="6 4""#
        } else {
            ""
        },
        d.join(" ")
    );
}

fn header(title: &str, xlabel: &str, ylabel: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="20" text-anchor="middle">{}</text>"#,
        W / 2.0,
        esc(title)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        W / 2.0,
        H - 15.0,
        esc(xlabel)
    );
    let _ = writeln!(
        s,
        r#"<text x="18" y="{}" text-anchor="middle" transform="rotate(-90 18 {})">{}</text>"#,
        H / 2.0,
        H / 2.0,
        esc(ylabel)
    );
    s
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The Allan plot: points with the 68 % band, each term's line and the sum of the fit.
pub fn allan_svg(
    title: &str,
    unit: &str,
    points: &[AllanPoint],
    terms: &[&TermEstimate],
    coefficients: Option<[f64; 5]>,
) -> String {
    let pts: Vec<&AllanPoint> = points.iter().filter(|p| p.adev > 0.0).collect();
    let mut s = header(title, "τ [s]", &format!("Allan deviation [{unit}]"));
    if pts.is_empty() {
        s.push_str("</svg>\n");
        return s;
    }
    let lx: Vec<f64> = pts.iter().map(|p| p.tau.log10()).collect();
    let lo: Vec<f64> = pts
        .iter()
        .map(|p| p.adev_lo.unwrap_or(p.adev).max(1e-300).log10())
        .collect();
    let hi: Vec<f64> = pts
        .iter()
        .map(|p| p.adev_hi.unwrap_or(p.adev).log10())
        .collect();
    let ax = Axes {
        x0: lx[0].floor(),
        x1: lx[lx.len() - 1].ceil().max(lx[0].floor() + 1.0),
        y0: lo.iter().copied().fold(f64::INFINITY, f64::min).floor(),
        y1: hi.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil(),
    };
    let ax = Axes {
        y1: if ax.y1 > ax.y0 { ax.y1 } else { ax.y0 + 1.0 },
        ..ax
    };
    // decade grid with 1eK labels
    let mut k = ax.x0;
    while k <= ax.x1 + 1e-9 {
        let x = ax.px(k);
        let _ = writeln!(
            s,
            r##"<line x1="{x:.1}" y1="{MT}" x2="{x:.1}" y2="{}" stroke="#ddd"/>"##,
            H - MB
        );
        let _ = writeln!(
            s,
            r#"<text x="{x:.1}" y="{}" text-anchor="middle">1e{}</text>"#,
            H - MB + 18.0,
            k as i64
        );
        k += 1.0;
    }
    let mut k = ax.y0;
    while k <= ax.y1 + 1e-9 {
        let y = ax.py(k);
        let _ = writeln!(
            s,
            r##"<line x1="{ML}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#ddd"/>"##,
            W - MR
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{:.1}" text-anchor="end">1e{}</text>"#,
            ML - 6.0,
            y + 4.0,
            k as i64
        );
        k += 1.0;
    }
    // band
    let mut band: Vec<String> = lx
        .iter()
        .zip(&hi)
        .map(|(x, y)| format!("{:.2},{:.2}", ax.px(*x), ax.py(*y)))
        .collect();
    band.extend(
        lx.iter()
            .zip(&lo)
            .rev()
            .map(|(x, y)| format!("{:.2},{:.2}", ax.px(*x), ax.py(*y))),
    );
    let _ = writeln!(
        s,
        r##"<polygon fill="#999" fill-opacity="0.3" stroke="none" points="{}"/>"##,
        band.join(" ")
    );
    let (t0, t1) = (pts[0].tau, pts[pts.len() - 1].tau);
    let taus: Vec<f64> = (0..=60)
        .map(|i| t0 * (t1 / t0).powf(i as f64 / 60.0))
        .collect();
    let clip = |v: f64| v.clamp(ax.y0 - 1.0, ax.y1 + 1.0);
    let mut legend = Vec::new();
    for e in terms {
        let Some(v) = e.value.filter(|v| *v > 0.0) else {
            continue;
        };
        let line: Vec<[f64; 2]> = taus
            .iter()
            .map(|t| [t.log10(), clip(e.term.adev_line(v, *t).log10())])
            .collect();
        let c = COLORS[(e.term.tau_exponent() + 2) as usize];
        polyline(&mut s, &ax, &line, c, 1.5, true);
        legend.push((
            format!(
                "{} (slope {:+}) = {:.4e} {}",
                e.term.name(),
                e.term.slope(),
                v,
                e.unit
            ),
            c,
        ));
    }
    if let Some(c) = coefficients {
        let line: Vec<[f64; 2]> = taus
            .iter()
            .map(|t| {
                let v: f64 = c.iter().zip(-2..=2).map(|(c, n)| c * t.powi(n)).sum();
                [t.log10(), clip(v.max(1e-300).sqrt().log10())]
            })
            .collect();
        polyline(&mut s, &ax, &line, "#777", 1.5, false);
        legend.push(("sum of fit".into(), "#777"));
    }
    let curve: Vec<[f64; 2]> = lx
        .iter()
        .zip(pts.iter())
        .map(|(x, p)| [*x, p.adev.log10()])
        .collect();
    polyline(&mut s, &ax, &curve, "black", 2.0, false);
    for p in &curve {
        let _ = writeln!(
            s,
            r#"<circle cx="{:.2}" cy="{:.2}" r="2.5" fill="black"/>"#,
            ax.px(p[0]),
            ax.py(p[1])
        );
    }
    legend.push(("Allan deviation, 68 % band".into(), "black"));
    for (i, (t, c)) in legend.iter().enumerate() {
        let y = MT + 18.0 + 18.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{c}" stroke-width="2"/>"#,
            W - 330.0,
            W - 305.0
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}">{}</text>"#,
            W - 300.0,
            y + 4.0,
            esc(t)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A trace (or several on one time axis), min/max-decimated to the figure's width.
pub fn traces_svg(title: &str, unit: &str, series: &[(&str, &[f64], f64)]) -> String {
    let mut s = header(title, "t [s]", &format!("rate [{unit}]"));
    let cols = (W - ML - MR) as usize;
    let decimated: Vec<Vec<[f64; 2]>> = series
        .iter()
        .map(|(_, y, fs)| trace::minmax(y, *fs, 0, y.len(), cols))
        .collect();
    let all = decimated.iter().flatten();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in all {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    if x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater)
        || y1.partial_cmp(&y0) != Some(std::cmp::Ordering::Greater)
    {
        s.push_str("</svg>\n");
        return s;
    }
    let ax = Axes { x0, x1, y0, y1 };
    let palette = ["#666", "#1f77b4", "#17becf", "#bcbd22", "#d62728"];
    for (i, (d, (name, _, _))) in decimated.iter().zip(series).enumerate() {
        let c = palette[i % palette.len()];
        polyline(&mut s, &ax, d, c, 1.0, false);
        let y = MT + 18.0 + 18.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{y}" fill="{c}">{}</text>"#,
            ML + 10.0,
            esc(name)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{ML}" y="{}">{:.4e} … {:.4e} {}</text>"#,
        H - MB + 18.0,
        y0,
        y1,
        esc(unit)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="end">{:.1} … {:.1} s</text>"#,
        W - MR,
        H - MB + 18.0,
        x0,
        x1
    );
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::allan::{AllanOptions, allan_deviation};
    use crate::core::units::Unit;

    #[test]
    fn allan_svg_is_well_formed_and_drawn_from_the_points() {
        let mut rng = crate::core::simulate::Rng::new(1);
        let y: Vec<f64> = (0..20_000).map(|_| rng.normal()).collect();
        let c = allan_deviation(&y, 100.0, Unit::DegPerS, &AllanOptions::default()).unwrap();
        let svg = allan_svg("test", "deg/s", &c.points, &[], None);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        // one marker per point and decade labels
        assert_eq!(svg.matches("<circle").count(), c.points.len());
        assert!(svg.contains(">1e-2<") && svg.contains(">1e1<"));
        let t = traces_svg("t", "deg/s", &[("raw", &y, 100.0)]);
        assert!(t.contains("<polyline") && t.matches(',').count() < 4 * 900);
    }
}
