//! The teaching figure ([`crate::core::noise::theory`], [`crate::core::simulate::envelope`]): the theoretical
//! Allan deviation of the terms a teacher sets — each term dashed in its colour with its slope in
//! the legend, their sum solid — the name of the term that dominates each τ region along the top,
//! and, when given, the Monte-Carlo envelope of simulated logs (5–95 % and 16–84 % bands, the
//! median) with one run's estimate.

use super::model::{Axis, Figure, Item, Marker, Scale, Shape, linear_range};
use super::{Corner, FOREGROUND, REFERENCE_COLOR, Rgb};
use crate::core::noise::theory::{Component, TheoryCurve};
use crate::core::simulate::envelope::Envelope;

/// The Gauss–Markov term's and the sine's colours (the five terms have [`super::term_color`]).
pub const EXTRA_COLORS: [Rgb; 2] = [Rgb(140, 86, 75), Rgb(227, 119, 194)];

/// A component's colour.
pub fn component_color(c: Component) -> Rgb {
    match c {
        Component::Term(t) => super::term_color(t),
        Component::GaussMarkov => EXTRA_COLORS[0],
        Component::Sine => EXTRA_COLORS[1],
    }
}

fn log_points(x: &[f64], y: &[f64]) -> Vec<[f64; 2]> {
    x.iter()
        .zip(y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0 && a.is_finite() && b.is_finite())
        .map(|(a, b)| [a.log10(), b.log10()])
        .collect()
}

/// One run's estimate at each τ: (τ, σ, lo, hi) of its 68 % interval.
pub type RunPoint = (f64, f64, Option<f64>, Option<f64>);

/// The colour of a real log drawn over the theory (tab:cyan, apart from the terms' colours).
pub const LOG_COLOR: Rgb = Rgb(23, 190, 207);

/// The theory figure; `envelope` adds the simulated bands, `run` one run's estimate with its 68 %
/// intervals over them, `log` a real log's curve (its legend label, its points) with its
/// intervals. The view frames the sum, the bands and the log: components far below them are
/// cut.
pub fn theory_figure(
    curve: &TheoryCurve,
    envelope: Option<&Envelope>,
    run: Option<&[RunPoint]>,
    log: Option<(&str, &[RunPoint])>,
) -> Figure {
    let mut items = vec![];
    let mut ys: Vec<f64> = vec![];
    if let Some(e) = envelope {
        let band = |lo: &[f64], hi: &[f64]| -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
            let mut x = vec![];
            let (mut l, mut h) = (vec![], vec![]);
            for j in 0..e.taus.len() {
                if e.taus[j] > 0.0 && lo[j] > 0.0 && hi[j] > 0.0 {
                    x.push(e.taus[j].log10());
                    l.push(lo[j].log10());
                    h.push(hi[j].log10());
                }
            }
            (x.len() >= 2).then_some((x, l, h))
        };
        for (lo, hi, opacity, label) in [
            (&e.p05, &e.p95, 0.15, "5–95 % of runs"),
            (&e.p16, &e.p84, 0.3, "16–84 % of runs"),
        ] {
            if let Some((x, lo, hi)) = band(lo, hi) {
                ys.extend(lo.iter().chain(&hi));
                items.push(Item::new(
                    Some(label),
                    REFERENCE_COLOR,
                    Shape::Band { x, lo, hi, opacity },
                ));
            }
        }
        let med = log_points(&e.taus, &e.p50);
        if med.len() >= 2 {
            items.push(Item::new(
                Some("median of runs"),
                REFERENCE_COLOR,
                Shape::Line {
                    points: med,
                    width: 1.5,
                    dashed: false,
                },
            ));
        }
    }
    for c in &curve.terms {
        let points = log_points(&curve.taus, &c.adev);
        if points.len() < 2 {
            continue;
        }
        let label = match c.component {
            Component::Term(t) => format!("{} (slope {})", c.name, t.slope_text()),
            _ => c.name.clone(),
        };
        items.push(Item::new(
            Some(&label),
            component_color(c.component),
            Shape::Line {
                points,
                width: 1.5,
                dashed: true,
            },
        ));
    }
    let total = log_points(&curve.taus, &curve.theory);
    ys.extend(total.iter().map(|p| p[1]));
    if total.len() >= 2 {
        items.push(Item::new(
            Some("theory (sum)"),
            FOREGROUND,
            Shape::Line {
                points: total,
                width: 2.5,
                dashed: false,
            },
        ));
    }
    let runs = run
        .map(|r| ("one simulated log, 68 % intervals", r, FOREGROUND))
        .into_iter()
        .chain(log.map(|(name, r)| (name, r, LOG_COLOR)));
    for (label, r, color) in runs {
        for &(t, _, lo, hi) in r {
            if let (Some(lo), Some(hi)) = (lo, hi)
                && t > 0.0
                && lo > 0.0
                && hi > lo
            {
                items.push(Item::new(
                    Some(label),
                    color,
                    Shape::Line {
                        points: vec![[t.log10(), lo.log10()], [t.log10(), hi.log10()]],
                        width: 1.0,
                        dashed: false,
                    },
                ));
            }
        }
        let pts: Vec<[f64; 2]> = r
            .iter()
            .filter(|(t, v, _, _)| *t > 0.0 && *v > 0.0)
            .map(|(t, v, _, _)| [t.log10(), v.log10()])
            .collect();
        ys.extend(pts.iter().map(|p| p[1]));
        items.push(Item::new(
            Some(label),
            color,
            Shape::Markers {
                points: pts,
                marker: Marker::Circle,
                radius: 3.0,
            },
        ));
    }
    let xs: Vec<f64> = curve
        .taus
        .iter()
        .filter(|t| **t > 0.0)
        .map(|t| t.log10())
        .collect();
    let x = linear_range(xs, 0.0);
    let y = if ys.is_empty() {
        [-1.0, 0.0]
    } else {
        linear_range(ys, 0.0)
    };
    let view = ([x[0] - 0.1, x[1] + 0.1], [y[0] - 0.6, y[1] + 0.5]);
    // the dominant term's name just above the sum, over the middle of its region (inside the
    // data's bounds, which the window's plot fits)
    for r in &curve.regions {
        let (a, b) = (r.tau_from_s.log10(), r.tau_to_s.log10());
        if b - a < 0.15 {
            continue;
        }
        let mid = (a + b) / 2.0;
        let Some(j) = (0..curve.taus.len())
            .filter(|&j| curve.taus[j] > 0.0 && curve.theory[j] > 0.0)
            .min_by(|&i, &j| {
                (curve.taus[i].log10() - mid)
                    .abs()
                    .total_cmp(&(curve.taus[j].log10() - mid).abs())
            })
        else {
            continue;
        };
        let col = curve
            .terms
            .iter()
            .find(|c| c.name == r.name)
            .map_or(FOREGROUND, |c| component_color(c.component));
        items.push(Item::new(
            None,
            col,
            Shape::Text {
                at: [mid - 0.05, curve.theory[j].log10() + 0.08],
                text: r.name.clone(),
            },
        ));
    }
    let mut fig = Figure {
        name: "theory".into(),
        title: "Theoretical Allan deviation of the terms set".into(),
        x: Axis {
            label: "τ [s]".into(),
            scale: Scale::Log10,
        },
        y: Axis {
            label: format!("σ(τ) [{}]", curve.unit),
            scale: Scale::Log10,
        },
        view,
        items,
        legend_corner: Corner::RightTop,
        equal_aspect: false,
    };
    fig.place_legend();
    fig
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::noise::theory::{TheorySpec, theory};

    /// The figure frames the sum, names each wide region inside the view, and gives each term its
    /// slope in the legend.
    #[test]
    fn the_figure_frames_the_sum_and_names_its_regions() {
        let spec = TheorySpec::of_sim(&crate::core::simulate::sample_spec());
        let c = theory(&spec, "deg/s").unwrap();
        let f = theory_figure(&c, None, None, None);
        let texts: Vec<(&[f64; 2], &String)> = f
            .items
            .iter()
            .filter_map(|i| match &i.shape {
                Shape::Text { at, text } => Some((at, text)),
                _ => None,
            })
            .collect();
        assert!(!texts.is_empty());
        for (at, t) in &texts {
            assert!(
                at[0] >= f.view.0[0]
                    && at[0] <= f.view.0[1]
                    && at[1] >= f.view.1[0]
                    && at[1] <= f.view.1[1],
                "{t} at {at:?} outside {:?}",
                f.view
            );
        }
        for p in c.theory.iter() {
            assert!(p.log10() > f.view.1[0] && p.log10() < f.view.1[1]);
        }
        let labels: Vec<String> = f.items.iter().filter_map(|i| i.label.clone()).collect();
        assert!(labels.contains(&"N (slope −1/2)".to_string()), "{labels:?}");
        assert!(labels.contains(&"R (slope +1)".to_string()), "{labels:?}");
    }
}
