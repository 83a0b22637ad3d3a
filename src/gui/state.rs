//! What the window holds: the persisted settings, the load form, the loaded log and what core
//! made of it, the simulate form.

use super::*;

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
    /// the dynamic Allan deviation: heat map, a window's curve, the N and B tracks
    Dynamic,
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
    /// a drag on the traces leaves its time range out (else it pans)
    pub drag_exclude: bool,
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
            drag_exclude: false,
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
    /// ranges left out (`--exclude`'s syntax); empty: none
    pub exclude: String,
}

impl LoadForm {
    pub(super) fn new(path: PathBuf) -> Self {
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
            exclude: String::new(),
        }
    }

    pub(super) fn options(&self) -> Result<LoadOptions, String> {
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
            exclude: self
                .exclude
                .parse()
                .map_err(|e: crate::core::segments::SegmentError| e.to_string())?,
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
    /// the dynamic Allan deviation with the window's options (None while it runs)
    pub dynamic: Option<Result<std::sync::Arc<crate::core::noise::dynamic::DynamicReport>, String>>,
    /// the window whose curve the Dynamic tab draws
    pub dynamic_cursor: usize,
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
            dynamic: None,
            dynamic_cursor: 0,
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
