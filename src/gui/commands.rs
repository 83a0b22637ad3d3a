//! What a panel asks the app to do ([`Command`]) and the one place it is done ([`GyrolabApp::apply`]):
//! the window's settings change here and nowhere else.

use super::*;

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
    /// the Teach view's envelope of its sliders' terms
    StartEnvelope,
    /// a range dragged on the traces (s from the first sample, either order) left out, and
    /// the log read again
    Exclude([f64; 2]),
    /// the n-th excluded range put back, and the log read again
    Include(usize),
    /// the Dynamic tab's window, step and estimator: stored, and the heat map made anew
    SetDynamic(crate::core::noise::dynamic::DynamicOptions),
    /// the window whose curve the Dynamic tab draws
    SetDynamicCursor(usize),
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

impl GyrolabApp {
    /// Carries out a command from a panel.
    pub fn apply(&mut self, cmd: Command) {
        match cmd {
            Command::OpenDialog => self.dialog(|| {
                JobResult::Picked(
                    rfd::FileDialog::new()
                        .add_filter("gyro and IMU logs", &crate::core::log::EXTENSIONS)
                        .pick_file(),
                )
            }),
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
                self.dialog(move || match cmd {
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
            Command::Exclude([a, b]) => self.edit_exclusions(|ex, span, period| {
                ex.add_dragged(a, b, span, period).map(|(_, text)| text)
            }),
            Command::SetDynamic(o) => {
                self.dynamic_opts = o;
                self.start_dynamic();
            }
            Command::SetDynamicCursor(j) => {
                if let Some(s) = &mut self.session {
                    s.dynamic_cursor = j;
                }
            }
            Command::Include(i) => self.edit_exclusions(|ex, _, _| {
                ex.remove(i)
                    .map(|r| format!("{}–{} s put back", r[0], r[1]))
            }),
            Command::StartEnvelope => self.start_envelope(),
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

    pub(super) fn simulate(&mut self) {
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
    pub(super) fn simulate_spec(&mut self, spec: SimSpec, name: &str) {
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
}

impl GyrolabApp {
    /// Edits the open log's exclusions with `edit` (given the list, the log's span and its
    /// sample period, in s) and reads the log again; an edit core refuses leaves the list and
    /// the data as they were and says why.
    fn edit_exclusions(
        &mut self,
        edit: impl FnOnce(
            &mut crate::core::segments::Exclusions,
            f64,
            f64,
        ) -> Result<String, crate::core::segments::SegmentError>,
    ) {
        let Some(s) = &mut self.session else { return };
        let series = s.series();
        let n = series.samples.len();
        let span = series.segments.report(n, series.rate_hz).span_s();
        let period = 1.0 / series.rate_hz;
        let mut ex: crate::core::segments::Exclusions = match s.form.exclude.parse() {
            Ok(e) => e,
            Err(e) => {
                self.error = Some(format!("exclude: {e}"));
                return;
            }
        };
        match edit(&mut ex, span, period) {
            Ok(text) => {
                s.form.exclude = ex.to_string();
                self.info = Some(text);
                self.apply(Command::Reload);
            }
            Err(e) => self.info = Some(e.to_string()),
        }
    }
}
