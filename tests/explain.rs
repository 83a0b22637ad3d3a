#![allow(clippy::unwrap_used)]
//! The guided reading (issue 16, item 5) against what it reads: on a simulated log of N + B + K,
//! the regions are the fit's own, each read-off note carries the report's value and read-off τ,
//! the few-clusters mark starts where samples/m first falls under 10 (counted here directly),
//! the cursor's explanation names the dominant term, `gyrolab allan --explain` prints core's
//! text, and the figure's marks stay inside the view. On the real ADIS16405 log: the floor at the
//! end of the range is called an upper bound, and its last octave is marked.

use gyrolab::core::figure::model::Shape;
use gyrolab::core::noise::AllanSettings;
use gyrolab::core::noise::allan_report;
use gyrolab::core::noise::explain::{FEW_CLUSTERS, explain_at, reading, reading_text};
use gyrolab::core::simulate::SimSpec;
use gyrolab::core::units::Terms;
use gyrolab::core::units::{Term, Unit};

mod common;

fn spec() -> SimSpec {
    SimSpec {
        rate_hz: 20.0,
        duration_s: 7200.0,
        units: Unit::DegPerS,
        terms: Terms::default()
            .with(Term::N, 5e-3)
            .with(Term::B, 1e-3)
            .with(Term::K, 2e-4),
        seed: 11,
        ..Default::default()
    }
}

#[test]
fn the_reading_says_what_the_report_found() {
    let series = common::series_of(&spec());
    let rep = allan_report(&series, &AllanSettings::default()).unwrap();
    let r = reading(&rep);
    // regions: the fit's dominance ranges, in τ order
    let fit = rep.noise.fit.as_ref().unwrap();
    assert!(!r.regions.is_empty());
    for reg in &r.regions {
        assert_eq!(
            fit.get(reg.term).unwrap().tau_range_s,
            Some((reg.tau_from_s, reg.tau_to_s))
        );
    }
    assert!(
        r.regions
            .windows(2)
            .all(|w| w[0].tau_from_s <= w[1].tau_from_s)
    );
    let names: Vec<Term> = r.regions.iter().map(|g| g.term).collect();
    assert!(
        names.contains(&Term::N) && names.contains(&Term::K),
        "{names:?}"
    );
    // read-offs: N at 1 s on its line, B at the minimum
    for note in &r.readoffs {
        let e = rep.noise.slopes.terms.get(note.term).unwrap();
        let v = e.value.unwrap();
        assert!(note.text.starts_with(&format!(
            "{} = {}",
            note.term.name(),
            gyrolab::core::units::sig(v, 3)
        )));
        match note.term {
            Term::B => {
                assert_eq!(Some(note.tau_s), rep.noise.slopes.tau_at_min_s);
                assert_eq!(Some(note.adev), rep.noise.slopes.sigma_min);
            }
            t => {
                assert_eq!(note.tau_s, e.read_tau_s);
                assert!((note.adev - t.adev_line(v, e.read_tau_s)).abs() < 1e-15);
            }
        }
    }
    // few clusters from the first point with samples/m < 10
    let n = series.samples.len();
    let first = rep
        .allan
        .points
        .iter()
        .find(|p| n / p.m < FEW_CLUSTERS)
        .unwrap();
    let f = r.few_clusters.as_ref().unwrap();
    assert_eq!(f.tau_from_s, first.tau);
    assert!(f.text.contains(&format!("({} at τ", n / first.m)));
    // the cursor: at τ ≈ 0.1 s N dominates; at the last point the few-clusters warning
    let at = explain_at(&r, &rep.allan.points, n, 0.1).unwrap();
    assert!(
        at.contains("N dominates here") && at.contains("Angle random walk"),
        "{at}"
    );
    let last = rep.allan.points.last().unwrap().tau;
    let end = explain_at(&r, &rep.allan.points, n, last).unwrap();
    assert!(end.contains("Few clusters here"), "{end}");
    assert!(explain_at(&r, &[], n, 1.0).is_none());
    // the CLI prints the same text after its tables
    let dir = std::env::temp_dir().join(format!("gyrolab-explain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("log.csv");
    let mut text = String::from("rate\n");
    for v in &series.samples {
        text.push_str(&format!("{v:e}\n"));
    }
    std::fs::write(&csv, text).unwrap();
    let png = dir.join("explain.png");
    let out = common::bin()
        .args([
            "allan",
            csv.to_str().unwrap(),
            "--rate",
            "20",
            "--explain",
            "--plot",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    let from_file = allan_report(
        &gyrolab::core::log::load(
            &csv,
            &gyrolab::core::log::LoadOptions {
                rate_hz: Some(20.0),
                ..Default::default()
            },
        )
        .unwrap(),
        &AllanSettings::default(),
    )
    .unwrap();
    assert!(
        stdout.ends_with(&reading_text(&reading(&from_file))),
        "{stdout}"
    );
    assert!(png.exists());
    let _ = std::fs::remove_dir_all(&dir);
    // the figure: one band per region and the few-clusters band, every label inside the view
    let mut fig = gyrolab::core::figure::allan::allan_figure(
        &rep.allan.points,
        "deg/s",
        &rep.noise,
        Default::default(),
        None,
    )
    .figure("allan", "t");
    let before = fig.items.len();
    gyrolab::core::figure::allan::overlay_reading(&mut fig, &r);
    let bands = fig
        .items
        .iter()
        .filter(|i| matches!(i.shape, Shape::Band { .. }) && i.label.is_none())
        .count();
    assert!(bands > r.regions.len());
    assert!(fig.items.len() > before + r.regions.len() + r.readoffs.len());
    let ([x0, x1], [y0, y1]) = fig.view;
    for i in &fig.items {
        if let Shape::Text { at, text } = &i.shape {
            assert!(
                at[0] >= x0 && at[0] <= x1 && at[1] >= y0 && at[1] <= y1,
                "{text} at {at:?}"
            );
        }
    }
}

#[test]
fn the_real_floor_at_the_end_is_called_an_upper_bound() {
    let Some(p) = common::shared("eval-data/real/adis16405_imu1.csv.gz") else {
        return;
    };
    let series = gyrolab::core::log::load(
        &p,
        &gyrolab::core::log::LoadOptions {
            column: Some(gyrolab::core::log::ColumnSel::Name("gyro_x_dps".into())),
            ..Default::default()
        },
    )
    .unwrap();
    let rep = allan_report(&series, &AllanSettings::default()).unwrap();
    let r = reading(&rep);
    let text = reading_text(&r);
    eprintln!("{text}");
    let b = r.readoffs.iter().find(|n| n.term == Term::B).unwrap();
    assert!(b.text.contains("upper bound"), "{}", b.text);
    let f = r.few_clusters.unwrap();
    assert!(
        f.tau_from_s <= b.tau_s,
        "the minimum lies among the few-clusters octaves"
    );
}
