//! Figure models: what each plot shows, in data coordinates, decided once in core. A model holds
//! the curves, bands, term segments, marks, legend entries (grouped, one per member, no duplicate
//! labels), colours and the default view; a drawer adds pixels and nothing else. The window draws
//! the Allan model; the SVG writer ([`svg`]) still builds its own Allan figure and is to move
//! onto the model.
//!
//! - [`allan`]: the log-log Allan plot of one series (log10 coordinates, as the window's plots
//!   have no log axes), framed on the data, with each term's line only where it lies within a decade below
//!   the curve.
//! - [`correlogram_range`]: the ACF/PACF y range from the values and the bands.
//! - [`svg`]: the SVG writer.

pub mod trace;

pub mod allan;
pub mod diagnostics;
pub mod dynamic;
pub mod lot;
pub mod model;
pub mod planner;
pub mod plots;
pub mod png;
pub mod set;
pub mod svg;
pub mod theory;

pub use model::Figure;
pub use png::figure_png;
pub use set::{FIGURE_NAMES, FigureFormat, FigureSource, write_figure};
pub use svg::{Page, figure_svg};

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// The colour of each verdict of a datasheet check: the window's labels, the HTML reports and
/// the figures alike.
pub fn verdict_color(v: crate::core::noise::spec::Verdict) -> Rgb {
    use crate::core::noise::spec::Verdict;
    match v {
        Verdict::Pass => Rgb(46, 125, 50),
        Verdict::Fail => Rgb(198, 40, 40),
        Verdict::Marginal => Rgb(239, 108, 0),
        Verdict::Unresolved => Rgb(117, 117, 117),
        Verdict::Info => Rgb(21, 101, 192),
    }
}

/// The data's colour: drawn in the theme's text colour by the window, black in SVG.
pub const FOREGROUND: Rgb = Rgb(0, 0, 0);

/// The palette of the five terms, in slope order (Q N B K R).
pub const TERM_COLORS: [Rgb; 5] = [
    Rgb(148, 103, 189),
    Rgb(31, 119, 180),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(255, 127, 14),
];

/// Colours of the axes of a multi-axis log (x, y, z of the gyro, then of the accelerometer).
pub const AXIS_COLORS: [Rgb; 6] = [
    Rgb(214, 39, 40),
    Rgb(44, 160, 44),
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(148, 103, 189),
    Rgb(23, 190, 207),
];

/// The colour of a series' own data (preprocessed trace, correlogram stems, segment variances).
pub const DATA_COLOR: Rgb = Rgb(31, 119, 180);
/// The colour of a member of the Allan family drawn over the Allan figure: its own, whatever
/// else is shown (MDEV teal, HDEV amber, OHDEV indigo, TOTDEV brown, …), none of them a
/// filter output's (magenta, cyan, olive), which share the Allan figure with it.
pub fn family_color(e: crate::core::allan::family::FamilyEstimator) -> Rgb {
    use crate::core::allan::family::FamilyEstimator as F;
    match e {
        F::Mdev => Rgb(0, 150, 136),
        F::Hdev => Rgb(255, 193, 7),
        F::Ohdev => Rgb(63, 81, 181),
        F::Totdev => Rgb(121, 85, 72),
        F::Mtotdev => Rgb(103, 58, 183),
        F::Htotdev => Rgb(130, 119, 23),
        F::Theo1 => Rgb(0, 131, 143),
        F::Theoh => Rgb(171, 71, 188),
        F::Tdev => Rgb(106, 27, 154),
        F::Ttotdev => Rgb(74, 20, 140),
        F::Mtie => Rgb(62, 39, 35),
        F::Tierms => Rgb(93, 64, 55),
    }
}

/// An axis's colour by its name: x red, y green, z blue where the name has an `x`, `y` or `z`
/// word (`gyro_x_dps`, `accel.z`), else the `i`-th of [`AXIS_COLORS`] (its place in the log).
pub fn axis_color(name: &str, i: usize) -> Rgb {
    let word = name
        .split(|c: char| !c.is_ascii_alphanumeric())
        .find_map(|w| match w.to_ascii_lowercase().as_str() {
            "x" => Some(0),
            "y" => Some(1),
            "z" => Some(2),
            _ => None,
        });
    AXIS_COLORS[word.unwrap_or(i % AXIS_COLORS.len())]
}

/// A term's colour (Q N B K R: [`TERM_COLORS`] in slope order).
pub fn term_color(t: crate::core::units::Term) -> Rgb {
    TERM_COLORS[t.index()]
}
/// The modelling series' PSD drawn over the raw one.
pub const MODELLING_COLOR: Rgb = Rgb(140, 86, 75);
/// The raw trace's colour.
pub const RAW_COLOR: Rgb = Rgb(110, 110, 110);
/// Alarms: removed outliers, clipped values, lags outside the band, the run test's threshold.
pub const ALERT_COLOR: Rgb = Rgb(214, 39, 40);
/// A time gap of the log shaded on the traces (the clock skipped: nothing was recorded).
pub const GAP_COLOR: Rgb = Rgb(150, 150, 150);
/// A range the user left out, shaded on the traces (recorded, but not analysed).
pub const EXCLUDED_COLOR: Rgb = Rgb(255, 127, 14);
/// Reference lines and bands (the ±1.96/√n band, the truth).
pub const REFERENCE_COLOR: Rgb = Rgb(128, 128, 128);

/// Colours of the filter outputs: modelling series, low-pass, Kalman.
pub const FILTER_COLORS: [Rgb; 3] = [Rgb(200, 0, 120), Rgb(23, 190, 207), Rgb(188, 189, 34)];

/// A corner of the plot area (where the legend goes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    LeftTop,
    RightTop,
    LeftBottom,
    RightBottom,
}

/// The colour of an AIC (or BIC) table cell by its difference Δ to the best model: full green at
/// 0, pale green at 2 (Burnham & Anderson, *Model selection and multimodel inference*, 2002,
/// §2.6: Δ ≤ 2, substantial support), fading to grey at 10 and beyond (essentially none); an
/// unknown Δ is grey.
pub fn delta_ic_color(delta: f64) -> Rgb {
    let mix = |a: Rgb, b: Rgb, t: f64| {
        let t = t.clamp(0.0, 1.0);
        let m = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * t).round() as u8;
        Rgb(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
    };
    let (best, near, none) = (Rgb(44, 160, 44), Rgb(186, 228, 179), Rgb(225, 225, 225));
    if !delta.is_finite() || delta < 0.0 {
        none
    } else if delta <= 2.0 {
        mix(best, near, delta / 2.0)
    } else {
        mix(near, none, (delta - 2.0) / 8.0)
    }
}

/// The corner whose quarter of `view` ([x0, x1], [y0, y1]) holds the fewest of `points`: where a
/// legend covers the least data.
pub fn emptiest_corner(view: ([f64; 2], [f64; 2]), points: &[[f64; 2]]) -> Corner {
    let (xm, ym) = (0.5 * (view.0[0] + view.0[1]), 0.5 * (view.1[0] + view.1[1]));
    let count = |left: bool, top: bool| {
        points
            .iter()
            .filter(|p| (p[0] < xm) == left && (p[1] > ym) == top)
            .count()
    };
    [
        (Corner::RightTop, count(false, true)),
        (Corner::LeftTop, count(true, true)),
        (Corner::RightBottom, count(false, false)),
        (Corner::LeftBottom, count(true, false)),
    ]
    .into_iter()
    .min_by_key(|(_, n)| *n)
    .map(|(c, _)| c)
    .unwrap_or(Corner::RightTop)
}

/// The y range of an ACF/PACF plot: symmetric about zero, covering every value at lags ≥ 1 of
/// each correlogram in `series` (lag 0 is 1 by definition and is neither drawn nor framed;
/// values beyond ±1 are drawn clipped at ±1) and the bands, with a 15 % margin.
pub fn correlogram_range(series: &[&[f64]], bands: &[f64]) -> (f64, f64) {
    let m = series
        .iter()
        .flat_map(|v| v.iter().skip(1).map(|x| x.clamp(-1.0, 1.0)))
        .chain(bands.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let m = if m > 0.0 { 1.15 * m } else { 1.0 };
    (-m, m)
}
