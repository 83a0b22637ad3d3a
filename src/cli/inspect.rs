//! `gyrolab inspect`: how a file is read and what in it needs reading first (core's
//! [`crate::core::session::inspect`]); exit 0 usable as is, 3 findings to read, 2 unreadable.

use super::*;
use crate::core::session::inspect::{InspectReport, inspect};

#[derive(Args, Debug)]
pub struct InspectArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// print one JSON object instead of the report
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn inspect_cmd(a: &InspectArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    if a.load.sample {
        return Err(CliError(
            "inspect reads a file: the bundled sample is made in memory, with no file to inspect"
                .into(),
        ));
    }
    let path = a.load.file_only()?;
    let rep = inspect(path, &a.load.options()).map_err(CliError::from)?;
    if a.json {
        crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from)?;
    } else {
        print_inspect(&rep, out).map_err(io)?;
    }
    Ok(if rep.usable { 0 } else { 3 })
}

fn print_inspect(rep: &InspectReport, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(out, "{}", rep.path)?;
    // a ROS or PX4 log: its IMU sources, the one read marked
    if rep.topic.is_some() {
        writeln!(out, "sources:")?;
        for s in &rep.sources {
            let mark = if rep.topic.as_deref() == Some(s.name.as_str()) {
                "*"
            } else {
                " "
            };
            writeln!(
                out,
                " {mark} {}  {} ({}), {} messages{}",
                s.name,
                s.message_type,
                s.format,
                s.messages,
                s.rate_hz
                    .map(|r| format!(", {} Hz", crate::core::units::rate_text(r)))
                    .unwrap_or_default()
            )?;
        }
    }
    if let Some(c) = &rep.clock {
        writeln!(
            out,
            "clock: {} Hz from the time column; step median {} s, p1 {} s, p99 {} s",
            crate::core::units::rate_text(c.rate_hz),
            crate::core::units::sig(c.median_step_s, 6),
            crate::core::units::sig(c.p1_step_s, 6),
            crate::core::units::sig(c.p99_step_s, 6)
        )?;
    }
    for ch in &rep.channels {
        writeln!(
            out,
            "{}: {} samples at {} Hz, {}; {} s kept in {} run(s){}",
            ch.column,
            ch.samples,
            crate::core::units::rate_text(ch.rate_hz),
            ch.units,
            crate::core::units::sig(ch.segments.kept_s, 6),
            ch.segments.kept.len(),
            ch.quantisation
                .map(|q| format!("; steps of {}", crate::core::units::sig(q, 4)))
                .unwrap_or_default()
        )?;
    }
    if rep.findings.is_empty() {
        writeln!(out, "findings: none; the log can be used as is")?;
    } else {
        writeln!(out, "findings:")?;
        for f in &rep.findings {
            writeln!(
                out,
                "  {:<15} {}{}{}",
                f.kind.name(),
                f.channel
                    .as_ref()
                    .map(|c| format!("[{c}] "))
                    .unwrap_or_default(),
                f.detail,
                f.at_s
                    .map(|t| format!(" (first at {} s)", crate::core::units::sig(t, 6)))
                    .unwrap_or_default()
            )?;
        }
        writeln!(
            out,
            "{}",
            if rep.usable {
                "the log can be used as is (information only above)"
            } else {
                "read the findings above before trusting the analysis (exit 3)"
            }
        )?;
    }
    Ok(())
}
