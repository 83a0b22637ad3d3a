//! The static-log guard: every noise number gyrolab reports (and Kalibr's file) describes a
//! sensor at rest. A moving sensor's rate varies slowly and far more than its sample-to-sample
//! noise, so its standard deviation dwarfs the Allan deviation at the shortest τ, which sees
//! only the noise: for white noise std(y) = ADEV(τ₀) exactly in expectation, and a static
//! sensor's slow terms (B, K, a thermal ramp) raise the ratio only a little over hours.
//! [`static_check`] flags a log whose ratio exceeds [`MOTION_RATIO`].

use serde::Serialize;

/// std(rate)/ADEV(τ₀) above which a log is taken to be moving. Measured (tests/motion.rs,
/// examples/motion_probe): static real logs 1.00–1.21 (ADIS16405 six axes, XSens MTi-G), the
/// simulated sample's five terms over 20 seeds at most 0.87; the Husky robot driving (test1.bag)
/// 8.9 on its gyro y (its other axes 0.9–1.9: one moving axis flags the log), PX4's flight
/// (sample.ulg) 9.9–23.6 on its gyros; a 5 deg/s sine at 0.2 Hz 60, turntable steps 45.
pub const MOTION_RATIO: f64 = 5.0;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct MotionCheck {
    /// the sample standard deviation of the rate
    pub std: f64,
    /// the non-overlapping Allan deviation at τ₀: √(Σ (y_{i+1} − y_i)² / (2(n − 1)))
    pub adev_tau0: f64,
    pub ratio: f64,
    pub moving: bool,
}

/// std(y)/ADEV(τ₀) of a series (None: fewer than 3 finite samples, or no sample-to-sample noise).
pub fn static_check(y: &[f64]) -> Option<MotionCheck> {
    // the finite samples, in order, without copying them (a log can be 10⁸ samples)
    let finite = || y.iter().copied().filter(|x| x.is_finite());
    // one pass for the count, the sum and the squared first differences, one for the variance
    let (mut count, mut sum, mut d2) = (0usize, 0.0f64, 0.0f64);
    let mut prev: Option<f64> = None;
    for x in finite() {
        count += 1;
        sum += x;
        if let Some(p) = prev {
            d2 += (x - p).powi(2);
        }
        prev = Some(x);
    }
    if count < 3 {
        return None;
    }
    let n = count as f64;
    let mean = sum / n;
    let std = (finite().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let adev = (d2 / (2.0 * (n - 1.0))).sqrt();
    if !(adev > 0.0 && std.is_finite()) {
        return None;
    }
    let ratio = std / adev;
    Some(MotionCheck {
        std,
        adev_tau0: adev,
        ratio,
        moving: ratio > MOTION_RATIO,
    })
}

/// How the warning begins.
pub const MOTION_PREFIX: &str = "the sensor seems to move";

/// The one-line warning of a moving log (None for a static one).
pub fn motion_warning(y: &[f64]) -> Option<String> {
    moving(y).map(|m| motion_text(&m))
}

/// The check of a log that moves (None for a static one, or one too short to say).
pub fn moving(y: &[f64]) -> Option<MotionCheck> {
    static_check(y).filter(|m| m.moving)
}

/// The warning that says a log moves, and by how much.
pub fn motion_text(m: &MotionCheck) -> String {
    format!(
        "{MOTION_PREFIX}: std(rate) is {:.1}× the shortest-τ Allan deviation (at rest: about 1; above {MOTION_RATIO}: motion); its noise terms describe motion, not the sensor at rest",
        m.ratio
    )
}
