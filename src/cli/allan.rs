//! `gyrolab allan`: the Allan report of one series, or of every channel (`--channels`), and its table printers.

use super::*;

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

/// Loads the chosen channels and analyses each, as `allan --channels` does.
pub fn channels_run(a: &AllanArgs, sel: &ChannelSel) -> Result<MultiReport, CliError> {
    let mut settings = allan_settings(a)?;
    // the axes' figure and table are read against the Allan curves
    settings.allan_curve = true;
    let series = a.load.load_channels(sel)?;
    crate::core::noise::channels_report(series, &settings).map_err(CliError::from)
}

pub(crate) fn list_cmd(a: &AllanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let sources = log::list_sources(a.load.file_only()?).map_err(CliError::from)?;
    if a.json {
        crate::core::export::write_json(&mut *out, &serde_json::json!({ "sources": sources }))
            .map_err(CliError::from)?;
        return Ok(());
    }
    for s in &sources {
        if s.format == crate::core::log::imu::SourceFormat::Columns {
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

pub(crate) fn print_multi(rep: &MultiReport, out: &mut dyn Write) -> std::io::Result<()> {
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
    let v = |e: Option<&TermEstimate>| match e {
        Some(TermEstimate {
            value: None,
            hi: Some(h),
            ..
        }) => format!("< {}", fmt_opt(Some(*h))),
        _ => fmt_opt(e.and_then(|e| e.value)),
    };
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

pub(crate) fn allan_settings(a: &AllanArgs) -> Result<AllanSettings, CliError> {
    let terms_from = match &a.terms_from {
        Some(t) => defaults::parse_terms_from(t, &a.estimator).map_err(CliError::from)?,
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

pub(crate) fn allan(a: &AllanArgs, out: &mut dyn Write) -> Result<(), CliError> {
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
            let r = crate::core::noise::explain::reading(&rep);
            write!(out, "\n{}", crate::core::noise::explain::reading_text(&r)).map_err(io)?;
        }
    }
    Ok(())
}

pub(crate) fn print_term(out: &mut dyn Write, e: &TermEstimate) -> std::io::Result<()> {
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
        if let (Some(s), Some(how)) = (&d.slopes, crate::core::noise::family::read_off(d.estimator))
        {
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
