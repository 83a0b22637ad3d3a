#![allow(clippy::unwrap_used)]
//! Tidy checks in the spirit of rust-analyzer's `tidy.rs`: small tests that read the source tree
//! and fail with a sentence saying what to fix. Each rule is a function over file texts, and each
//! is also run on a made-up violation, so a rule that could never fail would be caught.
//!
//! - core imports no GUI crate (egui, eframe, egui_plot, egui_kittest, rfd);
//! - `std::thread` is used only in the places ARCHITECTURE.md names (the batch workers, the
//!   window's jobs and the Teach view);
//! - every `src/…` path ARCHITECTURE.md names exists, and every room of core is in its code map;
//! - no import cycle between core's rooms (of any length);
//! - no public core function returns a `String` error.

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
/// lot's parallelism is its workers'), the window's jobs (the Teach view's among them) and
/// the text reader's gzip inflater.
const THREAD_PLACES: [&str; 3] = [
    "src/core/session/lot.rs",
    "src/gui/jobs.rs",
    "src/core/log/csv.rs",
];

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

/// The room of a file below `src/core/`: its first path component (`noise` for
/// `src/core/noise/fit.rs`, `units` for `src/core/units.rs`); None for `src/core/mod.rs`.
fn room_of(path: &str) -> Option<&str> {
    let rest = path.strip_prefix("src/core/")?;
    let first = rest.split('/').next()?;
    let room = first.strip_suffix(".rs").unwrap_or(first);
    (room != "mod").then_some(room)
}

/// The code of a file before its test module (tests may use any room: a simulator's data, a
/// report to check).
fn non_test_code(text: &str) -> &str {
    text.split("#[cfg(test)]").next().unwrap_or(text)
}

/// Each room's rooms, from `crate::core::ROOM` paths in its code (comments and tests left out),
/// and `super::ROOM` in core's own single files.
fn room_graph(
    files: &[(String, String)],
) -> std::collections::BTreeMap<String, std::collections::BTreeSet<String>> {
    let mut g: std::collections::BTreeMap<String, std::collections::BTreeSet<String>> =
        Default::default();
    let rooms: std::collections::BTreeSet<String> = files
        .iter()
        .filter_map(|(p, _)| room_of(p).map(str::to_string))
        .collect();
    for (path, text) in files {
        let Some(room) = room_of(path) else { continue };
        let single = !path["src/core/".len()..].contains('/');
        let deps = g.entry(room.to_string()).or_default();
        for (_, line) in code_lines(non_test_code(text)) {
            let mut named = Vec::new();
            for (i, _) in line.match_indices("crate::core::") {
                named.push(&line[i + "crate::core::".len()..]);
            }
            if single {
                for (i, _) in line.match_indices("super::") {
                    if i == 0
                        || !line[..i]
                            .ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':')
                    {
                        named.push(&line[i + "super::".len()..]);
                    }
                }
            }
            for rest in named {
                let target: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if target != room && rooms.contains(&target) {
                    deps.insert(target);
                }
            }
        }
    }
    g
}

/// Every import cycle between rooms, of any length, each as `a → b → … → a` (found by a
/// depth-first search from each room; each cycle reported once, from its smallest room).
fn room_cycles(
    g: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>,
) -> Vec<String> {
    fn walk(
        g: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>,
        start: &str,
        path: &mut Vec<String>,
        out: &mut Vec<String>,
    ) {
        let last = path.last().unwrap().clone();
        for next in g.get(&last).into_iter().flatten() {
            if next == start {
                out.push(format!("{} → {start}", path.join(" → ")));
            } else if next.as_str() > start && !path.contains(next) {
                path.push(next.clone());
                walk(g, start, path, out);
                path.pop();
            }
        }
    }
    let mut out = Vec::new();
    for start in g.keys() {
        walk(g, start, &mut vec![start.clone()], &mut out);
    }
    out
}

#[test]
fn no_import_cycle_between_rooms() {
    let files = sources(&root().join("src/core"));
    let g = room_graph(&files);
    let cycles = room_cycles(&g);
    assert!(
        cycles.is_empty(),
        "core's rooms import each other in a cycle; move the shared item down into the lower room (ARCHITECTURE.md lists their order):\n{}",
        cycles.join("\n")
    );
    // the rule can fail: a cycle of three rooms, one through `super::` in a single-file room,
    // and a test module's use of a higher room (allowed)
    let made_up = vec![
        (
            "src/core/a/mod.rs".to_string(),
            "use crate::core::b::X;".to_string(),
        ),
        (
            "src/core/b/x.rs".to_string(),
            "fn f() { crate::core::c::g() }".to_string(),
        ),
        (
            "src/core/c.rs".to_string(),
            "use super::a::Y; // crate::core::d::Z".to_string(),
        ),
        (
            "src/core/d.rs".to_string(),
            "fn h() {}\n#[cfg(test)]\nmod tests { use crate::core::a::Y; }".to_string(),
        ),
    ];
    assert_eq!(room_cycles(&room_graph(&made_up)), ["a → b → c → a"]);
}

/// Public functions of `files` (before their tests) whose result's error is a `String`.
fn string_errors(files: &[(String, String)]) -> Vec<String> {
    let mut bad = Vec::new();
    for (path, text) in files {
        let code: String = code_lines(non_test_code(text))
            .map(|(_, l)| format!("{l}\n"))
            .collect();
        for (i, _) in code.match_indices("pub fn ") {
            let sig_end = code[i..].find(['{', ';']).map_or(code.len(), |e| i + e);
            let sig: String = code[i..sig_end]
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            let Some(ret) = sig.split("->").nth(1) else {
                continue;
            };
            if ret.trim_start().starts_with("Result<") && ret.trim_end().ends_with(", String>") {
                let name: String = sig["pub fn ".len()..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                bad.push(format!("{path}: {name}"));
            }
        }
    }
    bad
}

#[test]
fn no_public_core_function_returns_a_string_error() {
    let bad = string_errors(&sources(&root().join("src/core")));
    assert!(
        bad.is_empty(),
        "public core functions return String errors; give each a thiserror type whose variants say what went wrong:\n{}",
        bad.join("\n")
    );
    let made_up = vec![(
        "src/core/x.rs".to_string(),
        "pub fn a(\n    x: f64,\n) -> Result<Vec<f64>, String> {\n}\npub fn b() -> Result<(), XError> {}\nfn c() -> Result<(), String> {}\n#[cfg(test)]\nmod t { pub fn d() -> Result<(), String> {} }".to_string(),
    )];
    assert_eq!(string_errors(&made_up), ["src/core/x.rs: a"]);
}

/// The rooms of core (folders and single files) that ARCHITECTURE.md's code map does not name
/// as `src/core/ROOM/` or `src/core/ROOM.rs`.
fn rooms_not_in(arch: &str, files: &[(String, String)]) -> Vec<String> {
    let mut rooms: Vec<(String, bool)> = files
        .iter()
        .filter_map(|(p, _)| {
            let room = room_of(p)?;
            Some((room.to_string(), p["src/core/".len()..].contains('/')))
        })
        .collect();
    rooms.sort();
    rooms.dedup();
    rooms
        .into_iter()
        .filter(|(r, folder)| {
            let named = if *folder {
                format!("`src/core/{r}/`")
            } else {
                format!("`src/core/{r}.rs`")
            };
            !arch.contains(&named)
        })
        .map(|(r, _)| r)
        .collect()
}

#[test]
fn every_room_is_in_architecture_md() {
    let arch = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let missing = rooms_not_in(&arch, &sources(&root().join("src/core")));
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md's code map must name every room of core (as `src/core/ROOM/` or `src/core/ROOM.rs`): add {missing:?}"
    );
    let made_up = vec![
        ("src/core/units.rs".to_string(), String::new()),
        ("src/core/live/mod.rs".to_string(), String::new()),
    ];
    assert_eq!(
        rooms_not_in("- `src/core/units.rs` — units", &made_up),
        ["live"]
    );
}
