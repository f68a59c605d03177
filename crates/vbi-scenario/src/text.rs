//! Scenario text after parsing: where a key is written, and the text with
//! command-line overrides applied (for the manifest).

use crate::ScenarioSpec;

/// The scenario text with `overrides` applied (dotted paths; missing tables created,
/// except that `road.samples`, `road.seed` and `road.analysis` need a `[road]` table, as
/// in [`crate::parse_scenario_with_overrides`]): what was actually run, for the
/// manifest. Comments are not kept. The text itself when it cannot be re-written.
pub fn effective_text(text: &str, overrides: &[(String, toml::Value)]) -> String {
    if overrides.is_empty() {
        return text.to_string();
    }
    let Ok(mut doc) = text.parse::<toml::Table>() else { return text.to_string() };
    for (path, value) in overrides {
        let parts: Vec<&str> = path.split('.').collect();
        if parts.first() == Some(&"road") && !doc.contains_key("road") {
            continue;
        }
        set_dotted(&mut doc, &parts, value.clone());
    }
    toml::to_string(&doc).unwrap_or_else(|_| text.to_string())
}

/// Set `parts` (a dotted path) in `table`, creating tables; nothing when a part on the
/// way is not a table.
fn set_dotted(table: &mut toml::Table, parts: &[&str], value: toml::Value) {
    match parts {
        [] => {}
        [last] => {
            table.insert(last.to_string(), value);
        }
        [first, rest @ ..] => {
            let entry = table.entry(first.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(t) = entry {
                set_dotted(t, rest, value);
            }
        }
    }
}

impl ScenarioSpec {
    /// The span of `key = value` inside the top-level `table` of the scenario text, found
    /// by its text (for diagnostics after validation; `None` when it is not written there).
    pub fn key_span(&self, table: &str, key: &str) -> Option<std::ops::Range<usize>> {
        let spec = self;
        let header = format!("[{table}]");
        let span = spec.table_span(table).or_else(|| {
            let mut offset = 0;
            for line in spec.source.split_inclusive('\n') {
                if line.trim() == header || line.trim_start().starts_with(&format!("{header} ")) {
                    return Some(offset..offset + line.trim_end().len());
                }
                offset += line.len();
            }
            None
        })?;
        let text = spec.source.get(span.start..)?;
        let mut offset = 0;
        for (n, line) in text.split_inclusive('\n').enumerate() {
            let trimmed = line.trim_start();
            if n > 0 && trimmed.starts_with('[') {
                break;
            }
            if let Some(rest) = trimmed.strip_prefix(key)
                && rest.trim_start().starts_with('=')
            {
                let start = span.start + offset + (line.len() - trimmed.len());
                let written = trimmed.split(" #").next().unwrap_or(trimmed).trim_end();
                return Some(start..start + written.len());
            }
            offset += line.len();
        }
        None
    }
}
