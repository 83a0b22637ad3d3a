#![allow(clippy::unwrap_used)]
//! Every command's `--json` validates against the JSON Schema `gyrolab schema NAME` prints
//! (the `jsonschema` crate, draft 2020-12, no network), carries `schema_version`, and uses the
//! one set of keys for deviation points; a mutated output fails, so the check can fail.

mod common;
use std::path::PathBuf;

use common::gyrolab as bin;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gyrolab-schema-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let r = bin().args(args).output().unwrap();
    assert!(
        r.status.success() || r.status.code() == Some(3),
        "{args:?}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    serde_json::from_slice(&r.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

fn validator(name: &str) -> jsonschema::Validator {
    let schema = json_of(&["schema", name]);
    jsonschema::validator_for(&schema).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn assert_valid(name: &str, v: &serde_json::Value) {
    let val = validator(name);
    let errors: Vec<String> = val
        .iter_errors(v)
        .take(5)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{name}: {errors:#?}");
    assert_eq!(v["schema_version"], gyrolab::core::export::SCHEMA_VERSION);
}

fn simulated(name: &str, args: &[&str]) -> PathBuf {
    common::simulated_log(&dir(), name, args)
}

#[test]
fn allan_and_analyze_validate_against_their_schemas() {
    let log = simulated(
        "a.csv",
        &[
            "--duration",
            "600",
            "--n",
            "0.005",
            "--b",
            "0.002",
            "--seed",
            "3",
        ],
    );
    let log = log.to_str().unwrap();
    let allan = json_of(&[
        "allan",
        log,
        "--estimator",
        "oadev,mdev,hdev,mtie",
        "--json",
    ]);
    assert_valid("allan", &allan);
    // one set of keys for every deviation point
    let keys = |p: &serde_json::Value| {
        let mut k: Vec<String> = p.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(
        keys(&allan["allan"]["points"][0]),
        ["alpha", "edf", "hi", "lo", "m", "n", "tau_s", "value"]
    );
    for d in allan["deviations"].as_array().unwrap() {
        assert_eq!(keys(&d["points"][0]), keys(&allan["allan"]["points"][0]));
    }
    let analyze = json_of(&["analyze", log, "--arma-max", "1,1", "--json"]);
    assert_valid("analyze", &analyze);
    // the check can fail: a point with the old keys, or no version, is refused
    let mut old = allan.clone();
    let p = old["allan"]["points"][0].as_object_mut().unwrap();
    let v = p.remove("tau_s").unwrap();
    p.insert("tau".into(), v);
    assert!(!validator("allan").is_valid(&old));
    let mut unversioned = analyze.clone();
    unversioned
        .as_object_mut()
        .unwrap()
        .remove("schema_version");
    assert!(!validator("analyze").is_valid(&unversioned));
    // and a schema names its outputs' version
    let s = json_of(&["schema", "allan"]);
    assert_eq!(
        s["properties"]["schema_version"]["const"],
        gyrolab::core::export::SCHEMA_VERSION
    );
}

#[test]
fn the_other_commands_validate_against_their_schemas() {
    let log = simulated(
        "b.csv",
        &[
            "--duration",
            "300",
            "--n",
            "0.005",
            "--k",
            "1e-4",
            "--seed",
            "4",
        ],
    );
    let log2 = simulated(
        "c.csv",
        &["--duration", "300", "--n", "0.006", "--seed", "5"],
    );
    let (log, log2) = (log.to_str().unwrap(), log2.to_str().unwrap());
    let spec = dir().join("spec.toml");
    std::fs::write(
        &spec,
        "part = \"demo\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0.45\n",
    )
    .unwrap();
    let spec = spec.to_str().unwrap();
    assert_valid("psd", &json_of(&["psd", log, "--json"]));
    assert_valid("check", &json_of(&["check", log, "--spec", spec, "--json"]));
    assert_valid(
        "batch",
        &json_of(&["batch", log, log2, "--spec", spec, "--json"]),
    );
    assert_valid(
        "envelope",
        &json_of(&[
            "envelope",
            "--n",
            "0.005",
            "--runs",
            "3",
            "--duration",
            "60",
            "--json",
        ]),
    );
    assert_valid(
        "theory",
        &json_of(&["theory", "--n", "0.005", "--b", "0.002", "--json"]),
    );
    assert_valid(
        "plan",
        &json_of(&["plan", "--n", "0.005", "--k", "3e-5", "--json"]),
    );
    assert_valid("inspect", &json_of(&["inspect", log, "--json"]));
    // several channels: a six-column CSV
    let six = common::six_axis_csv(&dir().join("six.csv"), 120.0, false);
    assert_valid(
        "inspect",
        &json_of(&["inspect", six.to_str().unwrap(), "--json"]),
    );
    assert_valid(
        "channels",
        &json_of(&[
            "allan",
            six.to_str().unwrap(),
            "--channels",
            "all",
            "--json",
        ]),
    );
}

#[test]
fn an_unknown_schema_name_lists_the_known_ones() {
    let r = bin().args(["schema", "allen"]).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("no output called 'allen'") && e.contains("analyze"),
        "{e}"
    );
    assert!(r.stdout.is_empty());
}
