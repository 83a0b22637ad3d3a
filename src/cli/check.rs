//! `gyrolab check`: a log against a datasheet spec through the session, with `--from`, and its printer.

use super::*;

#[derive(Args, Debug)]
pub struct CheckArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// the datasheet spec (TOML; `--spec-template` prints a commented one)
    #[arg(long, required_unless_present = "spec_template")]
    pub spec: Option<PathBuf>,
    /// print a commented spec template and exit
    #[arg(long, exclusive = true)]
    pub spec_template: bool,
    /// channels to check: gyro, accel, all, or a list of column/channel names (default: all the
    /// IMU axes of the log)
    #[arg(long, conflicts_with = "column")]
    pub channels: Option<String>,
    /// what is compared: slopes (IEEE 952 read-off: N at τ = 1 s, σ_min, K at τ = 3 s) or fit
    #[arg(long, default_value_t = crate::core::noise::spec::From::default())]
    pub from: crate::core::noise::spec::From,
    /// write the Allan figure of the gyro axes (or the accelerometer's, for a log without
    /// gyros) with the curve the datasheet implies, dashed, to this .png or .svg file
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// write a one-page self-contained HTML report (verdicts, tables, the figure) here,
    /// atomically
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// print one JSON object instead of the summary
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn check_cmd(c: &CheckArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    use crate::core::noise::spec;
    if c.spec_template {
        out.write_all(spec::spec_template().as_bytes())
            .map_err(io)?;
        return Ok(0);
    }
    let Some(path) = &c.spec else {
        return Err(CliError("--spec SPEC.toml is needed".into()));
    };
    let sp = session::read_spec(path)?;
    let settings = SessionSettings {
        channels: c.channels.clone(),
        check_from: c.from,
        ..SessionSettings::default()
    };
    let s = c.load.session(settings)?;
    let r = s.check(&sp, None, None)?;
    // the figure: the axes' Allan curves with the datasheet's, for --plot and --report
    let figure = crate::core::figure::set::check_figure(s.multi(None)?.as_ref(), &sp);
    if let Some(p) = &c.plot {
        let format = plot_format(p)?;
        let fig = figure
            .as_ref()
            .ok_or_else(|| CliError("no axis to draw".into()))?;
        write_figure(fig, format, p).map_err(CliError::from)?;
    }
    if let Some(p) = &c.report {
        let svg = figure
            .as_ref()
            .map(|f| crate::core::figure::figure_svg(f, crate::core::figure::Page::default()));
        let html = crate::core::export::html::check_report(&r, svg.as_deref(), VERSION);
        atomic_write(p, |w| w.write_all(html.as_bytes())).map_err(CliError::from)?;
    }
    if c.json {
        crate::core::export::write_json(&mut *out, &r).map_err(CliError::from)?;
    } else {
        print_check(&r, out).map_err(io)?;
    }
    Ok(r.verdict.exit_code() as u8)
}

pub(crate) fn print_check(
    r: &crate::core::noise::spec::CheckReport,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    use crate::core::noise::spec::LimitKind;
    let f = |v: Option<f64>| {
        v.map(|v| crate::core::units::sig(v, 3))
            .unwrap_or_else(|| "—".into())
    };
    writeln!(
        out,
        "{} against {} ({}), compared: {}",
        r.input.path,
        r.spec.part,
        r.spec.source,
        match r.from {
            crate::core::noise::spec::From::Slopes =>
                "IEEE 952 read-off (N at τ = 1 s, σ_min, K at τ = 3 s)",
            crate::core::noise::spec::From::Fit => "the five-term fit",
        }
    )?;
    for c in &r.channels {
        writeln!(
            out,
            "\n{} [{}]: {}",
            c.name,
            c.units,
            c.verdict.name().to_uppercase()
        )?;
        for k in &c.checks {
            let limit = match k.kind {
                LimitKind::Max => format!("max {}", crate::core::units::sig(k.limit, 3)),
                LimitKind::Typ => format!("typ {}", crate::core::units::sig(k.limit, 3)),
            };
            let margin = match (k.kind, k.margin_pct) {
                (LimitKind::Max, Some(m)) => format!(" (margin {m:+.0} %)"),
                (LimitKind::Typ, Some(m)) => format!(" ({m:.0} % of typical)"),
                _ => String::new(),
            };
            writeln!(
                out,
                "  {:<22} {:>9} [{}, {}] {:<15} {:<14} {:<10}{margin}",
                k.term.key(),
                f(k.measured),
                f(k.lo),
                f(k.hi),
                k.unit,
                limit,
                k.verdict.name()
            )?;
            if k.unresolved.is_some() {
                writeln!(out, "      {}", k.rule)?;
            }
        }
    }
    for w in r.warnings.iter().chain(&r.input.warnings) {
        writeln!(out, "! {w}")?;
    }
    writeln!(
        out,
        "\nverdict: {} (exit {}): {}",
        r.verdict.name().to_uppercase(),
        r.verdict.exit_code(),
        r.verdict_note
    )
}
