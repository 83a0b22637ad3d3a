//! What gyrolab writes for other programs: the JSON outputs' schema (its version, `Versioned`,
//! `write_json`, and each output's JSON Schema from the report types), the reports' JSON and CSV
//! exports ([`report`]) and the HTML pages ([`html`]). Files are written through
//! [`crate::core::files::atomic_write`].

pub mod html;
pub mod report;

use std::io::Write;

/// The version of gyrolab's JSON schema, the top-level `schema_version` of every `--json`
/// output and JSON export. 2: every deviation point has the keys `tau_s, m, value, lo, hi,
/// edf, alpha, n`; noise terms are objects keyed by the term (`deviations[].terms` too);
/// `gyrolab schema COMMAND` prints each command's JSON Schema. (1: the outputs before the
/// version was written.) CHANGELOG.md says what changed for existing users.
pub const SCHEMA_VERSION: u32 = 2;

/// A report with the schema's version in front (`{"schema_version": 2, …}`).
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct Versioned<'a, T: serde::Serialize> {
    pub schema_version: u32,
    #[serde(flatten)]
    pub body: &'a T,
}

impl<'a, T: serde::Serialize> Versioned<'a, T> {
    pub fn of(body: &'a T) -> Self {
        Versioned {
            schema_version: SCHEMA_VERSION,
            body,
        }
    }
}

/// One line of JSON (the report versioned) and a newline.
pub fn write_json<T: serde::Serialize>(
    out: &mut dyn Write,
    body: &T,
) -> Result<(), serde_json::Error> {
    serde_json::to_writer(&mut *out, &Versioned::of(body))?;
    writeln!(out).map_err(serde_json::Error::io)
}

/// The outputs that have a JSON Schema: the name `gyrolab schema NAME` takes and what prints it.
pub const SCHEMAS: &[(&str, &str)] = &[
    ("allan", "gyrolab allan --json"),
    ("channels", "gyrolab allan --channels … --json"),
    (
        "analyze",
        "gyrolab analyze --json, and the window's JSON export",
    ),
    ("psd", "gyrolab psd --json"),
    ("check", "gyrolab check --json"),
    ("batch", "gyrolab batch --json"),
    ("envelope", "gyrolab envelope --json"),
    ("theory", "gyrolab theory --json"),
    ("plan", "gyrolab plan --json"),
    ("inspect", "gyrolab inspect --json"),
    ("dynamic", "gyrolab dynamic --json"),
];

/// The JSON Schema (draft 2020-12) of what `name` prints ([`SCHEMAS`]), with its top-level
/// `schema_version`; None for a name not in the list.
pub fn schema(name: &str) -> Option<serde_json::Value> {
    let mut s = match name {
        "allan" => schemars::schema_for!(crate::core::noise::AllanReport),
        "channels" => schemars::schema_for!(crate::core::noise::MultiReport),
        "analyze" => schemars::schema_for!(crate::core::session::AnalyzeReport),
        "psd" => schemars::schema_for!(crate::core::spectrum::PsdReport),
        "check" => schemars::schema_for!(crate::core::noise::spec::CheckReport),
        "batch" => schemars::schema_for!(crate::core::session::lot::BatchReport),
        "envelope" => schemars::schema_for!(crate::core::simulate::envelope::Envelope),
        "theory" => schemars::schema_for!(crate::core::noise::theory::TheoryCurve),
        "plan" => schemars::schema_for!(crate::core::noise::planner::PlanReport),
        "inspect" => schemars::schema_for!(crate::core::session::inspect::InspectReport),
        "dynamic" => schemars::schema_for!(crate::core::noise::dynamic::DynamicReport),
        _ => return None,
    }
    .to_value();
    let what = SCHEMAS.iter().find(|(n, _)| *n == name).map(|(_, w)| *w);
    s["$comment"] = format!(
        "gyrolab JSON schema version {SCHEMA_VERSION}: {}",
        what.unwrap_or(name)
    )
    .into();
    s["properties"]["schema_version"] = serde_json::json!({
        "description": "the version of gyrolab's JSON schema",
        "type": "integer",
        "const": SCHEMA_VERSION,
    });
    match s["required"].as_array_mut() {
        Some(r) => r.insert(0, "schema_version".into()),
        None => s["required"] = serde_json::json!(["schema_version"]),
    }
    Some(s)
}

/// Why `batch --jsonl` outputs cannot be merged: the file, the line (1-based) and the reason.
#[derive(Debug, thiserror::Error)]
#[error("{file}, line {line}: {reason}")]
pub struct MergeError {
    pub file: String,
    pub line: usize,
    pub reason: String,
}

/// The rows of `batch --jsonl` outputs, as written (one row per file, then the run's summary
/// line), in the order given, and the files each run skipped. A run cut short (no summary line),
/// a row of another schema version or a line that is not a row is an error naming the file and
/// line. The summary lines' statistics are not read: [`crate::core::session::lot::summary`] recomputes the lot's
/// statistics, outliers and verdict from the rows, so a lot split across machines gives the
/// summary of one run over all its files.
pub fn merge_jsonl(
    outputs: &[(String, String)],
) -> Result<(Vec<crate::core::session::lot::FileResult>, Vec<String>), MergeError> {
    let mut rows = vec![];
    let mut skipped = vec![];
    for (file, text) in outputs {
        let err = |line: usize, reason: String| MergeError {
            file: file.clone(),
            line,
            reason,
        };
        let mut summary_seen = false;
        for (i, l) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            if summary_seen {
                return Err(err(i + 1, "a line after the summary line: two runs concatenated in one file? give each its own file".into()));
            }
            let mut v: serde_json::Value =
                serde_json::from_str(l).map_err(|e| err(i + 1, format!("not JSON: {e}")))?;
            let Some(obj) = v.as_object_mut() else {
                return Err(err(i + 1, "not a JSON object".into()));
            };
            match obj.remove("schema_version").and_then(|x| x.as_u64()) {
                Some(x) if x == u64::from(SCHEMA_VERSION) => {}
                Some(x) => {
                    return Err(err(
                        i + 1,
                        format!(
                            "schema version {x}, this gyrolab writes {}: merge outputs of one version",
                            SCHEMA_VERSION
                        ),
                    ));
                }
                None => {
                    return Err(err(
                        i + 1,
                        "no schema_version: not a gyrolab batch --jsonl line".into(),
                    ));
                }
            }
            if let Some(sm) = obj.get("summary") {
                summary_seen = true;
                if let Some(list) = sm.get("skipped").and_then(|x| x.as_array()) {
                    skipped.extend(list.iter().filter_map(|x| x.as_str()).map(String::from));
                }
                continue;
            }
            let row: crate::core::session::lot::FileResult = serde_json::from_value(v)
                .map_err(|e| err(i + 1, format!("not a batch row: {e}")))?;
            rows.push(row);
        }
        if !summary_seen {
            return Err(err(
                text.lines().count(),
                "no summary line: the run did not finish (or the file is cut); run it again".into(),
            ));
        }
    }
    Ok((rows, skipped))
}
