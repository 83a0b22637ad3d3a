//! The command line: one module per command (its flags, its run and its printers), and here
//! the parser, the dispatch, the error line and what the commands share. Each command maps its
//! flags onto core's settings, asks core (the analysis session for a log) and prints; no
//! default, threshold or format is decided here. Errors about data or files are printed by
//! `main` as one line on stderr, with exit code 2.
use crate::core::allan::family::EstimatorList;
use crate::core::allan::{AllanOptions, TauGrid};
use crate::core::figure::allan::AllanLayers;
use crate::core::figure::{Figure, FigureFormat, FigureSource, write_figure};
use crate::core::files::atomic_write;
use crate::core::filter::kalman::KalmanForm;
use crate::core::log::{self, ChannelSel, ColumnSel, LoadOptions, Quantity};
use crate::core::noise::AllanInput;
use crate::core::noise::AllanReport;
use crate::core::noise::AllanSettings;
use crate::core::noise::MultiReport;
use crate::core::noise::fit::{FitWeights, TermEstimate};
use crate::core::segments::Exclusions;
use crate::core::session::AnalyzeReport;
use crate::core::session::ModelSettings;
use crate::core::session::Settings;
use crate::core::session::settings::{self as defaults, AllGridCap, Cutoff, Decimate};
use crate::core::session::{
    self, KalibrSettings, Session, SessionError, SessionSettings, Setting, Source, TruthSource,
};
use crate::core::simulate::truth::TruthFile;
use crate::core::simulate::{self as sim, ArmaSpec, SimSpec};
use crate::core::timeseries::arma::Order;
use crate::core::timeseries::stationarity::Threshold;
use crate::core::units::{Sensor, Term, Unit};
use clap::{Args, CommandFactory, Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

mod allan;
mod analyze;
mod batch;
mod bench;
mod check;
mod dynamic;
mod envelope;
mod exercise;
mod inspect;
mod kalibr;
mod load;
mod plan;
mod psd;
mod schema;
mod simulate;
mod terms;
mod theory;

pub use allan::*;
pub use analyze::*;
pub use batch::*;
pub use bench::*;
pub use check::*;
pub use dynamic::*;
pub use envelope::*;
pub use exercise::*;
pub use inspect::*;
pub use kalibr::*;
pub use load::*;
pub use plan::*;
pub use psd::*;
use schema::*;
pub use simulate::*;
pub use terms::*;
pub use theory::*;

/// The version `--version` prints: the crate's, and the git commit when built from a checkout
/// (build.rs).
pub const VERSION: &str = match option_env!("GYROLAB_VERSION_LONG") {
    Some(v) => v,
    None => env!("CARGO_PKG_VERSION"),
};

#[derive(Parser, Debug)]
#[command(
    name = "gyrolab",
    version = VERSION,
    about = "Random-error analysis of MEMS gyroscopes: Allan variance, noise terms, simulation"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Allan deviation with confidence intervals and the five noise terms of a log
    Allan(AllanArgs),
    /// The whole method: Allan branch, preprocessing, run test, ACF/PACF, ARMA table, Kalman and
    /// low-pass filters compared (the paper's tables 2–4)
    Analyze(AnalyzeArgs),
    /// Power spectral density of a log by Welch's method, with its 68 % band
    Psd(PsdArgs),
    /// The Allan (or Hadamard) deviation in a sliding window: σ over time and τ, N and B tracks
    Dynamic(DynamicArgs),
    /// Write a simulated gyro log with known noise terms (and FILE.truth.json)
    Simulate(SimulateArgs),
    /// The theoretical Allan deviation of noise terms set by hand (closed forms): each term's
    /// curve with its slope, their sum, and the τ ranges where each dominates
    Theory(TheoryArgs),
    /// The estimator's scatter: M simulated logs of the same terms, the 5–95 % and 16–84 %
    /// bands of their Allan deviations at each τ, and how often their 68 % intervals cover the
    /// truth
    Envelope(EnvelopeArgs),
    /// How long to record: for noise terms set by hand, how precisely a record pins each term
    /// down, and the length a target (within ±x %, or resolved) needs
    Plan(PlanArgs),
    /// An exercise for a course: a simulated static log without its truth (DIR/exercise.csv)
    /// and a separate answer file (DIR/answer.json: the truth and gyrolab's own reading of the
    /// log, with 68 % intervals)
    Exercise(ExerciseArgs),
    /// How a file is read and what in it to read first: sources and topics, the clock (rate,
    /// jitter), gaps, backward and repeated stamps, dropped cells, quantisation, saturation,
    /// motion, and the terms the log is too short for. Exit 0: usable as is; 3: findings to
    /// read; 2: it cannot be read
    Inspect(InspectArgs),
    /// Time the Allan analysis of a file (whole pipeline, as the `allan` command runs it)
    Bench(BenchArgs),
    /// Write Kalibr's IMU noise file (imu.yaml) from the Allan analysis of every IMU axis
    Kalibr(KalibrArgs),
    /// Check a log against a datasheet (a TOML spec): a verdict per axis and term, and an exit
    /// code: 0 every limit passes, 1 one fails, 3 the rest are marginal or unresolved, 2 errors
    Check(CheckArgs),
    /// A lot of units in one run: every file (or every log in a directory) analysed by N
    /// workers, a row per file × axis, the lot's statistics and outliers, verdicts with --spec
    Batch(BatchArgs),
    /// Print the JSON Schema of a command's --json output (allan, channels, analyze, psd, check,
    /// batch, envelope, theory, plan); without a name, list them
    Schema {
        /// the output whose schema to print
        name: Option<String>,
    },
    /// Print a shell completion script (bash, zsh, fish, powershell, elvish) to stdout
    Completions { shell: clap_complete::Shell },
    /// Print the manual page (roff) to stdout: `gyrolab man | man -l -`
    Man,
    /// Open the workbench window (also: `gyrolab` alone, or `gyrolab FILE|DIR`)
    Gui {
        /// a log to open straight away; several logs or a directory open as a lot
        files: Vec<PathBuf>,
        /// a datasheet spec (TOML) to check the lot against
        #[arg(long)]
        spec: Option<PathBuf>,
    },
}

/// The manual page: the top-level page, then each command's synopsis, description and options
/// in sections of their own (one page, so `man -l` shows everything).
pub fn man_page() -> std::io::Result<Vec<u8>> {
    let cmd = Cli::command();
    let mut buf = Vec::new();
    let top = clap_mangen::Man::new(cmd.clone());
    top.render_title(&mut buf)?;
    top.render_name_section(&mut buf)?;
    top.render_synopsis_section(&mut buf)?;
    top.render_description_section(&mut buf)?;
    top.render_options_section(&mut buf)?;
    for sub in cmd.get_subcommands() {
        let name = format!("gyrolab {}", sub.get_name());
        writeln!(buf, ".SH \"{}\"", name.to_uppercase())?;
        let sub = sub.clone().bin_name(name);
        let m = clap_mangen::Man::new(sub);
        // the synopsis and options of the command, without repeating a title
        let mut part = Vec::new();
        m.render_synopsis_section(&mut part)?;
        m.render_description_section(&mut part)?;
        m.render_options_section(&mut part)?;
        // demote the command's sections to subsections of its own
        let text = String::from_utf8_lossy(&part).replace(".SH ", ".SS ");
        buf.extend_from_slice(text.as_bytes());
    }
    top.render_version_section(&mut buf)?;
    Ok(buf)
}

/// Whether `arg` names a subcommand (or clap's `help`): the first argument is then a command,
/// never a file to open.
pub fn is_command(arg: &str) -> bool {
    arg == "help"
        || Cli::command()
            .get_subcommands()
            .any(|c| c.get_name() == arg || c.get_all_aliases().any(|a| a == arg))
}

/// The headless commands, for messages (from clap's definition, so never out of date).
pub fn headless_commands() -> Vec<String> {
    Cli::command()
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .filter(|n| n != "gui")
        .collect()
}

/// Why the window cannot open here, if that is known before trying: no display server to draw
/// on (Linux and the BSDs: neither `DISPLAY` nor `WAYLAND_DISPLAY` is set).
pub fn no_display_reason() -> Option<String> {
    if !cfg!(all(unix, not(target_os = "macos"))) {
        return None;
    }
    let set = |v: &str| std::env::var_os(v).is_some_and(|x| !x.is_empty());
    if set("DISPLAY") || set("WAYLAND_DISPLAY") {
        return None;
    }
    Some(format!(
        "the window needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); the headless commands are {} (see gyrolab --help)",
        headless_commands().join(", ")
    ))
}

/// A session's error as one line: a refusal names the flag that lifts it.
impl From<SessionError> for CliError {
    fn from(e: SessionError) -> Self {
        match e.setting() {
            Some(s) => CliError(format!("{e} ({})", flag_of(s))),
            None => CliError(e.to_string()),
        }
    }
}

/// The flag of a session setting, as an error names it.
fn flag_of(s: Setting) -> &'static str {
    match s {
        Setting::AllowMotion => "--allow-motion writes it anyway",
        Setting::Channels => "--channels",
        Setting::Truth => "--truth",
    }
}

/// A failed command: one line for stderr.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CliError(pub String);

impl CliError {
    fn from<E: std::fmt::Display>(e: E) -> Self {
        CliError(e.to_string())
    }
}

/// Runs a parsed command, writing its output to `out`, and gives the process's exit code: 0,
/// or `check`'s verdict (1 fail, 3 marginal or unresolved); errors are 2.
pub fn run_status(cli: Cli, out: &mut dyn Write) -> Result<u8, CliError> {
    match cli.command {
        Command::Check(c) => check_cmd(&c, out),
        Command::Batch(b) => batch_cmd(&b, out),
        Command::Inspect(i) => inspect_cmd(&i, out),
        command => run(Cli { command }, out).map(|()| 0),
    }
}

/// Runs a parsed command, writing its output to `out`.
pub fn run(cli: Cli, out: &mut dyn Write) -> Result<(), CliError> {
    match cli.command {
        Command::Check(c) => check_cmd(&c, out).map(|_| ()),
        Command::Batch(b) => batch_cmd(&b, out).map(|_| ()),
        Command::Inspect(i) => inspect_cmd(&i, out).map(|_| ()),
        Command::Allan(a) => allan(&a, out),
        Command::Analyze(a) => analyze_cmd(&a, out),
        Command::Psd(p) => psd_cmd(&p, out),
        Command::Dynamic(d) => dynamic_cmd(&d, out),
        Command::Simulate(s) => simulate_cmd(&s, out),
        Command::Theory(t) => theory_cmd(&t, out),
        Command::Plan(p) => plan_cmd(&p, out),
        Command::Exercise(e) => exercise_cmd(&e, out),
        Command::Envelope(e) => envelope_cmd(&e, out),
        Command::Bench(b) => bench(&b, out),
        Command::Kalibr(k) => kalibr_cmd(&k, out),
        Command::Completions { shell } => {
            // into memory first: clap_complete panics on a failed write (a closed pipe)
            let mut buf = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "gyrolab", &mut buf);
            out.write_all(&buf).map_err(io)
        }
        Command::Man => out.write_all(&man_page().map_err(io)?).map_err(io),
        Command::Schema { name } => schema_cmd(name.as_deref(), out),
        Command::Gui { .. } => Err(CliError(
            "the window is opened by the gyrolab binary, not by cli::run".into(),
        )),
    }
}

fn io(e: std::io::Error) -> CliError {
    CliError(format!("cannot write output: {e}"))
}

/// Writes `figs` into `dir` as NAME.EXT; returns the paths written.
fn write_figures(
    figs: &[Figure],
    dir: &std::path::Path,
    format: FigureFormat,
) -> Result<Vec<PathBuf>, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError(format!(
            "{}: cannot create the directory: {e}",
            dir.display()
        ))
    })?;
    let mut out = Vec::new();
    for f in figs {
        let p = dir.join(format!("{}.{}", f.name, format.extension()));
        write_figure(f, format, &p).map_err(CliError::from)?;
        out.push(p);
    }
    Ok(out)
}

/// The format a --plot path names by its extension.
fn plot_format(p: &std::path::Path) -> Result<FigureFormat, CliError> {
    FigureFormat::of_path(p).ok_or_else(|| {
        CliError(format!(
            "{}: --plot writes .png or .svg; name the file with one of them",
            p.display()
        ))
    })
}

fn file_label(p: &std::path::Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

fn fmt_o(v: Option<f64>) -> String {
    v.map(|x| crate::core::units::sig(x, 4))
        .unwrap_or_else(|| "—".into())
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4e}")).unwrap_or_else(|| "—".into())
}
