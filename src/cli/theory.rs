//! `gyrolab theory`: the closed-form Allan deviation of terms set by hand.

use super::*;

#[derive(Args, Debug)]
pub struct TheoryArgs {
    #[command(flatten)]
    pub terms: TermArgs,
    /// a first-order Gauss–Markov term: its standard deviation (rate units; needs --gm-tau)
    #[arg(long, requires = "gm_tau")]
    pub gm_sigma: Option<f64>,
    /// the Gauss–Markov term's correlation time (s)
    #[arg(long, requires = "gm_sigma")]
    pub gm_tau: Option<f64>,
    /// a sinusoidal disturbance: its amplitude (rate units; needs --sine-freq)
    #[arg(long, requires = "sine_freq")]
    pub sine_amp: Option<f64>,
    /// the sinusoid's frequency (Hz, below Nyquist)
    #[arg(long, requires = "sine_amp")]
    pub sine_freq: Option<f64>,
    /// sample rate (Hz): τ₀ and the flicker cut-off (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// record length (s): the curve runs to a quarter of it (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    /// points per decade of τ
    #[arg(long, default_value_t = crate::core::session::defaults::THEORY_PER_DECADE as u16, value_parser = clap::value_parser!(u16).range(1..=1000))]
    pub per_decade: u16,
    /// also write the figure: each term dashed with its slope, the sum, the dominant terms named
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// JSON: {"taus", "theory", "terms": [{"name", "slope", "adev"}], "regions", "unit"}
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn theory_cmd(t: &TheoryArgs, out: &mut dyn Write) -> Result<(), CliError> {
    use crate::core::noise::theory;
    let spec = theory::TheorySpec {
        gauss_markov: t
            .gm_sigma
            .zip(t.gm_tau)
            .map(|(sigma, tau_c_s)| theory::GaussMarkov { sigma, tau_c_s }),
        sine: t
            .sine_amp
            .zip(t.sine_freq)
            .map(|(amplitude, freq_hz)| theory::Sine { amplitude, freq_hz }),
        ..t.terms.theory_spec(t.rate, t.duration)
    };
    spec.check().map_err(|e| CliError(format!("theory: {e}")))?;
    let format = t.plot.as_deref().map(plot_format).transpose()?;
    let curve = theory::theory_at(&spec, &spec.taus(t.per_decade as usize), t.units.symbol());
    if let (Some(p), Some(format)) = (&t.plot, format) {
        let fig = crate::core::figure::theory::theory_figure(&curve, None, None, None);
        write_figure(&fig, format, p).map_err(CliError::from)?;
    }
    if t.json {
        return crate::core::export::write_json(&mut *out, &curve).map_err(CliError::from);
    }
    let print = |out: &mut dyn Write| -> std::io::Result<()> {
        if curve.terms.is_empty() {
            writeln!(
                out,
                "no terms set: every deviation is 0 (give --q, --n, --b, --k, --r, --gm-sigma or --sine-amp)"
            )?;
            return Ok(());
        }
        writeln!(out, "theoretical Allan deviation [{}]:", curve.unit)?;
        write!(out, "  {:>11} {:>11}", "tau [s]", "total")?;
        for c in &curve.terms {
            let label = match c.slope {
                Some(s) => format!("{} ({s:+})", c.name),
                None => c.name.clone(),
            };
            write!(out, " {label:>11}")?;
        }
        writeln!(out)?;
        for (i, tau) in curve.taus.iter().enumerate() {
            write!(out, "  {tau:>11.4e} {:>11.4e}", curve.theory[i])?;
            for c in &curve.terms {
                write!(out, " {:>11.4e}", c.adev[i])?;
            }
            writeln!(out)?;
        }
        writeln!(out, "dominant term:")?;
        for r in &curve.regions {
            writeln!(
                out,
                "  {:<5} τ = {} … {} s",
                r.name,
                crate::core::units::sig(r.tau_from_s, 3),
                crate::core::units::sig(r.tau_to_s, 3)
            )?;
        }
        Ok(())
    };
    print(out).map_err(io)
}
