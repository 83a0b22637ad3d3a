//! The discrete Kalman filter built on an ARMA model — the paper's section 4.2, eq. 15–19.
//!
//! The gyro's random drift x_t follows the ARMA model (see [`crate::core::timeseries::arma`] for the sign
//! convention); the measurement is y_t = x_t + w_t with Var w = R. Two state spaces:
//!
//! * **Harvey** (default, correct for any p, q): α_t of size r = max(p, q + 1),
//!   T = [[φ₁, 1, 0, …], [φ₂, 0, 1, …], …, [φ_r, 0, …, 0]], process noise R ε_t with
//!   R = (1, θ₁, …, θ_{r−1})ᵀ, so Q = s σ² R Rᵀ (s the Q scale), Z = (1, 0, …).
//! * **paper**: A = [[φ₁, φ₂, …], [1, 0, …], …] (the AR companion matrix), B = [[1, θ₁, …], [0, …]],
//!   C = (1, 0, …), with U = (ε_t, ε_{t−1}, …) treated as white. That is not a valid ARMA state
//!   space: with U white, B Q Bᵀ collapses to σ²(1 + Σθ²) in the first component, i.e. an AR(p)
//!   driven by inflated white noise, and the MA term is lost. It is offered so that a user can
//!   reproduce the paper; for θ = 0 the two forms describe the same process and give the same
//!   filtered output (tested).
//!
//! Recursion (eq. 15–19): X̂(k|k−1) = A X̂(k−1), P(k|k−1) = A P Aᵀ + Q,
//! K = P(k|k−1) Cᵀ (C P(k|k−1) Cᵀ + R)⁻¹, X̂(k) = X̂(k|k−1) + K (y_k − C X̂(k|k−1)),
//! P(k) = (I − K C) P(k|k−1); output C X̂(k). Initial X̂(0) = 0 and P(0) = I as in the paper (or
//! the stationary covariance). Once the gain has converged (relative change below 1e-12) the
//! filter continues with the steady-state gain, which changes nothing but the time.

use crate::core::timeseries::arma::{self, ArmaModel};
use serde::{Deserialize, Serialize};

/// Which state space.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum KalmanForm {
    #[default]
    Harvey,
    Paper,
}

impl std::fmt::Display for KalmanForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            KalmanForm::Harvey => "harvey",
            KalmanForm::Paper => "paper",
        })
    }
}

impl std::str::FromStr for KalmanForm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "harvey" => Ok(KalmanForm::Harvey),
            "paper" => Ok(KalmanForm::Paper),
            o => Err(format!(
                "unknown Kalman form '{o}': expected harvey or paper"
            )),
        }
    }
}

/// Initial state.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum KalmanInit {
    /// X̂(0) = 0, P(0) = I, as the paper
    #[default]
    Paper,
    /// X̂(0) = 0, P(0) = the process's stationary covariance (scaled by Q)
    Stationary,
}

/// The filter's knobs (what the GUI's sliders move).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema)]
pub struct KalmanSettings {
    pub form: KalmanForm,
    /// measurement-noise variance R (units² per modelling sample)
    pub r: f64,
    /// factor on the model's σ² in Q
    pub q_scale: f64,
    pub init: KalmanInit,
}

/// The filter's output.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct KalmanOutput {
    #[serde(skip)]
    pub filtered: Vec<f64>,
    /// y_k − C X̂(k|k−1)
    #[serde(skip)]
    pub innovations: Vec<f64>,
    /// the gain once converged (None if it never converged)
    pub steady_gain: Option<Vec<f64>>,
    /// sample index at which the gain converged
    pub converged_at: Option<usize>,
    pub state_dim: usize,
}

/// Errors of the filter.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum KalmanError {
    #[error("measurement variance R must be positive and finite, got {0}")]
    BadR(f64),
    #[error("Q scale must be non-negative and finite, got {0}")]
    BadQScale(f64),
    #[error("the ARMA model has no stationary covariance (its AR part is not stationary)")]
    NotStationary,
    #[error("cancelled")]
    Cancelled,
}

/// (A, Q/σ² as a matrix, dimension) for a form.
fn system(model: &ArmaModel, form: KalmanForm) -> (Vec<f64>, Vec<f64>, usize) {
    match form {
        KalmanForm::Harvey => {
            let (t, rv) = arma::state_space(&model.ar, &model.ma);
            let r = t.nrows();
            let a = (0..r * r).map(|i| t[(i / r, i % r)]).collect();
            let q = (0..r * r).map(|i| rv[i / r] * rv[i % r]).collect();
            (a, q, r)
        }
        KalmanForm::Paper => {
            let s = model.ar.len().max(1);
            let mut a = vec![0.0; s * s];
            for (j, phi) in model.ar.iter().enumerate() {
                a[j] = *phi;
            }
            for i in 1..s {
                a[i * s + i - 1] = 1.0;
            }
            let mut q = vec![0.0; s * s];
            q[0] = 1.0 + model.ma.iter().map(|t| t * t).sum::<f64>();
            (a, q, s)
        }
    }
}

fn matvec(a: &[f64], x: &[f64], out: &mut [f64]) {
    let s = x.len();
    for i in 0..s {
        out[i] = (0..s).map(|j| a[i * s + j] * x[j]).sum();
    }
}

/// Runs the filter over `y` (the modelling series) with the ARMA `model`.
pub fn kalman_filter(
    y: &[f64],
    model: &ArmaModel,
    settings: &KalmanSettings,
) -> Result<KalmanOutput, KalmanError> {
    kalman_filter_cancellable(y, model, settings, None)
}

/// As [`kalman_filter`], checking `cancel` every [`crate::core::cancel::CHECK_EVERY`] samples.
pub fn kalman_filter_cancellable(
    y: &[f64],
    model: &ArmaModel,
    settings: &KalmanSettings,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<KalmanOutput, KalmanError> {
    filter_in_blocks(y, model, settings, cancel, crate::core::cancel::CHECK_EVERY)
}

/// The filter with the steady-state phase run in blocks of `block` samples and `cancel`
/// checked before each.
fn filter_in_blocks(
    y: &[f64],
    model: &ArmaModel,
    settings: &KalmanSettings,
    cancel: Option<&crate::core::cancel::Cancel>,
    block: usize,
) -> Result<KalmanOutput, KalmanError> {
    use crate::core::cancel::{CHECK_EVERY, cancelled};
    if !(settings.r.is_finite() && settings.r > 0.0) {
        return Err(KalmanError::BadR(settings.r));
    }
    if !(settings.q_scale.is_finite() && settings.q_scale >= 0.0) {
        return Err(KalmanError::BadQScale(settings.q_scale));
    }
    let (a, q1, s) = system(model, settings.form);
    let qs = settings.q_scale * model.sigma2;
    let q: Vec<f64> = q1.iter().map(|v| v * qs).collect();
    let mut p = vec![0.0; s * s];
    match settings.init {
        KalmanInit::Paper => (0..s).for_each(|i| p[i * s + i] = 1.0),
        KalmanInit::Stationary => {
            let am = nalgebra::DMatrix::from_row_slice(s, s, &a);
            let qm = nalgebra::DMatrix::from_row_slice(s, s, &q);
            let pm = arma::discrete_lyapunov(&am, &qm).ok_or(KalmanError::NotStationary)?;
            for i in 0..s {
                for j in 0..s {
                    p[i * s + j] = pm[(i, j)];
                }
            }
        }
    }
    let n = y.len();
    let mut x = vec![0.0; s];
    let mut xp = vec![0.0; s];
    let mut pp = vec![0.0; s * s];
    let mut tmp = vec![0.0; s * s];
    let mut k = vec![0.0; s];
    let mut filtered = Vec::with_capacity(n);
    let mut innovations = Vec::with_capacity(n);
    let mut prev_k0 = f64::NAN;
    let mut converged_at = None;
    let mut t = 0;
    while t < n {
        if t.is_multiple_of(CHECK_EVERY) && cancelled(cancel) {
            return Err(KalmanError::Cancelled);
        }
        // predict
        matvec(&a, &x, &mut xp);
        pp.copy_from_slice(&p);
        arma::propagate_covariance(&a, &mut pp, &q, &mut tmp);
        // gain and update
        let f = pp[0] + settings.r;
        for i in 0..s {
            k[i] = pp[i * s] / f;
        }
        let v = y[t] - xp[0];
        for i in 0..s {
            x[i] = xp[i] + k[i] * v;
        }
        for i in 0..s {
            for j in 0..s {
                p[i * s + j] = pp[i * s + j] - k[i] * pp[j];
            }
        }
        filtered.push(x[0]);
        innovations.push(v);
        t += 1;
        if (k[0] - prev_k0).abs() <= 1e-12 * k[0].abs().max(1e-300) {
            converged_at = Some(t);
            break;
        }
        prev_k0 = k[0];
    }
    if converged_at.is_some() {
        // in blocks, the state carried from one to the next: the same recursion, checked
        for block in y[t..].chunks(block.max(1)) {
            if cancelled(cancel) {
                return Err(KalmanError::Cancelled);
            }
            steady_loop(
                block,
                &a,
                &k,
                s,
                &mut x,
                &mut filtered,
                &mut innovations,
                settings.form,
            );
        }
    }
    Ok(KalmanOutput {
        filtered,
        innovations,
        steady_gain: converged_at.map(|_| k.clone()),
        converged_at,
        state_dim: s,
    })
}

/// The steady-state recursion, with the structure of A used (O(s) per sample).
#[allow(clippy::too_many_arguments)]
fn steady_loop(
    y: &[f64],
    a: &[f64],
    k: &[f64],
    s: usize,
    x: &mut [f64],
    filtered: &mut Vec<f64>,
    innovations: &mut Vec<f64>,
    form: KalmanForm,
) {
    // first column (Harvey) or first row (paper) of A holds φ
    let phi: Vec<f64> = match form {
        KalmanForm::Harvey => (0..s).map(|i| a[i * s]).collect(),
        KalmanForm::Paper => (0..s).map(|j| a[j]).collect(),
    };
    if s == 2 && form == KalmanForm::Harvey {
        // the common case, unrolled: xp = (φ₁x₀ + x₁, φ₂x₀)
        let (p1, p2, k0, k1) = (phi[0], phi[1], k[0], k[1]);
        let (mut x0, mut x1) = (x[0], x[1]);
        for &yt in y {
            let xp0 = p1 * x0 + x1;
            let xp1 = p2 * x0;
            let v = yt - xp0;
            x0 = xp0 + k0 * v;
            x1 = xp1 + k1 * v;
            filtered.push(x0);
            innovations.push(v);
        }
        x[0] = x0;
        x[1] = x1;
        return;
    }
    let mut xp = vec![0.0; s];
    for &yt in y {
        match form {
            KalmanForm::Harvey => {
                for i in 0..s - 1 {
                    xp[i] = phi[i] * x[0] + x[i + 1];
                }
                xp[s - 1] = phi[s - 1] * x[0];
            }
            KalmanForm::Paper => {
                xp[0] = (0..s).map(|j| phi[j] * x[j]).sum();
                xp[1..s].copy_from_slice(&x[..s - 1]);
            }
        }
        let v = yt - xp[0];
        for i in 0..s {
            x[i] = xp[i] + k[i] * v;
        }
        filtered.push(x[0]);
        innovations.push(v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sim(model: &ArmaModel, n: usize, r: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = crate::core::simulate::Rng::new(seed);
        let p = model.ar.len();
        let q = model.ma.len();
        let mut xs = vec![0.0; p];
        let mut es = vec![0.0; q];
        let mut truth = Vec::with_capacity(n);
        let mut y = Vec::with_capacity(n);
        for i in 0..n + 500 {
            let e = model.sigma2.sqrt() * rng.normal();
            let mut x = e;
            for j in 0..p {
                x += model.ar[j] * xs[j];
            }
            for j in 0..q {
                x += model.ma[j] * es[j];
            }
            if p > 0 {
                xs.rotate_right(1);
                xs[0] = x;
            }
            if q > 0 {
                es.rotate_right(1);
                es[0] = e;
            }
            if i >= 500 {
                truth.push(x);
                y.push(x + r.sqrt() * rng.normal());
            }
        }
        (truth, y)
    }

    #[test]
    fn blocks_change_nothing_and_a_cancel_stops() {
        let m = ArmaModel {
            ar: vec![0.6, 0.2],
            ma: vec![0.3],
            sigma2: 1.0,
        };
        let (_, y) = sim(&m, 100_000, 0.5, 4);
        let ks = KalmanSettings {
            form: KalmanForm::Harvey,
            r: 0.5,
            q_scale: 1.0,
            init: KalmanInit::Paper,
        };
        let one = filter_in_blocks(&y, &m, &ks, None, usize::MAX).unwrap();
        let blocked = filter_in_blocks(&y, &m, &ks, None, 1000).unwrap();
        assert!(one.converged_at.is_some_and(|t| t < 1000));
        assert_eq!(one.filtered, blocked.filtered);
        assert_eq!(one.innovations, blocked.innovations);
        let c = crate::core::cancel::Cancel::new();
        c.cancel();
        assert_eq!(
            kalman_filter_cancellable(&y, &m, &ks, Some(&c)).map(|_| ()),
            Err(KalmanError::Cancelled)
        );
    }

    #[test]
    fn forms_coincide_without_ma() {
        let m = ArmaModel {
            ar: vec![0.6, 0.2],
            ma: vec![],
            sigma2: 1.0,
        };
        let (_, y) = sim(&m, 5000, 0.5, 1);
        for init in [KalmanInit::Stationary, KalmanInit::Paper] {
            let run = |form| {
                kalman_filter(
                    &y,
                    &m,
                    &KalmanSettings {
                        form,
                        r: 0.5,
                        q_scale: 1.0,
                        init,
                    },
                )
                .unwrap()
                .filtered
            };
            let (h, p) = (run(KalmanForm::Harvey), run(KalmanForm::Paper));
            // from the same (stationary) start they agree throughout; from P0 = I, whose meaning
            // differs between the two coordinate systems, once the start is forgotten
            let from = if init == KalmanInit::Stationary {
                0
            } else {
                200
            };
            for t in from..y.len() {
                assert!(
                    (h[t] - p[t]).abs() < 1e-9,
                    "{init:?} t={t}: {} vs {}",
                    h[t],
                    p[t]
                );
            }
        }
    }

    #[test]
    fn paper_form_loses_the_ma_term() {
        let m = ArmaModel {
            ar: vec![0.5],
            ma: vec![0.8],
            sigma2: 1.0,
        };
        let (truth, y) = sim(&m, 20_000, 1.0, 2);
        let rmse = |form| {
            let f = kalman_filter(
                &y,
                &m,
                &KalmanSettings {
                    form,
                    r: 1.0,
                    q_scale: 1.0,
                    init: KalmanInit::Stationary,
                },
            )
            .unwrap()
            .filtered;
            (f.iter()
                .zip(&truth)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                / f.len() as f64)
                .sqrt()
        };
        let (h, p) = (rmse(KalmanForm::Harvey), rmse(KalmanForm::Paper));
        assert!(
            h < p,
            "Harvey {h} should beat the paper's form {p} when θ ≠ 0"
        );
    }

    #[test]
    fn limits_of_r() {
        let m = ArmaModel {
            ar: vec![0.9],
            ma: vec![],
            sigma2: 1.0,
        };
        let (_, y) = sim(&m, 2000, 1.0, 3);
        let run = |r| {
            kalman_filter(
                &y,
                &m,
                &KalmanSettings {
                    form: KalmanForm::Harvey,
                    r,
                    q_scale: 1.0,
                    init: KalmanInit::Paper,
                },
            )
            .unwrap()
        };
        // R → 0: the filter returns the measurement
        let f = run(1e-12).filtered;
        assert!(f.iter().zip(&y).all(|(a, b)| (a - b).abs() < 1e-6));
        // R → ∞: the filter returns its prediction (here, decaying to 0 from X0 = 0)
        let f = run(1e12).filtered;
        assert!(f.iter().all(|v| v.abs() < 1e-3));
        assert!(matches!(
            kalman_filter(
                &y,
                &m,
                &KalmanSettings {
                    form: KalmanForm::Harvey,
                    r: -1.0,
                    q_scale: 1.0,
                    init: KalmanInit::Paper
                }
            ),
            Err(KalmanError::BadR(_))
        ));
    }
}
