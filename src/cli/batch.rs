//! `gyrolab batch`: a lot of units (core's batch), its summary and exit policy, and its printer.

use super::*;

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// the logs, or directories of logs (with --merge: `batch --jsonl` outputs)
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// the FILES are `batch --jsonl` outputs of runs over parts of a lot: their rows are merged
    /// in the order given and the lot's statistics, outliers and verdict recomputed, as one run
    /// over all the files would give them (nothing is analysed again)
    #[arg(long, conflicts_with_all = ["threads", "channels", "rate", "units", "from"])]
    pub merge: bool,
    /// a datasheet spec: each unit's verdicts, and the lot's
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// what the rows and the check take: slopes (IEEE 952 read-off) or fit (the five-term fit)
    #[arg(long, default_value_t = crate::core::noise::spec::From::default())]
    pub from: crate::core::noise::spec::From,
    /// channels: gyro, accel, all, or a list of names (default: all the IMU axes)
    #[arg(long)]
    pub channels: Option<String>,
    /// sample rate (Hz) of logs without timestamps
    #[arg(long)]
    pub rate: Option<f64>,
    /// units: one for all, or gyro=U,accel=U
    #[arg(long)]
    pub units: Option<UnitsArg>,
    /// workers (each file is analysed on one of them, single-threaded; default: one per core)
    #[arg(long)]
    pub threads: Option<usize>,
    /// write the per-file × axis table here as CSV (atomically)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// one JSON object: files, lot statistics, verdict
    #[arg(long, conflicts_with = "jsonl")]
    pub json: bool,
    /// one JSON object per file as it finishes, then one summary object
    #[arg(long)]
    pub jsonl: bool,
    /// write the lot's one-page self-contained HTML report here, atomically
    #[arg(long)]
    pub report: Option<PathBuf>,
}

pub(crate) fn batch_cmd(b: &BatchArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    use crate::core::session::lot;
    use std::io::IsTerminal;
    if b.threads == Some(0) {
        return Err(CliError("--threads must be at least 1".into()));
    }
    let threads = b.threads.unwrap_or_else(lot::default_workers);
    let spec = b.spec.as_deref().map(session::read_spec).transpose()?;
    if b.merge {
        let mut outputs = vec![];
        for p in &b.files {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError(format!("{}: {e}", p.display())))?;
            outputs.push((p.display().to_string(), text));
        }
        let (results, skipped) =
            crate::core::export::merge_jsonl(&outputs).map_err(|e| CliError(e.to_string()))?;
        if b.jsonl {
            for r in &results {
                let line = serde_json::to_string(&crate::core::export::Versioned::of(r))
                    .map_err(|e| CliError(e.to_string()))?;
                writeln!(out, "{line}").map_err(io)?;
            }
        }
        return finish(b, out, results.len(), skipped, results, spec);
    }
    let sel = match &b.channels {
        Some(c) => c.parse::<ChannelSel>().map_err(CliError)?,
        None => ChannelSel::All,
    };
    let (files, skipped) = lot::expand_listed(&b.files).map_err(CliError::from)?;
    if !skipped.is_empty() {
        eprintln!("gyrolab: warning: {}", lot::skipped_warning(&skipped));
    }
    let opts = LoadOptions {
        rate_hz: b.rate,
        units: b.units.and_then(|u| u.gyro.or(u.single)),
        accel_units: b.units.and_then(|u| u.accel.or(u.single)),
        ..Default::default()
    };
    let tty = std::io::stderr().is_terminal();
    let total = files.len();
    let mut done = 0usize;
    let mut write_err: Option<std::io::Error> = None;
    let results = lot::run_batch(&files, &opts, &sel, spec.as_ref(), b.from, threads, |r| {
        done += 1;
        if tty {
            eprint!("\r[{done}/{total}] {}", r.path);
        }
        if b.jsonl && write_err.is_none() {
            let line =
                serde_json::to_string(&crate::core::export::Versioned::of(r)).unwrap_or_default();
            if let Err(e) = writeln!(out, "{line}") {
                write_err = Some(e);
            }
        }
    });
    if tty {
        eprintln!();
    }
    if let Some(e) = write_err {
        return Err(io(e));
    }
    finish(
        b,
        out,
        total,
        skipped.iter().map(|p| p.display().to_string()).collect(),
        results,
        spec,
    )
}

/// The lot's summary, its files (CSV, HTML) and what is printed, for a run or a merge.
fn finish(
    b: &BatchArgs,
    out: &mut dyn Write,
    total: usize,
    skipped: Vec<String>,
    results: Vec<crate::core::session::lot::FileResult>,
    spec: Option<crate::core::noise::spec::Spec>,
) -> Result<u8, CliError> {
    use crate::core::session::lot;
    let summary = lot::summary(total, skipped, &results);
    if let Some(p) = &b.out {
        let csv = lot::summary_csv(&results);
        atomic_write(p, |w| w.write_all(csv.as_bytes())).map_err(CliError::from)?;
    }
    if let Some(p) = &b.report {
        let html =
            crate::core::export::html::lot_report(&results, &summary.stats, spec.as_ref(), VERSION);
        atomic_write(p, |w| w.write_all(html.as_bytes())).map_err(CliError::from)?;
    }
    let code = summary.exit_code();
    if b.jsonl {
        let line = serde_json::json!({
            "schema_version": crate::core::export::SCHEMA_VERSION,
            "summary": summary,
        });
        writeln!(out, "{line}").map_err(io)?;
    } else if b.json {
        let report = lot::BatchReport { summary, results };
        crate::core::export::write_json(&mut *out, &report).map_err(CliError::from)?;
    } else {
        print_batch(
            &results,
            &summary.stats,
            summary.verdict,
            spec.as_ref(),
            out,
        )
        .map_err(io)?;
    }
    Ok(code)
}

pub(crate) fn print_batch(
    results: &[crate::core::session::lot::FileResult],
    stats: &[crate::core::session::lot::LotStat],
    verdict: Option<crate::core::noise::spec::Verdict>,
    spec: Option<&crate::core::noise::spec::Spec>,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    use crate::core::session::lot::{LotQuantity, lot_scale};
    let lines = crate::core::session::lot::spec_lines(spec);
    let f = |v: Option<f64>| {
        v.map(|v| crate::core::units::sig(v, 3))
            .unwrap_or_else(|| "—".into())
    };
    // each value in the spec's unit where it has a line, else the term's own; % of typ
    let cell = |a: &crate::core::session::lot::AxisRow, q: LotQuantity| {
        lot_scale(a.units, q, &lines).cell(q.of(a))
    };
    writeln!(
        out,
        "{:<40} {:<12} {:>32} {:>24} {:>24} {:<10}",
        "file", "axis", "N", "σ_min", "K", "verdict"
    )?;
    for r in results {
        if let Some(e) = &r.error {
            writeln!(out, "{:<40} ERROR: {e}", r.path)?;
            continue;
        }
        for a in &r.axes {
            writeln!(
                out,
                "{:<40} {:<12} {:>32} {:>24} {:>24} {:<10}",
                r.path,
                a.axis,
                cell(a, LotQuantity::N),
                cell(a, LotQuantity::SigmaMin),
                cell(a, LotQuantity::K),
                a.check.as_ref().map(|c| c.verdict.name()).unwrap_or("")
            )?;
        }
    }
    writeln!(
        out,
        "\nlot statistics (outliers: outside the others' Student-t prediction interval on a log scale; a lot with none gets a flag on a statistic with chance ≤ {} %):",
        crate::core::session::lot::OUTLIER_FALSE_ALARM * 100.0
    )?;
    for s in stats {
        let sc = lot_scale(s.units, s.term, &lines);
        let g = |v: f64| f(sc.of(Some(v)));
        writeln!(
            out,
            "  {:<12} {:<9} n={:<3} mean {} sd {} min {} max {} {} (worst {}){}",
            s.axis,
            s.term,
            s.count,
            g(s.mean),
            g(s.sd),
            g(s.min),
            g(s.max),
            sc.unit,
            s.worst,
            if s.outliers.is_empty() {
                String::new()
            } else {
                format!("; OUTLIERS: {}", s.outliers.join(", "))
            }
        )?;
    }
    if let Some(v) = verdict {
        writeln!(out, "\nlot verdict: {}", v.name().to_uppercase())?;
    }
    Ok(())
}
