//! The egui workbench. It turns core results into pixels and nothing more: every number it shows
//! comes from [`crate::core`]; long work (loading, the Allan analysis, the ARMA table, filtering)
//! runs on worker threads, and a newer request supersedes an older one.
//!
//! Layout: a top bar (file, estimator, τ grid, unit system, export), a left panel (the load
//! form, noise-term table, AIC table, Kalman sliders, comparison table) and a central area with
//! tabs (Allan plot, traces, ACF/PACF, run test). Panels are drawn by small functions that return
//! [`Command`]s; the app applies them after drawing.

pub mod lot;
mod panels;
pub mod plots;
pub mod teach;

use crate::core::allan::{AllanOptions, Estimator, TauGrid};
use crate::core::cancel::Cancel;
use crate::core::figure::FigureFormat;
use crate::core::filter::Cutoff;
use crate::core::filter::FilterKnobs;
use crate::core::filter::FilterRun;
use crate::core::log::{self, ColumnSel, LoadOptions, Quantity, Series};
use crate::core::noise::AllanReport;
use crate::core::noise::AllanSettings;
use crate::core::session;
use crate::core::session::AnalyzeReport;
use crate::core::session::Decimate;
use crate::core::session::ModelSettings;
use crate::core::session::settings::{DEFAULT_ARMA_MAX, DEFAULT_LOWPASS_FRACTION};
use crate::core::simulate::{self, SimSpec};
use crate::core::timeseries::arma::Order;
use crate::core::units::Unit;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, Sender, channel};

/// Which unit system the coefficient table shows (core's: the conversions of values and
/// intervals are [`crate::core::session::rules::shown`]).
pub use crate::core::session::rules::UnitSystem;

/// The central tabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Tab {
    #[default]
    Allan,
    Traces,
    Correlation,
    Stationarity,
    Spectrum,
    Diagnostics,
}

/// Settings that survive a restart (eframe persistence).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    pub estimator: Estimator,
    pub grid: TauGrid,
    pub units_shown: UnitSystem,
    pub show_terms: [bool; 5],
    pub show_sum: bool,
    pub tab: Tab,
    pub recent: Vec<PathBuf>,
    /// Kalman R as log10 of a multiple of the default N²·fs/K
    pub r_log_scale: f64,
    /// Kalman Q scale as log10
    pub q_log_scale: f64,
    /// low-pass cut-off as a fraction of the modelling rate
    pub lowpass_fraction: f64,
    pub arma_max: Order,
    pub overlay_traces: bool,
    /// draw the removed outliers on the raw trace; None: core's default for the log
    pub show_outliers: Option<bool>,
    /// draw every axis of a multi-axis log on the Allan plot
    pub overlay_axes: bool,
    /// a member of the Allan family drawn over the Allan curve (MDEV, HDEV or OHDEV)
    pub family_overlay: Option<crate::core::allan::family::FamilyEstimator>,
    /// the noise terms (the plot's lines, the per-axis table, Kalibr) from the overlaid curve
    /// instead of the Allan curve (`--terms-from`)
    pub terms_from_overlay: bool,
    /// which axes: gyro or accelerometer (their units differ)
    pub axes_group: crate::core::units::Sensor,
    /// where the per-axis table and the Kalibr file take N and K from
    pub kalibr_from: crate::core::noise::kalibr::KalibrFrom,
    /// where the datasheet check takes its values from (`gyrolab check --from`)
    pub check_from: crate::core::noise::spec::From,
    /// Kalibr's file written even for a log that seems to move (`gyrolab kalibr --allow-motion`)
    pub kalibr_allow_motion: bool,
    /// the plots' legends (off: collapsed, the data alone)
    pub show_legend: bool,
    /// the ARMA table coloured and ranked by BIC instead of AIC
    pub rank_by_bic: bool,
    /// the guided reading on the Allan plot (regions named, read-offs explained, few clusters
    /// marked; the explanation follows the cursor)
    pub guided_reading: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            estimator: Estimator::Overlapping,
            grid: TauGrid::Octave,
            units_shown: UnitSystem::Native,
            show_terms: [true; 5],
            show_sum: true,
            tab: Tab::Allan,
            recent: Vec::new(),
            r_log_scale: 0.0,
            q_log_scale: 0.0,
            lowpass_fraction: DEFAULT_LOWPASS_FRACTION,
            arma_max: DEFAULT_ARMA_MAX,
            overlay_traces: false,
            show_outliers: None,
            overlay_axes: true,
            family_overlay: None,
            terms_from_overlay: false,
            axes_group: crate::core::units::Sensor::Gyro,
            kalibr_from: crate::core::noise::kalibr::KalibrFrom::default(),
            check_from: crate::core::noise::spec::From::default(),
            kalibr_allow_motion: false,
            show_legend: true,
            rank_by_bic: false,
            guided_reading: false,
        }
    }
}

/// How the current file is read (the load form).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadForm {
    pub path: PathBuf,
    pub column: String,
    pub time_column: String,
    pub rate: String,
    /// None: deg/s (gyro) or m/s² (accelerometer) for text, the file's own for ROS and PX4 logs
    pub units: Option<Unit>,
    pub quantity: Quantity,
    /// IMU source of a ROS or PX4 log; empty: the one with the most messages
    pub topic: String,
    /// channels analysed together (gyro, accel, all, or names/indices); empty: every gyro/accel
    /// channel
    pub channels: String,
    /// the modelling rate's block length (auto: to about 10 Hz, as `analyze`)
    pub decimate: Decimate,
}

impl LoadForm {
    fn new(path: PathBuf) -> Self {
        LoadForm {
            path,
            column: String::new(),
            time_column: String::new(),
            rate: String::new(),
            units: None,
            quantity: Quantity::Rate,
            topic: String::new(),
            channels: String::new(),
            decimate: Decimate::Auto,
        }
    }

    fn options(&self) -> Result<LoadOptions, String> {
        let sel = |s: &str| (!s.trim().is_empty()).then(|| ColumnSel::parse(s));
        let rate_hz = if self.rate.trim().is_empty() {
            None
        } else {
            Some(
                self.rate
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| format!("rate '{}' is not a number", self.rate))?,
            )
        };
        Ok(LoadOptions {
            column: sel(&self.column),
            time_column: sel(&self.time_column),
            rate_hz,
            units: self.units,
            accel_units: self.units,
            quantity: self.quantity,
            topic: (!self.topic.trim().is_empty()).then(|| self.topic.trim().to_string()),
            cancel: None,
        })
    }
}

/// A loaded log and what core made of it: core's [`session::Session`] and the products the
/// window shows (each taken from it; none computed here).
pub struct Session {
    pub form: LoadForm,
    /// core's session: the series and every product, each made once
    pub core: std::sync::Arc<session::Session>,
    pub allan: std::sync::Arc<AllanReport>,
    /// the modelling branch (None while it runs or where it failed; see `model_error`); shared
    /// with the filter jobs the sliders start, so a slider never copies the series
    pub analysis: Option<std::sync::Arc<AnalyzeReport>>,
    pub model_error: Option<String>,
    /// the filter run on display (updated by the sliders)
    pub filters: Option<FilterRun>,
    pub selected: Option<Order>,
    /// the selected model's curves and diagnostics, made by the filter job (None: the
    /// analysis's own selection's)
    pub model_view: Option<crate::core::session::ModelView>,
    /// min/max pyramid of the raw trace, for drawing
    pub raw_pyramid: crate::core::figure::trace::MinMaxPyramid,
    /// every axis of a multi-axis log (ROS/PX4 IMU source, or a CSV with gyro/acc columns)
    pub channels: Option<crate::core::noise::MultiReport>,
    /// the IMU sources of a ROS or PX4 log
    pub sources: Vec<log::imu::ImuSource>,
    /// the log against the loaded spec (every axis of a multi-axis log, else the one series)
    pub check: Option<Result<crate::core::noise::spec::CheckReport, String>>,
}

impl Session {
    /// A session from results computed elsewhere (benchmarks, tests).
    pub fn for_bench(series: Series, allan: AllanReport, analysis: AnalyzeReport) -> Self {
        let source = session::Source::File(series.source.clone());
        let core = session::Session::with_truth(source, Default::default(), series, None);
        Session {
            form: LoadForm::new(core.series().source.clone()),
            selected: Some(analysis.arma.selected),
            allan: std::sync::Arc::new(allan),
            analysis: Some(std::sync::Arc::new(analysis)),
            model_error: None,
            filters: None,
            model_view: None,
            raw_pyramid: crate::core::figure::trace::MinMaxPyramid::new(&core.series().samples),
            channels: None,
            sources: Vec::new(),
            check: None,
            core: std::sync::Arc::new(core),
        }
    }

    /// The series as read.
    pub fn series(&self) -> &Series {
        self.core.series()
    }

    /// The deterministic signal of a simulated log (bias, ramp, motion), where known.
    pub fn truth(&self) -> Option<&[f64]> {
        self.core.truth()
    }

    /// Welch's PSD of the raw series (None: too short to have one).
    pub fn psd(&self) -> Option<&crate::core::spectrum::Psd> {
        self.spectrum().map(|s| &s.raw)
    }

    /// It averaged in log frequency, as the Spectrum tab draws it and `gyrolab psd` prints it.
    pub fn psd_plot(&self) -> Option<&crate::core::spectrum::Psd> {
        self.spectrum().map(|s| &s.averaged)
    }

    fn spectrum(&self) -> Option<&session::Spectrum> {
        // made on the load job's worker; here it is only read
        self.core.spectrum_ready()
    }
}

/// The simulate dialog's sliders (native units of deg/s).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SimForm {
    /// Q N B K R (written as the five fields q … r)
    #[serde(flatten)]
    pub terms: crate::core::units::Terms<f64>,
    pub bias: f64,
    pub duration_s: f64,
    pub open: bool,
}

impl Default for SimForm {
    /// Core's default spec ([`session::defaults::form_spec`]: the bundled sample's terms and
    /// length), as `gyrolab simulate` has it.
    fn default() -> Self {
        let d = session::defaults::form_spec();
        SimForm {
            terms: d.terms,
            bias: d.bias,
            duration_s: d.duration_s,
            open: false,
        }
    }
}

/// What a panel asks the app to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    OpenDialog,
    Open(PathBuf),
    OpenSample,
    Reload,
    Reanalyse,
    SelectModel(Order),
    Refilter,
    /// the Kalman and low-pass sliders moved: store them and rerun the filters
    SetKnobs(panels::SliderKnobs),
    /// where the per-axis table and the Kalibr file take N and K from
    SetKalibrFrom(crate::core::noise::kalibr::KalibrFrom),
    /// Kalibr's file written even for a log that seems to move
    SetKalibrAllowMotion(bool),
    /// where the datasheet check takes its values from
    SetCheckFrom(crate::core::noise::spec::From),
    Simulate,
    ExportJson,
    ExportCsv,
    /// the current tab's figures as PNG or SVG
    ExportFigures(FigureFormat),
    ExportKalibr,
    ConfirmOverwrite(PathBuf),
    CancelJob,
    /// several logs as a lot (the lot view)
    OpenLot(Vec<PathBuf>),
    OpenManyDialog,
    OpenFolderDialog,
    /// a unit of the lot opened alone
    OpenUnit(PathBuf),
    /// between the lot view and the single log's
    ShowLot(bool),
    SpecDialog,
    LoadSpec(PathBuf),
    ClearSpec,
    ExportLot(lot::LotExport),
    /// the Allan plot's estimator, τ grid and overlay: stored, and the log read again
    SetAllanView(AllanView),
    /// the unit system the tables show
    SetUnits(UnitSystem),
    /// the noise terms taken from the overlaid curve (or the Allan curve)
    SetTermsFromOverlay(bool),
    /// the ARMA table ranked by BIC (or AIC)
    SetRankByBic(bool),
    /// the simulate form under the top bar shown or hidden
    ShowSimulate(bool),
    /// the Teach view shown or hidden
    ShowTeach(bool),
    DismissError,
    DismissInfo,
}

/// What the top bar chooses for the Allan plot: the estimator, the τ grid and the overlaid
/// member of the family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllanView {
    pub estimator: Estimator,
    pub grid: TauGrid,
    pub family_overlay: Option<crate::core::allan::family::FamilyEstimator>,
}

impl AllanView {
    pub fn of(st: &Settings) -> Self {
        AllanView {
            estimator: st.estimator,
            grid: st.grid,
            family_overlay: st.family_overlay,
        }
    }
}

/// The kinds of job, each with its own generation and cancel token.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Job {
    Load,
    Axes,
    Analysis,
    Filters,
    Lot,
}

impl Job {
    const ALL: [Job; 5] = [Job::Load, Job::Axes, Job::Analysis, Job::Filters, Job::Lot];
    fn idx(self) -> usize {
        self as usize
    }
}

enum JobResult {
    Loaded {
        generation: u64,
        form: LoadForm,
        core: std::sync::Arc<session::Session>,
        allan: std::sync::Arc<AllanReport>,
        pyramid: Box<crate::core::figure::trace::MinMaxPyramid>,
    },
    Analysed {
        generation: u64,
        core: std::sync::Arc<session::Session>,
        result: Box<Result<std::sync::Arc<AnalyzeReport>, String>>,
    },
    Filtered {
        generation: u64,
        result: Box<Result<(FilterRun, Option<crate::core::session::ModelView>), String>>,
    },
    Channels {
        generation: u64,
        result: Box<Result<std::sync::Arc<session::Axes>, String>>,
    },
    Failed {
        job: Job,
        generation: u64,
        msg: String,
    },
    Picked(Option<PathBuf>),
    PickedMany(Vec<PathBuf>),
    PickedSpec(Option<PathBuf>),
    Lot {
        generation: u64,
        files: Vec<PathBuf>,
        results: Vec<crate::core::session::lot::FileResult>,
    },
}

/// The application.
pub struct GyrolabApp {
    pub settings: Settings,
    pub session: Option<Session>,
    /// a readable message for the last failure (the previous data stays loaded)
    pub error: Option<String>,
    pub info: Option<String>,
    pub sim: SimForm,
    /// the running jobs and what each is doing
    pub busy: std::collections::BTreeMap<Job, String>,
    pending_overwrite: Option<PathBuf>,
    /// the newest request of each kind of job; an older job's result is dropped on arrival
    generations: [u64; 5],
    /// the running job of each kind; cancelled when a newer one starts or on Cancel
    cancels: [Cancel; 5],
    tx: Sender<JobResult>,
    rx: Receiver<JobResult>,
    /// run jobs inline (tests): deterministic, no threads
    pub blocking: bool,
    /// results of superseded or cancelled jobs that arrived and were dropped
    pub dropped_results: u64,
    ctx: Option<egui::Context>,
    /// several logs analysed together (the lot view)
    pub lot: Option<lot::Lot>,
    /// the datasheet the lot (and a multi-axis log) is checked against
    pub spec: Option<lot::LoadedSpec>,
    /// the lot view is on display
    pub show_lot: bool,
    /// the Teach view's sliders (kept while it is closed)
    pub teach: teach::Teach,
    /// the Teach view is on display (over a log or a lot)
    pub show_teach: bool,
    /// files of the running lot job done, of how many
    lot_progress: (std::sync::Arc<std::sync::atomic::AtomicUsize>, usize),
}

impl GyrolabApp {
    /// A new app; `settings` from persistence if any.
    pub fn new(settings: Settings) -> Self {
        let (tx, rx) = channel();
        GyrolabApp {
            settings,
            session: None,
            error: None,
            info: None,
            sim: SimForm::default(),
            busy: Default::default(),
            pending_overwrite: None,
            generations: [0; 5],
            cancels: Default::default(),
            tx,
            rx,
            blocking: false,
            dropped_results: 0,
            ctx: None,
            lot: None,
            spec: None,
            show_lot: false,
            teach: teach::Teach::default(),
            show_teach: false,
            lot_progress: Default::default(),
        }
    }

    /// Builds the app for eframe, restoring persisted settings.
    pub fn from_creation_context(
        cc: &eframe::CreationContext<'_>,
        open: Vec<PathBuf>,
        spec: Option<PathBuf>,
    ) -> Self {
        let settings = cc
            .storage
            .and_then(|s| eframe::get_value::<Settings>(s, eframe::APP_KEY))
            .unwrap_or_default();
        let mut app = GyrolabApp::new(settings);
        app.ctx = Some(cc.egui_ctx.clone());
        app.open_args(open, spec);
        app
    }

    /// Opens a file as the command line or a drop does; a directory opens its logs as a lot.
    pub fn open(&mut self, path: PathBuf) {
        if path.is_dir() {
            self.apply(Command::OpenLot(vec![path]));
        } else {
            self.apply(Command::Open(path));
        }
    }

    /// What the command line asks: one file (or a directory: a lot), several files (a lot), a
    /// spec to check against.
    pub fn open_args(&mut self, mut files: Vec<PathBuf>, spec: Option<PathBuf>) {
        if let Some(s) = spec {
            self.apply(Command::LoadSpec(s));
        }
        match files.len() {
            0 => {}
            1 => self.open(files.remove(0)),
            _ => self.apply(Command::OpenLot(files)),
        }
    }

    /// Files done and files in the running lot job.
    pub fn lot_progress(&self) -> (usize, usize) {
        (
            self.lot_progress
                .0
                .load(std::sync::atomic::Ordering::Relaxed),
            self.lot_progress.1,
        )
    }

    /// Analyses a lot on workers (core's batch: each file single-threaded, as many files at once
    /// as there are cores), against the loaded spec if any. Directories give their logs.
    fn start_lot(&mut self, paths: Vec<PathBuf>) {
        let files = match crate::core::session::lot::expand_listed(&paths) {
            Ok((f, skipped)) => {
                if !skipped.is_empty() {
                    self.info = Some(crate::core::session::lot::skipped_warning(&skipped));
                }
                f
            }
            Err(e) => {
                self.error = Some(e.to_string());
                return;
            }
        };
        let (generation, cancel) = self.begin(
            Job::Lot,
            format!("analysing a lot of {} files", files.len()),
        );
        let done = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        self.lot_progress = (done.clone(), files.len());
        let spec = self.spec.as_ref().map(|s| s.spec.clone());
        let from = self.settings.check_from;
        let threads = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        self.spawn(move || {
            let opts = LoadOptions {
                cancel: Some(cancel),
                ..LoadOptions::default()
            };
            let results = crate::core::session::lot::run_batch(
                &files,
                &opts,
                &log::ChannelSel::All,
                spec.as_ref(),
                from,
                threads,
                |_| {
                    done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                },
            );
            JobResult::Lot {
                generation,
                files,
                results,
            }
        });
    }

    /// Reads and parses a spec; the lot is analysed again against it.
    fn load_spec(&mut self, path: PathBuf) {
        let parsed = session::read_spec(&path).map_err(|e| e.to_string());
        match parsed {
            Ok(spec) => {
                self.spec = Some(lot::LoadedSpec { path, spec });
                self.recheck();
                self.rerun_lot();
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The open log against the loaded spec: core's check on the products already made (none
    /// while the axes are still being analysed), with the check's `from`.
    fn recheck(&mut self) {
        let spec = self.spec.as_ref().map(|s| &s.spec);
        let from = self.settings.check_from;
        let Some(s) = &mut self.session else { return };
        s.check = spec.and_then(|sp| {
            s.core
                .check_ready(sp, Some(from))
                .map(|r| r.map_err(|e| e.to_string()))
        });
    }

    fn rerun_lot(&mut self) {
        if let Some(l) = &self.lot {
            let files = l.files.clone();
            self.start_lot(files);
        }
    }

    /// The lot's exports, in the directory of its first file (gyrolab-lot.csv, .html,
    /// gyrolab-lot.FIGURE.png/svg).
    fn export_lot(&mut self, what: lot::LotExport, overwrite: bool) {
        let Some(l) = &self.lot else { return };
        let dir = l.dir();
        let spec = self.spec.as_ref().map(|s| &s.spec);
        let mut outs: Vec<(PathBuf, String)> = vec![];
        let mut figs = vec![];
        match what {
            lot::LotExport::Csv => outs.push((
                dir.join("gyrolab-lot.csv"),
                crate::core::session::lot::summary_csv(&l.results),
            )),
            lot::LotExport::Report => outs.push((
                dir.join("gyrolab-lot.html"),
                crate::core::export::html::lot_report(
                    &l.results,
                    &l.stats,
                    spec,
                    env!("CARGO_PKG_VERSION"),
                ),
            )),
            lot::LotExport::Figures(format) => {
                let (curves, strips) = l.figures(spec);
                figs = curves.into_iter().chain(strips).collect();
                for f in &figs {
                    outs.push((
                        dir.join(format!("gyrolab-lot.{}.{}", f.name, format.extension())),
                        String::new(),
                    ));
                }
            }
        }
        if !overwrite && let Some((p, _)) = outs.iter().find(|(p, _)| p.exists()) {
            self.pending_overwrite = Some(p.clone());
            return;
        }
        for (i, (p, text)) in outs.iter().enumerate() {
            let r = match what {
                lot::LotExport::Figures(format) => {
                    crate::core::figure::write_figure(&figs[i], format, p)
                        .map_err(|e| e.to_string())
                }
                _ => crate::core::files::atomic_write(p, |w| w.write_all(text.as_bytes()))
                    .map_err(|e| e.to_string()),
            };
            if let Err(e) = r {
                self.error = Some(e);
                return;
            }
        }
        self.info = Some(format!(
            "wrote {}",
            outs.iter()
                .map(|(p, _)| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }

    fn spawn(&self, job: impl FnOnce() -> JobResult + Send + 'static) {
        if self.blocking {
            let r = job();
            let _ = self.tx.send(r);
            return;
        }
        let tx = self.tx.clone();
        let ctx = self.ctx.clone();
        std::thread::spawn(move || {
            let r = job();
            let _ = tx.send(r);
            if let Some(c) = ctx {
                c.request_repaint();
            }
        });
    }

    fn start_load(&mut self, form: LoadForm, truth_from: Option<SimSpec>) {
        self.start_load_after(form, truth_from, None);
    }

    /// A new job of kind `job`: the previous one of its kind is cancelled and its result will be
    /// dropped. Returns the job's generation and cancel token.
    fn begin(&mut self, job: Job, what: String) -> (u64, Cancel) {
        let i = job.idx();
        self.cancels[i].cancel();
        self.cancels[i] = Cancel::new();
        self.generations[i] += 1;
        self.busy.insert(job, what);
        (self.generations[i], self.cancels[i].clone())
    }

    /// Stops a running job: it ends at its next check, and whatever it still sends is dropped.
    fn stop(&mut self, job: Job) {
        if self.busy.remove(&job).is_some() {
            self.cancels[job.idx()].cancel();
            self.generations[job.idx()] += 1;
        }
    }

    /// Whether a result of `job` with `generation` is the newest request of its kind.
    fn current(&self, job: Job, generation: u64) -> bool {
        self.generations[job.idx()] == generation
    }

    /// Loads on a worker; `prepare` (e.g. writing a simulated log) runs first, on the worker too.
    fn start_load_after(
        &mut self,
        form: LoadForm,
        truth_from: Option<SimSpec>,
        prepare: Option<Box<dyn FnOnce() -> Result<(), String> + Send>>,
    ) {
        // the other jobs belong to the log being replaced
        for job in [Job::Axes, Job::Analysis, Job::Filters] {
            self.stop(job);
        }
        let (generation, cancel) =
            self.begin(Job::Load, format!("loading {}", form.path.display()));
        let settings = self.session_settings(&form, truth_from);
        self.spawn(move || {
            let failed = |msg: String| JobResult::Failed {
                job: Job::Load,
                generation,
                msg,
            };
            if let Some(p) = prepare
                && let Err(msg) = p()
            {
                return failed(msg);
            }
            let settings = match settings {
                Ok(s) => s,
                Err(msg) => return failed(msg),
            };
            let source = session::Source::File(form.path.clone());
            let core = match session::Session::open(source, settings, Some(&cancel)) {
                Ok(c) => c,
                Err(e) => return failed(e.to_string()),
            };
            let allan = match core.allan() {
                Ok(a) => a,
                Err(e) => return failed(e.to_string()),
            };
            // made here, off the UI thread, which then only reads it
            let _ = core.spectrum();
            let pyramid = Box::new(crate::core::figure::trace::MinMaxPyramid::new(
                &core.series().samples,
            ));
            JobResult::Loaded {
                generation,
                form,
                core: std::sync::Arc::new(core),
                allan,
                pyramid,
            }
        });
    }

    /// Every axis of the log, on a worker, where it is a multi-axis log (the rule is core's).
    fn start_channels(&mut self) {
        let Some(s) = &self.session else { return };
        let core = std::sync::Arc::clone(&s.core);
        let (generation, cancel) = self.begin(Job::Axes, "analysing every axis".into());
        self.spawn(move || {
            let result = core.axes(Some(&cancel)).map_err(|e| e.to_string());
            // what the check and Kalibr's file read, made here too
            if result.is_ok() {
                let _ = core.multi(Some(&cancel));
            }
            JobResult::Channels {
                generation,
                result: Box::new(result),
            }
        });
    }

    /// Core's session settings of the load form and the widgets.
    fn session_settings(
        &self,
        form: &LoadForm,
        truth_from: Option<SimSpec>,
    ) -> Result<session::SessionSettings, String> {
        Ok(session::SessionSettings {
            load: form.options()?,
            channels: Some(form.channels.trim().to_string()).filter(|c| !c.is_empty()),
            analysis: self.pipeline_settings_of(form.decimate),
            truth: match truth_from {
                Some(spec) => session::TruthSource::Simulated(spec),
                None => session::TruthSource::Beside,
            },
            check_from: self.settings.check_from,
            kalibr: self.kalibr_settings(),
            ..Default::default()
        })
    }

    /// Kalibr's choices the widgets describe.
    fn kalibr_settings(&self) -> session::KalibrSettings {
        session::KalibrSettings {
            from: self.settings.kalibr_from,
            allow_motion: self.settings.kalibr_allow_motion,
            ..Default::default()
        }
    }

    fn allan_settings(&self) -> AllanSettings {
        AllanSettings {
            allan: AllanOptions {
                estimator: self.settings.estimator,
                grid: self.settings.grid,
                ..Default::default()
            },
            deviations: self.settings.family_overlay.into_iter().collect(),
            terms_from: self.settings.family_overlay.filter(|e| {
                self.settings.terms_from_overlay
                    && crate::core::noise::family::read_off(*e).is_some()
            }),
            ..Default::default()
        }
    }

    /// The pipeline settings the window's widgets describe (everything else: core's defaults,
    /// as `gyrolab analyze` has them).
    pub fn pipeline_settings(&self) -> crate::core::session::Settings {
        let form_decimate = self
            .session
            .as_ref()
            .map(|s| s.form.decimate)
            .unwrap_or_default();
        self.pipeline_settings_of(form_decimate)
    }

    fn pipeline_settings_of(&self, decimate: Decimate) -> crate::core::session::Settings {
        crate::core::session::Settings {
            allan: self.allan_settings(),
            model: ModelSettings {
                decimate,
                arma_max: self.settings.arma_max,
                ..Default::default()
            },
        }
    }

    /// The sliders' knobs for the selected model.
    fn knobs(&self, order: Order) -> FilterKnobs {
        FilterKnobs {
            order,
            r_log_scale: self.settings.r_log_scale,
            q_log_scale: self.settings.q_log_scale,
            lowpass: Cutoff::Fraction(self.settings.lowpass_fraction),
        }
    }

    /// The modelling branch on a worker: core's session with the widgets' settings (the
    /// series, its Allan report and spectrum kept from the loaded one).
    fn start_analysis(&mut self) {
        let Some(s) = &self.session else { return };
        let mut settings = s.core.settings().clone();
        settings.analysis = self.pipeline_settings();
        settings.analysis.model.model = s.selected;
        settings.check_from = self.settings.check_from;
        settings.kalibr = self.kalibr_settings();
        let core = std::sync::Arc::new(s.core.with_settings(settings));
        let (generation, cancel) = self.begin(Job::Analysis, "fitting the ARMA table".into());
        self.spawn(move || {
            let r = core.analysis(Some(&cancel)).map_err(|e| e.to_string());
            JobResult::Analysed {
                generation,
                core,
                result: Box::new(r),
            }
        });
    }

    fn start_filter(&mut self) {
        let Some(s) = &self.session else { return };
        let Some(a) = &s.analysis else { return };
        let Some(order) = s.selected else { return };
        let a = std::sync::Arc::clone(a);
        let units = s.series().units;
        let knobs = self.knobs(order);
        let lb_lags = self.pipeline_settings().model.ljung_box_lags;
        let (generation, cancel) = self.begin(Job::Filters, "filtering".into());
        self.spawn(move || {
            // another model's curves and diagnostics are made here, off the UI thread
            let r = a
                .rerun_filters(&knobs, units, Some(&cancel))
                .map(|f| {
                    let view = (order != a.arma.selected)
                        .then(|| a.model_view_of(order, lb_lags))
                        .flatten();
                    (f, view)
                })
                .map_err(|e| e.to_string());
            JobResult::Filtered {
                generation,
                result: Box::new(r),
            }
        });
    }

    /// Applies finished jobs; returns whether anything changed.
    pub fn poll(&mut self) -> bool {
        let mut changed = false;
        while let Ok(r) = self.rx.try_recv() {
            changed = true;
            match r {
                JobResult::Loaded {
                    generation,
                    form,
                    core,
                    allan,
                    pyramid,
                } if self.current(Job::Load, generation) => {
                    self.busy.remove(&Job::Load);
                    self.error = None;
                    let path = form.path.clone();
                    self.settings.recent.retain(|p| p != &path);
                    self.settings.recent.insert(0, path);
                    self.settings.recent.truncate(8);
                    self.session = Some(Session {
                        form,
                        core,
                        allan,
                        analysis: None,
                        model_error: None,
                        filters: None,
                        model_view: None,
                        selected: None,
                        raw_pyramid: *pyramid,
                        channels: None,
                        sources: Vec::new(),
                        check: None,
                    });
                    self.recheck();
                    self.start_channels();
                    self.start_analysis();
                }
                JobResult::Channels { generation, result }
                    if self.current(Job::Axes, generation) =>
                {
                    self.busy.remove(&Job::Axes);
                    if let Some(s) = &mut self.session {
                        match *result {
                            Ok(a) => {
                                s.sources = a.sources.clone();
                                s.channels = a.report.clone();
                            }
                            Err(e) => {
                                s.sources = Vec::new();
                                s.channels = None;
                                self.info = Some(format!("axes not analysed together: {e}"));
                            }
                        }
                    }
                    self.recheck();
                }
                JobResult::Analysed {
                    generation,
                    core,
                    result,
                } if self.current(Job::Analysis, generation) => {
                    self.busy.remove(&Job::Analysis);
                    if let Some(s) = &mut self.session {
                        match *result {
                            Ok(a) => {
                                s.selected = Some(a.arma.selected);
                                s.filters = None;
                                s.model_view = None;
                                s.model_error = None;
                                s.analysis = Some(a);
                                // the session with the widgets' settings is the one on display
                                s.core = core;
                            }
                            Err(e) => {
                                s.model_error = Some(e.clone());
                                s.analysis = None;
                                self.error = Some(e);
                            }
                        }
                    }
                    self.start_filter();
                }
                JobResult::Filtered { generation, result }
                    if self.current(Job::Filters, generation) =>
                {
                    self.busy.remove(&Job::Filters);
                    if let Some(s) = &mut self.session {
                        match *result {
                            Ok((f, view)) => {
                                s.filters = Some(f);
                                s.model_view = view;
                            }
                            Err(e) => self.error = Some(e),
                        }
                    }
                }
                JobResult::Failed {
                    job,
                    generation,
                    msg,
                } if self.current(job, generation) => {
                    self.busy.remove(&job);
                    self.error = Some(msg);
                }
                JobResult::Picked(Some(p)) => self.apply(Command::Open(p)),
                JobResult::Picked(None) | JobResult::PickedSpec(None) => {}
                JobResult::PickedMany(v) if v.len() == 1 => {
                    self.open(v.into_iter().next().unwrap_or_default())
                }
                JobResult::PickedMany(v) if !v.is_empty() => self.apply(Command::OpenLot(v)),
                JobResult::PickedMany(_) => {}
                JobResult::PickedSpec(Some(p)) => self.apply(Command::LoadSpec(p)),
                JobResult::Lot {
                    generation,
                    files,
                    results,
                } if self.current(Job::Lot, generation) => {
                    self.busy.remove(&Job::Lot);
                    let axis = self.lot.as_ref().map(|l| (l.axis.clone(), l.sort));
                    let mut l = lot::Lot::new(files, results);
                    // a rerun (a new spec) keeps the axis and the order on display
                    if let Some((a, sort)) = axis
                        && l.axes().contains(&a)
                    {
                        l.axis = a;
                        l.sort = sort;
                    }
                    self.lot = Some(l);
                    self.show_lot = true;
                }
                _ => self.dropped_results += 1, // superseded or cancelled
            }
        }
        changed
    }

    /// Carries out a command from a panel.
    pub fn apply(&mut self, cmd: Command) {
        match cmd {
            Command::OpenDialog => {
                if self.blocking {
                    return;
                }
                let tx = self.tx.clone();
                let ctx = self.ctx.clone();
                std::thread::spawn(move || {
                    let p = rfd::FileDialog::new()
                        .add_filter("gyro and IMU logs", &crate::core::log::EXTENSIONS)
                        .pick_file();
                    let _ = tx.send(JobResult::Picked(p));
                    if let Some(c) = ctx {
                        c.request_repaint();
                    }
                });
            }
            Command::Open(p) => self.start_load(LoadForm::new(p), None),
            // made by the simulator, with its truth: an installed binary needs no file beside it
            Command::OpenSample => {
                self.simulate_spec(simulate::sample_spec(), "static_100hz_2h (sample).npy")
            }
            Command::Reload => {
                if let Some(s) = &self.session {
                    let form = s.form.clone();
                    self.start_load(form, None);
                }
            }
            Command::Reanalyse => self.start_analysis(),
            Command::SelectModel(o) => {
                if let Some(s) = &mut self.session {
                    s.selected = Some(o);
                }
                self.start_filter();
            }
            Command::Refilter => self.start_filter(),
            Command::SetKnobs(k) => {
                self.settings.r_log_scale = k.r_log_scale;
                self.settings.q_log_scale = k.q_log_scale;
                self.settings.lowpass_fraction = k.lowpass_fraction;
                self.start_filter();
            }
            Command::SetKalibrFrom(f) => self.settings.kalibr_from = f,
            Command::SetKalibrAllowMotion(on) => self.settings.kalibr_allow_motion = on,
            Command::SetCheckFrom(f) => {
                self.settings.check_from = f;
                self.recheck();
                // a lot's rows and verdicts follow it
                self.rerun_lot();
            }
            Command::Simulate => self.simulate(),
            Command::ExportJson => self.export(false, false),
            Command::ExportCsv => self.export(true, false),
            Command::ExportFigures(f) => self.export_figures(f, false),
            Command::ExportKalibr => self.export_kalibr(false),
            Command::ConfirmOverwrite(p) if self.show_lot => {
                self.pending_overwrite = None;
                let what = match p.extension().and_then(|e| e.to_str()) {
                    Some("svg") => lot::LotExport::Figures(FigureFormat::Svg),
                    Some("png") => lot::LotExport::Figures(FigureFormat::Png),
                    Some("html") => lot::LotExport::Report,
                    _ => lot::LotExport::Csv,
                };
                self.export_lot(what, true);
            }
            Command::ConfirmOverwrite(p) => {
                self.pending_overwrite = None;
                match p.extension().and_then(|e| e.to_str()) {
                    Some("svg") => self.export_figures(FigureFormat::Svg, true),
                    Some("png") => self.export_figures(FigureFormat::Png, true),
                    Some("yaml") => self.export_kalibr(true),
                    Some("csv") => self.export(true, true),
                    _ => self.export(false, true),
                }
            }
            Command::OpenLot(v) => self.start_lot(v),
            Command::OpenManyDialog | Command::OpenFolderDialog | Command::SpecDialog => {
                if self.blocking {
                    return;
                }
                let tx = self.tx.clone();
                let ctx = self.ctx.clone();
                std::thread::spawn(move || {
                    let r = match cmd {
                        Command::OpenFolderDialog => JobResult::PickedMany(
                            rfd::FileDialog::new().pick_folder().into_iter().collect(),
                        ),
                        Command::SpecDialog => JobResult::PickedSpec(
                            rfd::FileDialog::new()
                                .add_filter("datasheet spec", &["toml"])
                                .pick_file(),
                        ),
                        _ => JobResult::PickedMany(
                            rfd::FileDialog::new()
                                .add_filter("gyro and IMU logs", &crate::core::log::EXTENSIONS)
                                .pick_files()
                                .unwrap_or_default(),
                        ),
                    };
                    let _ = tx.send(r);
                    if let Some(c) = ctx {
                        c.request_repaint();
                    }
                });
            }
            Command::OpenUnit(p) => {
                self.show_lot = false;
                self.apply(Command::Open(p));
            }
            Command::ShowLot(on) => self.show_lot = on && self.lot.is_some(),
            Command::LoadSpec(p) => self.load_spec(p),
            Command::ClearSpec => {
                self.spec = None;
                self.recheck();
                self.rerun_lot();
            }
            Command::ExportLot(what) => self.export_lot(what, false),
            Command::SetAllanView(v) => {
                self.settings.estimator = v.estimator;
                self.settings.grid = v.grid;
                self.settings.family_overlay = v.family_overlay;
                self.apply(Command::Reload);
            }
            Command::SetUnits(u) => self.settings.units_shown = u,
            Command::SetTermsFromOverlay(on) => {
                self.settings.terms_from_overlay = on;
                self.apply(Command::Reload);
            }
            Command::SetRankByBic(on) => self.settings.rank_by_bic = on,
            Command::ShowSimulate(on) => self.sim.open = on,
            Command::ShowTeach(on) => self.show_teach = on,
            Command::DismissError => self.error = None,
            Command::DismissInfo => self.info = None,
            Command::CancelJob => {
                // every running job stops at its next check; whatever it would still send is
                // dropped, and the previous results stay shown
                for job in Job::ALL {
                    self.stop(job);
                }
                self.info = Some("cancelled".into());
            }
        }
    }

    fn simulate(&mut self) {
        let f = &self.sim;
        let spec = SimSpec {
            duration_s: f.duration_s,
            bias: f.bias,
            terms: f.terms,
            ..session::defaults::form_spec()
        };
        self.simulate_spec(spec, "simulated.npy");
    }

    /// Simulates `spec` into a temporary .npy named `name` and opens it with its truth.
    fn simulate_spec(&mut self, spec: SimSpec, name: &str) {
        let dir = std::env::temp_dir().join(format!("gyrolab-sim-{}", std::process::id()));
        let path = dir.join(name);
        let (p2, spec2) = (path.clone(), spec.clone());
        // generating and writing run on the worker with the load, so the UI never waits
        let prepare = Box::new(move || -> Result<(), String> {
            let sim = simulate::simulate(&spec2).map_err(|e| format!("simulate: {e}"))?;
            std::fs::create_dir_all(&dir).map_err(|e| format!("simulate: {e}"))?;
            crate::core::files::atomic_write(&p2, |w| log::npy::write_f64(w, &sim.samples))
                .map_err(|e| e.to_string())
        });
        let mut form = LoadForm::new(path);
        form.rate = spec.rate_hz.to_string();
        self.start_load_after(form, Some(spec), Some(prepare));
    }

    /// The current tab's figures beside the input (FILE.NAME.png or .svg, NAME from
    /// [`crate::core::figure::FIGURE_NAMES`]), drawn by core from the same figure models as the
    /// window, not grabbed from the screen; the traces over the whole log.
    fn export_figures(&mut self, format: FigureFormat, overwrite: bool) {
        let Some(s) = &self.session else { return };
        let input = s.form.path.clone();
        let figs = plots::current_figures(self);
        if figs.is_empty() {
            self.error = Some("nothing to export on this tab yet".into());
            return;
        }
        let paths: Vec<PathBuf> = figs
            .iter()
            .map(|f| beside(&input, &format!("{}.{}", f.name, format.extension())))
            .collect();
        if !overwrite && let Some(p) = paths.iter().find(|p| p.exists()) {
            self.pending_overwrite = Some(p.clone());
            return;
        }
        for (f, p) in figs.iter().zip(&paths) {
            if let Err(e) = crate::core::figure::write_figure(f, format, p) {
                self.error = Some(e.to_string());
                return;
            }
        }
        self.info = Some(format!(
            "wrote {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }

    /// Kalibr's imu.yaml beside the input (FILE.kalibr.yaml), from core's session: every axis
    /// of the log, refused for a log that seems to move as `gyrolab kalibr` refuses it.
    fn export_kalibr(&mut self, overwrite: bool) {
        if self.busy.contains_key(&Job::Axes) {
            self.error = Some(
                "the axes are still being analysed: export Kalibr's file when they are done".into(),
            );
            return;
        }
        let k = self.kalibr_settings();
        let Some(s) = &self.session else { return };
        let out = beside(&s.form.path, "kalibr.yaml");
        let file = match s.core.kalibr(Some(&k), None) {
            Ok(f) => f,
            Err(e) => {
                self.error = Some(match e.setting() {
                    Some(session::Setting::AllowMotion) => {
                        format!(
                            "{e} (tick 'write a moving log' beside the export to write it anyway)"
                        )
                    }
                    _ => e.to_string(),
                });
                return;
            }
        };
        if out.exists() && !overwrite {
            self.pending_overwrite = Some(out);
            return;
        }
        match crate::core::files::atomic_write(&out, |w| w.write_all(file.yaml.as_bytes())) {
            Ok(()) => self.info = Some(format!("wrote {}", out.display())),
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    fn export(&mut self, csv: bool, overwrite: bool) {
        let Some(s) = &self.session else { return };
        let out = beside(
            &s.form.path,
            if csv { "gyrolab.csv" } else { "gyrolab.json" },
        );
        if out == s.form.path {
            self.error = Some("refusing to overwrite the input file".into());
            return;
        }
        if out.exists() && !overwrite {
            self.pending_overwrite = Some(out);
            return;
        }
        let text = if csv {
            crate::core::export::report::coefficients_csv(&s.allan)
        } else {
            let knobs = s.selected.map(|o| self.knobs(o));
            match crate::core::export::report::report_json(
                &s.allan,
                s.analysis.as_deref(),
                &self.pipeline_settings(),
                knobs.as_ref(),
                s.filters.as_ref(),
            ) {
                Ok(t) => t,
                Err(e) => {
                    self.error = Some(e.to_string());
                    return;
                }
            }
        };
        let result = crate::core::files::atomic_write(&out, |w| w.write_all(text.as_bytes()));
        match result {
            Ok(()) => self.info = Some(format!("wrote {}", out.display())),
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    /// The whole window (also used by the UI tests).
    pub fn ui_root(&mut self, ui: &mut egui::Ui) {
        if self.ctx.is_none() {
            self.ctx = Some(ui.ctx().clone());
        }
        self.poll();
        let mut cmds = Vec::new();
        // keyboard and drops
        if ui
            .ctx()
            .input_mut(|i| i.consume_key(egui::Modifiers::COMMAND, egui::Key::O))
        {
            cmds.push(Command::OpenDialog);
        }
        let dropped: Vec<PathBuf> = ui.ctx().input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        match dropped.len() {
            0 => {}
            1 => {
                let p = dropped.into_iter().next().unwrap_or_default();
                if p.is_dir() {
                    cmds.push(Command::OpenLot(vec![p]));
                } else {
                    cmds.push(Command::Open(p));
                }
            }
            _ => cmds.push(Command::OpenLot(dropped)),
        }
        egui::Panel::top("top").show(ui, |ui| panels::top_bar(self, ui, &mut cmds));
        if let Some(p) = self.pending_overwrite.clone() {
            egui::Panel::top("confirm").show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.label(format!("{} exists. Overwrite it?", p.display()));
                    if ui.button("Overwrite").clicked() {
                        cmds.push(Command::ConfirmOverwrite(p.clone()));
                    }
                    if ui.button("Keep it").clicked() {
                        self.pending_overwrite = None;
                    }
                });
            });
        }
        let lot_view = self.show_lot && self.lot.is_some() && !self.show_teach;
        if self.show_teach {
            egui::Panel::left("teach_side")
                .resizable(true)
                .default_size(430.0)
                .size_range(320.0..=520.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| teach::side_panel(self, ui));
                });
        } else if lot_view {
            egui::Panel::left("lot_side")
                .resizable(true)
                .default_size(430.0)
                .size_range(320.0..=520.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical()
                        .show(ui, |ui| lot::side_panel(self, ui, &mut cmds));
                });
        } else if self.session.is_some() {
            egui::Panel::left("side")
                .resizable(true)
                .default_size(430.0)
                .size_range(320.0..=470.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical()
                        .show(ui, |ui| panels::side_panel(self, ui, &mut cmds));
                });
        }
        egui::CentralPanel::default().show(ui, |ui| {
            if self.show_teach {
                teach::central(self, ui);
            } else if lot_view {
                lot::central(self, ui);
            } else if self.session.is_none() {
                panels::start_page(self, ui, &mut cmds);
            } else {
                plots::central(self, ui);
            }
        });
        for c in cmds {
            self.apply(c);
        }
        if !self.busy.is_empty() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
    }
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// An export's path: FILE.SUFFIX in the input's directory (never the input itself).
fn beside(input: &std::path::Path, suffix: &str) -> PathBuf {
    input.with_file_name(format!("{}.{suffix}", file_name(input)))
}

impl eframe::App for GyrolabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.ui_root(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }
}

/// Opens the window (optionally straight into a file).
/// The window's icon: `assets/icon/gyrolab-256.png`, compiled in.
pub fn window_icon() -> Option<egui::IconData> {
    let (width, height, rgba) =
        crate::core::figure::png::decode_rgba(crate::core::figure::png::ICON_256)?;
    Some(egui::IconData {
        rgba,
        width,
        height,
    })
}

pub fn run(open: Vec<PathBuf>, spec: Option<PathBuf>) -> Result<(), String> {
    let mut viewport = egui::ViewportBuilder::default()
        .with_inner_size([1400.0, 900.0])
        .with_title("gyrolab")
        .with_app_id("gyrolab");
    if let Some(icon) = window_icon() {
        viewport = viewport.with_icon(icon);
    }
    let options = eframe::NativeOptions {
        viewport,
        ..Default::default()
    };
    eframe::run_native(
        "gyrolab",
        options,
        Box::new(move |cc| Ok(Box::new(GyrolabApp::from_creation_context(cc, open, spec)))),
    )
    .map_err(|e| format!("cannot open the window: {e}"))
}
