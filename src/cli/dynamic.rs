//! `gyrolab dynamic`: the dynamic Allan (or Hadamard) deviation through the session, as JSON or
//! a table of the N and B tracks.

use super::*;

#[derive(Args, Debug)]
pub struct DynamicArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// the sliding window, s (default: an eighth of the log)
    #[arg(long, value_name = "SECONDS")]
    pub window: Option<f64>,
    /// the step between windows, s (default: half the window)
    #[arg(long, value_name = "SECONDS")]
    pub step: Option<f64>,
    /// oadev or ohdev
    #[arg(long, default_value_t = crate::core::noise::dynamic::DynamicEstimator::default())]
    pub estimator: crate::core::noise::dynamic::DynamicEstimator,
    /// the warm-up test's window, s (default: 1/64 of the log; its step a quarter of it)
    #[arg(long, value_name = "SECONDS")]
    pub warmup_window: Option<f64>,
    /// print one JSON object instead of a table
    #[arg(long)]
    pub json: bool,
    /// write the heat map to this .png or .svg file, and the N and B tracks beside it
    /// (FILE_n.png, FILE_b.png)
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// write a one-page self-contained HTML report (the changes, the warm-up, the heat map and
    /// the tracks) here
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
}

/// The files `--plot FILE` writes: FILE (the heat map), then FILE_n and FILE_b (the tracks).
fn plot_paths(p: &std::path::Path) -> [PathBuf; 3] {
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = p
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let beside = |suffix: &str| p.with_file_name(format!("{stem}_{suffix}.{ext}"));
    [p.to_path_buf(), beside("n"), beside("b")]
}

pub(crate) fn dynamic_cmd(a: &DynamicArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let format = a.plot.as_deref().map(plot_format).transpose()?;
    let s = a.load.session(SessionSettings::default())?;
    let rep = s.dynamic(&crate::core::noise::dynamic::DynamicOptions {
        window_s: a.window,
        step_s: a.step,
        estimator: a.estimator,
        warmup_window_s: a.warmup_window,
    })?;
    if let (Some(p), Some(format)) = (&a.plot, format) {
        let figs = crate::core::figure::dynamic::dynamic_figures(&s.file_label(), &rep.dynamic);
        for (fig, path) in figs.iter().zip(plot_paths(p)) {
            write_figure(fig, format, &path).map_err(CliError::from)?;
        }
    }
    if let Some(p) = &a.report {
        let html = crate::core::export::html::dynamic_report(&rep, &s.file_label(), VERSION);
        atomic_write(p, |w| w.write_all(html.as_bytes())).map_err(CliError::from)?;
    }
    if a.json {
        crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from)?;
        return Ok(());
    }
    let d = &rep.dynamic;
    let io = |e: std::io::Error| CliError(e.to_string());
    writeln!(
        out,
        "{}  [{}]  dynamic {}: {} windows of {} s every {} s, τ {}–{} s",
        rep.input.path,
        rep.input.column,
        d.estimator,
        d.t_center_s.len(),
        crate::core::units::sig(d.window_s, 6),
        crate::core::units::sig(d.step_s, 6),
        d.taus
            .first()
            .map_or("–".into(), |t| crate::core::units::sig(*t, 4)),
        d.taus
            .last()
            .map_or("–".into(), |t| crate::core::units::sig(*t, 4)),
    )
    .map_err(io)?;
    let (n_head, b_head) = (format!("N [{}]", d.n_unit), format!("B [{}]", d.b_unit));
    writeln!(
        out,
        "{:>12} {:>16} {:>16} {:>10}",
        "t [s]", n_head, b_head, "run test"
    )
    .map_err(io)?;
    let rt = |j: usize| match d
        .run_tests
        .as_ref()
        .and_then(|r| r.stationary.get(j).copied().flatten())
    {
        Some(true) => "ok",
        Some(false) => "FLAGGED",
        None => "–",
    };
    let show = |p: &crate::core::noise::dynamic::TrackPoint| match p.value {
        Some(v) if p.bound => format!("< {}", crate::core::units::sig(v, 4)),
        Some(v) => crate::core::units::sig(v, 4),
        None => "–".into(),
    };
    for (j, t) in d.t_center_s.iter().enumerate() {
        writeln!(
            out,
            "{:>12} {:>16} {:>16} {:>10}",
            crate::core::units::sig(*t, 6),
            show(&d.n_track[j]),
            show(&d.b_track[j]),
            rt(j)
        )
        .map_err(io)?;
    }
    for c in &d.changes {
        writeln!(
            out,
            "change: {} ×{} from {} s to {} s ({} windows; Holm at {} %, at least {} %)",
            c.term,
            crate::core::units::sig(c.ratio, 3),
            crate::core::units::sig(c.from_s, 6),
            crate::core::units::sig(c.to_s, 6),
            c.windows,
            crate::core::noise::dynamic::CHANGE_ALPHA * 100.0,
            crate::core::noise::dynamic::MIN_RELEVANT_CHANGE * 100.0
        )
        .map_err(io)?;
    }
    if d.changes.is_empty() {
        writeln!(out, "no change of N or B found").map_err(io)?;
    }
    if let Some(r) = &d.run_tests {
        writeln!(
            out,
            "run test per window ({} segments, median threshold, {} % each): {} of {} windows flagged (about {} % expected of a stationary log)",
            r.segments,
            r.alpha * 100.0,
            r.flagged,
            r.tested,
            r.alpha * 100.0
        )
        .map_err(io)?;
    }
    match &d.warmup {
        Some(w) => writeln!(
            out,
            "warm-up: the bias settles at {} s (windows of {} s every {} s); leave it out with --exclude {} or --exclude-warmup",
            crate::core::units::sig(w.end_s, 6),
            crate::core::units::sig(w.window_s, 4),
            crate::core::units::sig(w.step_s, 4),
            w.suggested_exclusion
        ),
        None => writeln!(out, "no warm-up found"),
    }
    .map_err(io)?;
    Ok(())
}
