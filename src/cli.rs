//! The headless commands: `allan`, `simulate`, `bench`. Errors about data or files are printed by
//! `main` as one line on stderr, with exit code 2.

use crate::core::allan::family::{self, EstimatorList};
use crate::core::allan::{AllanOptions, TauGrid};
use crate::core::arma::Order;
use crate::core::export::atomic_write;
use crate::core::figure::allan::AllanLayers;
use crate::core::figure::{Figure, FigureFormat, FigureSource, write_figure};
use crate::core::kalman::KalmanForm;
use crate::core::log::{self, ChannelSel, ColumnSel, LoadOptions, Quantity};
use crate::core::noise_terms::{FitWeights, TermEstimate};
use crate::core::pipeline::settings::{self as defaults, AllGridCap, Cutoff, Decimate};
use crate::core::pipeline::truth::TruthFile;
use crate::core::pipeline::{
    self as pipeline, AllanInput, AllanReport, AllanSettings, AnalyzeReport, ModelSettings,
    MultiReport, Settings,
};
use crate::core::session::{
    self, KalibrSettings, Session, SessionError, SessionSettings, Setting, Source, TruthSource,
};
use crate::core::simulate::{self, ArmaSpec, SimSpec};
use crate::core::stationarity::Threshold;
use crate::core::units::{Sensor, Term, Unit};
use clap::{Args, CommandFactory, Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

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

#[derive(Args, Debug)]
pub struct KalibrArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// write the YAML here (atomically) instead of to standard output
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// where N and K come from: slopes (IEEE 952 read-off, as allan_variance_ros) or fit
    #[arg(long, default_value_t = crate::core::kalibr::KalibrFrom::default())]
    pub from: crate::core::kalibr::KalibrFrom,
    /// the axis to take (x, y, z or a channel name); default: the largest value over the axes
    #[arg(long)]
    pub axis: Option<String>,
    /// the `rostopic` to write (default: the log's IMU topic, or /imu0 for non-ROS logs)
    #[arg(long)]
    pub rostopic: Option<String>,
    /// channels of a text log: a list of names (default: the columns whose names say gyro/acc)
    #[arg(long, conflicts_with = "column")]
    pub channels: Option<String>,
    /// the curve N and K come from: oadev (default), or mdev, hdev, ohdev, totdev, htotdev,
    /// theo1 or theoh with their own relations (ohdev: K free of a rate ramp; theoh: to 0.75
    /// of the record)
    #[arg(long)]
    pub terms_from: Option<String>,
    /// write the file even when the log seems to move (its numbers then describe the motion)
    #[arg(long)]
    pub allow_motion: bool,
}

/// How to read a log.
#[derive(Args, Debug, Clone)]
pub struct LoadArgs {
    /// the log: .csv, .txt, .csv.gz, .npy, a ROS 1 bag (.bag), MCAP (.mcap) or PX4 ULog (.ulg)
    #[arg(required_unless_present = "sample")]
    pub file: Option<PathBuf>,
    /// the bundled sample instead of a file: a static gyro, 2 h at 100 Hz with all five terms,
    /// made in memory by the simulator (the same samples as sample-data/static_100hz_2h.csv.gz)
    #[arg(long, conflicts_with_all = ["file", "column", "time_column", "rate", "units", "topic"])]
    pub sample: bool,
    /// data column: header name or 0-based index (default: first numeric non-time column)
    #[arg(long)]
    pub column: Option<String>,
    /// time column: name or index (default: a header cell called t, time, t_s, timestamp …)
    #[arg(long)]
    pub time_column: Option<String>,
    /// sample rate in Hz (required without a time column; overrides it otherwise)
    #[arg(long)]
    pub rate: Option<f64>,
    /// units of the data: one unit (deg/s, rad/s, deg/h; m/s^2, g, mg) or per group,
    /// "gyro=deg/s,accel=g". Text/.npy default deg/s and m/s²; ROS and PX4 logs are rad/s and
    /// m/s², and a unit given here converts them
    #[arg(long)]
    pub units: Option<UnitsArg>,
    /// IMU source of a ROS or PX4 log: topic (/imu/data) or PX4 topic/instance (sensor_gyro/1);
    /// default: the one with the most messages (list them with --channels list)
    #[arg(long)]
    pub topic: Option<String>,
    /// what the column holds: rate, angle (integrated) or increment (delta angle per sample)
    #[arg(long, default_value = "rate")]
    pub quantity: Quantity,
}

impl LoadArgs {
    /// The file named, or the sample's name.
    pub fn path(&self) -> PathBuf {
        match &self.file {
            Some(f) if !self.sample => f.clone(),
            _ => PathBuf::from(simulate::SAMPLE_NAME),
        }
    }

    /// The one series asked for: the file's, or the bundled sample made in memory.
    pub fn load(&self) -> Result<log::Series, CliError> {
        match &self.file {
            Some(f) if !self.sample => log::load(f, &self.options()).map_err(CliError::from),
            _ => sample_series(),
        }
    }

    /// The source named: the file, or the bundled sample.
    pub fn source(&self) -> Source {
        match &self.file {
            Some(f) if !self.sample => Source::File(f.clone()),
            _ => Source::Sample,
        }
    }

    /// A session on the source with `settings` (its load options these flags').
    pub fn session(&self, settings: SessionSettings) -> Result<Session, CliError> {
        Session::open(
            self.source(),
            SessionSettings {
                load: self.options(),
                ..settings
            },
            None,
        )
        .map_err(CliError::from)
    }

    /// Several channels of the file (the sample has one).
    pub fn load_channels(&self, sel: &ChannelSel) -> Result<Vec<log::Series>, CliError> {
        self.file_only()
            .and_then(|f| log::load_channels(f, &self.options(), sel).map_err(CliError::from))
    }

    fn file_only(&self) -> Result<&std::path::Path, CliError> {
        match &self.file {
            Some(f) if !self.sample => Ok(f),
            _ => Err(CliError(
                "the bundled sample is one gyro channel: --channels and kalibr need a log with several axes"
                    .into(),
            )),
        }
    }

    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            column: self.column.as_deref().map(ColumnSel::parse),
            time_column: self.time_column.as_deref().map(ColumnSel::parse),
            rate_hz: self.rate,
            units: self.units.and_then(|u| u.gyro.or(u.single)),
            accel_units: self.units.and_then(|u| u.accel.or(u.single)),
            quantity: self.quantity,
            topic: self.topic.clone(),
            cancel: None,
        }
    }
}

/// The bundled sample as `load` would return it ([`session::sample_series`]).
pub fn sample_series() -> Result<log::Series, CliError> {
    session::sample_series().map_err(CliError::from)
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

/// `--units`: one unit, or "gyro=U,accel=U".
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UnitsArg {
    pub single: Option<Unit>,
    pub gyro: Option<Unit>,
    pub accel: Option<Unit>,
}

impl std::str::FromStr for UnitsArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut u = UnitsArg::default();
        if !s.contains('=') {
            u.single = Some(s.parse()?);
            return Ok(u);
        }
        for part in s.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("'{part}': expected gyro=UNIT or accel=UNIT"))?;
            let unit: Unit = v.parse()?;
            let want = match k.trim() {
                "gyro" => Sensor::Gyro,
                "accel" | "acc" => Sensor::Accel,
                o => return Err(format!("unknown group '{o}': expected gyro or accel")),
            };
            if unit.sensor() != want {
                return Err(format!(
                    "{} is not a {} unit",
                    unit,
                    if want == Sensor::Gyro {
                        "gyro (deg/s, rad/s, deg/h)"
                    } else {
                        "accelerometer (m/s^2, g, mg)"
                    }
                ));
            }
            match want {
                Sensor::Gyro => u.gyro = Some(unit),
                Sensor::Accel => u.accel = Some(unit),
            }
        }
        Ok(u)
    }
}

#[derive(Args, Debug)]
pub struct AllanArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// the Allan deviation (oadev = overlapping, adev = non-overlapping, the paper's eq. 1–2),
    /// optionally with other members of the family to compute beside it, comma-separated:
    /// mdev (modified Allan: tells white from flicker angle noise), tdev (time deviation: the
    /// angle error of averaging over τ), hdev / ohdev (Hadamard: blind to a rate ramp and a slow
    /// thermal drift, so K shows), mtie / tierms (the largest and the rms angle change over a
    /// window of τ), totdev / mtotdev / ttotdev / htotdev (total: the record extended by
    /// reflection, more degrees of freedom at long τ), theo1 / theoh (Thêo1 at τ = 0.75·m·τ₀,
    /// to 0.75 of the record, bias-corrected by noise type; ThêoH: OADEV, then Thêo1). The
    /// noise terms are fitted to the Allan deviation; the others go to
    /// `deviations` in the JSON. A list without adev or oadev (`--estimator ohdev`) skips the
    /// Allan curve (`allan` only; `allan.points` empty) and takes the noise terms from its first
    /// mdev, hdev or ohdev
    #[arg(long, default_value_t = EstimatorList::default())]
    pub estimator: EstimatorList,
    /// the curve the noise terms come from (default: the Allan deviation of --estimator):
    /// mdev, hdev, ohdev, totdev, htotdev, theo1 or theoh, fitted and read off with that
    /// estimator's own relations (the
    /// Hadamard ones have no R: a rate ramp does not bias their K); the per-axis table, the
    /// figure's lines and Kalibr's file then use them
    #[arg(long)]
    pub terms_from: Option<String>,
    /// tau grid: octave, decade, all or log:N
    #[arg(long, default_value_t = AllanOptions::default().grid)]
    pub taus: TauGrid,
    /// above this many samples, --taus all becomes log:50 (0: never)
    #[arg(long, default_value_t = defaults::ALL_GRID_CAP.above)]
    pub all_grid_cap: usize,
    /// delete 3σ outliers before the analysis (the paper's section 3.1, first step)
    #[arg(long)]
    pub remove_outliers: bool,
    /// weights of the five-term fit: edf (inverse variance of each point) or uniform (the paper's)
    #[arg(long, default_value_t = FitWeights::default())]
    pub fit_weights: FitWeights,
    /// print one JSON object instead of tables
    #[arg(long)]
    pub json: bool,
    /// analyse several channels at once: gyro, accel, all, a list of column/channel names, or
    /// `list` to show the IMU sources and channels of the file (exclusive with --column)
    #[arg(long, conflicts_with = "column")]
    pub channels: Option<String>,
    /// write the Allan figure (with --channels: every gyro axis, or every accelerometer axis of a
    /// log without gyros) to this .png or .svg file
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// a guided reading after the tables: each slope region and what it means, how each term
    /// was read, where few clusters remain (and on --plot's figure: the regions shaded and named,
    /// the read-off points marked)
    #[arg(long, conflicts_with_all = ["json", "channels"])]
    pub explain: bool,
}

#[derive(Args, Debug)]
pub struct PsdArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// samples a segment (default: the largest power of two giving 16 half-overlapped
    /// segments, at most 65536)
    #[arg(long)]
    pub segment: Option<usize>,
    /// overlap of neighbouring segments, a fraction of the segment in [0, 1)
    #[arg(long, default_value_t = crate::core::spectrum::DEFAULT_OVERLAP)]
    pub overlap: f64,
    /// the taper: hann, hamming, blackman or rect
    #[arg(long, default_value_t = crate::core::spectrum::Window::default())]
    pub window: crate::core::spectrum::Window,
    /// removed from each segment: none, constant (its mean) or linear
    #[arg(long, default_value_t = crate::core::spectrum::Detrend::default())]
    pub detrend: crate::core::spectrum::Detrend,
    /// print one JSON object instead of a table
    #[arg(long)]
    pub json: bool,
    /// write the spectrum figure (with the five-term fit's term PSDs) to this .png or .svg file
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub allan: AllanArgs,
    /// model the series as read (mean removed) instead of the section 3.1 preprocessing
    #[arg(long)]
    pub no_preprocess: bool,
    /// order of the polynomial trend removed by preprocessing
    #[arg(long, default_value_t = defaults::DEFAULT_TREND_ORDER)]
    pub trend_order: usize,
    /// block means of K samples before modelling (the model lives at rate/K); auto: down to
    /// about 10 Hz (K = round(rate/10)); 1: model at the log's rate
    #[arg(long, default_value_t = Decimate::Auto)]
    pub decimate: Decimate,
    /// largest ARMA orders "P,Q" of the AIC table
    #[arg(long, default_value_t = defaults::DEFAULT_ARMA_MAX)]
    pub arma_max: Order,
    /// segments of the run test
    #[arg(long, default_value_t = defaults::DEFAULT_SEGMENTS)]
    pub segments: usize,
    /// significance of the run test
    #[arg(long, default_value_t = defaults::DEFAULT_ALPHA)]
    pub alpha: f64,
    /// run-test threshold: midrange ((max+min)/2, the paper's) or median
    #[arg(long, default_value_t = Threshold::default())]
    pub threshold: Threshold,
    /// lags of the ACF/PACF
    #[arg(long, default_value_t = defaults::DEFAULT_LAGS)]
    pub lags: usize,
    /// lags of the residual diagnostics' Ljung–Box table (p-values at 1…N, p + q removed)
    #[arg(long, default_value_t = defaults::DEFAULT_LJUNG_BOX_LAGS)]
    pub ljung_box_lags: usize,
    /// Kalman measurement variance R (units² per modelling sample); default N² · rate/K
    #[arg(long)]
    pub kalman_r: Option<f64>,
    /// factor on the model's σ² in the Kalman Q
    #[arg(long, default_value_t = defaults::DEFAULT_KALMAN_Q_SCALE)]
    pub kalman_q_scale: f64,
    /// write every figure to DIR/NAME.EXT (created if missing): allan, allan_axes (multi-axis
    /// logs), psd, traces_raw, traces_model, acf, pacf, runtest, and the selected model's
    /// residual diagnostics: resid, resid_hist, qq, ljung_box, roots
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// format of --figures: png or svg
    #[arg(long, default_value_t = FigureFormat::Png, requires = "figures")]
    pub figure_format: FigureFormat,
    /// state space: harvey (correct) or paper (the paper's, which drops the MA term)
    #[arg(long, default_value_t = KalmanForm::default())]
    pub kalman_form: KalmanForm,
    /// ARMA order "P,Q" for the filter (default: best by AIC)
    #[arg(long)]
    pub model: Option<Order>,
    /// low-pass cut-off in Hz (default: a tenth of the modelling rate)
    #[arg(long)]
    pub lowpass_hz: Option<f64>,
    /// a simulator truth file: adds RMSE and delay against the true rate (default: the
    /// FILE.truth.json beside the log, where `gyrolab simulate` wrote one, as the window reads it)
    #[arg(long, conflicts_with = "no_truth")]
    pub truth: Option<PathBuf>,
    /// ignore a truth file beside the log
    #[arg(long)]
    pub no_truth: bool,
}

/// The five noise terms, in native units (the rate's unit U), as `simulate`, `theory` and
/// `envelope` take them (0: absent).
#[derive(Args, Debug, Clone, Copy)]
pub struct TermArgs {
    /// quantization noise Q (native units, e.g. deg)
    #[arg(long, default_value_t = 0.0)]
    pub q: f64,
    /// angle random walk N (e.g. deg/√s)
    #[arg(long, default_value_t = 0.0)]
    pub n: f64,
    /// bias instability B (e.g. deg/s)
    #[arg(long, default_value_t = 0.0)]
    pub b: f64,
    /// rate random walk K (e.g. deg/s/√s)
    #[arg(long, default_value_t = 0.0)]
    pub k: f64,
    /// rate ramp R (e.g. deg/s²)
    #[arg(long, default_value_t = 0.0)]
    pub r: f64,
}

impl TermArgs {
    /// A static simulation of these terms.
    pub fn sim_spec(&self, rate_hz: f64, duration_s: f64, units: Unit, seed: u64) -> SimSpec {
        SimSpec {
            rate_hz,
            duration_s,
            units,
            q: self.q,
            n: self.n,
            b: self.b,
            k: self.k,
            r: self.r,
            seed,
            ..Default::default()
        }
    }

    /// The theory of these terms (no Gauss–Markov term, no sine).
    pub fn theory_spec(&self, rate_hz: f64, duration_s: f64) -> crate::core::theory::TheorySpec {
        crate::core::theory::TheorySpec {
            q: self.q,
            n: self.n,
            b: self.b,
            k: self.k,
            r: self.r,
            rate_hz,
            duration_s,
            ..Default::default()
        }
    }
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// output file: .csv, .csv.gz or .npy (the truth goes to OUT.truth.json)
    #[arg(long)]
    pub out: PathBuf,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// duration in seconds (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    #[command(flatten)]
    pub terms: TermArgs,
    /// constant bias (rate units)
    #[arg(long, default_value_t = 0.0)]
    pub bias: f64,
    /// an ARMA component, "ar=a1,a2;ma=b1;sigma2=s"
    #[arg(long)]
    pub arma: Option<ArmaSpec>,
    /// fraction of samples made outliers
    #[arg(long, default_value_t = 0.0)]
    pub outliers: f64,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    #[arg(long, default_value_t = crate::core::session::defaults::SEED)]
    pub seed: u64,
    /// a motion profile: "sine:AMP,HZ" or "steps:DUR=RATE,DUR=RATE,…" (adds a true_rate column)
    #[arg(long)]
    pub motion: Option<simulate::Motion>,
}

#[derive(Args, Debug)]
pub struct EnvelopeArgs {
    #[command(flatten)]
    pub terms: TermArgs,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// record length of each run (s; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    /// number of simulated runs
    #[arg(long, default_value_t = crate::core::session::defaults::ENVELOPE_RUNS)]
    pub runs: usize,
    /// the first run's seed (the others follow it)
    #[arg(long, default_value_t = crate::core::session::defaults::SEED)]
    pub seed: u64,
    /// the Allan deviation: oadev (overlapping) or adev (non-overlapping)
    #[arg(long, default_value = "oadev")]
    pub estimator: crate::core::allan::Estimator,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    /// JSON: {"taus", "theory", "ideal", "p05", "p16", "p50", "p84", "p95", "coverage68",
    /// "clusters", "coverage68_pooled", "runs", "estimator"}
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct TheoryArgs {
    #[command(flatten)]
    pub terms: TermArgs,
    /// a first-order Gauss–Markov term: its standard deviation (rate units; needs --gm-tau)
    #[arg(long, requires = "gm_tau")]
    pub gm_sigma: Option<f64>,
    /// the Gauss–Markov term's correlation time (s)
    #[arg(long, requires = "gm_sigma")]
    pub gm_tau: Option<f64>,
    /// a sinusoidal disturbance: its amplitude (rate units; needs --sine-freq)
    #[arg(long, requires = "sine_freq")]
    pub sine_amp: Option<f64>,
    /// the sinusoid's frequency (Hz, below Nyquist)
    #[arg(long, requires = "sine_amp")]
    pub sine_freq: Option<f64>,
    /// sample rate (Hz): τ₀ and the flicker cut-off (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// record length (s): the curve runs to a quarter of it (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    /// points per decade of τ
    #[arg(long, default_value_t = crate::core::session::defaults::THEORY_PER_DECADE as u16, value_parser = clap::value_parser!(u16).range(1..=1000))]
    pub per_decade: u16,
    /// also write the figure: each term dashed with its slope, the sum, the dominant terms named
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// JSON: {"taus", "theory", "terms": [{"name", "slope", "adev"}], "regions", "unit"}
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ExerciseArgs {
    /// the folder to write exercise.csv and answer.json into (made if missing)
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub terms: TermArgs,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// duration in seconds (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    #[arg(long, default_value_t = crate::core::session::defaults::EXERCISE_SEED)]
    pub seed: u64,
    /// replace an exercise already in the folder
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    pub terms: TermArgs,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// the record length to judge (s; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    /// the term to plan for: Q, N, B, K or R (default: every term set)
    #[arg(long, value_parser = parse_term)]
    pub term: Option<Term>,
    /// the target: the term's 68 % interval within ±PCT % of its value
    #[arg(long, value_name = "PCT", conflicts_with = "resolved")]
    pub within: Option<f64>,
    /// the target: the term resolved (68 % interval excludes 0, half-width under 50 %); the
    /// default
    #[arg(long)]
    pub resolved: bool,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    /// also write the figure: each term's interval against record length, the target, this
    /// record
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// JSON: {"sentence", "plans": [{"term", "target", "duration_s", "current", "proposed",
    /// "curve"}]}
    #[arg(long)]
    pub json: bool,
}

fn parse_term(s: &str) -> Result<Term, String> {
    [Term::Q, Term::N, Term::B, Term::K, Term::R]
        .into_iter()
        .find(|t| t.name().eq_ignore_ascii_case(s.trim()))
        .ok_or_else(|| format!("{s:?} is not a noise term (Q, N, B, K or R)"))
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// the datasheet spec (TOML; `--spec-template` prints a commented one)
    #[arg(long, required_unless_present = "spec_template")]
    pub spec: Option<PathBuf>,
    /// print a commented spec template and exit
    #[arg(long, exclusive = true)]
    pub spec_template: bool,
    /// channels to check: gyro, accel, all, or a list of column/channel names (default: all the
    /// IMU axes of the log)
    #[arg(long, conflicts_with = "column")]
    pub channels: Option<String>,
    /// what is compared: slopes (IEEE 952 read-off: N at τ = 1 s, σ_min, K at τ = 3 s) or fit
    #[arg(long, default_value_t = crate::core::spec::From::default())]
    pub from: crate::core::spec::From,
    /// write the Allan figure of the gyro axes (or the accelerometer's, for a log without
    /// gyros) with the curve the datasheet implies, dashed, to this .png or .svg file
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// write a one-page self-contained HTML report (verdicts, tables, the figure) here,
    /// atomically
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// print one JSON object instead of the summary
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// the logs, or directories of logs
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// a datasheet spec: each unit's verdicts, and the lot's
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// what the rows and the check take: slopes (IEEE 952 read-off) or fit (the five-term fit)
    #[arg(long, default_value_t = crate::core::spec::From::default())]
    pub from: crate::core::spec::From,
    /// channels: gyro, accel, all, or a list of names (default: all the IMU axes)
    #[arg(long)]
    pub channels: Option<String>,
    /// sample rate (Hz) of logs without timestamps
    #[arg(long)]
    pub rate: Option<f64>,
    /// units: one for all, or gyro=U,accel=U
    #[arg(long)]
    pub units: Option<UnitsArg>,
    /// workers (each file is analysed on one of them)
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// write the per-file × axis table here as CSV (atomically)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// one JSON object: files, lot statistics, verdict
    #[arg(long, conflicts_with = "jsonl")]
    pub json: bool,
    /// one JSON object per file as it finishes, then one summary object
    #[arg(long)]
    pub jsonl: bool,
    /// write the lot's one-page self-contained HTML report here, atomically
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// repetitions (the best time is reported)
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// time several channels analysed together (as `allan --channels`; the thread count is
    /// RAYON_NUM_THREADS, default the number of cores)
    #[arg(long, conflicts_with = "column")]
    pub channels: Option<String>,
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
        command => run(Cli { command }, out).map(|()| 0),
    }
}

/// Runs a parsed command, writing its output to `out`.
pub fn run(cli: Cli, out: &mut dyn Write) -> Result<(), CliError> {
    match cli.command {
        Command::Check(c) => check_cmd(&c, out).map(|_| ()),
        Command::Batch(b) => batch_cmd(&b, out).map(|_| ()),
        Command::Allan(a) => allan(&a, out),
        Command::Analyze(a) => analyze_cmd(&a, out),
        Command::Psd(p) => psd_cmd(&p, out),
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

/// Loads the chosen channels and analyses each, as `allan --channels` does.
pub fn channels_run(a: &AllanArgs, sel: &ChannelSel) -> Result<MultiReport, CliError> {
    let mut settings = allan_settings(a)?;
    // the axes' figure and table are read against the Allan curves
    settings.allan_curve = true;
    let series = a.load.load_channels(sel)?;
    pipeline::channels_report(series, &settings).map_err(CliError::from)
}

fn list_cmd(a: &AllanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let sources = log::list_sources(a.load.file_only()?).map_err(CliError::from)?;
    if a.json {
        crate::core::export::write_json(&mut *out, &serde_json::json!({ "sources": sources }))
            .map_err(CliError::from)?;
        return Ok(());
    }
    for s in &sources {
        if s.format == "columns" {
            writeln!(out, "{}: columns {}", s.name, s.channels.join(", ")).map_err(io)?;
            continue;
        }
        writeln!(
            out,
            "{:<24} {:<20} {:>8} msgs {:>10} Hz  {}  [{}]{}",
            s.name,
            s.message_type,
            s.messages,
            s.rate_hz
                .map(|r| crate::core::units::sig(r, 5))
                .unwrap_or("—".into()),
            s.channels.join(","),
            s.clock,
            s.detail
                .as_ref()
                .map(|d| format!("  {d}"))
                .unwrap_or_default()
        )
        .map_err(io)?;
    }
    Ok(())
}

fn print_multi(rep: &MultiReport, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "{}{}",
        rep.input.path,
        rep.input
            .topic
            .as_ref()
            .map(|t| format!("  [{t}]"))
            .unwrap_or_default()
    )?;
    if let Some(src) = &rep.input.imu_source {
        writeln!(out, "  {src}")?;
    }
    for w in &rep.input.warnings {
        writeln!(out, "  ! {w}")?;
    }
    let v = |e: Option<&TermEstimate>| fmt_opt(e.and_then(|e| e.value));
    writeln!(
        out,
        "\n  {:<10} {:>9} {:>9} {:<7} | fit: {:>11} {:>11} {:>11} | slopes: {:>11} {:>11} {:>11}",
        "channel", "samples", "rate Hz", "units", "N", "B", "K", "N", "B", "K"
    )?;
    for c in &rep.channels {
        let fitted = |t: Term| {
            c.noise
                .fit
                .as_ref()
                .and_then(|f| f.get(t))
                .map(|e| v(Some(e)))
                .unwrap_or_else(|| "—".into())
        };
        let (fn_, fb, fk) = (fitted(Term::N), fitted(Term::B), fitted(Term::K));
        let s = &c.noise.slopes.terms;
        writeln!(
            out,
            "  {:<10} {:>9} {:>9} {:<7} |      {:>11} {:>11} {:>11} |         {:>11} {:>11} {:>11}",
            c.name,
            c.samples,
            crate::core::units::sig(c.rate_hz, 5),
            c.units,
            fn_,
            fb,
            fk,
            v(s.get(Term::N)),
            v(s.get(Term::B)),
            v(s.get(Term::K))
        )?;
    }
    writeln!(
        out,
        "\n  in customary units (gyro: the paper's; accelerometer: VRW, bias, acceleration random walk), and Kalibr's SI:"
    )?;
    for c in &rep.channels {
        let s = &c.noise.slopes.terms;
        let alt = |e: Option<&TermEstimate>| {
            e.and_then(|e| e.alt())
                .map(|a| format!("{} {}", fmt_opt(a.value), a.unit))
                .unwrap_or_default()
        };
        let kal = |e: Option<&TermEstimate>| {
            e.and_then(|e| e.kalibr.as_ref())
                .map(|k| format!("{} {}", fmt_opt(k.value), k.unit))
                .unwrap_or_default()
        };
        writeln!(
            out,
            "  {:<10} N {:<24} B {:<20} K {:<24} | N {} K {}",
            c.name,
            alt(s.get(Term::N)),
            alt(s.get(Term::B)),
            alt(s.get(Term::K)),
            kal(s.get(Term::N)),
            kal(s.get(Term::K))
        )?;
        for w in c.warnings.iter().chain(&c.allan.warnings) {
            writeln!(out, "      ! {w}")?;
        }
    }
    Ok(())
}

fn schema_cmd(name: Option<&str>, out: &mut dyn Write) -> Result<(), CliError> {
    use crate::core::export::{SCHEMAS, schema};
    let list = || {
        SCHEMAS
            .iter()
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let Some(name) = name else {
        for (n, what) in SCHEMAS {
            writeln!(out, "{n:<10} {what}").map_err(io)?;
        }
        return Ok(());
    };
    let s = schema(name).ok_or_else(|| {
        CliError(format!(
            "schema: no output called '{name}'; the outputs with a schema are {}",
            list()
        ))
    })?;
    let text = serde_json::to_string_pretty(&s).map_err(CliError::from)?;
    writeln!(out, "{text}").map_err(io)
}

fn kalibr_cmd(k: &KalibrArgs, out: &mut dyn Write) -> Result<(), CliError> {
    k.load.file_only()?;
    let settings = SessionSettings {
        analysis: Settings {
            allan: AllanSettings {
                terms_from: match &k.terms_from {
                    Some(t) => defaults::parse_terms_from(t, &EstimatorList::default())
                        .map_err(CliError)?,
                    None => None,
                },
                ..AllanSettings::default()
            },
            ..Settings::default()
        },
        channels: Some(k.channels.clone().unwrap_or_else(|| "all".into())),
        kalibr: KalibrSettings {
            from: k.from,
            axis: k.axis.clone(),
            rostopic: k.rostopic.clone(),
            allow_motion: k.allow_motion,
        },
        ..SessionSettings::default()
    };
    let file = k.load.session(settings)?.kalibr(None, None)?;
    match &k.out {
        Some(p) => {
            atomic_write(p, |w| w.write_all(file.yaml.as_bytes())).map_err(CliError::from)?;
            writeln!(out, "wrote {}", p.display()).map_err(io)?;
        }
        None => out.write_all(file.yaml.as_bytes()).map_err(io)?,
    }
    Ok(())
}

fn check_cmd(c: &CheckArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    use crate::core::spec;
    if c.spec_template {
        out.write_all(spec::spec_template().as_bytes())
            .map_err(io)?;
        return Ok(0);
    }
    let Some(path) = &c.spec else {
        return Err(CliError("--spec SPEC.toml is needed".into()));
    };
    let sp = session::read_spec(path)?;
    let settings = SessionSettings {
        channels: c.channels.clone(),
        check_from: c.from,
        ..SessionSettings::default()
    };
    let s = c.load.session(settings)?;
    let r = s.check(&sp, None, None)?;
    // the figure: the axes' Allan curves with the datasheet's, for --plot and --report
    let figure = s.check_figure(&sp, None)?;
    if let Some(p) = &c.plot {
        let format = plot_format(p)?;
        let fig = figure
            .as_ref()
            .ok_or_else(|| CliError("no axis to draw".into()))?;
        write_figure(fig, format, p).map_err(CliError::from)?;
    }
    if let Some(p) = &c.report {
        let svg = figure
            .as_ref()
            .map(|f| crate::core::figure::figure_svg(f, crate::core::figure::Page::default()));
        let html = spec::report_html(&r, svg.as_deref(), VERSION);
        atomic_write(p, |w| w.write_all(html.as_bytes())).map_err(CliError::from)?;
    }
    if c.json {
        crate::core::export::write_json(&mut *out, &r).map_err(CliError::from)?;
    } else {
        print_check(&r, out).map_err(io)?;
    }
    Ok(r.verdict.exit_code() as u8)
}

fn batch_cmd(b: &BatchArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    use crate::core::batch;
    use std::io::IsTerminal;
    if b.threads == 0 {
        return Err(CliError("--threads must be at least 1".into()));
    }
    let spec = b.spec.as_deref().map(session::read_spec).transpose()?;
    let sel = match &b.channels {
        Some(c) => c.parse::<ChannelSel>().map_err(CliError)?,
        None => ChannelSel::All,
    };
    let (files, skipped) = batch::expand_listed(&b.files).map_err(CliError)?;
    if !skipped.is_empty() {
        eprintln!("gyrolab: warning: {}", batch::skipped_warning(&skipped));
    }
    let opts = LoadOptions {
        rate_hz: b.rate,
        units: b.units.and_then(|u| u.gyro.or(u.single)),
        accel_units: b.units.and_then(|u| u.accel.or(u.single)),
        ..Default::default()
    };
    let tty = std::io::stderr().is_terminal();
    let total = files.len();
    let mut done = 0usize;
    let mut write_err: Option<std::io::Error> = None;
    let results = batch::run_batch(&files, &opts, &sel, spec.as_ref(), b.from, b.threads, |r| {
        done += 1;
        if tty {
            eprint!("\r[{done}/{total}] {}", r.path);
        }
        if b.jsonl && write_err.is_none() {
            let line =
                serde_json::to_string(&crate::core::export::Versioned::of(r)).unwrap_or_default();
            if let Err(e) = writeln!(out, "{line}") {
                write_err = Some(e);
            }
        }
    });
    if tty {
        eprintln!();
    }
    if let Some(e) = write_err {
        return Err(io(e));
    }
    let summary = batch::summary(
        total,
        skipped.iter().map(|p| p.display().to_string()).collect(),
        &results,
    );
    if let Some(p) = &b.out {
        let csv = batch::summary_csv(&results);
        atomic_write(p, |w| w.write_all(csv.as_bytes())).map_err(CliError::from)?;
    }
    if let Some(p) = &b.report {
        let html = batch::report_html(&results, &summary.stats, spec.as_ref(), VERSION);
        atomic_write(p, |w| w.write_all(html.as_bytes())).map_err(CliError::from)?;
    }
    let code = summary.exit_code();
    if b.jsonl {
        let line = serde_json::json!({
            "schema_version": crate::core::export::SCHEMA_VERSION,
            "summary": summary,
        });
        writeln!(out, "{line}").map_err(io)?;
    } else if b.json {
        let report = batch::BatchReport { summary, results };
        crate::core::export::write_json(&mut *out, &report).map_err(CliError::from)?;
    } else {
        print_batch(&results, &summary.stats, summary.verdict, out).map_err(io)?;
    }
    Ok(code)
}

fn print_batch(
    results: &[crate::core::batch::FileResult],
    stats: &[crate::core::batch::LotStat],
    verdict: Option<crate::core::spec::Verdict>,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let f = |v: Option<f64>| {
        v.map(|v| crate::core::units::sig(v, 3))
            .unwrap_or_else(|| "—".into())
    };
    writeln!(
        out,
        "{:<40} {:<12} {:>10} {:>10} {:>10} {:<10}",
        "file", "axis", "N", "σ_min", "K", "verdict"
    )?;
    for r in results {
        if let Some(e) = &r.error {
            writeln!(out, "{:<40} ERROR: {e}", r.path)?;
            continue;
        }
        for a in &r.axes {
            writeln!(
                out,
                "{:<40} {:<12} {:>10} {:>10} {:>10} {:<10}",
                r.path,
                a.axis,
                f(a.n.value),
                f(a.sigma_min.value),
                f(a.k.value),
                a.check.as_ref().map(|c| c.verdict.name()).unwrap_or("")
            )?;
        }
    }
    writeln!(
        out,
        "\nlot statistics (outliers: outside median ± 3 × 1.4826·MAD):"
    )?;
    for s in stats {
        writeln!(
            out,
            "  {:<12} {:<9} n={:<3} mean {} sd {} min {} max {} (worst {}){}",
            s.axis,
            s.term,
            s.count,
            f(Some(s.mean)),
            f(Some(s.sd)),
            f(Some(s.min)),
            f(Some(s.max)),
            s.worst,
            if s.outliers.is_empty() {
                String::new()
            } else {
                format!("; OUTLIERS: {}", s.outliers.join(", "))
            }
        )?;
    }
    if let Some(v) = verdict {
        writeln!(out, "\nlot verdict: {}", v.name().to_uppercase())?;
    }
    Ok(())
}

fn print_check(r: &crate::core::spec::CheckReport, out: &mut dyn Write) -> std::io::Result<()> {
    use crate::core::spec::LimitKind;
    let f = |v: Option<f64>| {
        v.map(|v| crate::core::units::sig(v, 3))
            .unwrap_or_else(|| "—".into())
    };
    writeln!(
        out,
        "{} against {} ({}), compared: {}",
        r.input.path,
        r.spec.part,
        r.spec.source,
        match r.from {
            crate::core::spec::From::Slopes =>
                "IEEE 952 read-off (N at τ = 1 s, σ_min, K at τ = 3 s)",
            crate::core::spec::From::Fit => "the five-term fit",
        }
    )?;
    for c in &r.channels {
        writeln!(
            out,
            "\n{} [{}]: {}",
            c.name,
            c.units,
            c.verdict.name().to_uppercase()
        )?;
        for k in &c.checks {
            let limit = match k.kind {
                LimitKind::Max => format!("max {}", crate::core::units::sig(k.limit, 3)),
                LimitKind::Typ => format!("typ {}", crate::core::units::sig(k.limit, 3)),
            };
            let margin = match (k.kind, k.margin_pct) {
                (LimitKind::Max, Some(m)) => format!(" (margin {m:+.0} %)"),
                (LimitKind::Typ, Some(m)) => format!(" ({m:.0} % of typical)"),
                _ => String::new(),
            };
            writeln!(
                out,
                "  {:<22} {:>9} [{}, {}] {:<15} {:<14} {:<10}{margin}",
                k.term.key(),
                f(k.measured),
                f(k.lo),
                f(k.hi),
                k.unit,
                limit,
                k.verdict.name()
            )?;
            if k.rule.contains("unresolved") {
                writeln!(out, "      {}", k.rule)?;
            }
        }
    }
    for w in r.warnings.iter().chain(&r.input.warnings) {
        writeln!(out, "! {w}")?;
    }
    writeln!(
        out,
        "\nverdict: {} (exit {})",
        r.verdict.name().to_uppercase(),
        r.verdict.exit_code()
    )
}

fn io(e: std::io::Error) -> CliError {
    CliError(format!("cannot write output: {e}"))
}

fn allan_settings(a: &AllanArgs) -> Result<AllanSettings, CliError> {
    let terms_from = match &a.terms_from {
        Some(t) => defaults::parse_terms_from(t, &a.estimator).map_err(CliError)?,
        None => None,
    };
    let mut s = AllanSettings {
        allan: AllanOptions {
            grid: a.taus,
            ..Default::default()
        },
        input: if a.remove_outliers {
            AllanInput::OutliersRemoved
        } else {
            AllanInput::Raw
        },
        fit_weights: a.fit_weights,
        trend_order: defaults::DEFAULT_TREND_ORDER,
        all_grid_cap: (a.all_grid_cap > 0).then_some(AllGridCap {
            above: a.all_grid_cap,
            to: defaults::ALL_GRID_CAP.to,
        }),
        ..Default::default()
    };
    s.set_estimators(&a.estimator, terms_from);
    Ok(s)
}

/// Loads and analyses, as the `allan` command does.
pub fn allan_run(a: &AllanArgs) -> Result<AllanReport, CliError> {
    let settings = SessionSettings {
        analysis: Settings {
            allan: allan_settings(a)?,
            ..Settings::default()
        },
        ..SessionSettings::default()
    };
    a.load
        .session(settings)?
        .into_allan()
        .map_err(CliError::from)
}

/// Loads and runs the whole method, as the `analyze` command does.
pub fn analyze_run(a: &AnalyzeArgs) -> Result<AnalyzeReport, CliError> {
    let s = analyze_session(a)?;
    let r = s.analysis(None)?;
    Ok(Arc::try_unwrap(r).unwrap_or_else(|r| (*r).clone()))
}

/// The session of an `analyze` command line.
fn analyze_session(a: &AnalyzeArgs) -> Result<Session, CliError> {
    if a.allan.channels.is_some() {
        return Err(CliError(
            "analyze models one series: choose it with --column (allan --channels analyses several)".into(),
        ));
    }
    let settings = SessionSettings {
        analysis: analyze_settings(a)?,
        truth: match &a.truth {
            Some(p) => TruthSource::File(p.clone()),
            None if a.no_truth => TruthSource::Off,
            None => TruthSource::Beside,
        },
        ..SessionSettings::default()
    };
    a.allan.load.session(settings)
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

/// The settings of an `analyze` command line.
pub fn analyze_settings(a: &AnalyzeArgs) -> Result<Settings, CliError> {
    let d = ModelSettings::default();
    Ok(Settings {
        allan: AllanSettings {
            // the method's report draws and tabulates the Allan curve
            allan_curve: true,
            ..allan_settings(&a.allan)?
        },
        model: ModelSettings {
            preprocess: !a.no_preprocess,
            trend_order: a.trend_order,
            decimate: a.decimate,
            arma_max: a.arma_max,
            segments: a.segments,
            alpha: a.alpha,
            threshold: a.threshold,
            lags: a.lags,
            ljung_box_lags: a.ljung_box_lags,
            kalman_r: a.kalman_r,
            kalman_q_scale: a.kalman_q_scale,
            kalman_form: a.kalman_form,
            model: a.model,
            lowpass: a.lowpass_hz.map(Cutoff::Hz).unwrap_or(d.lowpass),
            lowpass_order: d.lowpass_order,
        },
    })
}

fn analyze_cmd(a: &AnalyzeArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let session = analyze_session(a)?;
    let rep = session.analysis(None)?;
    let series = session.series();
    let spectrum = session.spectrum();
    if a.allan.json {
        crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from)?;
    } else {
        print_report(&rep.allan_report, out).map_err(io)?;
        print_analysis(&rep, out).map_err(io)?;
    }
    if let Some(dir) = &a.figures {
        let name = file_label(&a.allan.load.path());
        let src = FigureSource {
            name: &name,
            series,
            allan: &rep.allan_report,
            analysis: Some(&rep),
            filters: None,
            channels: None,
            layers: AllanLayers::default(),
            show_outliers: crate::core::trace::outliers_shown_by_default(
                rep.preprocess.outliers_removed,
                series.samples.len(),
            ),
            axes_sensor: Sensor::Gyro,
            psd: rep.psd.as_ref(),
            psd_plot: spectrum.as_ref().as_ref().map(|s| &s.averaged),
            view: None,
        };
        let written = write_figures(&src.all(), dir, a.figure_format)?;
        if !a.allan.json {
            let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
            writeln!(out, "\nFigures: {}", names.join(", ")).map_err(io)?;
        }
    }
    Ok(())
}

fn psd_cmd(a: &PsdArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let format = a.plot.as_deref().map(plot_format).transpose()?;
    let settings = SessionSettings {
        psd: crate::core::spectrum::WelchOptions {
            segment: a.segment,
            overlap: a.overlap,
            window: a.window,
            detrend: a.detrend,
        },
        ..SessionSettings::default()
    };
    let s = a.load.session(settings)?;
    let spectrum = s.spectrum_checked()?;
    let rep = pipeline::PsdReport {
        input: pipeline::InputInfo::of(s.series()),
        psd: spectrum.raw.clone(),
    };
    if let (Some(p), Some(format)) = (&a.plot, format) {
        // the five-term fit of the same series, drawn as term PSDs against the data
        let allan = s.allan().ok();
        let fit = allan.as_ref().and_then(|r| r.noise.fit.as_ref());
        let fig = crate::core::figure::plots::psd_figure(&crate::core::figure::plots::PsdInput {
            name: &s.file_label(),
            psd: &rep.psd,
            psd_plot: Some(&spectrum.averaged),
            modelling: None,
            fit,
            arma: None,
        });
        write_figure(&fig, format, p).map_err(CliError::from)?;
    }
    if a.json {
        crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from)?;
        return Ok(());
    }
    let p = &rep.psd;
    writeln!(
        out,
        "{}  [{}]  {} samples at {} Hz, units {}",
        rep.input.path,
        rep.input.column,
        rep.input.samples,
        crate::core::units::rate_text(rep.input.rate_hz),
        rep.input.units
    )
    .map_err(io)?;
    writeln!(
        out,
        "Welch PSD: {} window, segments of {} samples overlapping by {}, detrend {}, {} averages (EDF {:.1}); one-sided, {}",
        p.window, p.segment, p.overlap, p.detrend, p.averages, p.edf, p.unit
    )
    .map_err(io)?;
    writeln!(
        out,
        "{:>12} {:>12} {:>12} {:>12}",
        "f [Hz]", "PSD", "lo 68%", "hi 68%"
    )
    .map_err(io)?;
    let la = &spectrum.averaged;
    for i in 0..la.freq_hz.len() {
        writeln!(
            out,
            "{:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e}",
            la.freq_hz[i], la.psd[i], la.lo[i], la.hi[i]
        )
        .map_err(io)?;
    }
    Ok(())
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

/// The human-readable form of the modelling branch, like the paper's tables 2–4.
pub fn print_analysis(r: &AnalyzeReport, out: &mut dyn Write) -> std::io::Result<()> {
    let u = &r.allan_report.input.units;
    writeln!(
        out,
        "\nModelling series: {} samples at {} Hz (decimate {}, {}); preprocessing {} ({} outliers removed, trend order {}, coefficients {:?})",
        r.modelling.samples,
        crate::core::units::sig(r.modelling.rate_hz, 6),
        r.modelling.decimate,
        match r.modelling.decimate_rule {
            Decimate::Auto => "auto: block means to about 10 Hz",
            Decimate::By(_) => "as asked",
        },
        if r.preprocess.applied {
            "applied"
        } else {
            "off (mean removed)"
        },
        r.preprocess.outliers_removed,
        r.preprocess.trend_order,
        r.preprocess.trend_coefficients
    )?;
    let s = &r.stationarity;
    writeln!(
        out,
        "Run test ({} segments, α = {}): r = {}, n+ = {}, n- = {}, bounds ({}, {}) → {}",
        s.segments,
        s.alpha,
        s.runs,
        s.n_plus,
        s.n_minus,
        s.lower.map(|v| v.to_string()).unwrap_or("none".into()),
        s.upper.map(|v| v.to_string()).unwrap_or("none".into()),
        if s.stationary {
            "stationary"
        } else {
            "NOT stationary"
        }
    )?;
    let show = r.acf.len().min(11);
    writeln!(
        out,
        "ACF  lags 0..{}: {}",
        show - 1,
        r.acf[..show]
            .iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    )?;
    writeln!(
        out,
        "PACF lags 0..{}: {}",
        show - 1,
        r.pacf[..show]
            .iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    )?;
    writeln!(out, "     band ±{:.4}", r.band)?;
    writeln!(out, "\nARMA models (exact ML; AIC = −2 log L + 2(p+q+1)):")?;
    let table = session::rules::arma_table(&r.arma, session::rules::Criterion::Aic);
    writeln!(
        out,
        "  {:>2} {:>2} {:>14} {:>14} {:>8} {:<27} {:>14} {:>10} {:>5}  coefficients",
        "p", "q", "log L", "AIC", "ΔAIC", "support", "BIC", "LB p(10)", "conv"
    )?;
    for f in &r.arma.fits {
        let mark = |o: &Order| *o == f.order();
        let cell = table.cell(f.order());
        writeln!(
            out,
            "  {:>2} {:>2} {:>14.3} {:>14.3}{} {:>8.2} {:<27} {:>14.3}{} {:>10} {:>5}  φ {:?} θ {:?} σ² {}",
            f.p,
            f.q,
            f.loglik,
            f.aic,
            if mark(&r.arma.best_aic) { "*" } else { " " },
            cell.map_or(f64::NAN, |c| c.delta),
            cell.map_or("", |c| c.support.text()),
            f.bic,
            if mark(&r.arma.best_bic) { "*" } else { " " },
            fmt_o(f.ljung_box_p),
            if f.converged { "yes" } else { "NO" },
            f.ar.iter()
                .map(|v| crate::core::units::sig(*v, 4))
                .collect::<Vec<_>>(),
            f.ma.iter()
                .map(|v| crate::core::units::sig(*v, 4))
                .collect::<Vec<_>>(),
            crate::core::units::sig(f.sigma2, 4)
        )?;
    }
    writeln!(out, "  {}", session::rules::DELTA_HELP)?;
    let k = &r.kalman;
    writeln!(
        out,
        "\nKalman filter: ARMA({}, {}), {:?} form, R = {} {u}² ({}), Q scale {}",
        k.model.p,
        k.model.q,
        k.form,
        crate::core::units::sig(k.r, 4),
        k.r_source,
        k.q_scale
    )?;
    writeln!(
        out,
        "Low-pass: Butterworth order {}, zero phase, cut-off {} Hz",
        r.lowpass.order,
        crate::core::units::sig(r.lowpass.cutoff_hz, 4)
    )?;
    writeln!(out, "\nComparison (the paper's tables 3–4), {u}:")?;
    writeln!(
        out,
        "  {:<8} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "", "mean", "std", "RMSE", "delay s", "LB p"
    )?;
    for (name, f) in [
        ("raw", &r.filters.raw),
        ("low-pass", &r.filters.lowpass),
        ("Kalman", &r.filters.kalman),
    ] {
        writeln!(
            out,
            "  {:<8} {:>12.4e} {:>12.4e} {:>12} {:>10} {:>10}",
            name,
            f.mean,
            f.std,
            fmt_o(f.rmse),
            fmt_o(f.delay_s),
            fmt_o(f.innovations_ljung_box_p)
        )?;
    }
    for w in &r.warnings {
        writeln!(out, "  ! {w}")?;
    }
    Ok(())
}

fn allan(a: &AllanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if let Some(c) = &a.channels {
        if c.trim() == "list" {
            return list_cmd(a, out);
        }
        let sel = c.parse::<ChannelSel>().map_err(CliError)?;
        let format = a.plot.as_deref().map(plot_format).transpose()?;
        let rep = channels_run(a, &sel)?;
        if let (Some(p), Some(format)) = (&a.plot, format) {
            let name = file_label(&a.load.path());
            let fig = crate::core::figure::set::axes_plot(&rep, &name)
                .ok_or_else(|| CliError(format!("{name}: --plot: the log has no axes to draw")))?;
            write_figure(&fig, format, p).map_err(CliError::from)?;
        }
        if a.json {
            crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from)?;
        } else {
            print_multi(&rep, out).map_err(io)?;
        }
        return Ok(());
    }
    let format = a.plot.as_deref().map(plot_format).transpose()?;
    let rep = allan_run(a)?;
    if let (Some(p), Some(format)) = (&a.plot, format) {
        let fig =
            crate::core::figure::set::allan_plot(&rep, &file_label(&a.load.path()), a.explain);
        write_figure(&fig, format, p).map_err(CliError::from)?;
    }
    if a.json {
        crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from)?;
    } else {
        print_report(&rep, out).map_err(io)?;
        if a.explain {
            let r = crate::core::explain::reading(&rep);
            write!(out, "\n{}", crate::core::explain::reading_text(&r)).map_err(io)?;
        }
    }
    Ok(())
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4e}")).unwrap_or_else(|| "—".into())
}

fn print_term(out: &mut dyn Write, e: &TermEstimate) -> std::io::Result<()> {
    let kal = e
        .kalibr
        .as_ref()
        .map(|k| format!("{} {}", fmt_opt(k.value), k.unit))
        .unwrap_or_default();
    writeln!(
        out,
        "  {:<2} {:>11} [{:>11}, {:>11}] {:<10} | {:>11} {:<9} | {}",
        e.term.name(),
        fmt_opt(e.value),
        fmt_opt(e.lo),
        fmt_opt(e.hi),
        e.unit,
        fmt_opt(e.alt().and_then(|c| c.value)),
        e.alt().map(|c| c.unit.as_str()).unwrap_or(""),
        kal
    )?;
    for w in &e.warnings {
        writeln!(out, "       ! {w}")?;
    }
    Ok(())
}

/// The human-readable form of an Allan report.
pub fn print_report(rep: &AllanReport, out: &mut dyn Write) -> std::io::Result<()> {
    let i = &rep.input;
    writeln!(
        out,
        "{}  [{}]  {} samples at {} Hz  ({:.1} s)  units {}",
        i.path,
        i.column,
        i.samples,
        crate::core::units::rate_text(i.rate_hz),
        i.samples as f64 / i.rate_hz,
        i.units
    )?;
    if let Some(src) = &i.imu_source {
        writeln!(out, "  {src}")?;
    }
    for w in &i.warnings {
        writeln!(out, "  ! {w}")?;
    }
    let no_curve = rep.allan.points.is_empty();
    if no_curve {
        writeln!(out, "\nAllan deviation: not computed")?;
    } else {
        writeln!(
            out,
            "\nAllan deviation ({}, {} series, taus {}), 68.3 % intervals:",
            rep.allan.estimator.name(),
            rep.allan.input.name(),
            rep.allan.taus
        )?;
        writeln!(
            out,
            "  {:>11} {:>9} {:>11} {:>11} {:>11} {:>9} {:>10} {:>3}",
            "tau [s]", "m", "adev", "lo", "hi", "terms", "edf", "α"
        )?;
    }
    for p in &rep.allan.points {
        writeln!(
            out,
            "  {:>11.4e} {:>9} {:>11.4e} {:>11} {:>11} {:>9} {:>10} {:>3}",
            p.tau,
            p.m,
            p.adev,
            fmt_opt(p.adev_lo),
            fmt_opt(p.adev_hi),
            p.terms,
            p.edf
                .map(|e| format!("{e:.1}"))
                .unwrap_or_else(|| "—".into()),
            p.alpha
        )?;
    }
    for w in &rep.allan.warnings {
        writeln!(out, "  ! {w}")?;
    }
    for d in &rep.deviations {
        writeln!(
            out,
            "\n{} [{}], 68.3 % intervals:",
            d.estimator.name(),
            d.unit
        )?;
        writeln!(
            out,
            "  {:>11} {:>9} {:>11} {:>11} {:>11} {:>9} {:>10} {:>3}",
            "tau [s]",
            "m",
            d.estimator.name(),
            "lo",
            "hi",
            "terms",
            "edf",
            "α"
        )?;
        for p in &d.points {
            writeln!(
                out,
                "  {:>11.4e} {:>9} {:>11.4e} {:>11} {:>11} {:>9} {:>10} {:>3}",
                p.tau_s,
                p.m,
                p.value,
                fmt_opt(p.lo),
                fmt_opt(p.hi),
                p.n,
                p.edf
                    .map(|e| format!("{e:.1}"))
                    .unwrap_or_else(|| "—".into()),
                p.alpha.map(|a| a.to_string()).unwrap_or_else(|| "—".into())
            )?;
        }
        for w in &d.warnings {
            writeln!(out, "  ! {w}")?;
        }
        if let Some(t) = &d.terms {
            writeln!(
                out,
                " noise terms fitted to the {} curve (its own coefficients):",
                d.estimator.name()
            )?;
            for e in t {
                print_term(out, e)?;
            }
        }
        if let (Some(s), Some(how)) = (&d.slopes, family::read_off(d.estimator)) {
            writeln!(
                out,
                " read off the {} curve (N at τ={} s, K at τ={} s, B = σmin/{}):",
                d.estimator.name(),
                crate::core::units::sig(how.n_tau_s, 4),
                crate::core::units::sig(how.k_tau_s, 4),
                crate::core::units::sig(how.b_factor, 4)
            )?;
            for e in &s.terms {
                print_term(out, e)?;
            }
        }
    }
    writeln!(
        out,
        "\nNoise terms — native [68.3 % interval] | paper's units | Kalibr"
    )?;
    let from = rep.noise.terms_from.map(|e| e.name());
    if let Some(f) = &rep.noise.fit {
        match from {
            Some(e) => writeln!(out, " least-squares fit to the {e} curve (--terms-from):")?,
            None => writeln!(out, " five-term least-squares fit (eq. 3–5):")?,
        }
        for e in f {
            print_term(out, e)?;
        }
    }
    for w in &rep.noise.warnings {
        writeln!(out, "  ! {w}")?;
    }
    let s = &rep.noise.slopes;
    if no_curve && rep.noise.terms_from.is_none() {
        return Ok(());
    }
    match rep.noise.terms_from {
        Some(e) => writeln!(
            out,
            " slope read-off of the {} curve (--terms-from):",
            e.name()
        )?,
        None => writeln!(
            out,
            " slope read-off (IEEE 952: N at τ=1 s, K at τ=3 s, B = σmin/0.6643):"
        )?,
    }
    for e in &s.terms {
        print_term(out, e)?;
    }
    if let (Some(m), Some(t)) = (s.sigma_min, s.tau_at_min_s) {
        writeln!(
            out,
            "  σ_min = {m:.4e} {} at τ = {} s",
            i.units,
            crate::core::units::sig(t, 4)
        )?;
    }
    Ok(())
}

pub use crate::core::export::write_rate_csv as write_csv;

fn envelope_cmd(e: &EnvelopeArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let spec = e.terms.sim_spec(e.rate, e.duration, e.units, e.seed);
    let env = crate::core::envelope::envelope(&spec, e.runs, e.estimator, None, |_| {})
        .map_err(|m| CliError(format!("envelope: {m}")))?;
    if e.json {
        return crate::core::export::write_json(&mut *out, &env).map_err(CliError::from);
    }
    let print = |out: &mut dyn Write| -> std::io::Result<()> {
        writeln!(
            out,
            "{} runs of {} s at {} Hz, {} Allan deviation [{}]; theory: the simulator's exact curve",
            env.runs,
            e.duration,
            e.rate,
            env.estimator.short_name(),
            e.units.symbol()
        )?;
        writeln!(
            out,
            "  {:>11} {:>8} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11} {:>8}",
            "tau [s]", "clusters", "theory", "p05", "p16", "p50", "p84", "p95", "cover68"
        )?;
        for j in 0..env.taus.len() {
            writeln!(
                out,
                "  {:>11.4e} {:>8} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>8}",
                env.taus[j],
                env.clusters[j],
                env.theory[j],
                env.p05[j],
                env.p16[j],
                env.p50[j],
                env.p84[j],
                env.p95[j],
                env.coverage68[j]
                    .map(|c| format!("{:.1} %", 100.0 * c))
                    .unwrap_or_else(|| "—".into())
            )?;
        }
        if let Some(c) = env.coverage68_pooled {
            writeln!(
                out,
                "68 % intervals covering the theory, pooled over τ with ≥ {} clusters: {:.1} %",
                crate::core::envelope::POOLED_MIN_CLUSTERS,
                100.0 * c
            )?;
        }
        Ok(())
    };
    print(out).map_err(io)
}

fn exercise_cmd(e: &ExerciseArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let spec = e.terms.sim_spec(e.rate, e.duration, e.units, e.seed);
    let w = crate::core::exercise::write_exercise(&e.out, &spec, e.force)
        .map_err(|m| CliError(format!("exercise: {m}")))?;
    writeln!(
        out,
        "wrote {} ({} samples at {} Hz) and {} (the truth and gyrolab's reading: keep it from the students)",
        w.log.display(),
        w.samples,
        e.rate,
        w.answer.display()
    )
    .map_err(io)
}

fn plan_cmd(p: &PlanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    use crate::core::planner::{self, Target};
    use crate::core::units::sig;
    let spec = p.terms.theory_spec(p.rate, p.duration);
    spec.check().map_err(|e| CliError(format!("plan: {e}")))?;
    let target = match p.within {
        Some(pct) if !(pct.is_finite() && pct > 0.0 && pct < 100.0) => {
            return Err(CliError(format!(
                "plan: --within is a percentage in (0, 100), got {pct}"
            )));
        }
        Some(pct) => Target::Within(pct / 100.0),
        None => Target::Resolved,
    };
    let rep = planner::plan_report(&spec, p.term, target, p.units.symbol()).map_err(|e| {
        CliError(format!(
            "plan: {}",
            e.replace("give Q, N, B, K or R", "give --q, --n, --b, --k or --r")
        ))
    })?;
    if let Some(path) = &p.plot {
        let format = plot_format(path)?;
        let fig = crate::core::figure::planner::plan_figure(&rep.plans, p.duration);
        write_figure(&fig, format, path).map_err(CliError::from)?;
    }
    if p.json {
        return crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from);
    }
    let (plans, sentence) = (&rep.plans, &rep.sentence);
    let print = |out: &mut dyn Write| -> std::io::Result<()> {
        for pl in plans.iter() {
            let name = pl.term.name();
            match (pl.duration_s, pl.proposed) {
                (Some(d), Some(pr)) => writeln!(
                    out,
                    "{name} {}: record about {} ({} s), read at τ = {} s ({} clusters, EDF {:.1}): 68 % interval {:.3}…{:.3} × {name}",
                    pl.target.describe(),
                    planner::say_duration(d),
                    sig(d, 3),
                    sig(pr.tau_s, 3),
                    pr.clusters,
                    pr.edf,
                    pr.rel_lo,
                    pr.rel_hi
                )?,
                _ => writeln!(
                    out,
                    "{name} {}: not within {}",
                    pl.target.describe(),
                    planner::say_duration(planner::MAX_PLAN_S)
                )?,
            }
            match pl.current {
                Some(c) => writeln!(
                    out,
                    "  at {}: ±{} %{}",
                    planner::say_duration(p.duration),
                    sig(100.0 * c.half_width, 2),
                    if c.at_end {
                        " (the floor lies beyond the record: an upper bound)"
                    } else {
                        ""
                    }
                )?,
                None => writeln!(
                    out,
                    "  at {}: cannot be read",
                    planner::say_duration(p.duration)
                )?,
            }
        }
        writeln!(out, "{sentence}")
    };
    print(out).map_err(io)
}

fn theory_cmd(t: &TheoryArgs, out: &mut dyn Write) -> Result<(), CliError> {
    use crate::core::theory;
    let spec = theory::TheorySpec {
        gauss_markov: t
            .gm_sigma
            .zip(t.gm_tau)
            .map(|(sigma, tau_c_s)| theory::GaussMarkov { sigma, tau_c_s }),
        sine: t
            .sine_amp
            .zip(t.sine_freq)
            .map(|(amplitude, freq_hz)| theory::Sine { amplitude, freq_hz }),
        ..t.terms.theory_spec(t.rate, t.duration)
    };
    spec.check().map_err(|e| CliError(format!("theory: {e}")))?;
    let format = t.plot.as_deref().map(plot_format).transpose()?;
    let curve = theory::theory_at(&spec, &spec.taus(t.per_decade as usize), t.units.symbol());
    if let (Some(p), Some(format)) = (&t.plot, format) {
        let fig = crate::core::figure::theory::theory_figure(&curve, None, None, None);
        write_figure(&fig, format, p).map_err(CliError::from)?;
    }
    if t.json {
        return crate::core::export::write_json(&mut *out, &curve).map_err(CliError::from);
    }
    let print = |out: &mut dyn Write| -> std::io::Result<()> {
        if curve.terms.is_empty() {
            writeln!(
                out,
                "no terms set: every deviation is 0 (give --q, --n, --b, --k, --r, --gm-sigma or --sine-amp)"
            )?;
            return Ok(());
        }
        writeln!(out, "theoretical Allan deviation [{}]:", curve.unit)?;
        write!(out, "  {:>11} {:>11}", "tau [s]", "total")?;
        for c in &curve.terms {
            let label = match c.slope {
                Some(s) => format!("{} ({s:+})", c.name),
                None => c.name.clone(),
            };
            write!(out, " {label:>11}")?;
        }
        writeln!(out)?;
        for (i, tau) in curve.taus.iter().enumerate() {
            write!(out, "  {tau:>11.4e} {:>11.4e}", curve.theory[i])?;
            for c in &curve.terms {
                write!(out, " {:>11.4e}", c.adev[i])?;
            }
            writeln!(out)?;
        }
        writeln!(out, "dominant term:")?;
        for r in &curve.regions {
            writeln!(
                out,
                "  {:<5} τ = {} … {} s",
                r.name,
                crate::core::units::sig(r.tau_from_s, 3),
                crate::core::units::sig(r.tau_to_s, 3)
            )?;
        }
        Ok(())
    };
    print(out).map_err(io)
}

fn simulate_cmd(s: &SimulateArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let spec = SimSpec {
        rate_hz: s.rate,
        duration_s: s.duration,
        units: s.units,
        q: s.terms.q,
        n: s.terms.n,
        b: s.terms.b,
        k: s.terms.k,
        r: s.terms.r,
        bias: s.bias,
        arma: s.arma.clone(),
        outliers: s.outliers,
        seed: s.seed,
        motion: s.motion.clone(),
    };
    let sim = simulate::simulate(&spec).map_err(|e| CliError(format!("simulate: {e}")))?;
    let name = s.out.to_string_lossy().to_ascii_lowercase();
    let y = &sim.samples;
    let truth = spec
        .motion
        .as_ref()
        .map(|_| simulate::true_signal(&spec, y.len()));
    let truth = truth.as_deref();
    if name.ends_with(".npy") {
        atomic_write(&s.out, |w| log::npy::write_f64(w, y)).map_err(CliError::from)?;
    } else if name.ends_with(".gz") {
        atomic_write(&s.out, |w| {
            let mut gz = flate2::write::GzEncoder::new(w, flate2::Compression::default());
            write_csv(&mut gz, y, spec.rate_hz, truth)?;
            gz.finish()?;
            Ok(())
        })
        .map_err(CliError::from)?;
    } else if name.ends_with(".csv") || name.ends_with(".txt") {
        atomic_write(&s.out, |w| write_csv(w, y, spec.rate_hz, truth)).map_err(CliError::from)?;
    } else {
        return Err(CliError(format!(
            "{}: unknown output format: use .csv, .csv.gz or .npy",
            s.out.display()
        )));
    }
    let truth = simulate::truth_path(&s.out);
    let json = serde_json::to_string_pretty(&TruthFile::of(&spec, &sim)).map_err(CliError::from)?;
    atomic_write(&truth, |w| w.write_all(json.as_bytes())).map_err(CliError::from)?;
    writeln!(
        out,
        "wrote {} ({} samples at {} Hz) and {}",
        s.out.display(),
        y.len(),
        spec.rate_hz,
        truth.display()
    )
    .map_err(io)?;
    Ok(())
}

fn bench(b: &BenchArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if let Some(c) = &b.channels {
        let sel = c.parse::<ChannelSel>().map_err(CliError)?;
        let (mut best, mut best_load, mut n) = (f64::INFINITY, f64::INFINITY, (0, 0));
        for _ in 0..b.repeat.max(1) {
            let t0 = std::time::Instant::now();
            let series = b.load.load_channels(&sel)?;
            let t1 = t0.elapsed().as_secs_f64();
            let rep = pipeline::channels_report(series, &AllanSettings::default())
                .map_err(CliError::from)?;
            let t = t0.elapsed().as_secs_f64() - t1;
            n = (
                rep.channels.len(),
                rep.channels.first().map(|c| c.samples).unwrap_or(0),
            );
            best = best.min(t);
            best_load = best_load.min(t1);
        }
        writeln!(
            out,
            "{}: {} channels of {} samples, {} thread(s): overlapping octave Allan with intervals + fits of every channel: best {best:.3} s (load best {best_load:.3} s) over {} run(s)",
            b.load.path().display(),
            n.0,
            n.1,
            rayon::current_num_threads(),
            b.repeat.max(1)
        )
        .map_err(io)?;
        return Ok(());
    }
    let mut best = f64::INFINITY;
    let mut best_load = f64::INFINITY;
    let mut n = 0;
    for _ in 0..b.repeat.max(1) {
        let t0 = std::time::Instant::now();
        let series = b.load.load()?;
        let t1 = t0.elapsed().as_secs_f64();
        let rep =
            pipeline::allan_report(&series, &AllanSettings::default()).map_err(CliError::from)?;
        let t = t0.elapsed().as_secs_f64();
        n = rep.input.samples;
        best = best.min(t);
        best_load = best_load.min(t1);
    }
    writeln!(
        out,
        "{}: {n} samples, load + overlapping octave Allan with intervals + fits: best {best:.3} s (load {best_load:.3} s) over {} run(s)",
        b.load.path().display(),
        b.repeat.max(1)
    )
    .map_err(io)?;
    Ok(())
}
