#![allow(clippy::unwrap_used)]
//! Tidy checks in the spirit of rust-analyzer's `tidy.rs`: small tests that read the source tree
//! and fail with a sentence saying what to fix. Each rule is a function over file texts, and each
//! is also run on a made-up violation, so a rule that could never fail would be caught.
//!
//! - core imports no GUI crate (egui, eframe, egui_plot, egui_kittest, rfd);
//! - `std::thread` is used only in the places ARCHITECTURE.md names (the batch workers, the
//!   window's jobs and the Teach view);
//! - every `src/…` path ARCHITECTURE.md names exists.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file below `dir`, with its path relative to the crate root and its text.
fn sources(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(root()).unwrap().display().to_string();
                out.push((rel, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// The code of a file without its comments (a line's text after `//` is dropped).
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split("//").next().unwrap_or("")))
}

const GUI_CRATES: [&str; 5] = ["egui", "eframe", "egui_plot", "egui_kittest", "rfd"];

/// Lines of `files` that name a GUI crate as a path root.
fn gui_imports(files: &[(String, String)]) -> Vec<String> {
    let mut bad = Vec::new();
    for (path, text) in files {
        for (n, line) in code_lines(text) {
            for c in GUI_CRATES {
                let named = line.match_indices(&format!("{c}::")).any(|(i, _)| {
                    i == 0
                        || !line[..i]
                            .ends_with(|ch: char| ch.is_alphanumeric() || ch == '_' || ch == ':')
                });
                if named {
                    bad.push(format!("{path}:{n}: {}", line.trim()));
                }
            }
        }
    }
    bad
}

/// Files of `files` that use `std::thread` and are not in `allowed`.
fn thread_users(files: &[(String, String)], allowed: &[&str]) -> Vec<String> {
    files
        .iter()
        .filter(|(p, t)| {
            !allowed.contains(&p.as_str()) && code_lines(t).any(|(_, l)| l.contains("std::thread"))
        })
        .map(|(p, _)| p.clone())
        .collect()
}

/// The `src/…` paths a text names in backquotes that do not exist below `root`.
fn missing_paths(text: &str, root: &Path) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|s| s.starts_with("src/") && !s.contains(' '))
        .filter(|s| !root.join(s.split("::").next().unwrap()).exists())
        .map(str::to_string)
        .collect()
}

/// Where ARCHITECTURE.md allows threads: core's batch workers (each file single-threaded, a
/// lot's parallelism is its workers'), the window's jobs and the Teach view's.
const THREAD_PLACES: [&str; 3] = ["src/core/batch.rs", "src/gui/mod.rs", "src/gui/teach.rs"];

#[test]
fn core_imports_no_gui_crate() {
    let bad = gui_imports(&sources(&root().join("src/core")));
    assert!(
        bad.is_empty(),
        "core must stay headless: move these uses of a GUI crate into src/gui/:\n{}",
        bad.join("\n")
    );
    // the rule can fail
    let made_up = vec![(
        "src/core/x.rs".to_string(),
        "use egui::Ui;\nfn f() { let _ = eframe::run_native; } // egui:: in a comment is fine\nlet x = my_egui::y;".to_string(),
    )];
    assert_eq!(
        gui_imports(&made_up).len(),
        2,
        "{:?}",
        gui_imports(&made_up)
    );
}

#[test]
fn threads_only_where_architecture_md_says() {
    let arch = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    for p in THREAD_PLACES {
        assert!(
            arch.contains(p),
            "ARCHITECTURE.md must name {p}, a place with threads"
        );
    }
    let bad = thread_users(&sources(&root().join("src")), &THREAD_PLACES);
    assert!(
        bad.is_empty(),
        "std::thread outside the places ARCHITECTURE.md names ({THREAD_PLACES:?}): use rayon, or name the new place in ARCHITECTURE.md and here: {bad:?}"
    );
    let made_up = vec![(
        "src/core/live.rs".to_string(),
        "fn f() { std::thread::spawn(|| {}); }".to_string(),
    )];
    assert_eq!(thread_users(&made_up, &THREAD_PLACES), ["src/core/live.rs"]);
}

#[test]
fn every_path_in_architecture_md_exists() {
    let arch = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let missing = missing_paths(&arch, &root());
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md names paths that do not exist (moved or removed?): {missing:?}"
    );
    assert_eq!(
        missing_paths("see `src/core/nowhere.rs` and `src/core/units.rs`", &root()),
        ["src/core/nowhere.rs"]
    );
}
