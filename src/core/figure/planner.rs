//! The record-length figure ([`crate::core::noise::planner`]): the half-width of each term's 68 %
//! interval (% of its value) against record length, log-log, each term in its colour; the
//! target as a horizontal line, the length each term needs as a marker on it, and the record
//! judged as a vertical line.

use super::model::{Axis, Figure, Item, Marker, Scale, Shape, linear_range};
use super::{Corner, FOREGROUND, REFERENCE_COLOR};
use crate::core::noise::planner::{Plan, Target, say_duration};

/// The widest half-width drawn (%): beyond it the term says nothing.
const TOP_PERCENT: f64 = 1000.0;

/// The figure of `plans` (one per term, all of one target), with `judged_s` the record length
/// drawn as a vertical line.
pub fn plan_figure(plans: &[Plan], judged_s: f64) -> Figure {
    let mut items = vec![];
    let (mut xs, mut ys) = (vec![], vec![]);
    // drawn to ten times the longest length asked about (the record, a proposal)
    let end = plans
        .iter()
        .filter_map(|p| p.duration_s)
        .chain([judged_s])
        .filter(|d| d.is_finite())
        .fold(0.0f64, f64::max)
        * 10.0;
    for p in plans {
        let points: Vec<[f64; 2]> = p
            .curve
            .iter()
            .filter_map(|&(d, w)| {
                let w = 100.0 * w?;
                (w > 0.0 && w <= TOP_PERCENT && d > 0.0 && d <= end).then(|| [d.log10(), w.log10()])
            })
            .collect();
        if points.len() < 2 {
            continue;
        }
        xs.extend(points.iter().map(|p| p[0]));
        ys.extend(points.iter().map(|p| p[1]));
        let color = super::term_color(p.term);
        items.push(Item::new(
            Some(p.term.name()),
            color,
            Shape::Line {
                points,
                width: 2.0,
                dashed: false,
            },
        ));
        if let (Some(d), Some(pr)) = (p.duration_s, p.proposed) {
            let at = [d.log10(), (100.0 * pr.half_width).max(1e-6).log10()];
            items.push(Item::new(
                None,
                color,
                Shape::Markers {
                    points: vec![at],
                    marker: Marker::Diamond,
                    radius: 5.0,
                },
            ));
            items.push(Item::new(
                None,
                color,
                Shape::Text {
                    at: [at[0] + 0.05, at[1] + 0.05],
                    text: format!("{}: {}", p.term.name(), say_duration(d)),
                },
            ));
        }
    }
    let target = plans.first().map(|p| match p.target {
        Target::Within(f) => 100.0 * f,
        Target::Resolved => 50.0,
    });
    let x = linear_range(xs.iter().copied(), 0.0);
    if let Some(t) = target {
        ys.push(t.log10());
        items.push(Item::new(
            Some(&format!(
                "target: {}",
                plans.first().map_or(String::new(), |p| p.target.describe())
            )),
            REFERENCE_COLOR,
            Shape::Line {
                points: vec![[x[0], t.log10()], [x[1], t.log10()]],
                width: 1.5,
                dashed: true,
            },
        ));
    }
    let y = linear_range(ys, 0.0);
    if judged_s > 0.0 && judged_s.is_finite() {
        let j = judged_s.log10();
        items.push(Item::new(
            Some(&format!("this record: {}", say_duration(judged_s))),
            FOREGROUND,
            Shape::Line {
                points: vec![[j, y[0]], [j, y[1]]],
                width: 1.0,
                dashed: true,
            },
        ));
    }
    let mut fig = Figure {
        name: "plan".into(),
        title: "How long to record: each term's 68 % interval against record length".into(),
        x: Axis {
            label: "record length [s]".into(),
            scale: Scale::Log10,
        },
        y: Axis {
            label: "68 % half-width [% of the term]".into(),
            scale: Scale::Log10,
        },
        view: ([x[0] - 0.1, x[1] + 0.1], [y[0] - 0.2, y[1] + 0.2]),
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
    use crate::core::noise::planner::plan;
    use crate::core::noise::theory::TheorySpec;
    use crate::core::units::{Term, Terms};

    /// Each term's curve falls with length, and its marker sits on the target line.
    #[test]
    fn the_markers_sit_on_the_target() {
        let spec = TheorySpec {
            terms: Terms::default()
                .with(Term::N, 3e-3)
                .with(Term::B, 1e-3)
                .with(Term::K, 1e-5),
            rate_hz: 10.0,
            duration_s: 3600.0,
            ..Default::default()
        };
        let plans: Vec<Plan> = [Term::N, Term::B, Term::K]
            .into_iter()
            .map(|t| plan(&spec, t, Target::Within(0.2)).unwrap())
            .collect();
        let f = plan_figure(&plans, 3600.0);
        let markers: Vec<[f64; 2]> = f
            .items
            .iter()
            .filter_map(|i| match &i.shape {
                Shape::Markers { points, .. } => Some(points[0]),
                _ => None,
            })
            .collect();
        assert_eq!(markers.len(), 3);
        for m in markers {
            assert!((m[1] - 20f64.log10()).abs() < 0.01, "{m:?}");
            assert!(f.view.0[0] <= m[0] && m[0] <= f.view.0[1]);
        }
    }
}
