//! gyrolab's binary: parse the command line, then run a command or the window.
//!
//! `gyrolab` opens the window on its start page; `gyrolab gui [FILE]` and `gyrolab FILE` (FILE
//! not a command's name) open straight into a file; anything else is a headless command.
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let commands = [
        "allan",
        "analyze",
        "simulate",
        "bench",
        "kalibr",
        "help",
        "-h",
        "--help",
        "-V",
        "--version",
    ];
    let first = args.get(1).map(|a| a.to_string_lossy().into_owned());
    let gui_file = match first.as_deref() {
        None => Some(None),
        Some("gui") => Some(args.get(2).map(std::path::PathBuf::from)),
        Some(a) if !commands.contains(&a) && !a.starts_with('-') => {
            Some(Some(std::path::PathBuf::from(a)))
        }
        _ => None,
    };
    if let Some(file) = gui_file {
        #[cfg(not(feature = "gui"))]
        {
            let _ = file;
            eprintln!("gyrolab: built without the GUI (feature 'gui'); use a command, see --help");
            return ExitCode::from(2);
        }
        #[cfg(feature = "gui")]
        return match gyrolab::gui::run(file) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("gyrolab: {e}");
                ExitCode::from(2)
            }
        };
    }
    let cli = gyrolab::cli::Cli::parse();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match gyrolab::cli::run(cli, &mut out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gyrolab: {e}");
            ExitCode::from(2)
        }
    }
}
