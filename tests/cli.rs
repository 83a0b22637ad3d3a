#![allow(clippy::unwrap_used)]
//! The command line end to end: simulate → allan --json, the JSON interface, and errors.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gyrolab"))
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gyrolab-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn is_finite_or_null(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Null => true,
        _ => false,
    }
}

#[test]
fn simulate_then_allan_json() {
    let out = dir().join("sim.csv.gz");
    let st = bin()
        .args(["simulate", "--out"])
        .arg(&out)
        .args([
            "--duration",
            "600",
            "--n",
            "0.01",
            "--k",
            "1e-4",
            "--bias",
            "0.5",
            "--seed",
            "3",
        ])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let truth: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir().join("sim.csv.gz.truth.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(truth["N"]["value"], 0.01);
    assert_eq!(truth["N"]["unit"], "deg/√s");
    assert_eq!(truth["samples"], 60_000);

    let r = bin().arg("allan").arg(&out).arg("--json").output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["input"]["samples"], 60_000);
    assert_eq!(j["input"]["rate_hz"], 100.0);
    assert_eq!(j["input"]["units"], "deg/s");
    assert_eq!(j["input"]["column"], "rate");
    assert_eq!(j["allan"]["estimator"], "overlapping");
    assert_eq!(j["allan"]["input"], "raw");
    let pts = j["allan"]["points"].as_array().unwrap();
    assert_eq!(pts[0]["m"], 1);
    assert_eq!(j["schema_version"], gyrolab::core::export::SCHEMA_VERSION);
    for p in pts {
        // the keys of every deviation point, whatever the estimator (schema 2)
        for k in ["tau_s", "value", "lo", "hi", "edf"] {
            assert!(is_finite_or_null(&p[k]), "{k}: {}", p[k]);
        }
        assert!(p["alpha"].is_i64(), "{p}");
        assert!(p["n"].as_u64().unwrap() > 0);
        assert!(p["lo"].as_f64().unwrap() < p["value"].as_f64().unwrap());
    }
    for t in ["Q", "N", "B", "K", "R"] {
        let e = &j["noise"]["fit"][t];
        for k in ["value", "lo", "hi"] {
            assert!(is_finite_or_null(&e[k]), "fit {t}.{k}");
        }
        assert!(e["unit"].is_string() && e["paper"]["unit"].is_string());
        assert!(e["warnings"].is_array());
    }
    let n = j["noise"]["fit"]["N"]["value"].as_f64().unwrap();
    assert!((n / 0.01 - 1.0).abs() < 0.05, "N {n}");
    // the paper's unit: N in deg/√h is 60 × deg/√s
    let np = j["noise"]["fit"]["N"]["paper"]["value"].as_f64().unwrap();
    assert!((np / (60.0 * n) - 1.0).abs() < 1e-12);
    assert_eq!(j["noise"]["fit"]["N"]["kalibr"]["unit"], "rad/s/√Hz");
    assert!(j["noise"]["fit"]["Q"].get("kalibr").is_none());
    let sn = j["noise"]["slopes"]["N"]["value"].as_f64().unwrap();
    assert!((sn / 0.01 - 1.0).abs() < 0.05, "slope N {sn}");
    assert!(j["noise"]["slopes"]["B"]["value"].is_number());
}

#[test]
fn readable_table_without_json() {
    let out = dir().join("t.npy");
    assert!(
        bin()
            .args(["simulate", "--out"])
            .arg(&out)
            .args(["--duration", "100", "--n", "0.02"])
            .status()
            .unwrap()
            .success()
    );
    let r = bin()
        .arg("allan")
        .arg(&out)
        .args([
            "--rate",
            "100",
            "--estimator",
            "non-overlapping",
            "--taus",
            "decade",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8(r.stdout).unwrap();
    assert!(text.contains("non-overlapping"), "{text}");
    assert!(text.contains("slope read-off"), "{text}");
    assert!(text.contains("deg/√h"), "{text}");
}

fn fails_cleanly(args: &[&str], expect: &str) {
    let r = bin().args(args).output().unwrap();
    assert_eq!(r.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(expect), "{args:?}: {err}");
    assert!(r.stdout.is_empty(), "no output on failure");
}

#[test]
fn data_errors_are_one_line_and_exit_2() {
    let d = dir();
    let missing = d.join("missing.csv");
    fails_cleanly(&["allan", missing.to_str().unwrap()], "missing.csv");
    let short = d.join("short.csv");
    std::fs::write(&short, "1\n2\n3\n").unwrap();
    fails_cleanly(
        &["allan", short.to_str().unwrap(), "--rate", "10"],
        "too few samples",
    );
    fails_cleanly(&["allan", short.to_str().unwrap()], "--rate");
    fails_cleanly(
        &[
            "allan",
            short.to_str().unwrap(),
            "--rate",
            "10",
            "--column",
            "x",
        ],
        "no header",
    );
    let constant = d.join("const.csv");
    std::fs::write(&constant, "5\n".repeat(100)).unwrap();
    // a constant series has zero Allan deviation everywhere: reported, not a crash
    let r = bin()
        .args(["allan", constant.to_str().unwrap(), "--rate", "1", "--json"])
        .output()
        .unwrap();
    assert!(r.status.success() || r.status.code() == Some(2));
    assert!(!String::from_utf8_lossy(&r.stderr).contains("panicked"));
    fails_cleanly(
        &[
            "simulate",
            "--out",
            d.join("x.bin").to_str().unwrap(),
            "--duration",
            "1",
        ],
        "unknown output format",
    );
    fails_cleanly(
        &[
            "simulate",
            "--out",
            d.join("x.csv").to_str().unwrap(),
            "--n=-1",
        ],
        "non-negative",
    );
}

#[test]
fn analyze_json_interface() {
    let out = dir().join("moving.csv");
    assert!(
        bin()
            .args(["simulate", "--out"])
            .arg(&out)
            .args([
                "--duration",
                "600",
                "--n",
                "0.01",
                "--motion",
                "sine:0.5,0.05",
                "--seed",
                "4"
            ])
            .status()
            .unwrap()
            .success()
    );
    let truth = dir().join("moving.csv.truth.json");
    let r = bin()
        .arg("analyze")
        .arg(&out)
        .args([
            "--decimate",
            "10",
            "--arma-max",
            "2,1",
            "--segments",
            "10",
            "--lags",
            "20",
            "--json",
            "--truth",
        ])
        .arg(&truth)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    // the allan command's keys are all there
    for k in ["input", "allan", "noise"] {
        assert!(j.get(k).is_some(), "{k}");
    }
    assert_eq!(j["preprocess"]["applied"], true);
    assert!(
        j["preprocess"]["trend_coefficients"]
            .as_array()
            .unwrap()
            .len()
            == 2
    );
    assert_eq!(j["modelling"]["decimate"], 10);
    assert_eq!(j["modelling"]["rate_hz"], 10.0);
    assert_eq!(j["stationarity"]["segments"], 10);
    for k in ["runs", "n_plus", "n_minus", "stationary"] {
        assert!(!j["stationarity"][k].is_null(), "{k}");
    }
    assert_eq!(j["acf"].as_array().unwrap().len(), 21);
    assert_eq!(j["acf"][0], 1.0);
    assert_eq!(j["pacf"].as_array().unwrap().len(), 21);
    assert!(j["band"].as_f64().unwrap() > 0.0);
    // the spectra: the raw series at 100 Hz and the modelling series at 10 Hz
    assert_eq!(j["psd"]["rate_hz"], 100.0);
    assert_eq!(j["psd_modelling"]["rate_hz"], 10.0);
    let f = j["psd_modelling"]["freq_hz"].as_array().unwrap();
    assert_eq!(
        f.last().unwrap().as_f64().unwrap(),
        5.0,
        "up to the modelling Nyquist"
    );
    // the selected model against the data: its curves, PSD and residual diagnostics
    let sel = &j["arma"]["selected"];
    let (p, q) = (sel["p"].as_u64().unwrap(), sel["q"].as_u64().unwrap());
    assert_eq!(j["model_acf"].as_array().unwrap().len(), 21);
    assert!(!j["model_allan"].as_array().unwrap().is_empty());
    let d = &j["diagnostics"];
    assert_eq!((d["p"].as_u64(), d["q"].as_u64()), (Some(p), Some(q)));
    let lb = d["ljung_box"].as_array().unwrap();
    assert_eq!(lb.len(), 20);
    for l in lb {
        let lag = l["lag"].as_u64().unwrap();
        assert!(l["q"].as_f64().unwrap() >= 0.0);
        assert_eq!(l["p"].is_null(), lag <= p + q, "lag {lag}");
    }
    assert!(d["jarque_bera"]["p"].as_f64().unwrap() <= 1.0);
    assert_eq!(d["ar_roots"].as_array().unwrap().len() as u64, p);
    assert!(d["cancelling_pairs"].is_array());
    let arma_psd = &j["model_psd"]["arma"];
    assert_eq!(arma_psd["model"], format!("ARMA({p},{q})"));
    assert_eq!(arma_psd["rate_hz"], 10.0);
    let fa = arma_psd["freq_hz"].as_array().unwrap();
    assert_eq!(fa.len(), arma_psd["psd"].as_array().unwrap().len());
    assert!(fa.iter().all(|f| f.as_f64().unwrap() < 5.0));
    assert_eq!(j["model_psd"]["five_term"]["rate_hz"], 100.0);
    let fits = j["arma"]["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 6);
    for f in fits {
        for k in [
            "p",
            "q",
            "ar",
            "ma",
            "sigma2",
            "loglik",
            "aic",
            "bic",
            "converged",
            "ljung_box_p",
        ] {
            assert!(f.get(k).is_some(), "fit key {k}");
        }
    }
    for k in ["best_aic", "best_bic", "selected"] {
        assert!(
            j["arma"][k]["p"].is_u64() && j["arma"][k]["q"].is_u64(),
            "{k}"
        );
    }
    for f in ["raw", "lowpass", "kalman"] {
        let s = &j["filters"][f];
        assert!(s["mean"].is_f64() && s["std"].is_f64(), "{f}");
        assert!(s["rmse"].as_f64().unwrap() > 0.0, "{f} rmse");
        assert!(s["delay_s"].is_f64(), "{f} delay");
    }
    // the paper's form and an explicit model are accepted
    let r = bin()
        .arg("analyze")
        .arg(&out)
        .args([
            "--decimate",
            "10",
            "--arma-max",
            "2,1",
            "--model",
            "2,0",
            "--kalman-form",
            "paper",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["arma"]["selected"]["p"], 2);
    assert_eq!(j["kalman"]["form"], "paper");
    // a model outside the grid is a clean error
    fails_cleanly(
        &[
            "analyze",
            out.to_str().unwrap(),
            "--decimate",
            "10",
            "--arma-max",
            "1,1",
            "--model",
            "3,0",
        ],
        "outside the grid",
    );
}

/// A mistyped command is clap's "unrecognized subcommand" error with the list of commands,
/// exit 2 — never a window opened on a file of that name.
#[test]
fn a_mistyped_command_is_not_taken_for_a_file() {
    let o = bin().args(["alan", "x.csv"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unrecognized subcommand 'alan'"), "{err}");
    assert!(err.contains("allan"), "{err}");
}

/// `gyrolab FILE` without a display says so in one line and names the headless commands.
#[test]
fn opening_the_window_without_a_display_says_so() {
    let f = dir().join("no-display.csv");
    std::fs::write(&f, "t,rate\n0,1\n0.01,2\n").unwrap();
    let o = bin()
        .arg(&f)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("needs a display"), "{err}");
    for c in ["allan", "analyze", "simulate", "kalibr"] {
        assert!(err.contains(c), "{err}");
    }
}

#[test]
fn allan_plot_and_analyze_figures_write_their_files() {
    let sample =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let d = dir().join("figs");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for ext in ["svg", "png"] {
        let out = d.join(format!("a.{ext}"));
        let r = bin()
            .arg("allan")
            .arg(&sample)
            .arg("--plot")
            .arg(&out)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let bytes = std::fs::read(&out).unwrap();
        match ext {
            "svg" => {
                let t = String::from_utf8(bytes).unwrap();
                assert!(t.starts_with("<svg") && t.contains("Allan deviation [deg/s]"));
            }
            _ => assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n"),
        }
    }
    // a --plot that names no figure format is refused before any work, with no file left
    let bad = d.join("a.txt");
    let r = bin()
        .arg("allan")
        .arg(&sample)
        .arg("--plot")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains(".png or .svg") && !bad.exists());
    // analyze --figures writes every figure under its name
    let figs = d.join("all");
    let r = bin()
        .arg("analyze")
        .arg(&sample)
        .arg("--figures")
        .arg(&figs)
        .args(["--figure-format", "svg", "--json"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // the JSON on stdout stays one object
    let _: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&figs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "acf.svg",
            "allan.svg",
            "ljung_box.svg",
            "pacf.svg",
            "psd.svg",
            "qq.svg",
            "resid.svg",
            "resid_hist.svg",
            "roots.svg",
            "runtest.svg",
            "traces_model.svg",
            "traces_raw.svg"
        ]
    );
    // the names are listed in --help
    let h = bin().args(["analyze", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&h.stdout);
    for n in gyrolab::core::figure::FIGURE_NAMES {
        assert!(help.contains(n), "{n} not in analyze --help");
    }
}

#[test]
fn allan_sample_equals_the_bundled_file() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let run = |args: &[&std::ffi::OsStr]| {
        let r = bin().current_dir(dir()).args(args).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let mut j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        j["input"].as_object_mut().unwrap().remove("path");
        j
    };
    let a = run(&["allan".as_ref(), "--sample".as_ref(), "--json".as_ref()]);
    let b = run(&["allan".as_ref(), file.as_os_str(), "--json".as_ref()]);
    assert_eq!(a, b);
    // the sample is one channel: asking for several is a one-line error
    let r = bin()
        .args(["allan", "--sample", "--channels", "gyro"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("one gyro channel"));
}

#[test]
fn completions_source_cleanly_and_the_man_page_renders() {
    for shell in ["bash", "zsh", "fish", "powershell"] {
        let r = bin().args(["completions", shell]).output().unwrap();
        assert!(r.status.success(), "{shell}");
        let text = String::from_utf8(r.stdout).unwrap();
        assert!(
            text.contains("analyze") && text.contains("--figures"),
            "{shell}"
        );
        if shell == "bash" {
            let f = dir().join("gyrolab.bash");
            std::fs::write(&f, &text).unwrap();
            let n = Command::new("bash").arg("-n").arg(&f).status().unwrap();
            assert!(n.success(), "bash -n rejects the completion script");
        }
    }
    let r = bin().arg("man").output().unwrap();
    assert!(r.status.success());
    let roff = String::from_utf8(r.stdout).unwrap();
    assert!(roff.contains(".TH gyrolab 1"));
    for c in ["ALLAN", "ANALYZE", "SIMULATE", "KALIBR", "BENCH"] {
        assert!(roff.contains(&format!(".SH \"GYROLAB {c}\"")), "{c}");
    }
    // groff parses it without a warning, where groff is installed
    let page = dir().join("gyrolab.1");
    std::fs::write(&page, &roff).unwrap();
    match Command::new("groff")
        .args(["-man", "-k", "-Tutf8", "-ww", "-z"])
        .arg(&page)
        .output()
    {
        Ok(g) => {
            assert!(g.status.success());
            let w = String::from_utf8_lossy(&g.stderr);
            assert!(w.trim().is_empty(), "groff: {w}");
        }
        Err(_) => eprintln!("groff is not installed here: the man page was not rendered"),
    }
    // --version names the crate version
    let v = bin().arg("--version").output().unwrap();
    let v = String::from_utf8_lossy(&v.stdout);
    assert!(
        v.starts_with(&format!("gyrolab {}", env!("CARGO_PKG_VERSION"))),
        "{v}"
    );
}

#[test]
fn psd_json_and_plot() {
    let r = bin()
        .args([
            "psd",
            "--sample",
            "--segment",
            "4096",
            "--window",
            "hamming",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let p = &j["psd"];
    for k in [
        "freq_hz", "psd", "lo", "hi", "unit", "segment", "averages", "window", "detrend",
    ] {
        assert!(p.get(k).is_some(), "{k}");
    }
    assert_eq!(p["segment"], 4096);
    assert_eq!(p["window"], "hamming");
    assert_eq!(p["unit"], "(deg/s)²/Hz");
    assert_eq!(p["freq_hz"].as_array().unwrap().len(), 2049);
    // against the simulator's truth (N = 0.005, Q = 5e-4, B = 0.002, K = 3e-5, R = 3e-6): the
    // five-term model's one-sided PSD, white level 2N² = 5e-5 (deg/s)²/Hz, over 0.5–20 Hz where
    // N and Q dominate and B's flicker bank is flat-sloped
    use gyrolab::core::spectrum::term_psd;
    use gyrolab::core::units::Term;
    let truth = [
        (Term::Q, 5e-4),
        (Term::N, 0.005),
        (Term::B, 0.002),
        (Term::K, 3e-5),
        (Term::R, 3e-6),
    ];
    let f: Vec<f64> = serde_json::from_value(p["freq_hz"].clone()).unwrap();
    let s: Vec<f64> = serde_json::from_value(p["psd"].clone()).unwrap();
    let ratios: Vec<f64> = f
        .iter()
        .zip(&s)
        .filter(|(f, _)| (0.5..20.0).contains(*f))
        .map(|(f, s)| {
            s / truth
                .iter()
                .map(|(t, v)| term_psd(*t, *v, *f, 0.01))
                .sum::<f64>()
        })
        .collect();
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    eprintln!("sample PSD / truth model over 0.5–20 Hz: {mean:.4}");
    assert!((mean - 1.0).abs() < 0.03, "PSD / truth model: {mean}");
    let out = dir().join("psd.svg");
    let r = bin()
        .args(["psd", "--sample", "--plot"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.contains("Welch PSD, 68 % band") && svg.contains("five-term model"));
    // bad settings: one line, exit 2
    for (flag, val, expect) in [
        ("--segment", "2", "segment"),
        ("--segment", "99999999", "segment"),
        ("--overlap", "1", "overlap"),
    ] {
        let r = bin().args(["psd", "--sample", flag, val]).output().unwrap();
        assert_eq!(r.status.code(), Some(2));
        let e = String::from_utf8_lossy(&r.stderr);
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(e.contains(expect), "{e}");
    }
}

#[test]
fn other_estimators_go_to_deviations() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let r = bin()
        .arg("allan")
        .arg(&file)
        .args(["--estimator", "oadev,ohdev,mdev,mtie", "--json"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["allan"]["estimator"], "overlapping");
    let d = j["deviations"].as_array().unwrap();
    let names: Vec<&str> = d.iter().map(|x| x["estimator"].as_str().unwrap()).collect();
    assert_eq!(names, ["ohdev", "mdev", "mtie"]);
    let taus = j["allan"]["points"].as_array().unwrap().len();
    for x in d {
        assert_eq!(
            x["points"].as_array().unwrap().len(),
            taus,
            "on the Allan curve's grid"
        );
    }
    assert_eq!(d[0]["unit"], "deg/s");
    assert_eq!(d[2]["unit"], "deg");
    // the Hadamard curve carries its own noise terms, R absent with the reason
    let t = d[0]["terms"].as_object().unwrap();
    assert_eq!(t.len(), 5);
    assert!(
        t["R"]["value"].is_null()
            && t["R"]["warnings"][0]
                .as_str()
                .unwrap()
                .contains("rate ramp")
    );
    assert!(t["N"]["value"].as_f64().unwrap() > 0.0, "N");
    // MDEV has all five, R included (a ramp's second differences are Rτ²), and its own read-off
    let t = d[1]["terms"].as_object().unwrap();
    assert_eq!(t.len(), 5);
    assert!(t["R"]["value"].as_f64().is_some(), "MDEV's R");
    // a family member's points have the Allan curve's keys
    let keys = |p: &serde_json::Value| {
        let mut k: Vec<String> = p.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&d[1]["points"][0]), keys(&j["allan"]["points"][0]));
    assert!(d[1]["slopes"]["N"]["value"].as_f64().unwrap() > 0.0);
    assert_eq!(
        d[1]["slopes"]["N"]["read_tau_s"], 0.5,
        "MDEV's N line at τ = 1/2 s"
    );
    assert!(d[2].get("terms").is_none(), "MTIE has no noise terms");
    // without other estimators the key is absent (the JSON as it was)
    let r = bin()
        .arg("allan")
        .arg(&file)
        .arg("--json")
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(j.get("deviations").is_none());
    // one Allan deviation at a time; unknown names listed
    for (arg, msg) in [
        ("adev,oadev", "one Allan deviation at a time"),
        ("oadev,theo9", "expected adev, oadev"),
    ] {
        let r = bin()
            .arg("allan")
            .arg(&file)
            .args(["--estimator", arg])
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&r.stderr).contains(msg), "{arg}");
    }
}

/// `--terms-from ohdev`: the report's noise section (and so the per-axis table, the figure's
/// lines and Kalibr's file) come from the OHDEV curve; names without noise terms are refused
/// before the log is read.
#[test]
fn terms_from_another_estimator() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let run = |args: &[&str]| {
        let r = bin().arg("allan").arg(&file).args(args).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        serde_json::from_slice::<serde_json::Value>(&r.stdout).unwrap()
    };
    let plain = run(&["--json"]);
    assert!(plain["noise"].get("terms_from").is_none());
    let j = run(&["--terms-from", "ohdev", "--json"]);
    assert_eq!(j["noise"]["terms_from"], "ohdev");
    // computed though not in --estimator, and the noise section is its terms
    let d = &j["deviations"][0];
    assert_eq!(d["estimator"], "ohdev");
    for t in ["Q", "N", "B", "K"] {
        assert_eq!(j["noise"]["fit"][t]["value"], d["terms"][t]["value"], "{t}");
    }
    assert!(j["noise"]["fit"]["R"]["value"].is_null());
    assert_eq!(
        j["noise"]["slopes"]["K"]["read_tau_s"], 6.0,
        "OHDEV's K line at τ = 6 s"
    );
    assert_ne!(
        j["noise"]["fit"]["N"]["value"],
        plain["noise"]["fit"]["N"]["value"]
    );
    // the coefficients are the Allan variance the OHDEV terms imply: C₋₁ = N², C₂ = 0 (no R)
    let n = j["noise"]["fit"]["N"]["value"].as_f64().unwrap();
    let c = j["noise"]["coefficients"].as_array().unwrap();
    assert!((c[1].as_f64().unwrap() / (n * n) - 1.0).abs() < 1e-12);
    assert_eq!(c[4], 0.0);
    let text = bin()
        .arg("allan")
        .arg(&file)
        .args(["--terms-from", "mdev"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("least-squares fit to the mdev curve"),
        "{text}"
    );
    assert!(text.contains("slope read-off of the mdev curve"), "{text}");
    for (arg, msg) in [
        ("tdev", "take them from mdev"),
        ("mtie", "no noise-term relations"),
        ("adev", "the report's Allan deviation is oadev"),
        ("theo9", "unknown estimator"),
    ] {
        let r = bin()
            .arg("allan")
            .arg("/nonexistent/log.csv")
            .args(["--terms-from", arg])
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2), "{arg}");
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(e.contains(msg), "{arg}: {e}");
        assert!(!e.contains("nonexistent"), "refused before reading: {e}");
    }
}

/// Defaults once: `theory`, `plan`, `envelope` and `simulate` take the terms alone; rate and
/// length are the bundled sample's (100 Hz, 2 h), as the window's forms start from.
#[test]
fn theory_and_plan_take_the_terms_alone() {
    let sample = gyrolab::core::simulate::sample_spec();
    let r = bin()
        .args(["theory", "--n", "0.005", "--b", "0.002", "--json"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let taus = j["taus"].as_array().unwrap();
    // τ₀ = 1/100 Hz, and the curve runs to a quarter of 2 h
    assert_eq!(taus[0].as_f64().unwrap(), 1.0 / sample.rate_hz);
    let last = taus.last().unwrap().as_f64().unwrap();
    assert!(
        last <= sample.duration_s / 4.0 && last > sample.duration_s / 4.0 / 1.2,
        "{last}"
    );
    let r = bin()
        .args(["plan", "--n", "0.005", "--k", "3e-5", "--json"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(
        j["sentence"]
            .as_str()
            .unwrap()
            .starts_with("this 2.0 h log"),
        "{}",
        j["sentence"]
    );
    let r = bin()
        .args([
            "envelope",
            "--n",
            "0.005",
            "--runs",
            "3",
            "--duration",
            "60",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}
