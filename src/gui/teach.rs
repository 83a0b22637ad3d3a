//! The Teach view: sliders for Q, N, B, K, R, a Gauss–Markov
//! term and a sinusoid, the sample rate and the record length; the theoretical Allan deviation of
//! each term and of their sum is rebuilt from core's closed forms ([`crate::core::noise::theory`]) every
//! frame, so it follows a slider while it is dragged, and the term that dominates each τ region
//! is named over it. Nothing is simulated here: the view's simulated log and envelope are the
//! window's jobs ([`super::Job::TeachDraw`], [`super::Job::Envelope`]).

use super::{Command, GyrolabApp};
use crate::core::figure::theory::RunPoint;
use crate::core::noise::planner::{self, Plan, Target};
use crate::core::noise::theory::{GaussMarkov, Sine, TheoryCurve, TheorySpec, theory_at};
use crate::core::simulate::SimSpec;
use crate::core::simulate::envelope::Envelope;
use crate::core::units::{Term, Terms, Unit, sig};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A draw's settings: (rate, length, seed).
pub type DrawKey = (f64, f64, u64);

/// The Monte-Carlo envelope being computed (the window's [`super::Job::Envelope`]).
#[derive(Debug)]
pub struct EnvelopeJob {
    /// the terms, rate and length it is of
    pub spec: SimSpec,
    /// runs done so far, of [`ENVELOPE_RUNS`]
    pub done: Arc<AtomicUsize>,
    /// the envelope of the runs done so far (drawn as it fills in)
    pub partial: Option<Envelope>,
}

/// Runs of the window's envelope.
pub const ENVELOPE_RUNS: usize = crate::core::session::defaults::ENVELOPE_RUNS;

/// The sliders' state: each value as its log10 (the terms span decades), and whether it is on.
#[derive(Debug)]
pub struct Teach {
    /// (on, log10 of the value in deg/s-based native units) of Q, N, B, K, R
    pub terms: Terms<(bool, f64)>,
    /// (on, log10 σ [deg/s], log10 T [s])
    pub gauss_markov: (bool, f64, f64),
    /// (on, log10 amplitude [deg/s], log10 frequency [Hz])
    pub sine: (bool, f64, f64),
    pub log_rate_hz: f64,
    pub log_duration_s: f64,
    /// show one simulated log's estimate (its draw kept, the amplitudes applied each frame)
    pub show_draw: bool,
    /// the draw of the current rate and length (None: to be made), or why there is none
    pub draw: Option<Result<crate::core::simulate::envelope::Draw, String>>,
    pub draw_seed: u64,
    /// the settings `draw` is of
    pub draw_of: Option<DrawKey>,
    /// the settings of the draw being simulated (the window's [`super::Job::TeachDraw`])
    pub draw_pending: Option<DrawKey>,
    /// the last envelope finished, with the terms it is of (drawn only while they are the
    /// sliders' terms)
    pub envelope: Option<(SimSpec, Result<Envelope, String>)>,
    /// the envelope being computed
    pub envelope_job: Option<EnvelopeJob>,
    /// the record-length planner is shown (its answers in the side panel, its figure under the
    /// theory)
    pub show_plan: bool,
    /// its target: resolved, or within ±`plan_within_pct` %
    pub plan_resolved: bool,
    pub plan_within_pct: f64,
    /// the plans of the last terms and target asked about, with the planner's sentence on the
    /// record's length
    plan_cache: Option<PlanCache>,
    /// the unit the terms are in ([`TEACH_UNIT`], or the open log's when its terms were taken)
    pub unit: Unit,
    /// the open log whose fitted terms the sliders were set to, drawn over the theory
    pub overlay: Option<LogOverlay>,
    /// draw the overlay's curve
    pub show_overlay: bool,
    /// the folder "Export exercise" writes into, and what the last export said
    pub exercise_dir: String,
    pub exercise_msg: Option<Result<String, String>>,
}

/// The plans of some terms and target, and the planner's sentence on their record.
#[derive(Debug)]
struct PlanCache(
    TheorySpec,
    Target,
    Result<Vec<Plan>, planner::PlanError>,
    String,
);

/// A real log over the theory of its own fitted terms.
#[derive(Debug, Clone, PartialEq)]
pub struct LogOverlay {
    /// its file name
    pub name: String,
    /// its overlapping Allan deviation: (τ, σ, 68 % interval)
    pub points: Vec<RunPoint>,
    /// the five-term fit the sliders were set to: (term, value, lo, hi) in the log's unit
    pub fit: Vec<(Term, f64, Option<f64>, Option<f64>)>,
    /// the theory the sliders held when the terms were taken (the overlay's note says when
    /// they have moved since)
    pub taken: TheorySpec,
}

impl Default for Teach {
    /// The bundled sample's terms (`core::simulate::sample_spec`): 2 h at 100 Hz.
    fn default() -> Self {
        let s = crate::core::simulate::sample_spec();
        let l = |v: f64| v.log10();
        Teach {
            terms: s.terms.map(|_, v| (true, l(v))),
            gauss_markov: (false, -3.0, 1.5),
            sine: (false, -2.5, -1.0),
            log_rate_hz: l(s.rate_hz),
            log_duration_s: l(s.duration_s),
            show_draw: false,
            draw: None,
            draw_seed: 1,
            draw_of: None,
            draw_pending: None,
            envelope: None,
            envelope_job: None,
            show_plan: false,
            plan_resolved: false,
            plan_within_pct: 10.0,
            plan_cache: None,
            unit: TEACH_UNIT,
            overlay: None,
            show_overlay: true,
            exercise_dir: "gyrolab-exercise".into(),
            exercise_msg: None,
        }
    }
}

/// The unit the Teach view works in.
pub const TEACH_UNIT: Unit = Unit::DegPerS;

/// Each slider's range of log10 values.
const TERM_RANGES: Terms<(f64, f64)> = Terms([
    (-6.0, -1.0),
    (-5.0, 0.0),
    (-6.0, -1.0),
    (-8.0, -2.0),
    (-10.0, -3.0),
]);

impl Teach {
    /// The theory the sliders describe.
    pub fn spec(&self) -> TheorySpec {
        let rate_hz = 10f64.powf(self.log_rate_hz);
        TheorySpec {
            gauss_markov: self.gauss_markov.0.then(|| GaussMarkov {
                sigma: 10f64.powf(self.gauss_markov.1),
                tau_c_s: 10f64.powf(self.gauss_markov.2),
            }),
            sine: self.sine.0.then(|| Sine {
                amplitude: 10f64.powf(self.sine.1),
                // below Nyquist whatever the rate slider says
                freq_hz: 10f64.powf(self.sine.2).min(0.45 * rate_hz),
            }),
            rate_hz,
            duration_s: 10f64.powf(self.log_duration_s),
            terms: self.amplitudes(),
        }
    }

    /// The five amplitudes the sliders set (0 where a term is off).
    pub fn amplitudes(&self) -> Terms<f64> {
        self.terms
            .map(|_, (on, log_v)| if on { 10f64.powf(log_v) } else { 0.0 })
    }

    /// The rate, length and seed of the draw the view shows.
    fn draw_key(&self) -> DrawKey {
        let spec = self.spec();
        (spec.rate_hz, spec.duration_s, self.draw_seed)
    }

    /// The draw of the current rate, length and seed; None when the view shows none or it is
    /// still being simulated.
    pub fn current_draw(&self) -> Option<&Result<crate::core::simulate::envelope::Draw, String>> {
        if !self.show_draw {
            return None;
        }
        self.draw
            .as_ref()
            .filter(|_| self.draw_of == Some(self.draw_key()))
    }

    /// The draw the window is to simulate: the view shows one, has none of these settings, and
    /// none of them is on its way.
    pub fn wanted_draw(&self) -> Option<DrawKey> {
        let key = self.draw_key();
        let fresh = self.draw.is_some() && self.draw_of == Some(key);
        (self.show_draw && !fresh && self.draw_pending != Some(key)).then_some(key)
    }

    /// A draw is being simulated.
    pub fn drawing(&self) -> bool {
        self.draw_pending.is_some()
    }

    /// The simulator's spec of the sliders' five terms (the envelope's; the Gauss–Markov term
    /// and the sine are not simulated).
    pub fn sim_spec(&self) -> SimSpec {
        let t = self.spec();
        SimSpec {
            rate_hz: t.rate_hz,
            duration_s: t.duration_s,
            units: self.unit,
            seed: 1000,
            terms: t.terms,
            ..Default::default()
        }
    }

    /// The finished envelope when it is of the sliders' current terms.
    pub fn current_envelope(&self) -> Option<&Envelope> {
        match &self.envelope {
            Some((spec, Ok(e))) if *spec == self.sim_spec() => Some(e),
            _ => None,
        }
    }

    /// The envelope to draw: the finished one of the sliders' terms, else the one filling in.
    pub fn shown_envelope(&self) -> Option<&Envelope> {
        self.current_envelope().or_else(|| {
            self.envelope_job
                .as_ref()
                .filter(|j| j.spec == self.sim_spec())
                .and_then(|j| j.partial.as_ref())
        })
    }

    /// Sets the sliders to a log's five-term fit (its unit, rate and length too; the Gauss–Markov
    /// term and the sine off) and keeps its Allan deviation to draw over their theory. Errors:
    /// the log has no fit.
    pub fn take_from_log(
        &mut self,
        name: &str,
        report: &crate::core::noise::AllanReport,
        unit: Unit,
        duration_s: f64,
    ) -> Result<(), String> {
        let fit = report.noise.fit.as_ref().ok_or_else(|| {
            "the log has no five-term fit (too few points on its curve)".to_string()
        })?;
        // the window stops its job
        self.envelope_job = None;
        let mut taken = vec![];
        for t in Term::ALL {
            match fit.get(t).and_then(|e| e.value.map(|v| (v, e.lo, e.hi))) {
                Some((v, lo, hi)) if v > 0.0 && v.is_finite() => {
                    self.terms[t] = (true, v.log10());
                    taken.push((t, v, lo, hi));
                }
                _ => self.terms[t].0 = false,
            }
        }
        self.gauss_markov.0 = false;
        self.sine.0 = false;
        self.unit = unit;
        self.log_rate_hz = report.input.rate_hz.log10();
        self.log_duration_s = duration_s.log10();
        self.overlay = Some(LogOverlay {
            name: name.to_string(),
            points: report
                .allan
                .points
                .iter()
                .map(|p| (p.tau, p.adev, p.adev_lo, p.adev_hi))
                .collect(),
            fit: taken,
            taken: self.spec(),
        });
        self.show_overlay = true;
        Ok(())
    }

    /// Writes an exercise of the sliders' five terms (seeded with the draw's seed) into
    /// `exercise_dir`: core's log without its truth and its answer file; an exercise already
    /// there is kept.
    pub fn export_exercise(&mut self) {
        let spec = SimSpec {
            seed: self.draw_seed,
            ..self.sim_spec()
        };
        let dir = std::path::PathBuf::from(self.exercise_dir.trim());
        self.exercise_msg = Some(
            crate::core::simulate::exercise::write_exercise(&dir, &spec, false)
                .map_err(|e| e.to_string())
                .map(|w| {
                    format!(
                        "wrote {} ({} samples) and {}: hand out the log, keep the answers",
                        w.log.display(),
                        w.samples,
                        w.answer.display()
                    )
                }),
        );
    }

    /// The planner's target.
    pub fn plan_target(&self) -> Target {
        if self.plan_resolved {
            Target::Resolved
        } else {
            Target::Within(self.plan_within_pct / 100.0)
        }
    }

    /// The plan of every term on for the target (recomputed only when the terms, the rate, the
    /// length or the target change).
    pub fn plans(&mut self) -> &Result<Vec<Plan>, planner::PlanError> {
        let (spec, target) = (self.spec(), self.plan_target());
        if !matches!(&self.plan_cache, Some(PlanCache(s, t, _, _)) if *s == spec && *t == target) {
            self.plan_cache = None;
        }
        let c = self.plan_cache.get_or_insert_with(|| {
            let r = spec
                .check()
                .map_err(planner::PlanError::from)
                .and_then(|()| planner::plan_every_term(&spec, target));
            PlanCache(spec, target, r, planner::log_sentence(&spec))
        });
        &c.2
    }

    /// The planner's sentence on what the sliders' record resolves (cached with the plans).
    pub fn plan_sentence(&mut self) -> String {
        self.plans();
        self.plan_cache
            .as_ref()
            .map_or_else(String::new, |c| c.3.clone())
    }

    /// The curve drawn: 20 points a decade (None: a spec core refuses).
    pub fn curve(&self) -> Option<TheoryCurve> {
        let spec = self.spec();
        spec.check().ok()?;
        Some(theory_at(
            &spec,
            &spec.taus(crate::core::session::defaults::THEORY_PER_DECADE),
            self.unit.symbol(),
        ))
    }
}

fn log_slider(ui: &mut egui::Ui, v: &mut f64, range: (f64, f64), text: &str, unit: &str) {
    ui.horizontal(|ui| {
        ui.add(
            egui::Slider::new(v, range.0..=range.1)
                .show_value(false)
                .text(text),
        );
        ui.label(format!("{} {unit}", sig(10f64.powf(*v), 3)));
    });
}

/// A slider's range widened to hold `v` with a decade to spare (a log's terms may lie outside
/// the classroom ranges).
fn widened(r: (f64, f64), v: Option<f64>) -> (f64, f64) {
    match v {
        Some(v) if v.is_finite() => (r.0.min(v - 1.0), r.1.max(v + 1.0)),
        _ => r,
    }
}

/// The open log's section: take its fitted terms, draw its curve over their theory.
fn log_section(
    t: &mut Teach,
    session: Option<&super::Session>,
    ui: &mut egui::Ui,
    error: &mut Option<String>,
) {
    let Some(s) = session else {
        return;
    };
    let name = s.series().source.file_name().map_or_else(
        || "the open log".to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    if ui
        .button(format!("Take the terms from {name}"))
        .on_hover_text("set the sliders to the log's five-term fit, its rate and length, and draw its Allan deviation over their theory")
        .clicked()
    {
        let duration = s.series().samples.len() as f64 / s.series().rate_hz;
        if let Err(e) = t.take_from_log(&name, &s.allan, s.series().units, duration) {
            *error = Some(e);
        }
    }
    let Some(o) = &t.overlay else {
        return;
    };
    ui.checkbox(
        &mut t.show_overlay,
        format!("draw {} over the theory", o.name),
    );
    let fit: Vec<String> = o
        .fit
        .iter()
        .map(|&(term, v, lo, hi)| match (lo, hi) {
            (Some(lo), Some(hi)) if v > 0.0 => {
                format!("{} ±{} %", term.name(), sig(50.0 * (hi - lo) / v, 2))
            }
            _ => format!("{} (no interval)", term.name()),
        })
        .collect();
    ui.label(format!(
        "Its fit's own 68 % intervals: {}. The envelope below is then of logs simulated from that fit: where the log leaves it, the five-term model does not describe the log.",
        fit.join(", ")
    ));
    ui.label(format!(
        "By the planner, {}.",
        crate::core::noise::planner::log_sentence(&o.taken)
    ));
    if o.taken != t.spec() {
        ui.label("(the sliders have moved since the terms were taken)");
    }
}

pub(super) fn side_panel(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    let t = &mut app.teach;
    ui.heading("Teach: the Allan deviation of the noise terms");
    ui.label("Drag a slider: each term's line and their sum are redrawn from the closed forms (IEEE 952 annex C) as you drag. Nothing is simulated.");
    log_section(t, app.session.as_ref(), ui, &mut app.error);
    ui.add_space(6.0);
    let unit = t.unit;
    let taken = t.overlay.as_ref().map(|o| o.taken);
    for term in Term::ALL {
        ui.horizontal(|ui| {
            ui.checkbox(&mut t.terms[term].0, term.name());
            ui.add_enabled_ui(t.terms[term].0, |ui| {
                let v = taken.map(|s| s.terms[term].log10());
                log_slider(
                    ui,
                    &mut t.terms[term].1,
                    widened(TERM_RANGES[term], v),
                    term.long_name_for(unit.sensor()),
                    &unit.term_unit(term),
                );
            });
        });
    }
    ui.separator();
    ui.horizontal(|ui| {
        ui.checkbox(&mut t.gauss_markov.0, "Gauss–Markov term");
    });
    ui.add_enabled_ui(t.gauss_markov.0, |ui| {
        log_slider(ui, &mut t.gauss_markov.1, (-5.0, 0.0), "σ", unit.symbol());
        log_slider(
            ui,
            &mut t.gauss_markov.2,
            (-1.0, 4.0),
            "correlation time",
            "s",
        );
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut t.sine.0, "sinusoid (a vibration, a thermal cycle)");
    });
    ui.add_enabled_ui(t.sine.0, |ui| {
        log_slider(ui, &mut t.sine.1, (-5.0, 0.0), "amplitude", unit.symbol());
        let top = (0.45 * 10f64.powf(t.log_rate_hz)).log10();
        t.sine.2 = t.sine.2.min(top);
        log_slider(ui, &mut t.sine.2, (-4.0, top), "frequency", "Hz");
    });
    ui.separator();
    log_slider(
        ui,
        &mut t.log_rate_hz,
        widened((0.0, 3.0), taken.map(|s| s.rate_hz.log10())),
        "sample rate",
        "Hz",
    );
    log_slider(
        ui,
        &mut t.log_duration_s,
        widened((2.0, 6.0), taken.map(|s| s.duration_s.log10())),
        "record length",
        "s",
    );
    if ui.button("Reset to the bundled sample's terms").clicked() {
        *t = Teach::default();
    }
    ui.separator();
    ui.checkbox(&mut t.show_draw, "one simulated log of these terms")
        .on_hover_text("simulated once per draw; its Allan deviation then follows the sliders exactly, without simulating again (the sliders scale independent terms)");
    if t.show_draw {
        ui.horizontal(|ui| {
            if ui.button("New draw").clicked() {
                t.draw_seed += 1;
            }
            ui.label(format!("draw {}", t.draw_seed));
        });
        ui.label("The scatter of its points about the theory is the estimator's: widest at long τ, where few clusters remain; the Gauss–Markov term and the sine are not in it.");
        if let Some(Err(e)) = t.current_draw() {
            ui.colored_label(ui.visuals().warn_fg_color, format!("no draw: {e}"));
        }
        if t.drawing() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("simulating the five unit logs of the draw…");
            });
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
    }
    ui.separator();
    ui.horizontal(|ui| {
        if ui
            .button(format!("Envelope of {ENVELOPE_RUNS} simulated logs"))
            .on_hover_text("the 5–95 % and 16–84 % bands of their Allan deviations, and how often their 68 % intervals hold the truth")
            .clicked()
        {
            cmds.push(Command::StartEnvelope);
        }
        if let Some(j) = &t.envelope_job {
            ui.spinner();
            ui.label(format!(
                "{}/{ENVELOPE_RUNS} runs",
                j.done.load(Ordering::Relaxed)
            ));
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
    });
    match (&t.envelope, t.shown_envelope()) {
        (_, Some(e)) => {
            if let Some(c) = e.coverage68_pooled {
                let so_far = if e.runs < ENVELOPE_RUNS {
                    format!(" (so far, of {} runs)", e.runs)
                } else {
                    String::new()
                };
                ui.label(format!(
                    "{:.0} % of the runs' 68 % intervals hold the truth (τ with ≥ {} clusters){so_far}; the last octaves' bands are the widest",
                    100.0 * c,
                    crate::core::simulate::envelope::POOLED_MIN_CLUSTERS
                ));
            }
        }
        (Some((_, Err(e))), None) => {
            ui.colored_label(ui.visuals().warn_fg_color, format!("no envelope: {e}"));
        }
        (Some((_, Ok(_))), None) => {
            ui.label("the envelope shown was of other terms: press again for these");
        }
        (None, None) => {}
    }
    ui.separator();
    plan_section(t, ui);
    ui.separator();
    ui.horizontal(|ui| {
        if ui
            .button("Export exercise")
            .on_hover_text("a simulated log of these five terms without its truth, and a separate answer file (the truth and gyrolab's own reading, with intervals)")
            .clicked()
        {
            t.export_exercise();
        }
        ui.label("into");
        ui.add(egui::TextEdit::singleline(&mut t.exercise_dir).desired_width(180.0))
            .labelled_by(ui.label("folder").id);
    });
    match &t.exercise_msg {
        Some(Ok(m)) => {
            ui.label(m);
        }
        Some(Err(e)) => {
            ui.colored_label(ui.visuals().warn_fg_color, format!("no exercise: {e}"));
        }
        None => {}
    }
    ui.add_space(8.0);
    if let Some(c) = t.curve() {
        ui.strong("Where each term dominates");
        for r in &c.regions {
            ui.label(format!(
                "{}: τ = {} … {} s",
                r.name,
                sig(r.tau_from_s, 3),
                sig(r.tau_to_s, 3)
            ));
        }
    }
}

/// The record-length planner's controls and answers.
fn plan_section(t: &mut Teach, ui: &mut egui::Ui) {
    ui.checkbox(&mut t.show_plan, "How long to record")
        .on_hover_text(
            "from the EDF of the Allan variance at the τ each term is read from (core::planner)",
        );
    if !t.show_plan {
        return;
    }
    ui.horizontal(|ui| {
        ui.radio_value(&mut t.plan_resolved, false, "within");
        let pct = format!("±{:.0} %", t.plan_within_pct);
        ui.add_enabled(
            !t.plan_resolved,
            egui::Slider::new(&mut t.plan_within_pct, 1.0..=50.0)
                .logarithmic(true)
                .show_value(false)
                .text(pct),
        );
        ui.radio_value(&mut t.plan_resolved, true, "resolved");
    });
    let duration_s = t.spec().duration_s;
    let sentence = t.plan_sentence();
    match t.plans() {
        Ok(plans) => {
            for p in plans {
                let name = p.term.name();
                let text = match (p.duration_s, p.proposed) {
                    (Some(d), Some(pr)) => format!(
                        "{name} {}: record about {} (read at τ = {} s, {} clusters)",
                        p.target.describe(),
                        planner::say_duration(d),
                        sig(pr.tau_s, 3),
                        pr.clusters
                    ),
                    _ => format!(
                        "{name} {}: not within {}",
                        p.target.describe(),
                        planner::say_duration(planner::MAX_PLAN_S)
                    ),
                };
                let ok = p.duration_s.is_some_and(|d| d <= duration_s);
                if ok {
                    ui.label(text);
                } else {
                    ui.colored_label(ui.visuals().warn_fg_color, text);
                }
            }
            ui.label(format!("{sentence}."));
        }
        Err(e) => {
            ui.colored_label(ui.visuals().warn_fg_color, format!("no plan: {e}"));
        }
    }
}

pub(super) fn central(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let fg = ui.visuals().text_color();
    let amps = app.teach.amplitudes();
    let run = match app.teach.current_draw() {
        Some(Ok(d)) => Some(d.estimate(&amps)),
        _ => None,
    };
    match app.teach.curve() {
        Some(c) => {
            let log = app
                .teach
                .overlay
                .as_ref()
                .filter(|_| app.teach.show_overlay)
                .map(|o| (o.name.as_str(), o.points.as_slice()));
            let fig = crate::core::figure::theory::theory_figure(
                &c,
                app.teach.shown_envelope(),
                run.as_deref(),
                log,
            );
            ui.strong(&fig.title);
            let plan_fig = if app.teach.show_plan {
                let judged = app.teach.spec().duration_s;
                match app.teach.plans() {
                    Ok(p) if !p.is_empty() => {
                        Some(crate::core::figure::planner::plan_figure(p, judged))
                    }
                    _ => None,
                }
            } else {
                None
            };
            let height = plan_fig
                .as_ref()
                .map(|_| (ui.available_height() * 0.58).max(200.0));
            super::plots::draw_figure(
                ui,
                &fig,
                fg,
                super::plots::PlotOpts {
                    legend: app.settings.show_legend,
                    height,
                    ..Default::default()
                },
            );
            if let Some(pf) = plan_fig {
                ui.strong(&pf.title);
                super::plots::draw_figure(
                    ui,
                    &pf,
                    fg,
                    super::plots::PlotOpts {
                        legend: app.settings.show_legend,
                        ..Default::default()
                    },
                );
            }
        }
        None => {
            ui.label("no theory for these settings");
        }
    }
}
