//! `gyrolab envelope`: the estimator's scatter over simulated runs.

use super::*;

#[derive(Args, Debug)]
pub struct EnvelopeArgs {
    #[command(flatten)]
    pub terms: TermArgs,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// record length of each run (s; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    /// number of simulated runs
    #[arg(long, default_value_t = crate::core::session::defaults::ENVELOPE_RUNS)]
    pub runs: usize,
    /// the first run's seed (the others follow it)
    #[arg(long, default_value_t = crate::core::session::defaults::SEED)]
    pub seed: u64,
    /// the Allan deviation: oadev (overlapping) or adev (non-overlapping)
    #[arg(long, default_value = "oadev")]
    pub estimator: crate::core::allan::Estimator,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    /// JSON: {"taus", "theory", "ideal", "p05", "p16", "p50", "p84", "p95", "coverage68",
    /// "clusters", "coverage68_pooled", "runs", "estimator"}
    #[arg(long)]
    pub json: bool,
}

pub use crate::core::files::write_rate_csv as write_csv;

pub(crate) fn envelope_cmd(e: &EnvelopeArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let spec = e.terms.sim_spec(e.rate, e.duration, e.units, e.seed);
    let env = crate::core::simulate::envelope::envelope(&spec, e.runs, e.estimator, None, |_| {})
        .map_err(|m| CliError(format!("envelope: {m}")))?;
    if e.json {
        return crate::core::export::write_json(&mut *out, &env).map_err(CliError::from);
    }
    let print = |out: &mut dyn Write| -> std::io::Result<()> {
        writeln!(
            out,
            "{} runs of {} s at {} Hz, {} Allan deviation [{}]; theory: the simulator's exact curve",
            env.runs,
            e.duration,
            e.rate,
            env.estimator.short_name(),
            e.units.symbol()
        )?;
        writeln!(
            out,
            "  {:>11} {:>8} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11} {:>8}",
            "tau [s]", "clusters", "theory", "p05", "p16", "p50", "p84", "p95", "cover68"
        )?;
        for j in 0..env.taus.len() {
            writeln!(
                out,
                "  {:>11.4e} {:>8} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>8}",
                env.taus[j],
                env.clusters[j],
                env.theory[j],
                env.p05[j],
                env.p16[j],
                env.p50[j],
                env.p84[j],
                env.p95[j],
                env.coverage68[j]
                    .map(|c| format!("{:.1} %", 100.0 * c))
                    .unwrap_or_else(|| "—".into())
            )?;
        }
        if let Some(c) = env.coverage68_pooled {
            writeln!(
                out,
                "68 % intervals covering the theory, pooled over τ with ≥ {} clusters: {:.1} %",
                crate::core::simulate::envelope::POOLED_MIN_CLUSTERS,
                100.0 * c
            )?;
        }
        Ok(())
    };
    print(out).map_err(io)
}
