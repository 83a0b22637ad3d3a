//! Puts the git commit into `gyrolab --version` when built from a checkout (nothing when built
//! from a package, or where git is absent).
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs");
    let commit = Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty());
    if let Some(c) = commit {
        let dirty = Command::new("git")
            .args(["status", "--porcelain", "--untracked-files=no"])
            .output()
            .ok()
            .is_some_and(|o| !o.stdout.is_empty());
        let c = if dirty { format!("{c}-modified") } else { c };
        println!(
            "cargo:rustc-env=GYROLAB_VERSION_LONG={} (git {c})",
            std::env::var("CARGO_PKG_VERSION").unwrap_or_default()
        );
    }
}
