//! The filter comparison of the paper's section 5: the ARMA-based Kalman filter, a zero-phase
//! Butterworth low-pass and a moving average on the modelling series, with mean, standard
//! deviation and (against a truth) RMSE and delay, and the Allan deviation of each output. This
//! is the part of `analyze` that the GUI reruns when a slider moves.

use crate::core::allan::{self, AllanOptions, AllanPoint};
use crate::core::cancel::{Cancel, cancelled};
use crate::core::filter::kalman::{self, KalmanForm, KalmanInit, KalmanSettings};
use crate::core::filter::lowpass;
use crate::core::segments::{FillRule, Segments};
use crate::core::timeseries::arma::{self, ArmaModel, Order};
use crate::core::units::Unit;
use serde::{Deserialize, Serialize};

/// The low-pass cut-off as a fraction of the modelling rate.
pub const DEFAULT_LOWPASS_FRACTION: f64 = 0.1;
/// The largest cut-off, as a fraction of the modelling rate (below Nyquist's 0.5).
pub const MAX_LOWPASS_FRACTION: f64 = 0.49;

/// The low-pass cut-off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Cutoff {
    /// a fraction of the modelling rate
    Fraction(f64),
    /// Hz
    Hz(f64),
}

impl Default for Cutoff {
    fn default() -> Self {
        Cutoff::Fraction(DEFAULT_LOWPASS_FRACTION)
    }
}

impl Cutoff {
    /// The cut-off in Hz at modelling rate `fs` (a fraction is kept below Nyquist).
    pub fn hz(self, fs: f64) -> f64 {
        match self {
            Cutoff::Fraction(f) => f.min(MAX_LOWPASS_FRACTION) * fs,
            Cutoff::Hz(h) => h,
        }
    }
}

/// Mean, standard deviation and (with a truth) RMSE and delay of one filter's output.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct FilterStats {
    pub mean: f64,
    pub std: f64,
    pub rmse: Option<f64>,
    pub delay_s: Option<f64>,
    /// why there is no delay where there is a truth (e.g. a static log: nothing to lag behind)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_note: Option<String>,
    /// Ljung–Box p-value of the filter's innovations at 10 lags, where it has them
    pub innovations_ljung_box_p: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Filters {
    pub raw: FilterStats,
    pub lowpass: FilterStats,
    pub kalman: FilterStats,
    /// a centred moving average whose length L = round(fs/(2 f_c)) puts its first null at twice
    /// the low-pass cut-off (the simplest digital filter, for reference)
    pub moving_average: FilterStats,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct KalmanSection {
    pub form: KalmanForm,
    pub model: Order,
    pub r: f64,
    /// where R came from
    pub r_source: String,
    pub q_scale: f64,
    pub steady_gain: Option<Vec<f64>>,
    pub converged_at: Option<usize>,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LowpassSection {
    pub cutoff_hz: f64,
    pub order: usize,
}

/// Allan deviations of the three outputs at the modelling rate.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FilterAllan {
    pub raw: Vec<AllanPoint>,
    pub lowpass: Vec<AllanPoint>,
    pub kalman: Vec<AllanPoint>,
}

/// The truth at the modelling rate, after the data's preprocessing.
#[derive(Debug, Clone)]
pub struct Truth {
    pub samples: Vec<f64>,
    /// None: the truth still moves, so a delay can be measured; Some(reason): it does not
    /// (a static log once bias and ramp are removed), and only the RMSE is reported
    pub no_motion: Option<String>,
}

/// The filter knobs (what the GUI's sliders move).
#[derive(Debug, Clone)]
pub struct FilterSettings {
    pub model: ArmaModel,
    pub order: Order,
    pub form: KalmanForm,
    pub r: f64,
    pub r_source: String,
    pub q_scale: f64,
    pub lowpass_hz: f64,
    pub lowpass_order: usize,
}

/// The outputs of [`run_filters`].
#[derive(Debug, Clone)]
pub struct FilterRun {
    pub kalman: KalmanSection,
    pub lowpass: LowpassSection,
    pub filters: Filters,
    pub filter_allan: FilterAllan,
    pub lowpass_out: Vec<f64>,
    pub kalman_out: Vec<f64>,
}

/// Errors of the filters.
#[derive(Debug, thiserror::Error)]
pub enum FilterError {
    #[error("Kalman: {0}")]
    Kalman(#[from] kalman::KalmanError),
    #[error("low-pass: {0}")]
    Lowpass(#[from] lowpass::LowpassError),
    #[error("model ({0}) is not in the ARMA table")]
    NoModel(Order),
    #[error("cancelled")]
    Cancelled,
}

/// What the sliders set, relative to the analysis' defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterKnobs {
    pub order: Order,
    /// log10 of the factor on the default Kalman R
    pub r_log_scale: f64,
    /// log10 of the factor on the model's σ² in Q
    pub q_log_scale: f64,
    pub lowpass: Cutoff,
}

fn stats(y: &[f64], truth: Option<&Truth>, rate_hz: f64) -> FilterStats {
    let n = y.len().max(1) as f64;
    let mean = y.iter().sum::<f64>() / n;
    let std = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let (mut rmse, mut delay_s, mut delay_note) = (None, None, None);
    if let Some(t) = truth
        && t.samples.len() == y.len()
        && !y.is_empty()
    {
        rmse = Some(
            (y.iter()
                .zip(&t.samples)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                / n)
                .sqrt(),
        );
        match &t.no_motion {
            None => delay_s = delay(y, &t.samples, rate_hz).map(|d| d / rate_hz),
            Some(why) => delay_note = Some(why.clone()),
        }
    }
    FilterStats {
        mean,
        std,
        rmse,
        delay_s,
        delay_note,
        innovations_ljung_box_p: None,
    }
}

/// The lag (samples, fractional; positive = `y` lags `truth`) that maximises their cross-covariance (the
/// biased 1/n estimate, which favours the shortest of equal peaks of a periodic truth), within
/// ±min(n/4, 10 s) samples; None for a constant truth.
fn delay(y: &[f64], truth: &[f64], rate_hz: f64) -> Option<f64> {
    let n = y.len();
    let my = y.iter().sum::<f64>() / n as f64;
    let mt = truth.iter().sum::<f64>() / n as f64;
    let var_t: f64 = truth.iter().map(|v| (v - mt).powi(2)).sum();
    if var_t <= 0.0 {
        return None;
    }
    let max_lag = ((n / 4) as f64).min(10.0 * rate_hz).max(1.0) as i64;
    let cov = |lag: i64| -> f64 {
        let mut s = 0.0;
        for i in 0..n {
            let j = i as i64 - lag;
            if j >= 0 && j < n as i64 {
                s += (y[i] - my) * (truth[j as usize] - mt);
            }
        }
        s / n as f64
    };
    let covs: Vec<f64> = (-max_lag..=max_lag).map(cov).collect();
    let (imax, _) = covs
        .iter()
        .enumerate()
        .fold((0usize, f64::NEG_INFINITY), |b, (i, v)| {
            if *v > b.1 { (i, *v) } else { b }
        });
    // sub-sample peak by a parabola through the maximum and its neighbours
    let frac = if imax > 0 && imax + 1 < covs.len() {
        let (a, b, c) = (covs[imax - 1], covs[imax], covs[imax + 1]);
        let d = a - 2.0 * b + c;
        if d < 0.0 { 0.5 * (a - c) / d } else { 0.0 }
    } else {
        0.0
    };
    Some((imax as i64 - max_lag) as f64 + frac)
}

/// The Kalman and low-pass filters on the modelling series `z` (rate `fs`), their comparison
/// (against `truth` where given) and the Allan deviation of each output. `cancel` is checked
/// between the stages, inside the Kalman filter every block of samples and inside the low-pass
/// filter between its passes.
pub fn run_filters(
    z: &[f64],
    truth: Option<&Truth>,
    fs: f64,
    units: Unit,
    f: &FilterSettings,
    cancel: Option<&Cancel>,
) -> Result<FilterRun, FilterError> {
    run_filters_kept(z, &Segments::default(), truth, fs, units, f, cancel)
}

/// One filter applied to one contiguous piece.
type PieceFilter<'a> = dyn FnMut(&[f64]) -> Result<Vec<f64>, FilterError> + 'a;

/// Each filter run on every contiguous piece of `z` alone ([`Segments::pieces`]: the kept runs
/// of `mask` split at their dropped cells): the Kalman filter restarts from its initial state at
/// each, the low-pass's forward–backward pass and the moving average stay inside it, so no
/// output carries the state across a gap. The outputs are joined in sample order; the
/// comparison is over the kept samples; each output's Allan curve is the mask's (runs, or the
/// fill rule with dropped cells). The Kalman section's gain is the longest piece's. With a
/// trivial mask it is [`run_filters`].
pub fn run_filters_kept(
    z: &[f64],
    mask: &Segments,
    truth: Option<&Truth>,
    fs: f64,
    units: Unit,
    f: &FilterSettings,
    cancel: Option<&Cancel>,
) -> Result<FilterRun, FilterError> {
    let pieces = mask.pieces(z.len());
    let longest = pieces
        .iter()
        .enumerate()
        .max_by_key(|(i, r)| (r.len(), std::cmp::Reverse(*i)))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let each = |out: &mut Vec<f64>, g: &mut PieceFilter<'_>| {
        for r in &pieces {
            out.extend(g(&z[r.clone()])?);
        }
        Ok::<(), FilterError>(())
    };
    let ks = KalmanSettings {
        form: f.form,
        r: f.r,
        q_scale: f.q_scale,
        init: KalmanInit::Paper,
    };
    let check = || {
        if cancelled(cancel) {
            Err(FilterError::Cancelled)
        } else {
            Ok(())
        }
    };
    let fa = |y: &[f64]| {
        let o = AllanOptions::default();
        if mask.is_contiguous() {
            allan::allan_deviation(y, fs, units, &o)
        } else if mask.has_holes() {
            allan::allan_deviation_filled(y, mask, FillRule::default(), fs, units, &o)
        } else {
            allan::allan_deviation_runs(y, &mask.runs(y.len()), fs, units, &o)
        }
        .map(|c| c.points)
        .unwrap_or_default()
    };
    // The Kalman branch and the low-pass branch are independent (rayon::join: each result is
    // exactly what it would be alone, so this changes nothing but the time).
    let (kal_branch, lp_branch) = rayon::join(
        || -> Result<_, FilterError> {
            check()?;
            let mut kal: Option<kalman::KalmanOutput> = None;
            let (mut filtered, mut innovations) = (Vec::with_capacity(z.len()), Vec::new());
            for (i, r) in pieces.iter().enumerate() {
                let k = kalman::kalman_filter_cancellable(&z[r.clone()], &f.model, &ks, cancel)
                    .map_err(|e| match e {
                        kalman::KalmanError::Cancelled => FilterError::Cancelled,
                        e => e.into(),
                    })?;
                filtered.extend_from_slice(&k.filtered);
                innovations.extend_from_slice(&k.innovations);
                if i == longest {
                    kal = Some(k);
                }
            }
            let mut kal = match kal {
                Some(k) => k,
                None => kalman::kalman_filter_cancellable(z, &f.model, &ks, cancel).map_err(
                    |e| match e {
                        kalman::KalmanError::Cancelled => FilterError::Cancelled,
                        e => e.into(),
                    },
                )?,
            };
            if pieces.len() > 1 {
                kal.filtered = filtered;
                kal.innovations = innovations;
            }
            check()?;
            let mut kstats = stats(&kal.filtered, truth, fs);
            kstats.innovations_ljung_box_p = arma::ljung_box(&kal.innovations, 10, 0).1;
            let allan = fa(&kal.filtered);
            Ok((kal, kstats, allan))
        },
        || -> Result<_, FilterError> {
            check()?;
            let mut lp = Vec::with_capacity(z.len());
            each(&mut lp, &mut |x| {
                lowpass::lowpass_cancellable(x, f.lowpass_order, f.lowpass_hz, fs, cancel).map_err(
                    |e| match e {
                        lowpass::LowpassError::Cancelled => FilterError::Cancelled,
                        e => e.into(),
                    },
                )
            })?;
            let ma_len = ((fs / (2.0 * f.lowpass_hz)).round() as usize).max(1);
            let mut ma = Vec::with_capacity(z.len());
            each(&mut ma, &mut |x| Ok(lowpass::moving_average(x, ma_len)?))?;
            check()?;
            let lp_stats = stats(&lp, truth, fs);
            let ma_stats = stats(&ma, truth, fs);
            let raw_stats = stats(z, truth, fs);
            check()?;
            let (lp_allan, raw_allan) = (fa(&lp), fa(z));
            Ok((lp, lp_stats, ma_stats, raw_stats, lp_allan, raw_allan))
        },
    );
    let (kal, kstats, kal_allan) = kal_branch?;
    let (lp, lp_stats, ma_stats, raw_stats, lp_allan, raw_allan) = lp_branch?;
    check()?;
    Ok(FilterRun {
        kalman: KalmanSection {
            form: f.form,
            model: f.order,
            r: f.r,
            r_source: f.r_source.clone(),
            q_scale: f.q_scale,
            steady_gain: kal.steady_gain.clone(),
            converged_at: kal.converged_at,
        },
        lowpass: LowpassSection {
            cutoff_hz: f.lowpass_hz,
            order: f.lowpass_order,
        },
        filters: Filters {
            raw: raw_stats,
            lowpass: lp_stats,
            kalman: kstats,
            moving_average: ma_stats,
        },
        filter_allan: FilterAllan {
            raw: raw_allan,
            lowpass: lp_allan,
            kalman: kal_allan,
        },
        lowpass_out: lp,
        kalman_out: kal.filtered,
    })
}
