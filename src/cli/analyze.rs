//! `gyrolab analyze`: the whole method through the session, its figures and printers.

use super::*;

#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub allan: AllanArgs,
    /// model the series as read (mean removed) instead of the section 3.1 preprocessing
    #[arg(long)]
    pub no_preprocess: bool,
    /// order of the polynomial trend removed by preprocessing
    #[arg(long, default_value_t = defaults::DEFAULT_TREND_ORDER)]
    pub trend_order: usize,
    /// block means of K samples before modelling (the model lives at rate/K); auto: down to
    /// about 10 Hz (K = round(rate/10)); 1: model at the log's rate
    #[arg(long, default_value_t = Decimate::Auto)]
    pub decimate: Decimate,
    /// largest ARMA orders "P,Q" of the AIC table
    #[arg(long, default_value_t = defaults::DEFAULT_ARMA_MAX)]
    pub arma_max: Order,
    /// segments of the run test
    #[arg(long, default_value_t = defaults::DEFAULT_SEGMENTS)]
    pub segments: usize,
    /// significance of the run test
    #[arg(long, default_value_t = defaults::DEFAULT_ALPHA)]
    pub alpha: f64,
    /// run-test threshold: midrange ((max+min)/2, the paper's) or median
    #[arg(long, default_value_t = Threshold::default())]
    pub threshold: Threshold,
    /// lags of the ACF/PACF
    #[arg(long, default_value_t = defaults::DEFAULT_LAGS)]
    pub lags: usize,
    /// lags of the residual diagnostics' Ljung–Box table (p-values at 1…N, p + q removed)
    #[arg(long, default_value_t = defaults::DEFAULT_LJUNG_BOX_LAGS)]
    pub ljung_box_lags: usize,
    /// Kalman measurement variance R (units² per modelling sample); default N² · rate/K
    #[arg(long)]
    pub kalman_r: Option<f64>,
    /// factor on the model's σ² in the Kalman Q
    #[arg(long, default_value_t = defaults::DEFAULT_KALMAN_Q_SCALE)]
    pub kalman_q_scale: f64,
    /// write every figure to DIR/NAME.EXT (created if missing): allan, allan_axes (multi-axis
    /// logs), psd, traces_raw, traces_model, acf, pacf, runtest, and the selected model's
    /// residual diagnostics: resid, resid_hist, qq, ljung_box, roots
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// format of --figures: png or svg
    #[arg(long, default_value_t = FigureFormat::Png, requires = "figures")]
    pub figure_format: FigureFormat,
    /// state space: harvey (correct) or paper (the paper's, which drops the MA term)
    #[arg(long, default_value_t = KalmanForm::default())]
    pub kalman_form: KalmanForm,
    /// ARMA order "P,Q" for the filter (default: best by AIC)
    #[arg(long)]
    pub model: Option<Order>,
    /// low-pass cut-off in Hz (default: a tenth of the modelling rate)
    #[arg(long)]
    pub lowpass_hz: Option<f64>,
    /// a simulator truth file: adds RMSE and delay against the true rate (default: the
    /// FILE.truth.json beside the log, where `gyrolab simulate` wrote one, as the window reads it)
    #[arg(long, conflicts_with = "no_truth")]
    pub truth: Option<PathBuf>,
    /// ignore a truth file beside the log
    #[arg(long)]
    pub no_truth: bool,
}

/// Loads and runs the whole method, as the `analyze` command does.
pub fn analyze_run(a: &AnalyzeArgs) -> Result<AnalyzeReport, CliError> {
    let s = analyze_session(a)?;
    let r = s.analysis(None)?;
    Ok(Arc::try_unwrap(r).unwrap_or_else(|r| (*r).clone()))
}

/// The session of an `analyze` command line.
pub(crate) fn analyze_session(a: &AnalyzeArgs) -> Result<Session, CliError> {
    if a.allan.channels.is_some() {
        return Err(CliError(
            "analyze models one series: choose it with --column (allan --channels analyses several)".into(),
        ));
    }
    let settings = SessionSettings {
        analysis: analyze_settings(a)?,
        truth: match &a.truth {
            Some(p) => TruthSource::File(p.clone()),
            None if a.no_truth => TruthSource::Off,
            None => TruthSource::Beside,
        },
        ..SessionSettings::default()
    };
    a.allan.load.session(settings)
}

/// The settings of an `analyze` command line.
pub fn analyze_settings(a: &AnalyzeArgs) -> Result<Settings, CliError> {
    let d = ModelSettings::default();
    Ok(Settings {
        allan: AllanSettings {
            // the method's report draws and tabulates the Allan curve
            allan_curve: true,
            ..allan_settings(&a.allan)?
        },
        model: ModelSettings {
            preprocess: !a.no_preprocess,
            trend_order: a.trend_order,
            decimate: a.decimate,
            arma_max: a.arma_max,
            segments: a.segments,
            alpha: a.alpha,
            threshold: a.threshold,
            lags: a.lags,
            ljung_box_lags: a.ljung_box_lags,
            kalman_r: a.kalman_r,
            kalman_q_scale: a.kalman_q_scale,
            kalman_form: a.kalman_form,
            model: a.model,
            lowpass: a.lowpass_hz.map(Cutoff::Hz).unwrap_or(d.lowpass),
            lowpass_order: d.lowpass_order,
        },
    })
}

pub(crate) fn analyze_cmd(a: &AnalyzeArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let session = analyze_session(a)?;
    let rep = session.analysis(None)?;
    let series = session.series();
    let spectrum = session.spectrum();
    if a.allan.json {
        crate::core::export::write_json(&mut *out, &*rep).map_err(CliError::from)?;
    } else {
        print_report(&rep.allan_report, out).map_err(io)?;
        print_analysis(&rep, out).map_err(io)?;
    }
    if let Some(dir) = &a.figures {
        let name = file_label(&a.allan.load.path());
        let src = FigureSource {
            name: &name,
            series,
            allan: &rep.allan_report,
            analysis: Some(&rep),
            filters: None,
            channels: None,
            layers: AllanLayers::default(),
            show_outliers: crate::core::figure::trace::outliers_shown_by_default(
                rep.preprocess.outliers_removed,
                series.samples.len(),
            ),
            axes_sensor: Sensor::Gyro,
            psd: rep.psd.as_ref(),
            psd_plot: spectrum.as_ref().as_ref().map(|s| &s.averaged),
            view: None,
        };
        let written = write_figures(&src.all(), dir, a.figure_format)?;
        if !a.allan.json {
            let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
            writeln!(out, "\nFigures: {}", names.join(", ")).map_err(io)?;
        }
    }
    Ok(())
}

/// The human-readable form of the modelling branch, like the paper's tables 2–4.
pub fn print_analysis(r: &AnalyzeReport, out: &mut dyn Write) -> std::io::Result<()> {
    let u = &r.allan_report.input.units;
    writeln!(
        out,
        "\nModelling series: {} samples at {} Hz (decimate {}, {}); preprocessing {} ({} outliers removed, trend order {}, coefficients {:?})",
        r.modelling.samples,
        crate::core::units::sig(r.modelling.rate_hz, 6),
        r.modelling.decimate,
        match r.modelling.decimate_rule {
            Decimate::Auto => "auto: block means to about 10 Hz",
            Decimate::By(_) => "as asked",
        },
        if r.preprocess.applied {
            "applied"
        } else {
            "off (mean removed)"
        },
        r.preprocess.outliers_removed,
        r.preprocess.trend_order,
        r.preprocess.trend_coefficients
    )?;
    let s = &r.stationarity;
    writeln!(
        out,
        "Run test ({} segments, α = {}): r = {}, n+ = {}, n- = {}, bounds ({}, {}) → {}",
        s.segments,
        s.alpha,
        s.runs,
        s.n_plus,
        s.n_minus,
        s.lower.map(|v| v.to_string()).unwrap_or("none".into()),
        s.upper.map(|v| v.to_string()).unwrap_or("none".into()),
        if s.stationary {
            "stationary"
        } else {
            "NOT stationary"
        }
    )?;
    let show = r.acf.len().min(11);
    writeln!(
        out,
        "ACF  lags 0..{}: {}",
        show - 1,
        r.acf[..show]
            .iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    )?;
    writeln!(
        out,
        "PACF lags 0..{}: {}",
        show - 1,
        r.pacf[..show]
            .iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    )?;
    writeln!(out, "     band ±{:.4}", r.band)?;
    writeln!(out, "\nARMA models (exact ML; AIC = −2 log L + 2(p+q+1)):")?;
    let table = session::rules::arma_table(&r.arma, session::rules::Criterion::Aic);
    writeln!(
        out,
        "  {:>2} {:>2} {:>14} {:>14} {:>8} {:<27} {:>14} {:>10} {:>5}  coefficients",
        "p", "q", "log L", "AIC", "ΔAIC", "support", "BIC", "LB p(10)", "conv"
    )?;
    for f in &r.arma.fits {
        let mark = |o: &Order| *o == f.order();
        let cell = table.cell(f.order());
        writeln!(
            out,
            "  {:>2} {:>2} {:>14.3} {:>14.3}{} {:>8.2} {:<27} {:>14.3}{} {:>10} {:>5}  φ {:?} θ {:?} σ² {}",
            f.p,
            f.q,
            f.loglik,
            f.aic,
            if mark(&r.arma.best_aic) { "*" } else { " " },
            cell.map_or(f64::NAN, |c| c.delta),
            cell.map_or("", |c| c.support.text()),
            f.bic,
            if mark(&r.arma.best_bic) { "*" } else { " " },
            fmt_o(f.ljung_box_p),
            if f.converged { "yes" } else { "NO" },
            f.ar.iter()
                .map(|v| crate::core::units::sig(*v, 4))
                .collect::<Vec<_>>(),
            f.ma.iter()
                .map(|v| crate::core::units::sig(*v, 4))
                .collect::<Vec<_>>(),
            crate::core::units::sig(f.sigma2, 4)
        )?;
    }
    writeln!(out, "  {}", session::rules::DELTA_HELP)?;
    let k = &r.kalman;
    writeln!(
        out,
        "\nKalman filter: ARMA({}, {}), {:?} form, R = {} {u}² ({}), Q scale {}",
        k.model.p,
        k.model.q,
        k.form,
        crate::core::units::sig(k.r, 4),
        k.r_source,
        k.q_scale
    )?;
    writeln!(
        out,
        "Low-pass: Butterworth order {}, zero phase, cut-off {} Hz",
        r.lowpass.order,
        crate::core::units::sig(r.lowpass.cutoff_hz, 4)
    )?;
    writeln!(out, "\nComparison (the paper's tables 3–4), {u}:")?;
    writeln!(
        out,
        "  {:<8} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "", "mean", "std", "RMSE", "delay s", "LB p"
    )?;
    for (name, f) in [
        ("raw", &r.filters.raw),
        ("low-pass", &r.filters.lowpass),
        ("Kalman", &r.filters.kalman),
    ] {
        writeln!(
            out,
            "  {:<8} {:>12.4e} {:>12.4e} {:>12} {:>10} {:>10}",
            name,
            f.mean,
            f.std,
            fmt_o(f.rmse),
            fmt_o(f.delay_s),
            fmt_o(f.innovations_ljung_box_p)
        )?;
    }
    for w in &r.warnings {
        writeln!(out, "  ! {w}")?;
    }
    Ok(())
}
