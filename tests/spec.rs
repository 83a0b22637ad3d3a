//! The datasheet check: the spec's unit conversions against worked examples from two public
//! datasheets, verdicts on simulated units of known noise, the real ADIS16405 against its
//! datasheet, and the command's exit codes and refusals.
mod common;
use gyrolab::core::log::Series;
use gyrolab::core::noise::AllanSettings;
use gyrolab::core::noise::channels_report;
use gyrolab::core::noise::spec::{self, LimitKind, Quantity, Spec, Verdict};
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::Unit;
use gyrolab::core::units::{Term, Terms};
use std::path::PathBuf;

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Worked by hand (π/180 = 0.0174533, √2 = 1.41421, g₀ = 9.80665 m/s²):
/// * ADIS16405 (Analog Devices data sheet, Table 1): ARW 2.0 °/√h → N = 2.0/60 °/√s =
///   0.033333 °/√s = 5.8178e-4 rad/√s; rate noise density 0.05 °/s/√Hz, one-sided → N = 0.05/√2
///   = 0.035355 °/√s = 6.1706e-4 rad/√s (2.1213 °/√h: the datasheet's two lines agree within
///   6 % only when the density is read as one-sided; two-sided it would be 3.0 °/√h); bias
///   stability 0.007 °/s = 1.2217e-4 rad/s; accelerometer bias stability 0.2 mg = 1.9613e-3 m/s²,
///   VRW 0.2 m/s/√h = 3.3333e-3 m/s/√s.
/// * Xsens MTi-1 (Xsens MTi 1-series data sheet: gyro noise density 0.007 °/s/√Hz, in-run bias
///   stability 10 °/h; accelerometer noise density 120 µg/√Hz): N = 0.007/√2 °/√s = 4.9497e-3
///   °/√s = 8.6389e-5 rad/√s (0.29698 °/√h); B-line 10 °/h = 4.8481e-5 rad/s; accelerometer
///   N = 120e-6·9.80665/√2 = 8.3213e-4 m/s/√s (VRW 0.049928 m/s/√h).
#[test]
fn conversions_equal_worked_examples() {
    let one = |sensor: &str, key: &str, unit: &str, v: f64, extra: &str| {
        let text = format!(
            "part = \"x\"\nsource = \"y\"\n[{sensor}.{key}]\nunit = \"{unit}\"\ntyp = {v}\n{extra}"
        );
        let s = Spec::parse(&text).unwrap();
        let l = s.lines().unwrap().remove(0);
        l.typ.unwrap() * l.to_si
    };
    for (got, want, what) in [
        (
            one("gyro", "angle_random_walk", "deg/sqrt(h)", 2.0, ""),
            5.8178e-4,
            "ADIS ARW",
        ),
        (
            one("gyro", "angle_random_walk", "°/√hr", 2.0, ""),
            5.8178e-4,
            "ADIS ARW typed with symbols",
        ),
        (
            one(
                "gyro",
                "rate_noise_density",
                "deg/s/sqrt(Hz)",
                0.05,
                "sided = \"one\"",
            ),
            6.1706e-4,
            "ADIS density",
        ),
        (
            one(
                "gyro",
                "rate_noise_density",
                "°/s/√Hz",
                0.05,
                "sided = \"two\"",
            ),
            8.7266e-4,
            "ADIS density, two-sided",
        ),
        (
            one("gyro", "bias_stability", "deg/s", 0.007, ""),
            1.2217e-4,
            "ADIS bias",
        ),
        (
            one("accel", "bias_stability", "mg", 0.2, ""),
            1.9613e-3,
            "ADIS accel bias",
        ),
        (
            one("accel", "velocity_random_walk", "m/s/sqrt(h)", 0.2, ""),
            3.3333e-3,
            "ADIS VRW",
        ),
        (
            one(
                "gyro",
                "rate_noise_density",
                "deg/s/rtHz",
                0.007,
                "sided = \"one\"",
            ),
            8.6389e-5,
            "MTi-1 density",
        ),
        (
            one("gyro", "bias_stability", "deg/h", 10.0, ""),
            4.8481e-5,
            "MTi-1 bias",
        ),
        (
            one("accel", "noise_density", "µg/√Hz", 120.0, "sided = \"one\""),
            8.3213e-4,
            "MTi-1 accel density",
        ),
        (
            one("gyro", "rate_random_walk", "rad/s^2/sqrt(Hz)", 2e-5, ""),
            2e-5,
            "Kalibr random walk",
        ),
    ] {
        assert!(rel(got, want) < 1e-4, "{what}: {got} vs {want}");
    }
    // the ADIS16405's two N lines agree only as one-sided
    let arw = 5.8178e-4;
    assert!(rel(6.1706e-4, arw) < 0.07 && rel(8.7266e-4, arw) > 0.4);
}

/// Refusals, each naming what is wrong.
#[test]
fn bad_specs_are_refused_with_the_reason() {
    let head = "part = \"x\"\nsource = \"y\"\n";
    for (body, expect) in [
        (
            "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\ntyp = 1\ncolour = 3\n",
            "unknown field",
        ),
        (
            "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = -1\n",
            "positive",
        ),
        (
            "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0\n",
            "positive",
        ),
        (
            "[gyro.angle_random_walk]\nunit = \"furlong\"\ntyp = 1\n",
            "not one of",
        ),
        (
            "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\n",
            "give typ, max or both",
        ),
        (
            "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\ntyp = 3\nmax = 2\n",
            "typ (3) above max (2)",
        ),
        (
            "[gyro.rate_noise_density]\nunit = \"deg/s/sqrt(Hz)\"\ntyp = 0.05\n",
            "sided",
        ),
        (
            "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\ntyp = 1\nsided = \"one\"\n",
            "'sided' does not apply",
        ),
        (
            "[gyro.velocity_random_walk]\nunit = \"m/s/sqrt(h)\"\ntyp = 1\n",
            "velocity_random_walk belongs under [accel]",
        ),
        (
            "[accel.bias_stability]\nunit = \"deg/h\"\ntyp = 1\n",
            "not one of",
        ),
        ("", "neither"),
        (
            "[gyro.bias_stability]\nunit = \"deg/h\"\ntyp = 1\nconvention = \"median\"\n",
            "unknown variant",
        ),
    ] {
        let e = Spec::parse(&format!("{head}{body}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(expect), "{body}: {e}");
    }
    assert!(Spec::parse("part = 1").is_err());
    // the template parses, and so does the shipped ADIS16405 spec
    Spec::parse(spec::spec_template()).unwrap();
    let adis = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/specs/adis16405.toml"),
    )
    .unwrap();
    let s = Spec::parse(&adis).unwrap();
    assert_eq!(s.part, "ADIS16405");
}

#[allow(clippy::unwrap_used)]
fn unit_report(n: f64, hours: f64, seed: u64) -> gyrolab::core::noise::MultiReport {
    let spec = SimSpec {
        rate_hz: 100.0,
        duration_s: hours * 3600.0,
        units: Unit::DegPerS,
        terms: Terms::default()
            .with(Term::Q, 0.0)
            .with(Term::N, n)
            .with(Term::B, 0.0)
            .with(Term::K, 0.0)
            .with(Term::R, 0.0),
        seed,
        ..Default::default()
    };
    let y = simulate(&spec).unwrap().samples;
    let s = Series {
        samples: y,
        rate_hz: 100.0,
        units: Unit::DegPerS,
        source: "sim".into(),
        column: "gyro_x".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
        segments: Default::default(),
        clock: None,
    };
    channels_report(vec![s], &AllanSettings::default()).unwrap()
}

/// Simulated units of known white noise against an ARW max of 0.3 °/√h (20 seeds each, 2 h at
/// 100 Hz): at 0.8 × the limit at least 19 of 20 pass, at 1.25 × at least 19 of 20 fail; the
/// split at 1.0 × is reported.
#[test]
fn verdicts_on_simulated_units() {
    let limit = 0.3; // deg/√h
    let sp = Spec::parse(&format!(
        "part = \"sim\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = {limit}\n"
    ))
    .unwrap();
    for (factor, want) in [
        (0.8, Verdict::Pass),
        (1.25, Verdict::Fail),
        (1.0, Verdict::Info),
    ] {
        let n = factor * limit / 60.0; // deg/√s
        let mut counts = std::collections::BTreeMap::new();
        for seed in 0..20 {
            let r =
                spec::check(&unit_report(n, 2.0, 1000 + seed), &sp, spec::From::Slopes).unwrap();
            let c = &r.channels[0].checks[0];
            assert_eq!(c.kind, LimitKind::Max);
            *counts.entry(c.verdict.name()).or_insert(0) += 1;
        }
        eprintln!("N at {factor} × the limit: {counts:?}");
        if want != Verdict::Info {
            assert!(
                counts.get(want.name()).copied().unwrap_or(0) >= 19,
                "{factor}: {counts:?}"
            );
        }
    }
}

/// The real ADIS16405 log against its datasheet (typical values: ratios, no verdicts), and a
/// K limit the 2.8 h log cannot resolve.
#[test]
fn the_adis16405_against_its_datasheet() {
    let Some(p) = common::shared("eval-data/real/adis16405_imu1.csv.gz") else {
        return;
    };
    let series = gyrolab::core::log::load_channels(
        &p,
        &Default::default(),
        &gyrolab::core::log::ChannelSel::All,
    )
    .unwrap();
    let rep = channels_report(series, &AllanSettings::default()).unwrap();
    let adis = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/specs/adis16405.toml"),
    )
    .unwrap();
    let r = spec::check(&rep, &Spec::parse(&adis).unwrap(), spec::From::Slopes).unwrap();
    assert_eq!(r.verdict, Verdict::Info);
    assert_eq!(r.channels.len(), 6);
    for c in &r.channels {
        for k in &c.checks {
            eprintln!(
                "{} {}: {:.1} % of typical",
                c.name,
                k.term.key(),
                k.margin_pct.unwrap()
            );
            assert_eq!(k.verdict, Verdict::Info);
        }
    }
    // gyro X's ARW: the slope read-off 2.49 °/√h (README), 124 % of the typical 2.0
    let arw = &r.channels[0].checks[0];
    assert!((arw.measured.unwrap() - 2.49).abs() < 0.01, "{arw:?}");
    let with_k = format!("{adis}\n[gyro.rate_random_walk]\nunit = \"deg/h/sqrt(h)\"\nmax = 1000\n");
    let r = spec::check(&rep, &Spec::parse(&with_k).unwrap(), spec::From::Slopes).unwrap();
    let k = r.channels[0]
        .checks
        .iter()
        .find(|c| c.term == Quantity::RateRandomWalk)
        .unwrap();
    assert_eq!(k.verdict, Verdict::Unresolved, "{k:?}");
    assert!(
        k.rule.contains("no +1/2 region right of the minimum") && k.rule.contains("K <"),
        "{}",
        k.rule
    );
    assert_eq!(r.verdict, Verdict::Unresolved);
    assert!(
        r.channels
            .iter()
            .all(|c| c.units != gyrolab::core::units::Unit::G
                || c.checks.iter().all(|k| k.term != Quantity::RateRandomWalk))
    );
}

/// `gyrolab check`: exit 0 when every limit passes, 1 when one fails, 3 when the rest are
/// unresolved, 2 for a bad spec; `--spec-template` alone; `--json` as documented.
#[test]
fn the_command_and_its_exit_codes() {
    let dir = std::env::temp_dir().join(format!("gyrolab-spec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sample =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let write = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("part = \"sample\"\nsource = \"test\"\n{body}")).unwrap();
        p
    };
    // the sample's N is 0.005 deg/√s = 0.3 deg/√h (its truth file)
    let arw = |max: f64| format!("[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = {max}\n");
    let run = |spec: &PathBuf, extra: &[&str]| {
        common::bin()
            .arg("check")
            .arg(&sample)
            .args(["--channels", "rate", "--units", "deg/s", "--spec"])
            .arg(spec)
            .args(extra)
            .output()
            .unwrap()
    };
    let pass = run(&write("pass.toml", &arw(0.5)), &[]);
    assert_eq!(
        pass.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&pass.stderr)
    );
    let text = String::from_utf8_lossy(&pass.stdout);
    assert!(
        text.contains("PASS") && text.contains("verdict: PASS (exit 0)"),
        "{text}"
    );
    let fail = run(&write("fail.toml", &arw(0.2)), &["--json"]);
    assert_eq!(fail.status.code(), Some(1));
    let j: serde_json::Value = serde_json::from_slice(&fail.stdout).unwrap();
    assert_eq!(j["verdict"], "fail");
    let c = &j["channels"][0]["checks"][0];
    for key in [
        "term",
        "measured",
        "lo",
        "hi",
        "limit",
        "kind",
        "unit",
        "verdict",
        "margin_pct",
        "rule",
    ] {
        assert!(c.get(key).is_some(), "{key}");
    }
    assert_eq!(c["kind"], "max");
    assert!(c["margin_pct"].as_f64().unwrap() < 0.0);
    assert_eq!(j["spec"]["part"], "sample");
    // K on a 2 h log: the read-off is extrapolated → unresolved, exit 3
    let k = run(
        &write(
            "k.toml",
            &format!(
                "{}[gyro.rate_random_walk]\nunit = \"deg/h/sqrt(h)\"\nmax = 1000\n",
                arw(0.5)
            ),
        ),
        &["--json"],
    );
    let j: serde_json::Value = serde_json::from_slice(&k.stdout).unwrap();
    let verdicts: Vec<&str> = j["channels"][0]["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["verdict"].as_str().unwrap())
        .collect();
    eprintln!("{verdicts:?}");
    assert_eq!(verdicts, ["pass", "unresolved"]);
    assert_eq!(k.status.code(), Some(3));
    assert_eq!(j["verdict"], "unresolved");
    // a bad spec is a data error: exit 2, one line naming the file
    let bad = run(
        &write(
            "bad.toml",
            "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = -1\n",
        ),
        &[],
    );
    assert_eq!(bad.status.code(), Some(2));
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(
        e.contains("bad.toml") && e.contains("positive") && e.trim().lines().count() == 1,
        "{e}"
    );
    // --plot: the Allan figure with the datasheet's implied curve, dashed
    let svg = dir.join("check.svg");
    let r = run(
        &write("plot.toml", &arw(0.5)),
        &["--plot", svg.to_str().unwrap()],
    );
    assert_eq!(r.status.code(), Some(0));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("sample datasheet") && text.contains("dasharray"),
        "the dashed curve"
    );
    // --report: one self-contained HTML page, written atomically
    let html = dir.join("report.html");
    let r = run(
        &write("report.toml", &arw(0.2)),
        &["--report", html.to_str().unwrap()],
    );
    assert_eq!(r.status.code(), Some(1));
    let page = std::fs::read_to_string(&html).unwrap();
    for want in [
        "<!DOCTYPE html>",
        "verdict: <b",
        "FAIL",
        "angle_random_walk",
        "<svg",
        "sample datasheet",
        "gyrolab 0.",
    ] {
        assert!(page.contains(want), "{want}");
    }
    // self-contained: no scripts, stylesheets or images fetched from elsewhere
    assert!(!page.contains("<script") && !page.contains("<link") && !page.contains("<img"));
    let nowhere = dir.join("no-such-dir").join("r.html");
    let r = run(
        &write("report2.toml", &arw(0.2)),
        &["--report", nowhere.to_str().unwrap()],
    );
    assert_eq!(r.status.code(), Some(2));
    assert!(!nowhere.exists());
    let t = common::bin()
        .args(["check", "--spec-template"])
        .output()
        .unwrap();
    assert_eq!(t.status.code(), Some(0));
    Spec::parse(&String::from_utf8_lossy(&t.stdout)).unwrap();
    let missing = common::bin().arg("check").arg(&sample).output().unwrap();
    assert_eq!(missing.status.code(), Some(2));
}

/// A check never passes what it did not check: a gyro log against a spec of accelerometer
/// lines only, and against a spec whose every limit is unresolved (K on the 2 h sample, where
/// the curve has no +1/2 region), are exit 3 with the reason on the verdict line; a spec of
/// typical values only is exit 0 and says that nothing was limited, with the % of typ.
#[test]
fn a_check_that_checked_nothing_does_not_pass() {
    let dir = std::env::temp_dir().join(format!("gyrolab-spec-nothing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sample =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let run = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("part = \"sample\"\nsource = \"test\"\n{body}")).unwrap();
        let o = common::bin()
            .arg("check")
            .arg(&sample)
            .args(["--channels", "rate", "--units", "deg/s", "--spec"])
            .arg(&p)
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).to_string(),
        )
    };
    let (code, text) = run(
        "accel.toml",
        "[accel.velocity_random_walk]\nunit = \"m/s/sqrt(h)\"\nmax = 0.1\n",
    );
    assert_eq!(code, Some(3), "{text}");
    assert!(
        text.contains("verdict: UNRESOLVED (exit 3): nothing was checked: the log has gyro axes, the spec only accel lines"),
        "{text}"
    );
    let (code, text) = run(
        "k.toml",
        "[gyro.rate_random_walk]\nunit = \"deg/h/sqrt(h)\"\nmax = 30.0\n",
    );
    assert_eq!(code, Some(3), "{text}");
    assert!(
        text.contains("nothing was judged: every one of the 1 limits is unresolved"),
        "{text}"
    );
    let (code, text) = run(
        "typ.toml",
        "[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\ntyp = 0.3\n",
    );
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains(
            "verdict: INFO (exit 0): nothing was limited: the spec has typical values only"
        ),
        "{text}"
    );
    // the sample's N is 0.3 deg/√h: about 100 % of typ
    let json = {
        let p = dir.join("typ.toml");
        let o = common::bin()
            .arg("check")
            .arg(&sample)
            .args(["--channels", "rate", "--units", "deg/s", "--json", "--spec"])
            .arg(&p)
            .output()
            .unwrap();
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let pct = json["channels"][0]["checks"][0]["margin_pct"]
        .as_f64()
        .unwrap();
    assert!((90.0..110.0).contains(&pct), "{pct} % of typ");
    std::fs::remove_dir_all(&dir).ok();
}
