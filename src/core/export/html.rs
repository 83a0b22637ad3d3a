//! The self-contained HTML pages: the datasheet check's report an engineer attaches to a ticket
//! (`check … --report`) and the lot's (`batch … --report`), each with its figures as inline SVG.

use crate::core::figure::svg::escape as html_escape;
use crate::core::noise::spec::*;
use crate::core::session::lot::*;

/// The one-page report an engineer attaches to a ticket (`check … --report out.html`):
/// self-contained HTML — the verdict, the spec, every axis's checks with their rules, the
/// inline SVG figure (from the figure model), the settings and gyrolab's version.
pub fn check_report(r: &CheckReport, figure_svg: Option<&str>, version: &str) -> String {
    let e = html_escape;
    let f = |v: Option<f64>| {
        v.map(|v| crate::core::units::sig(v, 3))
            .unwrap_or_else(|| "—".into())
    };
    let colour = |v: Verdict| crate::core::figure::verdict_color(v).hex();
    let mut s = String::new();
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
    s.push_str(&format!(
        "<title>{} against {}</title>\n",
        e(&r.input.path),
        e(&r.spec.part)
    ));
    s.push_str("<style>body{font-family:sans-serif;margin:2em;max-width:70em}table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left}td.v{color:white;font-weight:bold}small{color:#555}</style>\n</head><body>\n");
    s.push_str(&format!(
        "<h1>{} against {}</h1>\n<p style=\"font-size:1.4em\">verdict: <b style=\"color:{}\">{}</b> (exit code {}): {}</p>\n",
        e(&r.input.path),
        e(&r.spec.part),
        colour(r.verdict),
        r.verdict.name().to_uppercase(),
        r.verdict.exit_code(),
        e(&r.verdict_note)
    ));
    s.push_str(&format!(
        "<p>Spec: {} — {}. Compared: {}. Against a max: pass when the 68 % interval's upper end is below the limit, fail when its lower end is above, marginal when it straddles; against a typ: the ratio, no verdict; unresolved: the log cannot resolve the term.</p>\n",
        e(&r.spec.part),
        e(&r.spec.source),
        r.from.describe()
    ));
    for w in r.warnings.iter().chain(&r.input.warnings) {
        s.push_str(&format!("<p style=\"color:#c62828\">! {}</p>\n", e(w)));
    }
    for c in &r.channels {
        s.push_str(&format!(
            "<h2>{} [{}]: <span style=\"color:{}\">{}</span></h2>\n<table><tr><th>line</th><th>measured</th><th>68 % interval</th><th>unit</th><th>limit</th><th>verdict</th><th>margin / ratio</th><th>rule</th></tr>\n",
            e(&c.name),
            e(c.units.symbol()),
            colour(c.verdict),
            c.verdict.name()
        ));
        for k in &c.checks {
            s.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>[{}, {}]</td><td>{}</td><td>{} {}</td><td class=\"v\" style=\"background:{}\">{}</td><td>{}</td><td><small>{}</small></td></tr>\n",
                k.term.key(),
                f(k.measured),
                f(k.lo),
                f(k.hi),
                e(&k.unit),
                match k.kind {
                    LimitKind::Max => "max",
                    LimitKind::Typ => "typ",
                },
                crate::core::units::sig(k.limit, 3),
                colour(k.verdict),
                k.verdict.name(),
                k.margin_pct
                    .map(|m| match k.kind {
                        LimitKind::Max => format!("{m:+.0} %"),
                        LimitKind::Typ => format!("{m:.0} % of typical"),
                    })
                    .unwrap_or_default(),
                e(&k.rule)
            ));
        }
        s.push_str("</table>\n");
    }
    if let Some(svg) = figure_svg {
        s.push_str("<h2>Allan deviation, with the curve the datasheet implies (dashed)</h2>\n");
        s.push_str(svg);
        s.push('\n');
    }
    s.push_str(&format!(
        "<p><small>gyrolab {} · spec source: {} · IMU source: {}</small></p>\n</body></html>\n",
        e(version),
        e(&r.spec.source),
        e(r.input.imu_source.as_deref().unwrap_or("text columns"))
    ));
    s
}

/// The lot's one-page report (`batch … --report out.html`): self-contained HTML with the lot's
/// verdict, the statistics and outliers per axis and term, and a row per file × axis (error rows
/// included), the lot's figures ([`crate::core::figure::lot::lot_figures`]) as inline SVG, the
/// spec and gyrolab's version.
pub fn lot_report(
    results: &[FileResult],
    stats: &[LotStat],
    spec: Option<&Spec>,
    version: &str,
) -> String {
    let figures = crate::core::figure::lot::lot_figures(results, stats, spec);
    let e = html_escape;
    let f = |v: Option<f64>| {
        v.map(|v| crate::core::units::sig(v, 3))
            .unwrap_or_else(|| "—".into())
    };
    let verdict = lot_verdict(results);
    let errors = results.iter().filter(|r| r.error.is_some()).count();
    let mut s = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>gyrolab lot report</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;padding:0.2em 0.5em;text-align:left}.bad{background:#ffebee}</style>\n</head><body>\n",
    );
    s.push_str(&format!(
        "<h1>Lot of {} files</h1>\n<p>{} analysed, {} error row(s){}</p>\n",
        results.len(),
        results.len() - errors,
        errors,
        match (verdict, spec) {
            (Some(v), Some(sp)) => format!(
                "; against {} ({}): <b>{}</b>",
                e(&sp.part),
                e(&sp.source),
                v.name().to_uppercase()
            ),
            _ => String::new(),
        }
    ));
    s.push_str("<h2>Lot statistics</h2>\n<p>Outliers: a unit outside the other units' Student-t prediction interval (log scale, widened by the unit's own interval where it is wider); a lot with no outlier gets any flag on one statistic with chance ≤ 5 %.</p>\n<table><tr><th>axis</th><th>term</th><th>units</th><th>n</th><th>mean</th><th>sd</th><th>median</th><th>min</th><th>max</th><th>worst</th><th>outliers</th></tr>\n");
    use crate::core::session::lot::{LotQuantity, lot_scale};
    let lines = crate::core::session::lot::spec_lines(spec);
    for st in stats {
        let sc = lot_scale(st.units, st.term, &lines);
        let f = |v: Option<f64>| f(sc.of(v));
        s.push_str(&format!(
            "<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            if st.outliers.is_empty() { "" } else { " class=\"bad\"" },
            e(&st.axis),
            st.term,
            e(&sc.unit),
            st.count,
            f(Some(st.mean)),
            f(Some(st.sd)),
            f(Some(st.median)),
            f(Some(st.min)),
            f(Some(st.max)),
            e(&st.worst),
            e(&st.outliers.join(", "))
        ));
    }
    s.push_str("</table>\n<h2>Units</h2>\n<table><tr><th>file</th><th>axis</th><th>N</th><th>σ_min</th><th>K</th><th>verdict</th></tr>\n");
    for r in results {
        if let Some(err) = &r.error {
            s.push_str(&format!(
                "<tr class=\"bad\"><td>{}</td><td colspan=\"5\">error: {}</td></tr>\n",
                e(&r.path),
                e(err)
            ));
            continue;
        }
        for a in &r.axes {
            let v = a.check.as_ref().map(|c| c.verdict);
            // each value in the spec's unit where it has a line, else the term's own; % of typ
            let cell = |q: LotQuantity| e(&lot_scale(a.units, q, &lines).cell(q.of(a)));
            s.push_str(&format!(
                "<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                if v == Some(Verdict::Fail) {
                    " class=\"bad\""
                } else {
                    ""
                },
                e(&r.path),
                e(&a.axis),
                cell(LotQuantity::N),
                cell(LotQuantity::SigmaMin),
                cell(LotQuantity::K),
                v.map(|v| v.name()).unwrap_or("")
            ));
        }
    }
    s.push_str("</table>\n");
    if !figures.is_empty() {
        s.push_str("<h2>Figures</h2>\n");
        let page = crate::core::figure::Page {
            width: 900.0,
            height: 480.0,
        };
        for (i, f) in figures.iter().enumerate() {
            s.push_str(&format!(
                "<h3>{}</h3>\n{}\n",
                e(&f.title),
                crate::core::figure::svg::inline_svg(f, page, i)
            ));
        }
    }
    s.push_str(&format!(
        "<p><small>gyrolab {} · N read off at τ = 1 s, σ_min the Allan minimum, K read off at τ = 3 s (native units of each axis)</small></p>\n</body></html>\n",
        e(version)
    ));
    s
}

/// The dynamic deviation's one-page report (`dynamic … --report out.html`): self-contained HTML
/// with what was computed (window, step, estimator), the changes found and the warm-up with the
/// rules that decided them and their false-alarm rates, the heat map and both tracks as inline
/// SVG, and gyrolab's version.
pub fn dynamic_report(
    r: &crate::core::noise::dynamic::DynamicReport,
    name: &str,
    version: &str,
) -> String {
    use crate::core::noise::dynamic::{CHANGE_ALPHA, MIN_RELEVANT_CHANGE};
    use crate::core::units::sig;
    let e = html_escape;
    let d = &r.dynamic;
    let mut s = String::new();
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
    s.push_str(&format!(
        "<title>{}: dynamic {}</title>\n",
        e(&r.input.path),
        d.estimator.to_string().to_uppercase()
    ));
    s.push_str("<style>body{font-family:sans-serif;margin:2em;max-width:70em}table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left}small{color:#555}</style>\n</head><body>\n");
    s.push_str(&format!(
        "<h1>{} [{}]: the noise over the log</h1>\n<p>Dynamic {}: {} windows of {} s every {} s, τ {}–{} s; {} samples at {} Hz, values in {}.</p>\n",
        e(&r.input.path),
        e(&r.input.column),
        d.estimator.to_string().to_uppercase(),
        d.t_center_s.len(),
        sig(d.window_s, 5),
        sig(d.step_s, 5),
        d.taus.first().map_or("–".into(), |t| sig(*t, 3)),
        d.taus.last().map_or("–".into(), |t| sig(*t, 3)),
        r.input.samples,
        crate::core::units::rate_text(r.input.rate_hz),
        e(&d.unit)
    ));
    s.push_str(&format!(
        "<h2>Changes of N and B</h2>\n<p>A window is flagged where its term differs from the median window beyond its own 68 % interval and by more than {} %, Holm's step-down at {} % family-wise over the windows; consecutive flagged windows are one change, from where it is half made.</p>\n",
        MIN_RELEVANT_CHANGE * 100.0,
        CHANGE_ALPHA * 100.0
    ));
    if d.changes.is_empty() {
        s.push_str("<p><b>No change found.</b></p>\n");
    } else {
        s.push_str("<table><tr><th>term</th><th>×</th><th>from [s]</th><th>to [s]</th><th>windows</th></tr>\n");
        for c in &d.changes {
            s.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                e(&c.term),
                sig(c.ratio, 3),
                sig(c.from_s, 6),
                sig(c.to_s, 6),
                c.windows
            ));
        }
        s.push_str("</table>\n");
    }
    s.push_str("<h2>Warm-up</h2>\n");
    match &d.warmup {
        Some(w) => s.push_str(&format!(
            "<p><b>The bias settles at {} s</b>: adjacent windows of {} s (every {} s) differ by more than {} {} (z = {} × √2 × σ_A(W), σ_A(W) = {} from the log's second half, Bonferroni at {} %) up to there. Leave it out with <code>--exclude {}</code> or <code>--exclude-warmup</code>.</p>\n",
            sig(w.end_s, 5),
            sig(w.window_s, 4),
            sig(w.step_s, 4),
            sig(w.threshold, 3),
            e(&d.unit),
            sig(w.z, 3),
            sig(w.sigma_w, 3),
            CHANGE_ALPHA * 100.0,
            e(&w.suggested_exclusion)
        )),
        None => s.push_str("<p>No warm-up found at the log's start (tested on a log without gaps or exclusions only).</p>\n"),
    }
    for (i, fig) in crate::core::figure::dynamic::dynamic_figures(name, d)
        .iter()
        .enumerate()
    {
        s.push_str(&format!("<h2>{}</h2>\n", e(&fig.title)));
        s.push_str(&crate::core::figure::svg::inline_svg(
            fig,
            Default::default(),
            i,
        ));
        s.push('\n');
    }
    s.push_str(&format!(
        "<p><small>gyrolab {}</small></p>\n</body></html>\n",
        e(version)
    ));
    s
}
