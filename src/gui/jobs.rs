//! The window's jobs: each kind ([`Job`]) has a generation and a [`Cancel`]; a newer request
//! supersedes an older one, whose result is dropped on arrival. Work runs on worker threads
//! (inline when `blocking`, for tests); [`GyrolabApp::poll`] applies what has arrived.

use super::*;
use crate::core::simulate::envelope::{Draw, Envelope};

/// The kinds of job, each with its own generation and cancel token.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Job {
    Load,
    Axes,
    Analysis,
    Filters,
    Lot,
    /// the Teach view's simulated log
    TeachDraw,
    /// the Teach view's Monte-Carlo envelope
    Envelope,
    /// the dynamic Allan deviation of the open log
    Dynamic,
}

impl Job {
    pub(super) const COUNT: usize = 8;
    pub(super) const ALL: [Job; Job::COUNT] = [
        Job::Load,
        Job::Axes,
        Job::Analysis,
        Job::Filters,
        Job::Lot,
        Job::TeachDraw,
        Job::Envelope,
        Job::Dynamic,
    ];
    pub(super) fn idx(self) -> usize {
        self as usize
    }
}

pub(super) enum JobResult {
    Drawn {
        generation: u64,
        key: teach::DrawKey,
        result: Box<Result<Draw, String>>,
    },
    /// the envelope of the runs done so far (drawn as it fills in)
    EnvelopePartial {
        generation: u64,
        envelope: Box<Envelope>,
    },
    Enveloped {
        generation: u64,
        result: Box<Result<Envelope, String>>,
    },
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
    Dynamic {
        generation: u64,
        result: Box<Result<std::sync::Arc<crate::core::noise::dynamic::DynamicReport>, String>>,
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

impl GyrolabApp {
    /// Analyses a lot on workers (core's batch: each file single-threaded, as many files at once
    /// as there are cores), against the loaded spec if any. Directories give their logs.
    pub(super) fn start_lot(&mut self, paths: Vec<PathBuf>) {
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
        let threads = crate::core::session::lot::default_workers();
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

    /// A file dialog on a worker (rfd blocks its thread); none when `blocking` (tests: no portal
    /// answers there).
    pub(super) fn dialog(&self, pick: impl FnOnce() -> JobResult + Send + 'static) {
        if !self.blocking {
            self.spawn(pick);
        }
    }

    pub(super) fn spawn(&self, job: impl FnOnce() -> JobResult + Send + 'static) {
        if self.blocking {
            let r = job();
            let _ = self.tx.send(r);
            // the next frame takes it
            if let Some(c) = &self.ctx {
                c.request_repaint();
            }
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

    pub(super) fn start_load(&mut self, form: LoadForm, truth_from: Option<SimSpec>) {
        self.start_load_after(form, truth_from, None);
    }

    /// A new job of kind `job`: the previous one of its kind is cancelled and its result will be
    /// dropped. Returns the job's generation and cancel token.
    pub(super) fn begin(&mut self, job: Job, what: String) -> (u64, Cancel) {
        let i = job.idx();
        self.cancels[i].cancel();
        self.cancels[i] = Cancel::new();
        self.generations[i] += 1;
        self.busy.insert(job, what);
        (self.generations[i], self.cancels[i].clone())
    }

    /// Stops a running job: it ends at its next check, and whatever it still sends is dropped.
    pub(super) fn stop(&mut self, job: Job) {
        if self.busy.remove(&job).is_some() {
            self.cancels[job.idx()].cancel();
            self.generations[job.idx()] += 1;
            match job {
                Job::Envelope => self.teach.envelope_job = None,
                // not asked for again until the box is ticked again
                Job::TeachDraw => {
                    self.teach.draw_pending = None;
                    self.teach.show_draw = false;
                }
                _ => {}
            }
        }
    }

    /// The Teach view's jobs after a frame: its simulated log, when it shows one and has none of
    /// its rate, length and seed (five unit logs simulated and summed: a 2 h 100 Hz draw takes
    /// about a second); an envelope the view has dropped (reset, terms taken from a log) stops.
    pub(super) fn start_teach_jobs(&mut self) {
        if self.teach.envelope_job.is_none() && self.busy.contains_key(&Job::Envelope) {
            self.stop(Job::Envelope);
        }
        let Some(key) = self.teach.wanted_draw() else {
            return;
        };
        let (generation, _) = self.begin(Job::TeachDraw, "simulating the Teach view's log".into());
        self.teach.draw_pending = Some(key);
        self.spawn(move || JobResult::Drawn {
            generation,
            key,
            result: Box::new(Draw::new(key.0, key.1, key.2).map_err(|e| e.to_string())),
        });
    }

    /// The envelope of the Teach view's terms ([`teach::ENVELOPE_RUNS`] runs), replacing one still
    /// running; what is done so far arrives after each chunk.
    pub(super) fn start_envelope(&mut self) {
        let spec = self.teach.sim_spec();
        let (generation, cancel) = self.begin(
            Job::Envelope,
            format!("envelope of {} simulated logs", teach::ENVELOPE_RUNS),
        );
        let done = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        self.teach.envelope_job = Some(teach::EnvelopeJob {
            spec: spec.clone(),
            done: done.clone(),
            partial: None,
        });
        let (tx, ctx) = (self.tx.clone(), self.ctx.clone());
        self.spawn(move || {
            let result = crate::core::simulate::envelope::envelope(
                &spec,
                teach::ENVELOPE_RUNS,
                crate::core::allan::Estimator::Overlapping,
                Some(&cancel),
                &mut |e: &Envelope| {
                    done.store(e.runs, std::sync::atomic::Ordering::Relaxed);
                    let _ = tx.send(JobResult::EnvelopePartial {
                        generation,
                        envelope: Box::new(e.clone()),
                    });
                    if let Some(c) = &ctx {
                        c.request_repaint();
                    }
                },
            )
            .map_err(|e| e.to_string());
            JobResult::Enveloped {
                generation,
                result: Box::new(result),
            }
        });
    }

    /// Whether a result of `job` with `generation` is the newest request of its kind.
    pub(super) fn current(&self, job: Job, generation: u64) -> bool {
        self.generations[job.idx()] == generation
    }

    /// Loads on a worker; `prepare` (e.g. writing a simulated log) runs first, on the worker too.
    pub(super) fn start_load_after(
        &mut self,
        form: LoadForm,
        truth_from: Option<SimSpec>,
        prepare: Option<Box<dyn FnOnce() -> Result<(), String> + Send>>,
    ) {
        // the other jobs belong to the log being replaced
        for job in [Job::Axes, Job::Analysis, Job::Filters, Job::Dynamic] {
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
            let _ = core.inspect();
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
    pub(super) fn start_channels(&mut self) {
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

    /// The dynamic Allan deviation of the open log with the Dynamic tab's options, on a worker.
    pub(super) fn start_dynamic(&mut self) {
        let Some(s) = &mut self.session else { return };
        s.dynamic = None;
        let core = std::sync::Arc::clone(&s.core);
        let opts = self.dynamic_opts;
        let (generation, _) = self.begin(Job::Dynamic, "the dynamic Allan deviation".into());
        self.spawn(move || JobResult::Dynamic {
            generation,
            result: Box::new(
                core.dynamic(&opts)
                    .map(std::sync::Arc::new)
                    .map_err(|e| e.to_string()),
            ),
        });
    }

    /// The modelling branch on a worker: core's session with the widgets' settings (the
    /// series, its Allan report and spectrum kept from the loaded one).
    pub(super) fn start_analysis(&mut self) {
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

    pub(super) fn start_filter(&mut self) {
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
                        dynamic: None,
                        dynamic_cursor: 0,
                    });
                    self.recheck();
                    self.start_channels();
                    self.start_analysis();
                    self.start_dynamic();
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
                JobResult::Dynamic { generation, result }
                    if self.current(Job::Dynamic, generation) =>
                {
                    self.busy.remove(&Job::Dynamic);
                    if let Some(s) = &mut self.session {
                        let rows = result
                            .as_ref()
                            .as_ref()
                            .map_or(0, |d| d.dynamic.t_center_s.len());
                        s.dynamic_cursor = s.dynamic_cursor.min(rows.saturating_sub(1));
                        s.dynamic = Some(*result);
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
                JobResult::Drawn {
                    generation,
                    key,
                    result,
                } if self.current(Job::TeachDraw, generation) => {
                    self.busy.remove(&Job::TeachDraw);
                    self.teach.draw = Some(*result);
                    self.teach.draw_of = Some(key);
                    self.teach.draw_pending = None;
                }
                JobResult::EnvelopePartial {
                    generation,
                    envelope,
                } if self.current(Job::Envelope, generation) => {
                    if let Some(j) = &mut self.teach.envelope_job {
                        j.partial = Some(*envelope);
                    }
                }
                JobResult::Enveloped { generation, result }
                    if self.current(Job::Envelope, generation) =>
                {
                    self.busy.remove(&Job::Envelope);
                    if let Some(j) = self.teach.envelope_job.take() {
                        self.teach.envelope = Some((j.spec, *result));
                    }
                }
                _ => self.dropped_results += 1, // superseded or cancelled
            }
        }
        changed
    }
}
