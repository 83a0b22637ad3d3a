#![allow(clippy::unwrap_used)]
//! A corpus of broken logs, each with the exact behaviour expected of the command line: exit 2,
//! one line on stderr naming the file (and line where it applies), no `panicked`, nothing on
//! stdout — or, where a partial result is meaningful, success with the problem as a warning.
//! Also: every input the fuzzers crashed on, kept in tests/fuzz-regressions/.

mod common;
use common::npy;
use std::path::{Path, PathBuf};
use std::process::Command;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gyrolab-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_gyrolab"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The command fails cleanly with a message containing each of `expect`.
fn fails(file: &Path, extra: &[&str], expect: &[&str]) {
    let f = file.to_str().unwrap();
    let mut args = vec!["allan", f];
    args.extend_from_slice(extra);
    let (code, out, err) = run(&args);
    assert_eq!(code, Some(2), "{args:?}: {err}");
    assert!(out.is_empty(), "{args:?}: stdout not empty");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    let name = file.file_name().unwrap().to_str().unwrap();
    assert!(
        err.contains(name),
        "{args:?}: the message must name the file: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{args:?}: expected '{e}' in: {err}");
    }
}

/// The command succeeds and warns with each of `expect` (in the JSON's warnings).
fn warns(file: &Path, extra: &[&str], expect: &[&str]) -> serde_json::Value {
    let f = file.to_str().unwrap();
    let mut args = vec!["allan", f, "--json"];
    args.extend_from_slice(extra);
    let (code, out, err) = run(&args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let w = format!("{} {}", j["input"]["warnings"], j["allan"]["warnings"]);
    for e in expect {
        assert!(w.contains(e), "{args:?}: expected warning '{e}' in {w}");
    }
    j
}

fn numbers(n: usize) -> String {
    let mut rng = gyrolab::core::simulate::Rng::new(1);
    (0..n).map(|_| format!("{}\n", rng.normal())).collect()
}

fn timed(n: usize) -> String {
    let mut rng = gyrolab::core::simulate::Rng::new(2);
    let mut s = String::from("t,g\n");
    for i in 0..n {
        s.push_str(&format!("{},{}\n", i as f64 * 0.01, rng.normal()));
    }
    s
}

#[test]
fn empty_header_only_one_row() {
    fails(&write("empty.csv", b""), &["--rate", "1"], &["empty file"]);
    fails(
        &write("header.csv", b"t,gyro\n"),
        &[],
        &["header row but no data"],
    );
    fails(
        &write("one.csv", b"t,gyro\n0,1.5\n"),
        &[],
        &["at least 2 timestamps"],
    );
    fails(
        &write("one.txt", b"1.5\n"),
        &["--rate", "10"],
        &["too few samples"],
    );
}

#[test]
fn bad_cells_are_dropped_and_counted() {
    let mut s = timed(1000);
    s = s.replacen("0.5,", "0.5,abc\n0.505,", 1); // a text cell mid-file
    let lines: Vec<&str> = s.lines().collect();
    let mut t = lines[..300].join("\n");
    t.push_str("\n3.0,NaN\n3.01,inf\n3.02,\n");
    t.push_str(&lines[300..].join("\n"));
    t.push('\n');
    let j = warns(
        &write("cells.csv", t.as_bytes()),
        &[],
        &[
            "4 row(s) dropped",
            "line 52",
            "line 301",
            "line 302",
            "line 303",
        ],
    );
    assert!(j["input"]["samples"].as_u64().unwrap() >= 999);
}

#[test]
fn ragged_rows_and_wrong_delimiter() {
    let mut s = String::from("t,a,b\n");
    for i in 0..200 {
        if i % 50 == 7 {
            s.push_str(&format!("{},1\n", i as f64 * 0.1)); // missing column b
        } else {
            s.push_str(&format!("{},1,{}\n", i as f64 * 0.1, i % 3));
        }
    }
    warns(
        &write("ragged.csv", s.as_bytes()),
        &["--column", "b"],
        &["4 row(s) dropped", "column 2 missing"],
    );
    // '|' is no delimiter gyrolab knows: the whole line is one non-numeric cell
    fails(
        &write("pipes.csv", b"a|b\n1|2\n3|4\n"),
        &["--rate", "1"],
        &["no numeric data column"],
    );
}

#[test]
fn bom_crlf_latin1_header() {
    let body = timed(100).replace('\n', "\r\n");
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(body.as_bytes());
    warns(&write("bom.csv", &bom), &[], &[]);
    // the header's degree sign as a Latin-1 byte (0xB0), not UTF-8
    let mut bytes = b"t,gyro_\xb0/s".to_vec();
    bytes.extend_from_slice(timed(100).trim_start_matches("t,g").as_bytes());
    let j = warns(&write("latin1.csv", &bytes), &[], &[]);
    assert!(j["input"]["column"].as_str().unwrap().starts_with("gyro_"));
}

#[test]
fn binary_and_truncated_gzip() {
    fails(
        &write("garbage.csv", &[0u8, 159, 146, 150, 7, 0, 1]),
        &["--rate", "1"],
        &["binary"],
    );
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    std::io::Write::write_all(&mut gz, timed(5000).as_bytes()).unwrap();
    let bytes = gz.finish().unwrap();
    fails(
        &write("cut.csv.gz", &bytes[..bytes.len() * 2 / 3]),
        &[],
        &["gzip"],
    );
}

#[test]
fn npy_corruptions() {
    let mut rng = gyrolab::core::simulate::Rng::new(3);
    let vals: Vec<f64> = (0..1000).map(|_| rng.normal()).collect();
    let le: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
    let be: Vec<u8> = vals.iter().flat_map(|v| v.to_be_bytes()).collect();
    fails(
        &write("hdr.npy", b"\x93NUMPY\x01\x00\xff\x00{'descr"),
        &["--rate", "1"],
        &["not a valid .npy"],
    );
    fails(
        &write("i8.npy", &npy("<i8", "(1000,)", &le)),
        &["--rate", "1"],
        &["unsupported .npy dtype '<i8'"],
    );
    // a header that promises 10¹² values is checked against the file before any allocation
    fails(
        &write("huge.npy", &npy("<f8", "(1000000000000,)", &le)),
        &["--rate", "1"],
        &["truncated .npy"],
    );
    fails(
        &write("short.npy", &npy("<f8", "(2000,)", &le)),
        &["--rate", "1"],
        &["truncated .npy"],
    );
    let a = warns(
        &write("le.npy", &npy("<f8", "(1000,)", &le)),
        &["--rate", "1"],
        &[],
    );
    let b = warns(
        &write("be.npy", &npy(">f8", "(1000,)", &be)),
        &["--rate", "1"],
        &[],
    );
    assert_eq!(
        a["allan"]["points"], b["allan"]["points"],
        "big-endian data reads the same"
    );
}

#[test]
fn timestamps_backward_repeated_jumping() {
    let mut s = String::from("time,g\n");
    let mut rng = gyrolab::core::simulate::Rng::new(4);
    for i in 0..500 {
        let t = match i {
            100 => 0.99,                           // repeated (same as i = 99)
            200 => 1.5,                            // backward
            _ if i > 300 => i as f64 * 0.01 + 5.0, // a jump of 5 s (a clock reset forwards)
            _ => i as f64 * 0.01,
        };
        s.push_str(&format!("{t},{}\n", rng.normal()));
    }
    warns(
        &write("clock.csv", s.as_bytes()),
        &[],
        &[
            // the clock's jump is a time gap, never bridged; the steps after the repeated and
            // the backward stamps are caught up by the samples after them: not gaps
            "1 time gap(s) of 5.000000 s",
            "2 step(s) longer than 1.5 × the median step that the next samples catch up",
            "1 repeated",
            "1 backward",
            "kept in file order",
        ],
    );
}

#[test]
fn constant_short_and_huge_series() {
    let j = warns(
        &write("const.csv", "5\n".repeat(100).as_bytes()),
        &["--rate", "1"],
        &["constant"],
    );
    assert!(j["noise"]["fit"].is_null());
    fails(
        &write("few.txt", numbers(6).as_bytes()),
        &["--rate", "1"],
        &["too few samples"],
    );
    let big: String = (0..100)
        .map(|i| format!("{}\n", if i % 2 == 0 { 1e308 } else { -1e308 }))
        .collect();
    fails(
        &write("huge.txt", big.as_bytes()),
        &["--rate", "1"],
        &["overflow"],
    );
    // too short for the modelling branch: segments and ARMA orders
    let f = write("short_model.txt", numbers(60).as_bytes());
    let (code, _, err) = run(&[
        "analyze",
        f.to_str().unwrap(),
        "--rate",
        "1",
        "--segments",
        "40",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("run test") && err.contains("segments"),
        "{err}"
    );
    let (code, _, err) = run(&[
        "analyze",
        f.to_str().unwrap(),
        "--rate",
        "1",
        "--segments",
        "5",
        "--lags",
        "5",
        "--arma-max",
        "3,2",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("ARMA") && err.contains("too few"), "{err}");
    // more Ljung–Box lags than the residuals allow: the analysis runs and says so
    let f = write("lb_lags.txt", numbers(400).as_bytes());
    let (code, out, err) = run(&[
        "analyze",
        f.to_str().unwrap(),
        "--rate",
        "1",
        "--segments",
        "5",
        "--lags",
        "5",
        "--arma-max",
        "1,1",
        "--ljung-box-lags",
        "100000",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(j["diagnostics"]["ljung_box"].as_array().unwrap().is_empty());
    let w = j["warnings"].to_string();
    assert!(
        w.contains("Ljung–Box: 100000 lags asked, 0 computed"),
        "{w}"
    );
    let (code, _, err) = run(&[
        "analyze",
        f.to_str().unwrap(),
        "--rate",
        "1",
        "--ljung-box-lags=-3",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("ljung-box-lags"), "{err}");
}

/// Every member of the family, and noise terms taken from a Hadamard curve, on series too short
/// for them: curves with what fits, the noise section empty with the reason, never a panic; a
/// name without noise terms is refused.
#[test]
fn every_estimator_on_too_short_series() {
    for n in [8, 40] {
        let f = write(&format!("short_family_{n}.txt"), numbers(n).as_bytes());
        let j = warns(
            &f,
            &[
                "--rate",
                "1",
                "--estimator",
                "oadev,mdev,tdev,hdev,ohdev,mtie,tierms,totdev,mtotdev,ttotdev,htotdev,theo1,theoh",
                "--terms-from",
                "ohdev",
            ],
            &[],
        );
        assert_eq!(j["deviations"].as_array().unwrap().len(), 12);
        assert!(j["noise"]["fit"].is_null());
        let w = j["noise"]["warnings"].to_string();
        assert!(
            w.contains("terms from ohdev: the ohdev curve has fewer than five points"),
            "{w}"
        );
    }
    // refused before the file is read: the message names the option, not the file
    let f = write("short_family_tie.txt", numbers(100).as_bytes());
    let (code, out, err) = run(&["allan", f.to_str().unwrap(), "--terms-from", "tierms"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty() && !err.contains("panicked"));
    assert!(
        err.contains("--terms-from tierms") && err.contains("no noise-term relations"),
        "{err}"
    );
    // MTOTDEV is reported raw: no noise terms from it, and the reason
    let (code, out, err) = run(&["allan", f.to_str().unwrap(), "--terms-from", "mtotdev"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty() && err.contains("reported raw"), "{err}");
    // ThêoH's terms on a series too short for Thêo1 (m ≥ 10): the Allan part alone, no panic
    for n in [8usize, 15, 30] {
        let f = write(&format!("short_theoh_{n}.txt"), numbers(n).as_bytes());
        let (code, _, err) = run(&[
            "allan",
            f.to_str().unwrap(),
            "--rate",
            "1",
            "--estimator",
            "theoh,theo1,totdev",
            "--terms-from",
            "theoh",
            "--json",
        ]);
        assert!(!err.contains("panicked"), "{err}");
        assert!(code == Some(0) || code == Some(1), "n={n}: {code:?} {err}");
    }
}

/// The family alone (`--estimator ohdev`, no Allan curve) refuses what the Allan curve refuses,
/// with the same one-line errors, and on a series too short for its τ gives empty curves.
#[test]
fn the_family_alone_on_bad_series() {
    let short = write("alone_short.txt", numbers(5).as_bytes());
    fails(
        &short,
        &["--rate", "1", "--estimator", "ohdev"],
        &["too few samples"],
    );
    let huge = write("alone_huge.txt", b"1\n2\n1e300\n4\n5\n6\n7\n8\n9\n10\n");
    fails(
        &huge,
        &["--rate", "1", "--estimator", "mdev,mtie"],
        &["1e300"],
    );
    let j = warns(
        &write("alone_nine.txt", numbers(9).as_bytes()),
        &["--rate", "1", "--estimator", "hdev,mdev"],
        &["not asked for"],
    );
    assert!(j["allan"]["points"].as_array().unwrap().is_empty());
    assert_eq!(j["deviations"].as_array().unwrap().len(), 2);
}

#[test]
fn bad_rates_columns_and_paths() {
    let f = write("ok.txt", numbers(100).as_bytes());
    for r in ["0", "-5", "NaN"] {
        fails(&f, &[&format!("--rate={r}")], &["positive"]);
    }
    let c = write("cols.csv", timed(100).as_bytes());
    fails(&c, &["--column", "gyro_z"], &["'gyro_z' not found", "t, g"]);
    fails(&c, &["--column", "9"], &["index 9 does not exist"]);
    let d = dir().join("a_directory");
    std::fs::create_dir_all(&d).unwrap();
    fails(&d, &["--rate", "1"], &["directory"]);
    // a path through a regular file cannot be opened (root may read anything, so not chmod)
    let through = c.join("inside.csv");
    fails(&through, &["--rate", "1"], &["cannot read"]);
}

#[test]
fn input_files_are_never_modified() {
    let f = write("keep.csv", timed(500).as_bytes());
    let before = std::fs::read(&f).unwrap();
    let (code, _, _) = run(&[
        "analyze",
        f.to_str().unwrap(),
        "--segments",
        "5",
        "--lags",
        "5",
        "--arma-max",
        "1,1",
    ]);
    assert_eq!(code, Some(0));
    assert_eq!(std::fs::read(&f).unwrap(), before);
}

#[test]
fn fuzzer_findings_stay_fixed() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions");
    let mut count = 0;
    for target in ["csv_reader", "npy_reader", "analysis", "imu_readers"] {
        let Ok(entries) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            let ext = match target {
                "npy_reader" => "npy",
                // the reader is chosen by the file's first bytes (bag, MCAP or ULog magic)
                "imu_readers" => "bin",
                _ => "csv",
            };
            let copy = dir().join(format!("fuzz-{count}.{ext}"));
            std::fs::copy(&p, &copy).unwrap();
            let (code, _, err) = if target == "analysis" {
                // the analysis target reads raw f64s; a text log of the same values
                let bytes = std::fs::read(&p).unwrap();
                let text: String = bytes
                    .chunks_exact(8)
                    .map(|c| format!("{:e}\n", f64::from_le_bytes(c.try_into().unwrap())))
                    .collect();
                std::fs::write(&copy, text).unwrap();
                run(&[
                    "analyze",
                    copy.to_str().unwrap(),
                    "--rate",
                    "10",
                    "--segments",
                    "4",
                    "--lags",
                    "5",
                    "--arma-max",
                    "1,1",
                    // every figure too: a finding crashed the SVG writer's tick labels
                    "--figures",
                    dir()
                        .join(format!("fuzz-{count}-figures"))
                        .to_str()
                        .unwrap(),
                    "--figure-format",
                    "svg",
                ])
            } else {
                run(&["allan", copy.to_str().unwrap(), "--rate", "100"])
            };
            assert!(code == Some(0) || code == Some(2), "{}: {err}", p.display());
            assert!(!err.contains("panicked"), "{}: {err}", p.display());
            count += 1;
        }
    }
    eprintln!("{count} fuzzer finding(s) replayed");
    assert!(count >= 1, "the regression corpus is missing");
}

#[test]
fn a_file_larger_than_memory_is_refused_not_killed() {
    // a sparse .npy whose data (64 GB, all holes) exceeds any machine this runs on
    let p = dir().join("larger_than_memory.npy");
    {
        let rows: u64 = 8_000_000_000;
        let mut f = std::fs::File::create(&p).unwrap();
        std::io::Write::write_all(&mut f, &npy("<f8", &format!("({rows},)"), &[])).unwrap();
        let len = f.metadata().unwrap().len();
        f.set_len(len + rows * 8).unwrap();
    }
    let avail = gyrolab::core::log::available_memory();
    if avail.is_none_or(|a| a > 60_000_000_000) {
        eprintln!("note: more than 60 GB available (or unknown): refusal test skipped");
        let _ = std::fs::remove_file(&p);
        return;
    }
    fails(&p, &["--rate", "1"], &["memory is available"]);
    std::fs::remove_file(&p).unwrap();
}

#[test]
fn figure_outputs_to_bad_places_fail_cleanly() {
    let f = write("fig_ok.txt", numbers(400).as_bytes());
    let fs = f.to_str().unwrap();
    let one_line = |args: &[&str], expect: &[&str]| {
        let (code, _, err) = run(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        for e in expect {
            assert!(err.contains(e), "{args:?}: expected '{e}' in: {err}");
        }
    };
    // a --plot that is neither .png nor .svg, or in a directory that does not exist
    let pdf = dir().join("fig.pdf");
    one_line(
        &["allan", fs, "--rate", "1", "--plot", pdf.to_str().unwrap()],
        &["fig.pdf", ".png or .svg"],
    );
    assert!(!pdf.exists());
    let nowhere = dir().join("no/such/dir/fig.png");
    one_line(
        &[
            "allan",
            fs,
            "--rate",
            "1",
            "--plot",
            nowhere.to_str().unwrap(),
        ],
        &["fig.png"],
    );
    // --figures naming a regular file, and --figure-format without --figures or unknown
    one_line(
        &["analyze", fs, "--rate", "1", "--figures", fs],
        &["fig_ok.txt", "directory"],
    );
    let (code, _, err) = run(&["analyze", fs, "--rate", "1", "--figure-format", "svg"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--figures"), "{err}");
    let (code, _, err) = run(&[
        "analyze",
        fs,
        "--rate",
        "1",
        "--figures",
        "/tmp/x",
        "--figure-format",
        "jpg",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("png or svg"), "{err}");
    // a constant series has no band and no fit: its figure is still written, framed
    let c = write("fig_const.csv", "5\n".repeat(100).as_bytes());
    for ext in ["svg", "png"] {
        let out = dir().join(format!("fig_const.{ext}"));
        let (code, _, err) = run(&[
            "allan",
            c.to_str().unwrap(),
            "--rate",
            "1",
            "--plot",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{err}");
        assert!(std::fs::metadata(&out).unwrap().len() > 100);
    }
}

/// `batch --report` on a lot of broken, constant and too-short logs: error rows and empty
/// figures, never a panic; a report to a directory that does not exist is one clear line and
/// no file.
#[test]
fn batch_reports_on_broken_lots_fail_cleanly() {
    let lot = dir().join("broken_lot");
    std::fs::create_dir_all(&lot).unwrap();
    std::fs::write(lot.join("a_empty.csv"), b"t_s,gyro_x_dps\n").unwrap();
    std::fs::write(lot.join("b_const.csv"), "5\n".repeat(100).as_bytes()).unwrap();
    std::fs::write(lot.join("c_short.csv"), numbers(3).as_bytes()).unwrap();
    std::fs::write(lot.join("d_garbage.npy"), b"\x93NUMPY\x01\x00garbage").unwrap();
    let page = dir().join("broken_lot.html");
    let l = lot.to_str().unwrap();
    let (code, _, err) = run(&[
        "batch",
        l,
        "--rate",
        "1",
        "--report",
        page.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "error rows: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        html.contains("Lot of 4 files") && html.contains("error: "),
        "{html}"
    );
    assert!(html.ends_with("</html>\n"));
    let nowhere = dir().join("no/such/dir/lot.html");
    let (code, _, err) = run(&[
        "batch",
        l,
        "--rate",
        "1",
        "--report",
        nowhere.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("lot.html"), "{err}");
    assert!(!nowhere.exists());
}

/// A lot folder with files that are not logs: they are skipped with a one-line warning (named in
/// the JSON's `skipped`), the logs analysed; a folder with no log at all is an error naming what
/// was skipped.
#[test]
fn non_log_files_in_a_lot_folder_are_skipped_with_a_warning() {
    let lot = dir().join("mixed_lot");
    std::fs::create_dir_all(&lot).unwrap();
    std::fs::write(lot.join("unit.txt"), numbers(400).as_bytes()).unwrap();
    std::fs::write(lot.join("README.md"), b"# notes\n").unwrap();
    std::fs::write(lot.join("spec.toml"), b"part = 1\n").unwrap();
    let l = lot.to_str().unwrap();
    let (code, out, err) = run(&["batch", l, "--rate", "1", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("skipped 2 file(s)") && err.contains("README.md"),
        "{err}"
    );
    let j: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(j["files"], 1);
    assert_eq!(j["skipped"].as_array().unwrap().len(), 2);
    let empty = dir().join("no_logs_lot");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(empty.join("notes.md"), b"x").unwrap();
    let (code, _, err) = run(&["batch", empty.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("no log files") && err.contains("notes.md"),
        "{err}"
    );
}

/// `theory` and `envelope` refuse impossible terms, rates and lengths with one line on stderr
/// and nothing on stdout; values no closed form breaks on (1e300, tiny records) give finite
/// curves or a clean refusal, never a panic.
#[test]
fn theory_envelope_plan_and_exercise_refuse_bad_input() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["theory", "--rate", "0", "--duration", "10"],
            "sample rate",
        ),
        (
            &["theory", "--rate", "NaN", "--duration", "10"],
            "sample rate",
        ),
        (
            &["theory", "--rate", "10", "--duration", "0.1"],
            "at least two samples",
        ),
        (
            &["theory", "--k=-1e-3", "--rate", "10", "--duration", "10"],
            "--k must be ≥ 0",
        ),
        (
            &["theory", "--b", "inf", "--rate", "10", "--duration", "10"],
            "--b must be ≥ 0",
        ),
        (
            &["theory", "--q", "1e300", "--rate", "10", "--duration", "10"],
            "at most 1e100",
        ),
        (
            &["theory", "--n", "1", "--rate", "1e300", "--duration", "10"],
            "sample rate",
        ),
        (
            &[
                "theory",
                "--sine-amp",
                "1",
                "--sine-freq",
                "6",
                "--rate",
                "10",
                "--duration",
                "100",
            ],
            "below Nyquist",
        ),
        (
            &[
                "theory",
                "--gm-sigma",
                "1",
                "--gm-tau",
                "0",
                "--rate",
                "10",
                "--duration",
                "100",
            ],
            "correlation time",
        ),
        (
            &[
                "envelope",
                "--n",
                "0.01",
                "--rate",
                "10",
                "--duration",
                "100",
                "--runs",
                "1",
            ],
            "at least 2 runs",
        ),
        (
            &[
                "envelope",
                "--n",
                "0.01",
                "--rate",
                "10",
                "--duration",
                "0.5",
            ],
            "too few",
        ),
        (
            &["envelope", "--n=-0.01", "--rate", "10", "--duration", "100"],
            "envelope",
        ),
        (
            &[
                "envelope",
                "--n",
                "0.01",
                "--rate",
                "0",
                "--duration",
                "100",
            ],
            "envelope",
        ),
        (&["plan", "--rate", "10"], "no terms set"),
        (
            &["plan", "--rate", "10", "--term", "B", "--n", "1"],
            "B is 0",
        ),
        (&["plan", "--rate", "0", "--n", "1"], "sample rate"),
        (
            &["plan", "--rate", "10", "--n", "1", "--duration", "1e300"],
            "at most",
        ),
        (&["plan", "--rate", "10", "--n", "NaN"], "--n must be ≥ 0"),
        (
            &["plan", "--rate", "10", "--b", "1", "--within", "0"],
            "percentage",
        ),
        (
            &["plan", "--rate", "10", "--b", "1", "--within", "100"],
            "percentage",
        ),
        (
            &["plan", "--rate", "10", "--b", "1", "--within", "NaN"],
            "percentage",
        ),
        (
            &["exercise", "--out", "/nonexistent-gyrolab/x"],
            "every term is 0",
        ),
        (
            &[
                "exercise",
                "--out",
                "/nonexistent-gyrolab/x",
                "--n",
                "1",
                "--rate",
                "0",
            ],
            "rate",
        ),
        (
            &["exercise", "--out", "/nonexistent-gyrolab/x", "--n", "NaN"],
            "exercise",
        ),
        (
            &[
                "exercise",
                "--out",
                "/nonexistent-gyrolab/x",
                "--n",
                "1",
                "--duration=-5",
            ],
            "exercise",
        ),
        (
            &[
                "exercise",
                "--out",
                "/proc/gyrolab-cannot",
                "--n",
                "1",
                "--duration",
                "10",
            ],
            "/proc/gyrolab-cannot",
        ),
    ];
    for (args, expect) in cases {
        let (code, out, err) = run(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(
            out.is_empty() && !err.contains("panicked"),
            "{args:?}: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains(expect),
            "{args:?}: expected '{expect}' in {err}"
        );
    }
    let (code, out, err) = run(&[
        "theory",
        "--q",
        "1e100",
        "--r",
        "1e100",
        "--b",
        "1e-300",
        "--rate",
        "1e6",
        "--duration",
        "1e12",
        "--per-decade",
        "2",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!out.contains("NaN") && !out.contains("null,"), "{out}");
}

/// `kalibr --inflate` takes a finite factor ≥ 1: below 1, 0, negative, nan, inf or not a number
/// is refused in one line (exit 2), before the log is read, and `--out` is not written.
#[test]
fn kalibr_refuses_an_inflation_factor_below_one_or_not_a_number() {
    let out = dir().join("inflated.yaml");
    let o = out.to_str().unwrap();
    for bad in ["0.5", "0", "-3", "nan", "inf", "ten", ""] {
        let flag = format!("--inflate={bad}");
        let (code, stdout, err) = run(&["kalibr", &flag, "--out", o]);
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(stdout.is_empty(), "{bad}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            err.contains("inflation factor") || err.contains("--inflate"),
            "{bad}: {err}"
        );
        assert!(!out.exists(), "{bad}: a file was written");
    }
}

#[test]
fn exclusions_that_overlap_fall_outside_or_leave_too_little() {
    let f = write("ex.csv", timed(2000).as_bytes());
    // overlapping ranges are merged, with a warning; a range beyond the log is warned of
    let j = warns(
        &f,
        &["--exclude", "1:5,4:6,100:200"],
        &["overlap; excluded as one range 1:6", "beyond the log"],
    );
    let end = j["allan"]["segments"]["excluded"][0][1].as_f64().unwrap();
    assert!((end - 6.0).abs() < 1e-9, "{end}");
    // nothing left, or fewer samples than the shortest τ needs: an error naming the file
    fails(&f, &["--exclude", "0:20"], &["leave no sample"]);
    fails(&f, &["--exclude", "0.05:20"], &["too few samples"]);
    // not a range: refused by the flag's parser (clap's own message, exit 2)
    let (code, _, err) = run(&["allan", f.to_str().unwrap(), "--exclude", "5:1"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("empty or reversed"), "{err}");
    let (code, _, err) = run(&[
        "inspect",
        f.to_str().unwrap(),
        "--exclude-file",
        "/nonexistent",
    ]);
    assert_eq!(code, Some(2));
    assert!(err.contains("/nonexistent"), "{err}");
}

/// Issue 32: a spectrum asked for with a segment longer than every kept range is refused with a
/// segment that fits, naming the file; the analysis of a log cut into runs too short for the run
/// test's segments says which stage and why.
#[test]
fn a_spectrum_segment_longer_than_every_kept_range_is_refused_with_one_that_fits() {
    let f = write("psd_gaps.csv", timed(2000).as_bytes());
    let path = f.to_str().unwrap();
    let (code, out, err) = run(&["psd", path, "--exclude", "6:7,13:14", "--segment", "1024"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty() && !err.contains("panicked"), "{err}");
    assert!(
        err.contains("psd_gaps.csv") && err.contains("--segment 512"),
        "{err}"
    );
    // the segment that fits works
    let (code, out, err) = run(&["psd", path, "--exclude", "6:7,13:14", "--segment", "512"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("3 averages in 3 kept ranges"), "{out}");
}

/// `gyrolab dynamic` on bad input: a window longer than the log, a window under 8 samples, a
/// step of zero or longer than the log, a log of one row, a non-numeric window — each a one-line
/// error naming the file (or clap's), exit 2, never a panic.
#[test]
fn dynamic_refuses_bad_windows_steps_and_logs() {
    let f = write("dyn.csv", timed(2000).as_bytes());
    let one = write("dyn_one.csv", b"t,g\n0,1\n");
    let path = f.to_str().unwrap();
    for (file, extra, expect) in [
        (path, vec!["--window", "100"], "longer than the log"),
        (path, vec!["--window", "0.02"], "at least 8"),
        (
            path,
            vec!["--window", "5", "--step", "0"],
            "step must be a positive",
        ),
        (
            path,
            vec!["--window", "5", "--step", "100"],
            "longer than the log",
        ),
        (one.to_str().unwrap(), vec![], "dyn_one.csv"),
    ] {
        let mut args = vec!["dynamic", file];
        args.extend(extra.iter());
        let (code, out, err) = run(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(
            out.is_empty() && !err.contains("panicked"),
            "{args:?}: {err}"
        );
        assert!(
            err.contains(expect),
            "{args:?}: expected '{expect}' in: {err}"
        );
    }
    let (code, _, err) = run(&["dynamic", path, "--window", "abc"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // --plot to a format it does not write (refused before anything is computed), or into a
    // directory that is not there (the write's error): nothing printed, nothing half-written
    for (plot, expect) in [
        ("heat.txt", "--plot writes .png or .svg"),
        ("/nonexistent/dir/h.svg", "nonexistent"),
    ] {
        let (code, out, err) = run(&["dynamic", path, "--window", "5", "--plot", plot]);
        assert_eq!(code, Some(2), "{plot}: {err}");
        assert!(
            out.is_empty() && err.contains(expect) && !err.contains("panicked"),
            "{plot}: {err}"
        );
    }
    // a warm-up window that cannot be: no warm-up, and no panic
    let (code, out, err) = run(&["dynamic", path, "--window", "5", "--warmup-window=-3"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("no warm-up found"), "{out}");
    // --exclude-warmup on a log too short to test and on one row: a warning, or the load's error
    let (code, out, err) = run(&["allan", path, "--exclude-warmup"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("--exclude-warmup: no warm-up found"), "{out}");
    let (code, _, err) = run(&["allan", one.to_str().unwrap(), "--exclude-warmup"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("dyn_one.csv") && !err.contains("panicked"),
        "{err}"
    );
}
