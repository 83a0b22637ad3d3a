//! `gyrolab psd`: Welch's PSD through the session; the table prints the averaging the figures draw.

use super::*;

#[derive(Args, Debug)]
pub struct PsdArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// samples a segment (default: the largest power of two giving 16 half-overlapped
    /// segments, at most 65536)
    #[arg(long)]
    pub segment: Option<usize>,
    /// overlap of neighbouring segments, a fraction of the segment in [0, 1)
    #[arg(long, default_value_t = crate::core::spectrum::DEFAULT_OVERLAP)]
    pub overlap: f64,
    /// the taper: hann, hamming, blackman or rect
    #[arg(long, default_value_t = crate::core::spectrum::Window::default())]
    pub window: crate::core::spectrum::Window,
    /// removed from each segment: none, constant (its mean) or linear
    #[arg(long, default_value_t = crate::core::spectrum::Detrend::default())]
    pub detrend: crate::core::spectrum::Detrend,
    /// print one JSON object instead of a table
    #[arg(long)]
    pub json: bool,
    /// write the spectrum figure (with the five-term fit's term PSDs) to this .png or .svg file
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
}

pub(crate) fn psd_cmd(a: &PsdArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let format = a.plot.as_deref().map(plot_format).transpose()?;
    let settings = SessionSettings {
        psd: crate::core::spectrum::WelchOptions {
            segment: a.segment,
            overlap: a.overlap,
            window: a.window,
            detrend: a.detrend,
        },
        ..SessionSettings::default()
    };
    let s = a.load.session(settings)?;
    let spectrum = s.spectrum_checked()?;
    let rep = crate::core::spectrum::PsdReport {
        input: crate::core::noise::InputInfo::of(s.series()),
        psd: spectrum.raw.clone(),
    };
    if let (Some(p), Some(format)) = (&a.plot, format) {
        // the five-term fit of the same series, drawn as term PSDs against the data
        let allan = s.allan().ok();
        let fit = allan.as_ref().and_then(|r| r.noise.fit.as_ref());
        let fig = crate::core::figure::plots::psd_figure(&crate::core::figure::plots::PsdInput {
            name: &s.file_label(),
            psd: &rep.psd,
            psd_plot: Some(&spectrum.averaged),
            modelling: None,
            fit,
            arma: None,
        });
        write_figure(&fig, format, p).map_err(CliError::from)?;
    }
    if a.json {
        crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from)?;
        return Ok(());
    }
    let p = &rep.psd;
    writeln!(
        out,
        "{}  [{}]  {} samples at {} Hz, units {}",
        rep.input.path,
        rep.input.column,
        rep.input.samples,
        crate::core::units::rate_text(rep.input.rate_hz),
        rep.input.units
    )
    .map_err(io)?;
    writeln!(
        out,
        "Welch PSD: {} window, segments of {} samples overlapping by {}, detrend {}, {} (EDF {}); one-sided, {}",
        p.window,
        p.segment,
        p.overlap,
        p.detrend,
        p.averages_text(),
        p.edf.map_or("per bin".to_string(), |e| format!("{e:.1}")),
        p.unit
    )
    .map_err(io)?;
    writeln!(
        out,
        "{:>12} {:>12} {:>12} {:>12}",
        "f [Hz]", "PSD", "lo 68%", "hi 68%"
    )
    .map_err(io)?;
    let la = &spectrum.averaged;
    for i in 0..la.freq_hz.len() {
        writeln!(
            out,
            "{:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e}",
            la.freq_hz[i], la.psd[i], la.lo[i], la.hi[i]
        )
        .map_err(io)?;
    }
    Ok(())
}
