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
    /// print one JSON object instead of a table
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn dynamic_cmd(a: &DynamicArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let s = a.load.session(SessionSettings::default())?;
    let rep = s.dynamic(&crate::core::noise::dynamic::DynamicOptions {
        window_s: a.window,
        step_s: a.step,
        estimator: a.estimator,
    })?;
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
    writeln!(out, "{:>12} {:>16} {:>16}", "t [s]", n_head, b_head).map_err(io)?;
    let show = |p: &crate::core::noise::dynamic::TrackPoint| match p.value {
        Some(v) if p.bound => format!("< {}", crate::core::units::sig(v, 4)),
        Some(v) => crate::core::units::sig(v, 4),
        None => "–".into(),
    };
    for (j, t) in d.t_center_s.iter().enumerate() {
        writeln!(
            out,
            "{:>12} {:>16} {:>16}",
            crate::core::units::sig(*t, 6),
            show(&d.n_track[j]),
            show(&d.b_track[j])
        )
        .map_err(io)?;
    }
    Ok(())
}
