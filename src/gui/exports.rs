//! The window's exports (JSON, CSV, figures, Kalibr's file, a lot's files): each written
//! atomically beside the input, an existing file replaced only when confirmed.

use super::*;

impl GyrolabApp {
    /// The lot's exports, in the directory of its first file (gyrolab-lot.csv, .html,
    /// gyrolab-lot.FIGURE.png/svg).
    pub(super) fn export_lot(&mut self, what: lot::LotExport, overwrite: bool) {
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

    /// The current tab's figures beside the input (FILE.NAME.png or .svg, NAME from
    /// [`crate::core::figure::FIGURE_NAMES`]), drawn by core from the same figure models as the
    /// window, not grabbed from the screen; the traces over the whole log.
    pub(super) fn export_figures(&mut self, format: FigureFormat, overwrite: bool) {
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
    pub(super) fn export_kalibr(&mut self, overwrite: bool) {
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

    pub(super) fn export(&mut self, csv: bool, overwrite: bool) {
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
}

pub(super) fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// An export's path: FILE.SUFFIX in the input's directory (never the input itself).
pub(super) fn beside(input: &std::path::Path, suffix: &str) -> PathBuf {
    input.with_file_name(format!("{}.{suffix}", file_name(input)))
}
