//! `gyrolab batch` on a generated lot of 24 simulated 1 h logs: one unit 1.5 × noisier, one file
//! truncated. The noisy unit is the lot's outlier and fails a spec set between the two; the
//! truncated file is an error row; every other unit is analysed; `--jsonl` lines parse one by
//! one; the CSV summary has a row per file × axis.
#![allow(clippy::unwrap_used)]
mod common;
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::Unit;
use gyrolab::core::units::{Term, Terms};
use std::io::Write;
use std::path::PathBuf;

const N: f64 = 0.005; // deg/√s = 0.3 deg/√h
const RATE: f64 = 20.0;

/// A gyro log's text: a time column and the rate at [`RATE`].
fn csv_text(y: &[f64]) -> String {
    let mut text = String::from("t_s,gyro_x_dps\n");
    for (i, v) in y.iter().enumerate() {
        text.push_str(&format!("{},{v}\n", i as f64 / RATE));
    }
    text
}

fn lot() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gyrolab-lot-{}", std::process::id()));
    if dir.join("unit_23.csv.gz").is_file() {
        return dir;
    }
    std::fs::create_dir_all(&dir).unwrap();
    for u in 0..24u64 {
        let n = if u == 7 { 1.5 * N } else { N };
        let y = simulate(&SimSpec {
            rate_hz: RATE,
            duration_s: 3600.0,
            units: Unit::DegPerS,
            terms: Terms::default()
                .with(Term::Q, 0.0)
                .with(Term::N, n)
                .with(Term::B, 0.0005)
                .with(Term::K, 0.0)
                .with(Term::R, 0.0),
            seed: 900 + u,
            ..Default::default()
        })
        .unwrap()
        .samples;
        let text = csv_text(&y);
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        gz.write_all(text.as_bytes()).unwrap();
        let mut bytes = gz.finish().unwrap();
        if u == 12 {
            // cut in the middle: the gzip stream ends early
            bytes.truncate(bytes.len() / 2);
        }
        std::fs::write(dir.join(format!("unit_{u:02}.csv.gz")), bytes).unwrap();
    }
    dir
}

/// A folder beside the lot's (`ext` its extension) holding the lot's spec: an ARW max between
/// the good units (0.3 deg/√h) and the noisy one (0.45).
fn side_with_spec(dir: &std::path::Path, ext: &str) -> (PathBuf, PathBuf) {
    let side = dir.with_extension(ext);
    std::fs::create_dir_all(&side).unwrap();
    let spec = side.join("spec.toml");
    std::fs::write(
        &spec,
        "part = \"lot\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0.36\n",
    )
    .unwrap();
    (side, spec)
}

#[test]
fn a_lot_with_an_outlier_and_a_broken_file() {
    let dir = lot();
    let (side, spec) = side_with_spec(&dir, "out");
    let csv = side.join("summary.csv");
    let r = common::bin()
        .arg("batch")
        .arg(&dir)
        .args(["--threads", "2", "--spec"])
        .arg(&spec)
        .arg("--out")
        .arg(&csv)
        .arg("--report")
        .arg(side.join("lot.html"))
        .arg("--json")
        .output()
        .unwrap();
    // a unit fails: exit 1 (a failure outranks the error row)
    assert_eq!(
        r.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["files"], 24);
    assert_eq!(j["errors"], 1);
    assert_eq!(j["verdict"], "fail");
    let res = j["results"].as_array().unwrap();
    for (i, f) in res.iter().enumerate() {
        let name = f["path"].as_str().unwrap();
        assert!(
            name.ends_with(&format!("unit_{i:02}.csv.gz")),
            "in input order"
        );
        match i {
            12 => assert!(f["error"].as_str().unwrap().len() > 5, "{f}"),
            7 => assert_eq!(f["verdict"], "fail", "{f}"),
            _ => {
                assert!(f.get("error").is_none(), "{f}");
                assert_eq!(f["verdict"], "pass", "{name}: {f}");
                let n = f["axes"][0]["n"]["value"].as_f64().unwrap();
                assert!((n / N - 1.0).abs() < 0.05, "{name}: N {n}");
            }
        }
    }
    let stats = j["stats"].as_array().unwrap();
    let n_stat = stats.iter().find(|s| s["term"] == "N").unwrap();
    assert_eq!(n_stat["count"], 23);
    let out: Vec<&str> = n_stat["outliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    // the noisy unit is flagged; the rule's 3 robust σ of a lot whose N read-offs scatter by
    // about 1 % may flag one more (seed 903's read-off is 2.6 % above the median)
    eprintln!("N outliers: {out:?}");
    assert!(out.iter().any(|o| o.ends_with("unit_07.csv.gz")), "{out:?}");
    assert!(out.len() <= 2, "{out:?}");
    assert!(
        n_stat["worst"]
            .as_str()
            .unwrap()
            .ends_with("unit_07.csv.gz")
    );
    // the report: the lot's verdict, the outlier row marked, the error row, self-contained
    let page = std::fs::read_to_string(side.join("lot.html")).unwrap();
    for want in [
        "Lot of 24 files",
        "23 analysed, 1 error row(s)",
        "FAIL",
        "unit_07.csv.gz",
        "error: ",
        "gyrolab 0.",
    ] {
        assert!(page.contains(want), "{want}");
    }
    assert!(!page.contains("<script") && !page.contains("<link"));
    // its figures inline: the axis's curves and the ARW strip, each with its own clip path
    assert_eq!(page.matches("<svg").count(), 2);
    assert!(page.contains("clipPath id=\"plot0\"") && page.contains("url(#plot1)"));
    // the CSV: a header, 23 axis rows and one error row
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 25);
    // every row, the error row too, has the header's columns; each axis row its kept duration
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let kept = header.iter().position(|h| *h == "kept_s").unwrap();
    for l in text.lines().skip(1) {
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{l}");
        if !l.contains("unit_12") {
            assert!(cells[kept].parse::<f64>().unwrap() > 0.0, "{l}");
        }
    }
    assert!(
        text.lines()
            .any(|l| l.contains("unit_12") && l.trim_end().len() > 40)
    );
    // --jsonl: one object per file as it finishes, then the summary; same results with 1 worker
    let r = common::bin()
        .arg("batch")
        .arg(&dir)
        .args(["--threads", "1", "--jsonl"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2), "an error row, no spec");
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&r.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 25);
    assert!(lines[24].get("summary").is_some());
    for l in &lines[..24] {
        let i = res.iter().position(|f| f["path"] == l["path"]).unwrap();
        // the analysis of a file does not depend on the worker count (verdicts aside: no spec)
        assert_eq!(l["axes"][0]["n"], res[i]["axes"][0]["n"]);
    }
    // a missing directory or no logs: a clear error
    let r = common::bin()
        .arg("batch")
        .arg(dir.join("nope"))
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
}

/// The lot's strip plot and curves, from the library: every analysed unit is a dot with its
/// interval, the noisy unit alone is marked failing, the limit is the spec's, and the curves'
/// figure draws the failing unit in red on top.
#[test]
fn the_lot_figures_mark_the_failing_unit() {
    use gyrolab::core::figure::lot::{lot_curves, lot_strip};
    use gyrolab::core::figure::model::Shape;
    use gyrolab::core::log::{ChannelSel, LoadOptions};
    use gyrolab::core::session::lot::{self as batch, lot_stats, lot_terms};
    let dir = lot();
    let files = batch::expand(&[dir]).unwrap();
    let spec = gyrolab::core::noise::spec::Spec::parse(
        "part = \"lot\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0.36\ntyp = 0.3\n",
    )
    .unwrap();
    let opts = LoadOptions::default();
    let results = batch::run_batch(
        &files,
        &opts,
        &ChannelSel::All,
        Some(&spec),
        Default::default(),
        2,
        |_| {},
    );
    let stats = lot_stats(&results);
    let terms = lot_terms(&results, &stats);
    assert_eq!(terms.len(), 1, "one spec line (typ and max share it)");
    let t = &terms[0];
    assert_eq!(t.name, "angle_random_walk");
    assert_eq!(t.limit, Some(0.36));
    assert_eq!(t.typ, Some(0.3));
    assert_eq!(
        t.points.len(),
        23,
        "one dot per analysed unit, none for the cut file"
    );
    let failing: Vec<usize> = t
        .points
        .iter()
        .filter(|p| p.fails)
        .map(|p| p.file)
        .collect();
    assert_eq!(failing, vec![7]);
    assert!(t.points.iter().find(|p| p.file == 7).unwrap().outlier);
    // a good unit's value is 0.3 deg/√h within a few %, with an interval around it
    let p0 = &t.points[0];
    assert!((p0.value / 0.3 - 1.0).abs() < 0.05, "{}", p0.value);
    assert!(p0.lo.unwrap() < p0.value && p0.value < p0.hi.unwrap());
    let fig = lot_strip(t);
    let legend: Vec<String> = fig.legend().into_iter().map(|e| e.label).collect();
    assert!(legend.iter().any(|l| l == "fails the spec"), "{legend:?}");
    assert!(
        legend.iter().any(|l| l.starts_with("datasheet max 0.36")),
        "{legend:?}"
    );
    // the view frames every dot and the limit
    assert!(
        fig.view.1[0] < 0.28 && fig.view.1[1] > 0.45,
        "{:?}",
        fig.view
    );
    let curves = lot_curves(&results, &t.axes[0], Some(&spec)).unwrap();
    let last_unit = curves
        .items
        .iter()
        .rposition(|i| matches!(i.shape, Shape::Line { dashed: false, .. }))
        .unwrap();
    assert_eq!(
        curves.items[last_unit].label.as_deref(),
        Some("fails: unit_07.csv.gz")
    );
    assert!(
        curves
            .items
            .iter()
            .any(|i| i.label.as_deref() == Some("lot datasheet"))
    );
    // 23 curves: more than a legend holds, so the passing units share one entry
    let entries = curves.legend();
    assert!(entries.len() <= 4, "{entries:?}");
}

/// The window's Cancel reaches a lot: with the token set before it starts, no file is
/// analysed and each comes back as "cancelled"; a token never set changes nothing.
#[test]
fn a_cancelled_lot_analyses_no_file() {
    use gyrolab::core::cancel::Cancel;
    use gyrolab::core::log::{ChannelSel, LoadOptions};
    use gyrolab::core::session::lot::run_batch;
    let dir = std::env::temp_dir().join(format!("gyrolab-lot-cancel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = vec![];
    for u in 0..3u64 {
        let y = simulate(&SimSpec {
            rate_hz: RATE,
            duration_s: 600.0,
            units: Unit::DegPerS,
            terms: Terms::default().with(Term::N, N),
            seed: 40 + u,
            ..Default::default()
        })
        .unwrap()
        .samples;
        let text = csv_text(&y);
        let p = dir.join(format!("unit_{u}.csv"));
        std::fs::write(&p, text).unwrap();
        files.push(p);
    }
    let run = |cancel: Option<Cancel>| {
        let opts = LoadOptions {
            cancel,
            ..LoadOptions::default()
        };
        let mut seen = 0;
        let r = run_batch(
            &files,
            &opts,
            &ChannelSel::All,
            None,
            Default::default(),
            2,
            |_| seen += 1,
        );
        (r, seen)
    };
    let (plain, seen) = run(None);
    assert_eq!(seen, 3);
    assert!(
        plain
            .iter()
            .all(|r| r.error.is_none() && !r.axes.is_empty())
    );
    let (live, _) = run(Some(Cancel::new()));
    assert_eq!(live, plain, "a token never set changes no result");
    let stop = Cancel::new();
    stop.cancel();
    let (stopped, seen) = run(Some(stop));
    assert_eq!(seen, 0, "no file analysed after the token is set");
    assert_eq!(stopped.len(), 3);
    for (r, f) in stopped.iter().zip(&files) {
        assert_eq!(r.path, f.display().to_string());
        assert_eq!(r.error.as_deref(), Some("cancelled"));
        assert!(r.axes.is_empty());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The lot outlier rule on values drawn directly: a unit-to-unit spread of 10 % (CV) and each
/// unit's own estimation noise (2 %, as N on a 1 h log; its 68 % interval given). Per statistic, a clean lot of 5,
/// 6, 10, 24 or 50 units gets any flag in at most 6 % of 10⁴ lots (the rule is calibrated at
/// 5 %); in lots of 6, a unit at 2× the lot's median is flagged in at least 90 % of lots. The
/// old rule (median ± 3·1.4826·MAD) flagged 21 % of clean lots of 6; `examples/lot_outliers.rs`
/// prints the whole table, with 1.5×.
#[test]
fn lot_outliers_hold_their_false_alarm_rate_from_5_to_50_units() {
    use gyrolab::core::session::lot::{UnitValue, outliers};
    let mut rng = gyrolab::core::simulate::Rng::new(7);
    let mut lot = |n: usize, bad: f64| -> Vec<UnitValue> {
        (0..n)
            .map(|i| {
                let f = if i == 0 { bad } else { 1.0 };
                let v = f * (0.1 * rng.normal() + 0.02 * rng.normal()).exp();
                UnitValue {
                    value: v,
                    lo: Some(v * (-0.02f64).exp()),
                    hi: Some(v * 0.02f64.exp()),
                }
            })
            .collect()
    };
    let lots = 10_000;
    for n in [5, 6, 10, 24, 50] {
        let flagged = (0..lots)
            .filter(|_| !outliers(&lot(n, 1.0)).is_empty())
            .count();
        let pct = 100.0 * flagged as f64 / lots as f64;
        eprintln!("{n} units: a clean lot flagged in {pct:.2} %");
        assert!(pct <= 6.0, "{n} units: {pct} %");
        // the rule is not idle: near its budget, not far below
        assert!(pct >= 3.0, "{n} units: {pct} %");
    }
    let caught = (0..lots)
        .filter(|_| outliers(&lot(6, 2.0)).contains(&0))
        .count();
    let pct = 100.0 * caught as f64 / lots as f64;
    eprintln!("a unit at 2× in a lot of 6: flagged in {pct:.1} %");
    assert!(pct >= 90.0, "{pct} %");
}

/// A lot split across two `--jsonl` runs and merged (`batch --merge A.jsonl B.jsonl`) gives
/// the summary line of one run over all its files, byte for byte — the statistics, outliers
/// and verdict recomputed from the rows — and the same rows; a run cut short (no summary
/// line) and a line that is not a row are refused, naming the file and the line.
#[test]
fn a_lot_split_in_two_runs_and_merged_is_the_lot_of_one_run() {
    let dir = lot();
    let (side, spec) = side_with_spec(&dir, "merge");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let run = |fs: &[PathBuf], extra: &[&str]| {
        let o = common::bin()
            .arg("batch")
            .args(fs)
            .arg("--spec")
            .arg(&spec)
            .args(extra)
            .output()
            .unwrap();
        (o.status.code(), String::from_utf8(o.stdout).unwrap())
    };
    let (code_all, all) = run(&files, &["--jsonl"]);
    let (_, a) = run(&files[..10], &["--jsonl"]);
    let (_, b) = run(&files[10..], &["--jsonl"]);
    let (pa, pb) = (side.join("a.jsonl"), side.join("b.jsonl"));
    std::fs::write(&pa, &a).unwrap();
    std::fs::write(&pb, &b).unwrap();
    let merged = common::bin()
        .args(["batch", "--merge", "--jsonl"])
        .arg(&pa)
        .arg(&pb)
        .output()
        .unwrap();
    assert_eq!(
        merged.status.code(),
        code_all,
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    let merged = String::from_utf8(merged.stdout).unwrap();
    let last = |t: &str| t.lines().last().unwrap().to_string();
    assert!(last(&all).contains("\"summary\""), "{all}");
    assert_eq!(last(&merged), last(&all));
    // the unit at 1.5× is the lot's outlier in both, and the lot fails
    assert!(
        last(&all).contains("unit_07") && code_all == Some(1),
        "{}",
        last(&all)
    );
    let rows = |t: &str| {
        let mut v: Vec<String> = t
            .lines()
            .filter(|l| !l.contains("\"summary\""))
            .map(String::from)
            .collect();
        v.sort();
        v
    };
    assert_eq!(rows(&merged), rows(&all));
    assert_eq!(rows(&all).len(), 24);
    // the statistics do not depend on the rows' order: B before A gives the same summary
    let swapped = common::bin()
        .args(["batch", "--merge", "--jsonl"])
        .arg(&pb)
        .arg(&pa)
        .output()
        .unwrap();
    assert_eq!(
        last(&String::from_utf8(swapped.stdout).unwrap()),
        last(&all)
    );
    // refusals: a cut run, a line that is not a row
    let cut = side.join("cut.jsonl");
    std::fs::write(&cut, a.lines().take(3).collect::<Vec<_>>().join("\n")).unwrap();
    let junk = side.join("junk.jsonl");
    std::fs::write(
        &junk,
        format!(
            "{}{{\"schema_version\":2,\"path\":7}}\n",
            a.lines().next().unwrap().to_string() + "\n"
        ),
    )
    .unwrap();
    for (f, want) in [
        (&cut, "no summary line"),
        (&junk, "line 2: not a batch row"),
    ] {
        let o = common::bin()
            .args(["batch", "--merge"])
            .arg(&pb)
            .arg(f)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(
            e.contains(want) && e.contains(f.file_name().unwrap().to_str().unwrap()),
            "{e}"
        );
        assert!(o.stdout.is_empty());
    }
    std::fs::remove_dir_all(&side).ok();
}
