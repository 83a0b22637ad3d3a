//! The egui workbench. It turns core results into pixels and nothing more: every number it shows
//! comes from [`crate::core`]; long work (loading, the Allan analysis, the ARMA table, filtering)
//! runs on worker threads, and a newer request supersedes an older one.
//!
//! Layout: a top bar (file, estimator, τ grid, unit system, export), a left panel (the load
//! form, noise-term table, AIC table, Kalman sliders, comparison table) and a central area with
//! tabs (Allan plot, traces, ACF/PACF, run test). Panels are drawn by small functions that return
//! [`Command`]s; the app applies them after drawing.

mod commands;
mod exports;
mod jobs;
pub mod lot;
mod panels;
pub mod plots;
mod state;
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

pub use commands::{AllanView, Command};
pub use jobs::Job;
use jobs::JobResult;
pub use state::*;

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
    generations: [u64; Job::COUNT],
    /// the running job of each kind; cancelled when a newer one starts or on Cancel
    cancels: [Cancel; Job::COUNT],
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
    /// the Dynamic tab's window, step and estimator (None: core's defaults), kept across loads
    pub dynamic_opts: crate::core::noise::dynamic::DynamicOptions,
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
            generations: [0; Job::COUNT],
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
            dynamic_opts: Default::default(),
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
                    egui::ScrollArea::vertical()
                        .show(ui, |ui| teach::side_panel(self, ui, &mut cmds));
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
                plots::central(self, ui, &mut cmds);
            }
        });
        for c in cmds {
            self.apply(c);
        }
        self.start_teach_jobs();
        if !self.busy.is_empty() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
    }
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
