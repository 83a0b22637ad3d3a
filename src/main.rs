//! gyrolab's binary: parse the command line and run a command.
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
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
