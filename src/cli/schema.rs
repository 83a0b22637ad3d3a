//! `gyrolab schema`: the JSON Schema of each command's output (core's `export::schema`).

use super::*;

pub(crate) fn schema_cmd(name: Option<&str>, out: &mut dyn Write) -> Result<(), CliError> {
    use crate::core::export::{SCHEMAS, schema};
    let list = || {
        SCHEMAS
            .iter()
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let Some(name) = name else {
        for (n, what) in SCHEMAS {
            writeln!(out, "{n:<10} {what}").map_err(io)?;
        }
        return Ok(());
    };
    let s = schema(name).ok_or_else(|| {
        CliError(format!(
            "schema: no output called '{name}'; the outputs with a schema are {}",
            list()
        ))
    })?;
    let text = serde_json::to_string_pretty(&s).map_err(CliError::from)?;
    writeln!(out, "{text}").map_err(io)
}
