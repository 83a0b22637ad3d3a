#![allow(clippy::unwrap_used)]
//! Exercises (issue 16, item 6): `gyrolab exercise` writes a log without its truth and an answer
//! file whose reading is what gyrolab reads from that very file, whose truth is the simulator's
//! spec, and it never replaces an earlier exercise unless told to.

use gyrolab::core::log::{LoadOptions, load};
use gyrolab::core::noise::AllanSettings;
use gyrolab::core::noise::allan_report;
use gyrolab::core::simulate::exercise::{ANSWER_NAME, Answer, LOG_NAME};
use gyrolab::core::units::Term;

mod common;

#[test]
fn the_answer_is_gyrolab_reading_of_the_log_it_answers() {
    let dir = std::env::temp_dir().join(format!("gyrolab-exercise-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let args = [
        "exercise",
        "--out",
        dir.to_str().unwrap(),
        "--n",
        "5e-3",
        "--b",
        "1e-3",
        "--k",
        "1e-4",
        "--rate",
        "20",
        "--duration",
        "3600",
        "--seed",
        "4",
    ];
    let out = common::bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let log = dir.join(LOG_NAME);
    // the log alone: two columns, no truth column, no truth file beside it
    let text = std::fs::read_to_string(&log).unwrap();
    assert_eq!(text.lines().next(), Some("t_s,rate"));
    assert_eq!(text.lines().count(), 72_001);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    let answer: Answer =
        serde_json::from_str(&std::fs::read_to_string(dir.join(ANSWER_NAME)).unwrap()).unwrap();
    // the truth is the spec given
    for (t, v) in [
        (Term::Q, 0.0),
        (Term::N, 5e-3),
        (Term::B, 1e-3),
        (Term::K, 1e-4),
        (Term::R, 0.0),
    ] {
        let e = answer.truth.terms.get(t).unwrap();
        assert_eq!((e.value, e.lo, e.hi), (Some(v), Some(v), Some(v)));
    }
    assert_eq!(answer.truth.spec.seed, 4);
    assert_eq!(answer.truth.samples, 72_000);
    // gyrolab's reading is that of the file as any user would load it
    let series = load(&log, &LoadOptions::default()).unwrap();
    assert_eq!(series.rate_hz, 20.0);
    let rep = allan_report(&series, &AllanSettings::default()).unwrap();
    assert_eq!(answer.gyrolab_fit, rep.noise.fit);
    assert_eq!(answer.gyrolab_slopes, rep.noise.slopes);
    // and it reads N near the truth: within 5 % (N is resolved to a fraction of a percent)
    let n = rep.noise.slopes.terms.get(Term::N).unwrap().value.unwrap();
    assert!((n / 5e-3 - 1.0).abs() < 0.05, "{n}");
    // an exercise already there is not replaced, unless --force
    let again = common::bin().args(args).output().unwrap();
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("exists"));
    assert_eq!(std::fs::read_to_string(&log).unwrap(), text);
    let mut forced: Vec<&str> = args.to_vec();
    let last = forced.len() - 1;
    forced[last] = "5";
    forced.push("--force");
    let f = common::bin().args(&forced).output().unwrap();
    assert!(f.status.success());
    assert_ne!(std::fs::read_to_string(&log).unwrap(), text);
    let _ = std::fs::remove_dir_all(&dir);
}
