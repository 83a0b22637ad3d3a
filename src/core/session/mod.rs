//! One analysis of one source: the session both front ends call.
//!
//! A [`Session`] is made from a [`Source`] (a file, the bundled sample, a simulated spec) and
//! [`SessionSettings`] (how to read it, the analysis settings with every default, the spectrum's
//! options, the datasheet check's and Kalibr's choices). It owns every product and every decision
//! between the loaded series and what gyrolab prints, draws or exports:
//!
//! - [`Session::allan`]: the Allan branch (`allan`), [`Session::axes`] every axis of a
//!   multi-axis log (core's rule for what is one), [`Session::multi`] the axes or the one series;
//! - [`Session::spectrum`]: Welch's PSD and its one averaging in log frequency, the same for the
//!   `psd` table and every figure ([`PSD_PER_DECADE`](crate::core::spectrum::PSD_PER_DECADE));
//! - [`Session::analysis`]: the whole method (`analyze`), reusing the Allan report and the PSD
//!   already made;
//! - [`Session::check`]: the datasheet check, with its `from`, and its figure;
//! - [`Session::kalibr`]: Kalibr's file, with the motion guard;
//! - [`rules`]: the ARMA table's selection rules (best IC, ΔIC support), the whiteness verdict,
//!   the τ grid a log gets.
//!
//! Each product is computed once, on first request, and cached; a request takes a [`Cancel`]
//! checked at the long loops, and a cancelled computation caches nothing. Products share the
//! series through an `Arc`, and a session is `Send + Sync`, so the window's worker threads ask
//! for them while the window draws the ones already made.
//!
//! Errors name **settings** ([`Setting`]), not flags or widgets: the CLI maps a setting to its
//! flag, the window to its widget ([`SessionError::setting`]).
//!
//! A command line becomes flags → [`SessionSettings`] → session → print; a window job becomes
//! widgets → settings → session → draw.

pub mod analyze;
pub mod inspect;
pub mod lot;
pub mod settings;

pub use analyze::{AnalyzeError, AnalyzeReport, ModelPsd, ModelView, PsdCurve, Traces, analyze};
pub use settings::{Decimate, ModelSettings, Settings};

pub mod defaults;
pub mod rules;

use crate::core::cancel::{self, Cancel};
use crate::core::log::{self, ChannelSel, LoadError, LoadOptions, Series, imu::ImuSource};
use crate::core::noise::AllanReport;
use crate::core::noise::MultiReport;
use crate::core::noise::ReportError;
use crate::core::noise::channels::AxesError;
use crate::core::noise::kalibr::{self, KalibrFrom, KalibrImu};
use crate::core::noise::spec::{self, CheckReport, Spec};
use crate::core::simulate::{self, SimSpec};
use crate::core::spectrum::{Psd, WelchOptions};
use crate::core::units::Sensor;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// Where a session's series comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// a log file (any format [`log::load`] reads)
    File(PathBuf),
    /// the bundled sample, made in memory from [`simulate::sample_spec`]
    Sample,
    /// a simulated log with its truth; `name` is what `input.path` says
    Simulated { spec: SimSpec, name: String },
}

impl Source {
    /// The path the reports name: the file's, or the sample's or simulation's name.
    pub fn path(&self) -> PathBuf {
        match self {
            Source::File(p) => p.clone(),
            Source::Sample => PathBuf::from(simulate::SAMPLE_NAME),
            Source::Simulated { name, .. } => PathBuf::from(name),
        }
    }

    /// The simulation behind the series (the sample's spec for the sample), if any.
    pub fn sim_spec(&self) -> Option<SimSpec> {
        match self {
            Source::File(_) => None,
            Source::Sample => Some(simulate::sample_spec()),
            Source::Simulated { spec, .. } => Some(spec.clone()),
        }
    }
}

/// Where the truth of a simulated log comes from (the filters' comparison against it).
#[derive(Debug, Clone, Default, PartialEq)]
pub enum TruthSource {
    /// a simulated source's own truth; a file's truth file beside it (OUT.truth.json), if any
    #[default]
    Beside,
    /// this truth file
    File(PathBuf),
    /// the truth of this simulation (a simulated log written to a file, then opened)
    Simulated(SimSpec),
    /// none
    Off,
}

/// Kalibr's file: which curve, axis and topic, and whether a moving log may be written.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KalibrSettings {
    pub from: KalibrFrom,
    /// the axis (x, y, z or a channel name); None: the largest value over the axes
    pub axis: Option<String>,
    /// the `rostopic`; None: the log's IMU topic, or /imu0
    pub rostopic: Option<String>,
    /// write the file even when the log seems to move
    pub allow_motion: bool,
    /// the factor every value is multiplied by (1: the measured values)
    pub inflate: kalibr::Inflate,
}

/// Everything a session is made with. `Default` is every default of gyrolab.
#[derive(Debug, Clone, Default)]
pub struct SessionSettings {
    /// how to read the file (its `cancel` is ignored: each request takes its own)
    pub load: LoadOptions,
    /// the channels analysed together (a list, `gyro`, `accel`, `all`); None: core's
    /// multi-axis rule ([`crate::core::noise::axes_report`])
    pub channels: Option<String>,
    /// the Allan and modelling settings
    pub analysis: crate::core::session::Settings,
    /// Welch's options of the spectrum
    pub psd: WelchOptions,
    pub truth: TruthSource,
    /// where the datasheet check takes its values from
    pub check_from: spec::From,
    pub kalibr: KalibrSettings,
    /// leave out the bias's warm-up at the log's start, where one is found
    /// ([`crate::core::noise::dynamic::warmup_of`] on the log before its exclusions); with the
    /// exclusions of `load`, if any
    pub exclude_warmup: bool,
}

/// A setting that an error names; the CLI maps it to its flag, the window to its widget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// [`KalibrSettings::allow_motion`]
    AllowMotion,
    /// [`SessionSettings::channels`]
    Channels,
    /// [`SessionSettings::truth`]
    Truth,
}

impl Setting {
    /// The setting's name in the session's settings.
    pub fn key(self) -> &'static str {
        match self {
            Setting::AllowMotion => "kalibr.allow_motion",
            Setting::Channels => "channels",
            Setting::Truth => "truth",
        }
    }
}

/// Why a session's request failed. The texts name the file; a refusal names the setting that
/// would lift it.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error(transparent)]
    Axes(#[from] AxesError),
    #[error(transparent)]
    Analyze(#[from] AnalyzeError),
    #[error("simulate: {0}")]
    Simulate(#[from] simulate::SimError),
    #[error("{path}: {reason}")]
    Truth { path: String, reason: String },
    /// a request refused for the data's sake; `setting` lifts the refusal
    #[error("{path}: {reason}")]
    Refused {
        path: String,
        reason: String,
        setting: Setting,
    },
    #[error("{path}: {reason}")]
    Kalibr { path: String, reason: String },
    #[error("{path}: {reason}")]
    Check { path: String, reason: String },
    #[error("{0}")]
    Input(String),
    #[error("cancelled")]
    Cancelled,
}

impl SessionError {
    /// The setting that lifts a refusal, if this is one.
    pub fn setting(&self) -> Option<Setting> {
        match self {
            SessionError::Refused { setting, .. } => Some(*setting),
            _ => None,
        }
    }

    fn is_cancelled(&self) -> bool {
        matches!(
            self,
            SessionError::Cancelled
                | SessionError::Analyze(AnalyzeError::Cancelled)
                | SessionError::Load(LoadError::Cancelled { .. })
        ) || matches!(
            self,
            SessionError::Axes(AxesError::Load(LoadError::Cancelled { .. }))
        )
    }
}

/// A product computed once: the first request computes it (holding the slot's lock, so a second
/// request waits for the first's result instead of computing it again); an error is not kept,
/// so a cancelled request leaves the slot empty. What is made is read without waiting.
struct Slot<T> {
    value: OnceLock<Arc<T>>,
    making: Mutex<()>,
}

impl<T> Default for Slot<T> {
    fn default() -> Self {
        Slot {
            value: OnceLock::new(),
            making: Mutex::new(()),
        }
    }
}

impl<T> Slot<T> {
    fn get_or_try(
        &self,
        f: impl FnOnce() -> Result<T, SessionError>,
    ) -> Result<Arc<T>, SessionError> {
        if let Some(v) = self.value.get() {
            return Ok(Arc::clone(v));
        }
        let _making = self.making.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(v) = self.value.get() {
            return Ok(Arc::clone(v));
        }
        let v = Arc::new(f()?);
        Ok(Arc::clone(self.value.get_or_init(|| v)))
    }

    /// The product if it is made (never waits for one being made).
    fn ready(&self) -> Option<Arc<T>> {
        self.value.get().cloned()
    }

    /// The same slot where `same` (its inputs are unchanged: what one session makes, the other
    /// reads), else an empty one.
    fn shared(from: &Arc<Slot<T>>, same: bool) -> Arc<Slot<T>> {
        if same {
            Arc::clone(from)
        } else {
            Arc::default()
        }
    }
}

/// The axes of a log: its IMU sources (ROS and PX4 logs) and, where it is a multi-axis log,
/// every axis analysed.
#[derive(Debug, Clone, Default)]
pub struct Axes {
    pub sources: Vec<ImuSource>,
    pub report: Option<MultiReport>,
}

/// Welch's PSD of the series as read and its one averaging in log frequency (the `psd` table
/// and every figure).
#[derive(Debug, Clone)]
pub struct Spectrum {
    pub raw: Psd,
    pub averaged: Psd,
}

/// Kalibr's file of a session: the values and the YAML text.
#[derive(Debug, Clone)]
pub struct KalibrFile {
    pub imu: KalibrImu,
    pub yaml: String,
}

/// One analysis of one source. See the module's documentation.
pub struct Session {
    source: Source,
    settings: SessionSettings,
    series: Arc<Series>,
    truth: Option<Arc<Vec<f64>>>,
    // each product's slot; shared with a session made by `with_settings` where its inputs are
    // the same
    allan: Arc<Slot<AllanReport>>,
    axes: Arc<Slot<Axes>>,
    multi: Arc<Slot<MultiReport>>,
    spectrum: Arc<Slot<Option<Spectrum>>>,
    analysis: Arc<Slot<AnalyzeReport>>,
    inspect: Arc<Slot<Option<inspect::InspectReport>>>,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("source", &self.source)
            .field("samples", &self.series.samples.len())
            .finish_non_exhaustive()
    }
}

/// The bundled sample as [`log::load`] would return it, made by the simulator from
/// [`simulate::sample_spec`].
pub fn sample_series() -> Result<Series, SessionError> {
    simulated_series(&simulate::sample_spec(), simulate::SAMPLE_NAME)
}

/// A series made in memory with the load options' exclusions applied (a file's are applied as
/// it is read).
fn excluded(mut series: Series, load: &log::LoadOptions) -> Result<Series, SessionError> {
    if !load.exclude.is_empty() {
        series.exclude(&load.exclude).map_err(|e| {
            SessionError::Load(log::LoadError::format(&series.source, e.to_string()))
        })?;
    }
    Ok(series)
}

/// The series with its warm-up (if one is found) and `load`'s exclusions left out; a warning
/// says what was found.
fn without_warmup(
    mut series: Series,
    load: &log::LoadOptions,
) -> Result<(Series, crate::core::segments::Exclusions), SessionError> {
    let mut ex = load.exclude.clone();
    match crate::core::noise::dynamic::warmup_of(&series, None) {
        Some(w) => {
            series.warnings.push(format!(
                "--exclude-warmup: the bias settles at {} s (windows of {} s every {} s); {} s left out",
                crate::core::units::sig(w.end_s, 6),
                crate::core::units::sig(w.window_s, 4),
                crate::core::units::sig(w.step_s, 4),
                w.suggested_exclusion
            ));
            ex.0.push([0.0, w.end_s]);
        }
        None => series.warnings.push(if series.segments.is_contiguous() {
            "--exclude-warmup: no warm-up found; nothing left out for it".to_string()
        } else {
            "--exclude-warmup: the log has time gaps, which the warm-up test does not take; nothing left out for it".to_string()
        }),
    }
    let opts = log::LoadOptions {
        exclude: ex,
        ..load.clone()
    };
    Ok((excluded(series, &opts)?, opts.exclude))
}

fn simulated_series(spec: &SimSpec, name: &str) -> Result<Series, SessionError> {
    let sim = simulate::simulate(spec)?;
    Ok(Series {
        samples: sim.samples,
        rate_hz: spec.rate_hz,
        units: spec.units,
        source: PathBuf::from(name),
        column: "rate".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
        segments: Default::default(),
        clock: None,
    })
}

impl Session {
    /// Reads (or makes) the source's series; the products are made on request.
    pub fn open(
        source: Source,
        settings: SessionSettings,
        cancel: Option<&Cancel>,
    ) -> Result<Session, SessionError> {
        // with the warm-up left out, the log is read whole, tested, then excluded from
        let mut load = settings.load.clone();
        if settings.exclude_warmup {
            load.exclude = crate::core::segments::Exclusions(Vec::new());
        }
        let series = match &source {
            Source::File(p) => {
                let mut opts = load.clone();
                opts.cancel = cancel.cloned();
                log::load(p, &opts)?
            }
            Source::Sample => excluded(sample_series()?, &load)?,
            Source::Simulated { spec, name } => excluded(simulated_series(spec, name)?, &load)?,
        };
        let mut settings = settings;
        let series = if settings.exclude_warmup {
            let (series, ex) = without_warmup(series, &settings.load)?;
            // every other read of the log (its axes, Kalibr's) leaves out the same
            settings.load.exclude = ex;
            series
        } else {
            series
        };
        if cancel::cancelled(cancel) {
            return Err(SessionError::Cancelled);
        }
        Session::of_series(source, settings, series)
    }

    /// A session on a series already read (its truth found as [`SessionSettings::truth`] says).
    pub fn of_series(
        source: Source,
        settings: SessionSettings,
        series: Series,
    ) -> Result<Session, SessionError> {
        let n = series.samples.len();
        let truth = match (&settings.truth, &source) {
            (TruthSource::Off, _) => None,
            (TruthSource::File(p), _) => Some(
                crate::core::simulate::truth::read_truth(p, n, series.rate_hz).map_err(|e| {
                    SessionError::Truth {
                        path: p.display().to_string(),
                        reason: e.to_string(),
                    }
                })?,
            ),
            (TruthSource::Simulated(sp), _) => Some(simulate::true_signal(sp, n)),
            (TruthSource::Beside, Source::File(p)) => {
                crate::core::simulate::truth::truth_beside(p, n, series.rate_hz)
            }
            (TruthSource::Beside, s) => s.sim_spec().map(|sp| simulate::true_signal(&sp, n)),
        };
        Ok(Session::with_truth(source, settings, series, truth))
    }

    /// A session on a series already read, with its truth given (none read).
    pub fn with_truth(
        source: Source,
        settings: SessionSettings,
        series: Series,
        truth: Option<Vec<f64>>,
    ) -> Session {
        Session {
            source,
            settings,
            series: Arc::new(series),
            truth: truth.map(Arc::new),
            allan: Arc::default(),
            axes: Arc::default(),
            multi: Arc::default(),
            spectrum: Arc::default(),
            analysis: Arc::default(),
            inspect: Arc::default(),
        }
    }

    /// The same source, series and truth with other settings (their load options are not read
    /// again: the series is kept). The products that the changed settings do not touch are
    /// shared, made or still to be made (what either session makes, both have): the spectrum
    /// where the Welch options are the same, the Allan report and the axes where the Allan
    /// settings and the channels are; the analysis is made anew.
    pub fn with_settings(&self, settings: SessionSettings) -> Session {
        let same_psd = settings.psd == self.settings.psd;
        let same_allan = settings.analysis.allan == self.settings.analysis.allan
            && settings.channels == self.settings.channels;
        Session {
            source: self.source.clone(),
            series: Arc::clone(&self.series),
            truth: self.truth.clone(),
            allan: Slot::shared(&self.allan, same_allan),
            axes: Slot::shared(&self.axes, same_allan),
            multi: Slot::shared(&self.multi, same_allan),
            spectrum: Slot::shared(&self.spectrum, same_psd),
            analysis: Arc::default(),
            // the file and its load options are the same: so is how it is read
            inspect: Slot::shared(&self.inspect, true),
            settings,
        }
    }

    pub fn source(&self) -> &Source {
        &self.source
    }

    pub fn settings(&self) -> &SessionSettings {
        &self.settings
    }

    pub fn series(&self) -> &Series {
        &self.series
    }

    /// The deterministic signal of a simulated log, where known.
    pub fn truth(&self) -> Option<&[f64]> {
        self.truth.as_deref().map(Vec::as_slice)
    }

    /// The path the reports name, as text.
    pub fn label(&self) -> String {
        self.source.path().display().to_string()
    }

    /// The file's name alone (figure titles).
    pub fn file_label(&self) -> String {
        let p = self.source.path();
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| p.display().to_string())
    }

    /// The Allan branch of the series (`gyrolab allan`).
    pub fn allan(&self) -> Result<Arc<AllanReport>, SessionError> {
        self.allan.get_or_try(|| {
            Ok(crate::core::noise::allan_report(
                &self.series,
                &self.settings.analysis.allan,
            )?)
        })
    }

    /// The Allan report of a session asked for nothing else (`gyrolab allan`): the series is
    /// handed to the Allan analysis, which forms the phase in its memory (one array in memory,
    /// README "Speed and memory"); a series shared with another session is copied.
    pub fn into_allan(self) -> Result<AllanReport, SessionError> {
        if let Some(a) = self.allan.ready() {
            return Ok(Arc::try_unwrap(a).unwrap_or_else(|a| (*a).clone()));
        }
        let settings = self.settings.analysis.allan;
        let series = Arc::try_unwrap(self.series).unwrap_or_else(|s| (*s).clone());
        Ok(crate::core::noise::allan_report_owned(series, &settings)?)
    }

    /// The Allan report if it is made.
    pub fn allan_ready(&self) -> Option<Arc<AllanReport>> {
        self.allan.ready()
    }

    /// Every axis of a multi-axis log, by core's rule ([`crate::core::noise::axes_report`]); a sample or a
    /// simulation has one axis.
    pub fn axes(&self, cancel: Option<&Cancel>) -> Result<Arc<Axes>, SessionError> {
        self.axes.get_or_try(|| {
            let Source::File(path) = &self.source else {
                return Ok(Axes::default());
            };
            let mut opts = self.settings.load.clone();
            opts.cancel = cancel.cloned();
            let (sources, report) = crate::core::noise::axes_report(
                path,
                &opts,
                self.settings.channels.as_deref(),
                &self.axes_settings(),
            )?;
            if cancel::cancelled(cancel) {
                return Err(SessionError::Cancelled);
            }
            Ok(Axes { sources, report })
        })
    }

    /// The axes report if it is made.
    pub fn axes_ready(&self) -> Option<Arc<Axes>> {
        self.axes.ready()
    }

    /// The Allan settings of the per-axis analysis: the session's, with the Allan curve drawn
    /// (the axes' figure and table are read against it).
    fn axes_settings(&self) -> crate::core::noise::AllanSettings {
        crate::core::noise::AllanSettings {
            allan_curve: true,
            ..self.settings.analysis.allan.clone()
        }
    }

    /// What the datasheet check and Kalibr's file read: every axis of a multi-axis log, the
    /// channels named in [`SessionSettings::channels`], or else the one series.
    pub fn multi(&self, cancel: Option<&Cancel>) -> Result<Arc<MultiReport>, SessionError> {
        self.multi.get_or_try(|| {
            if let Some(r) = &self.axes(cancel)?.report {
                return Ok(r.clone());
            }
            if let (Source::File(path), Some(named)) = (&self.source, &self.settings.channels) {
                // a list that names one channel: that channel, not the default column
                let sel = named
                    .parse::<ChannelSel>()
                    .map_err(|e| SessionError::Input(format!("{}: {e}", path.display())))?;
                let mut opts = self.settings.load.clone();
                opts.cancel = cancel.cloned();
                let series = log::load_channels(path, &opts, &sel)?;
                return Ok(crate::core::noise::channels_report(
                    series,
                    &self.axes_settings(),
                )?);
            }
            let a = self.allan()?;
            Ok(MultiReport::of_one(&a, self.series.units.sensor()))
        })
    }

    /// The multi-axis report if it is made, or what it will be where the axes are known.
    pub fn multi_ready(&self) -> Option<Arc<MultiReport>> {
        if let Some(m) = self.multi.ready() {
            return Some(m);
        }
        let axes = self.axes_ready()?;
        // what is left is quick (a copy, or the one series' report) and needs nothing unmade
        if axes.report.is_none()
            && (self.settings.channels.is_some() || self.allan_ready().is_none())
        {
            return None;
        }
        self.multi(None).ok()
    }

    /// Welch's PSD of the series as read, and its averaging for tables and figures (None: the
    /// series is too short for one segment).
    pub fn spectrum(&self) -> Arc<Option<Spectrum>> {
        let s = self.spectrum.get_or_try(|| Ok(self.welch().ok()));
        s.unwrap_or_else(|_| Arc::new(None))
    }

    /// Welch's PSD of the series with the session's options, and its averaging.
    fn welch(&self) -> Result<Spectrum, crate::core::spectrum::SpectrumError> {
        let s = &self.series;
        let raw = crate::core::spectrum::welch_series(s, &self.settings.psd)?;
        Ok(Spectrum {
            averaged: crate::core::session::analyze::plotted(&raw),
            raw,
        })
    }

    /// How the file is read ([`inspect::inspect`], `gyrolab inspect`): None for a source that
    /// is not a file, or a file that cannot be inspected.
    pub fn inspect(&self) -> Arc<Option<inspect::InspectReport>> {
        let s = self.inspect.get_or_try(|| {
            Ok(match &self.source {
                Source::File(p) => inspect::inspect(p, &self.settings.load).ok(),
                _ => None,
            })
        });
        s.unwrap_or_else(|_| Arc::new(None))
    }

    /// How the file is read, if it is made (never waits).
    pub fn inspect_ready(&self) -> Option<&inspect::InspectReport> {
        self.inspect.value.get().and_then(|s| s.as_ref().as_ref())
    }

    /// The spectrum if it is made (never waits).
    pub fn spectrum_ready(&self) -> Option<&Spectrum> {
        self.spectrum.value.get().and_then(|s| s.as_ref().as_ref())
    }

    /// The dynamic Allan (or Hadamard) deviation of the series (`gyrolab dynamic`), made anew
    /// for each window and step asked.
    pub fn dynamic(
        &self,
        opts: &crate::core::noise::dynamic::DynamicOptions,
    ) -> Result<crate::core::noise::dynamic::DynamicReport, SessionError> {
        crate::core::noise::dynamic::dynamic_report(&self.series, opts)
            .map_err(|e| SessionError::Input(format!("{}: {e}", self.label())))
    }

    /// The spectrum with its errors (`gyrolab psd`: a series too short says why).
    pub fn spectrum_checked(&self) -> Result<Spectrum, SessionError> {
        match self.spectrum().as_ref() {
            Some(s) => Ok(s.clone()),
            // not kept: asked again, only for the reason
            None => self
                .welch()
                .map_err(|e| SessionError::Input(format!("{}: {e}", self.label()))),
        }
    }

    /// The whole method (`gyrolab analyze`), reusing the Allan report and the raw PSD.
    pub fn analysis(&self, cancel: Option<&Cancel>) -> Result<Arc<AnalyzeReport>, SessionError> {
        self.analysis.get_or_try(|| {
            let allan = self.allan()?;
            let spectrum = self.spectrum();
            // the analysis's raw PSD has Welch's default options
            let psd = (self.settings.psd == WelchOptions::default())
                .then(|| spectrum.as_ref().as_ref().map(|s| s.raw.clone()));
            let pre = crate::core::session::analyze::Precomputed {
                allan: Some((*allan).clone()),
                psd,
            };
            let settings = &self.settings.analysis;
            crate::core::session::analyze::analyze_with(
                &self.series,
                settings,
                self.truth(),
                cancel,
                pre,
            )
            .map_err(|e| {
                let e = SessionError::from(e);
                if e.is_cancelled() {
                    SessionError::Cancelled
                } else {
                    e
                }
            })
        })
    }

    /// The analysis if it is made.
    pub fn analysis_ready(&self) -> Option<Arc<AnalyzeReport>> {
        self.analysis.ready()
    }

    /// The datasheet check of [`Session::multi`] against `spec`, with `from` (None: the
    /// session's [`SessionSettings::check_from`]).
    pub fn check(
        &self,
        spec: &Spec,
        from: Option<spec::From>,
        cancel: Option<&Cancel>,
    ) -> Result<CheckReport, SessionError> {
        let m = self.multi(cancel)?;
        self.check_of(&m, spec, from)
    }

    /// As [`Session::check`] on the products already made; None while the axes are not known.
    pub fn check_ready(
        &self,
        spec: &Spec,
        from: Option<spec::From>,
    ) -> Option<Result<CheckReport, SessionError>> {
        let m = self.multi_ready()?;
        Some(self.check_of(&m, spec, from))
    }

    fn check_of(
        &self,
        m: &MultiReport,
        sp: &Spec,
        from: Option<spec::From>,
    ) -> Result<CheckReport, SessionError> {
        spec::check(m, sp, from.unwrap_or(self.settings.check_from)).map_err(|e| {
            SessionError::Check {
                path: self.label(),
                reason: e.to_string(),
            }
        })
    }

    /// Kalibr's file from [`Session::multi`], refused for a log that seems to move unless
    /// `k.allow_motion` (None: the session's [`SessionSettings::kalibr`]).
    pub fn kalibr(
        &self,
        k: Option<&KalibrSettings>,
        cancel: Option<&Cancel>,
    ) -> Result<KalibrFile, SessionError> {
        let k = k.unwrap_or(&self.settings.kalibr);
        let rep = self.multi(cancel)?;
        let path = self.label();
        if let Some(m) = rep.motion()
            && !k.allow_motion
        {
            return Err(SessionError::Refused {
                path,
                reason: format!("{m}; Kalibr's noise parameters need a log at rest"),
                setting: Setting::AllowMotion,
            });
        }
        let imu = kalibr::kalibr_imu(
            &rep,
            k.rostopic.as_deref(),
            k.from,
            k.axis.as_deref(),
            k.inflate,
        )
        .map_err(|e| SessionError::Kalibr {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        let yaml = imu.to_yaml(&format!(
            "{path}{}",
            rep.input
                .topic
                .as_ref()
                .map(|t| format!(" [{t}]"))
                .unwrap_or_default()
        ));
        Ok(KalibrFile { imu, yaml })
    }
}

/// The sensor a check's figure shows: gyro where the report has a gyro axis, else
/// accelerometer.
pub fn checked_sensor(rep: &MultiReport) -> Sensor {
    if rep.channels.iter().any(|c| c.sensor == Sensor::Gyro) {
        Sensor::Gyro
    } else {
        Sensor::Accel
    }
}

/// Reads and parses a datasheet spec; the error names the file.
pub fn read_spec(path: &Path) -> Result<Spec, SessionError> {
    let text = std::fs::read_to_string(path).map_err(|e| SessionError::Check {
        path: path.display().to_string(),
        reason: format!("cannot read the spec: {e}"),
    })?;
    Spec::parse(&text).map_err(|e| SessionError::Check {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}
