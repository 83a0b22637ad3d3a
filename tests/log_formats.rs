#![allow(clippy::unwrap_used)]
//! Reading logs: CSV dialects, gzip, NumPy, quantities, time columns and their warnings.

mod common;
use common::npy;
use gyrolab::core::log::{self, ColumnSel, LoadError, LoadOptions, Quantity};
use std::io::Write;
use std::path::PathBuf;

fn tmp(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gyrolab-logs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn rate(r: f64) -> LoadOptions {
    LoadOptions {
        rate_hz: Some(r),
        ..Default::default()
    }
}

#[test]
fn delimiters_header_comments_bom_crlf() {
    let cases: [(&str, &[u8]); 5] = [
        (
            "comma.csv",
            b"# logger v1\nt,gx,gy\n0,1.5,9\n0.1,2.5,9\n0.2,3.5,9\n",
        ),
        ("semi.csv", b"t;gx;gy\n0;1.5;9\n0.1;2.5;9\n0.2;3.5;9\n"),
        (
            "tab.txt",
            b"t\tgx\tgy\r\n0\t1.5\t9\r\n0.1\t2.5\t9\r\n0.2\t3.5\t9\r\n",
        ),
        (
            "space.dat",
            b"  t    gx   gy\n 0   1.5  9\n 0.1  2.5  9\n  0.2 3.5 9\n",
        ),
        (
            "bom.csv",
            b"\xEF\xBB\xBFt,gx,gy\r\n0,1.5,9\r\n0.1,2.5,9\r\n0.2,3.5,9\r\n",
        ),
    ];
    for (name, bytes) in cases {
        let s = log::load(&tmp(name, bytes), &LoadOptions::default()).unwrap();
        assert_eq!(s.samples, vec![1.5, 2.5, 3.5], "{name}");
        assert_eq!(s.column, "gx", "{name}");
        assert!((s.rate_hz - 10.0).abs() < 1e-9, "{name}: {}", s.rate_hz);
    }
}

#[test]
fn no_header_needs_a_rate_and_takes_the_first_column() {
    let p = tmp("plain.txt", b"0.1\n0.2\n0.3\n");
    let e = log::load(&p, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("--rate"), "{e}");
    let s = log::load(&p, &rate(100.0)).unwrap();
    assert_eq!(s.samples, vec![0.1, 0.2, 0.3]);
    assert_eq!(s.rate_hz, 100.0);
}

#[test]
fn column_by_name_and_index_and_missing() {
    let p = tmp("cols.csv", b"time_ms,a,b\n0,1,10\n10,2,20\n20,3,30\n");
    let by_name = log::load(
        &p,
        &LoadOptions {
            column: Some(ColumnSel::Name("b".into())),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(by_name.samples, vec![10.0, 20.0, 30.0]);
    // time_ms is scaled to seconds: 10 ms steps = 100 Hz
    assert!((by_name.rate_hz - 100.0).abs() < 1e-9);
    let by_index = log::load(
        &p,
        &LoadOptions {
            column: Some(ColumnSel::Index(1)),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(by_index.samples, vec![1.0, 2.0, 3.0]);
    let e = log::load(
        &p,
        &LoadOptions {
            column: Some(ColumnSel::Name("gyro".into())),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("'gyro' not found") && e.to_string().contains("time_ms, a, b"),
        "{e}"
    );
    let e = log::load(
        &p,
        &LoadOptions {
            column: Some(ColumnSel::Index(7)),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("index 7 does not exist"), "{e}");
}

#[test]
fn time_column_gaps_repeats_and_backward_steps_are_warned() {
    let t = [
        0.0, 1.0, 2.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 10.0, 9.2, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0,
    ];
    let text: String = std::iter::once("t,g\n".to_string())
        .chain(t.iter().map(|t| format!("{t},1\n")))
        .collect();
    let p = tmp("gaps.csv", text.as_bytes());
    let s = log::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(s.samples.len(), t.len(), "nothing is dropped");
    assert_eq!(s.rate_hz, 1.0);
    let w = s.warnings.join("\n");
    // the two samples missing after t = 2 are a time gap: the runs say so
    let runs = s.runs();
    assert_eq!(runs.len(), 2, "{runs:?}");
    assert_eq!((runs[1].start, runs[1].at), (3, 5), "{runs:?}");
    let rep = s.segments.report(s.samples.len(), s.rate_hz);
    assert_eq!(rep.gaps, vec![[3.0, 5.0]]);
    // the backward stamp's next step is long, but the samples after it catch up: not a gap
    assert!(w.contains("1 step(s) longer than 1.5"), "{w}");
    assert!(w.contains("1 repeated"), "{w}");
    assert!(w.contains("1 backward"), "{w}");
}

#[test]
fn bad_cells_are_dropped_with_line_numbers_or_fail_past_ten_percent() {
    let mut text = String::from("t,g\n");
    for i in 0..100 {
        let cell = match i {
            10 => "nan".to_string(),
            20 => String::new(),
            30 => "oops".to_string(),
            _ => format!("{}", i as f64 * 0.5),
        };
        text.push_str(&format!("{},{cell}\n", i as f64 * 0.01));
    }
    let s = log::load(&tmp("bad.csv", text.as_bytes()), &LoadOptions::default()).unwrap();
    assert_eq!(s.samples.len(), 97);
    let w = s.warnings.join("\n");
    assert!(w.contains("3 row(s) dropped"), "{w}");
    assert!(
        w.contains("line 12") && w.contains("line 22") && w.contains("line 32"),
        "{w}"
    );
    // a column that is mostly text fails with the first bad line named
    let e = log::load(
        &tmp("text.csv", b"a,b\n1,x\n2,y\n3,z\n4,5\n"),
        &LoadOptions {
            column: Some(ColumnSel::Name("b".into())),
            rate_hz: Some(1.0),
            ..Default::default()
        },
    )
    .unwrap_err();
    match e {
        LoadError::Line { line, .. } => assert_eq!(line, 2),
        other => panic!("expected a line error, got {other}"),
    }
}

#[test]
fn gzip_and_truncated_gzip() {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    let mut text = String::from("t_s,rate\n");
    for i in 0..2000 {
        text.push_str(&format!("{},{}\n", i as f64 / 50.0, (i % 7) as f64));
    }
    gz.write_all(text.as_bytes()).unwrap();
    let bytes = gz.finish().unwrap();
    let s = log::load(&tmp("ok.csv.gz", &bytes), &LoadOptions::default()).unwrap();
    assert_eq!(s.samples.len(), 2000);
    assert!((s.rate_hz - 50.0).abs() < 1e-9);
    let e = log::load(
        &tmp("cut.csv.gz", &bytes[..bytes.len() / 2]),
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("gzip"), "{e}");
}

#[test]
fn npy_dtypes_orders_and_shapes() {
    let vals = [1.25f64, -2.5, 3.75];
    let le8: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
    let be8: Vec<u8> = vals.iter().flat_map(|v| v.to_be_bytes()).collect();
    let le4: Vec<u8> = vals
        .iter()
        .flat_map(|v| (*v as f32).to_le_bytes())
        .collect();
    let be4: Vec<u8> = vals
        .iter()
        .flat_map(|v| (*v as f32).to_be_bytes())
        .collect();
    for (name, d, bytes) in [
        ("le8.npy", "<f8", &le8),
        ("be8.npy", ">f8", &be8),
        ("le4.npy", "<f4", &le4),
        ("be4.npy", ">f4", &be4),
    ] {
        let s = log::load(&tmp(name, &npy(d, "(3,)", bytes)), &rate(1.0)).unwrap();
        assert_eq!(s.samples, vals.to_vec(), "{name}");
    }
    // 2-D, C order: rows of (a, b)
    let rows: Vec<u8> = [1.0f64, 10.0, 2.0, 20.0, 3.0, 30.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let p = tmp("two.npy", &npy("<f8", "(3, 2)", &rows));
    let s = log::load(
        &p,
        &LoadOptions {
            column: Some(ColumnSel::Index(1)),
            rate_hz: Some(1.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.samples, vec![10.0, 20.0, 30.0]);
    // header promises more than the file holds
    let e = log::load(&tmp("short.npy", &npy("<f8", "(1000,)", &le8)), &rate(1.0)).unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    let e = log::load(&tmp("int.npy", &npy("<i4", "(3,)", &le4)), &rate(1.0)).unwrap_err();
    assert!(
        e.to_string().contains("unsupported .npy dtype '<i4'"),
        "{e}"
    );
    let e = log::load(&tmp("junk.npy", b"\x93NUMPX garbage"), &rate(1.0)).unwrap_err();
    assert!(e.to_string().contains("not a valid .npy"), "{e}");
}

#[test]
fn quantities_become_rate() {
    // angle samples 0, 1, 3, 6 deg at 2 Hz → rates 2, 4, 6 deg/s
    let p = tmp("angle.txt", b"0\n1\n3\n6\n");
    let s = log::load(
        &p,
        &LoadOptions {
            rate_hz: Some(2.0),
            quantity: Quantity::Angle,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.samples, vec![2.0, 4.0, 6.0]);
    let s = log::load(
        &p,
        &LoadOptions {
            rate_hz: Some(2.0),
            quantity: Quantity::Increment,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.samples, vec![0.0, 2.0, 6.0, 12.0]);
}

#[test]
fn unreadable_inputs_are_named() {
    let dir = std::env::temp_dir();
    let e = log::load(&dir, &rate(1.0)).unwrap_err();
    assert!(e.to_string().contains("directory"), "{e}");
    let e = log::load(&dir.join("no-such-gyrolab-file.csv"), &rate(1.0)).unwrap_err();
    assert!(e.to_string().contains("no-such-gyrolab-file.csv"), "{e}");
    let e = log::load(&tmp("empty.csv", b""), &rate(1.0)).unwrap_err();
    assert!(e.to_string().contains("empty file"), "{e}");
    let e = log::load(&tmp("hdr.csv", b"t,g\n"), &rate(1.0)).unwrap_err();
    assert!(e.to_string().contains("header row but no data"), "{e}");
    let e = log::load(&tmp("bin.csv", b"\x00\x01\x02garbage\n"), &rate(1.0)).unwrap_err();
    assert!(e.to_string().contains("binary"), "{e}");
    let e = log::load(&tmp("ok.csv", b"1\n2\n"), &rate(0.0)).unwrap_err();
    assert!(e.to_string().contains("positive"), "{e}");
}

#[test]
fn a_column_name_that_contradicts_the_units_is_warned() {
    let p = tmp("rad.csv", b"t_s,gyro_x_rad_s\n0,0.1\n0.01,0.2\n0.02,0.3\n");
    use gyrolab::core::units::Unit;
    // no units given: the column name's, said so
    let s = log::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(s.units, Unit::RadPerS);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("units rad/s taken from the column name")),
        "{:?}",
        s.warnings
    );
    // units given that contradict the name: the user's, with a warning
    let s = log::load(
        &p,
        &LoadOptions {
            units: Some(Unit::DegPerS),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.units, Unit::DegPerS);
    assert!(
        s.warnings.iter().any(|w| w.contains("suggests rad/s")),
        "{:?}",
        s.warnings
    );
    // units given that agree: nothing to say
    let s = log::load(
        &p,
        &LoadOptions {
            units: Some(Unit::RadPerS),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // an accelerometer column in g, among others: each takes its own
    let p = tmp(
        "acc.csv",
        b"t_s,gyro_z_dps,acc_x_g,acc_y_mg,accel_z_m_s2\n0,1,1,1,1\n0.01,2,2,2,2\n0.02,3,3,3,3\n",
    );
    let s = log::load_channels(&p, &LoadOptions::default(), &log::ChannelSel::All).unwrap();
    let units: Vec<Unit> = s.iter().map(|s| s.units).collect();
    assert_eq!(units, [Unit::DegPerS, Unit::G, Unit::MilliG, Unit::MPerS2]);
}

/// Every axis of a text log read in one pass is what reading each column alone gives: its own
/// bad rows skipped (an empty cell, a word, a short row, a bad time stamp), its own unit, a
/// quoted row split by the csv crate, a comment line; gzip the same.
#[test]
fn the_axes_of_a_text_log_read_together_are_each_column_read_alone() {
    let mut text = String::from("# a comment\nt_s,gyro_x_dps,gyro_y_dps,acc_z_g\n");
    for i in 0..400 {
        let t = format!("{:.2}", i as f64 * 0.01);
        let (x, y, z) = (
            format!("{}", (i as f64 * 0.37).sin()),
            format!("{}", (i as f64 * 0.11).cos()),
            format!("{}", 1.0 + 1e-3 * (i % 7) as f64),
        );
        let row = match i {
            17 => format!("{t},,{y},{z}"),
            40 => format!("{t},{x},abc,{z}"),
            41 => format!("{t},{x}"),
            90 => format!("bad,{x},{y},{z}"),
            120 => format!("\"{t}\",\"{x}\",{y},{z}"),
            _ => format!("{t},{x},{y},{z}"),
        };
        text.push_str(&row);
        text.push('\n');
    }
    let plain = tmp("axes_together.csv", text.as_bytes());
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(text.as_bytes()).unwrap();
    let packed = tmp("axes_together.csv.gz", &gz.finish().unwrap());
    for p in [plain, packed] {
        let opts = LoadOptions::default();
        let together = log::load_channels(&p, &opts, &log::ChannelSel::All).unwrap();
        assert_eq!(together.len(), 3);
        for s in &together {
            let alone = log::load(
                &p,
                &LoadOptions {
                    column: Some(ColumnSel::Name(s.column.clone())),
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(s.samples, alone.samples, "{}", s.column);
            assert_eq!((s.rate_hz, s.units), (alone.rate_hz, alone.units));
            assert_eq!(s.warnings, alone.warnings);
        }
        // each column skipped its own rows: x lost 17 and 90 (the bad time stamp); y 40, 41
        // (short) and 90; z 41 and 90
        let lens: Vec<usize> = together.iter().map(|s| s.samples.len()).collect();
        assert_eq!(lens, [398, 397, 398]);
    }
}

/// A text log longer than a piece (4 MiB) is parsed in pieces, a batch at a time on several
/// threads, and a gzip one is inflated on a thread of its own: the series, their warnings (line
/// numbers included) and an error's line are what one thread reads.
#[test]
fn a_text_log_read_in_parts_is_the_log_read_in_one_pass() {
    use gyrolab::core::log::ChannelSel;
    let pool = |k: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
    };
    // ~23 MB, 700 000 rows (six pieces: two batches on two threads): bad cells early, in the
    // middle and late, a comment, a quoted cell
    let n = 700_000;
    let mut text = String::from("t_s,gyro_x,gyro_y\n");
    for i in 0..n {
        let t = i as f64 * 0.01;
        let (a, b) = ((i as f64 * 0.1).sin() * 1e-3, (i as f64 * 0.37).cos());
        match i {
            1000 | 350_001 | 699_000 => text.push_str(&format!("{t:.2},oops,{b:.9}\n")),
            500_000 => text.push_str("# a comment\n"),
            600_000 => text.push_str(&format!("{t:.2},\"{a:.9}\",{b:.9}\n")),
            _ => text.push_str(&format!("{t:.2},{a:.9},{b:.9}\n")),
        }
    }
    let plain = tmp("parts.csv", text.as_bytes());
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(text.as_bytes()).unwrap();
    let zipped = tmp("parts.csv.gz", &gz.finish().unwrap());
    let opts = LoadOptions::default();
    let read = |k: usize, p: &PathBuf| {
        pool(k)
            .install(|| log::load_channels(p, &opts, &ChannelSel::All))
            .unwrap()
    };
    let one = read(1, &plain);
    assert_eq!(one.len(), 2);
    assert_eq!(one[0].samples.len(), n - 4);
    let w = one[0].warnings.join(" | ");
    assert!(
        w.contains("line 1002:") && w.contains("line 350003:"),
        "{w}"
    );
    for (k, p) in [(2, &plain), (3, &plain), (2, &zipped), (1, &zipped)] {
        let other = read(k, p);
        for (a, b) in one.iter().zip(&other) {
            assert_eq!(a.samples, b.samples, "{k} threads, {}", p.display());
            assert_eq!(a.warnings, b.warnings, "{k} threads, {}", p.display());
            assert_eq!(
                serde_json::to_string(&a.segments).unwrap(),
                serde_json::to_string(&b.segments).unwrap()
            );
            assert_eq!(a.clock, b.clock);
        }
    }
    // a NUL byte late in the file: the same line named whatever the split
    let mut bad = text.clone().into_bytes();
    let at = bad.len() * 7 / 10;
    bad[at] = 0;
    let line = 1 + bad[..at].iter().filter(|c| **c == b'\n').count() as u64;
    let p = tmp("parts-nul.csv", &bad);
    for k in [1, 2] {
        match pool(k).install(|| log::load(&p, &opts)) {
            Err(LoadError::Line { line: l, msg, .. }) => {
                assert_eq!(l, line, "{k} threads: {msg}");
                assert!(msg.contains("NUL"), "{msg}");
            }
            other => panic!("{k} threads: {other:?}"),
        }
    }
}
