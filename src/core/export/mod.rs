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
