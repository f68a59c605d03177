//! The spanned TOML document: parsing, overrides, the span → key-path index, and the
//! translation of TOML/serde errors into diagnostics.

use std::borrow::Cow;
use std::ops::Range;
use std::sync::Arc;

use miette::NamedSource;
use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::{ErrorInner, ErrorKind, ScenarioError, quoted_list, suggest};
use crate::raw::RawScenario;
use crate::schema;

/// Builds diagnostics against one source text, and knows which paths were overridden.
pub(crate) struct Ctx {
    pub source: NamedSource<Arc<str>>,
    pub text_len: usize,
    /// (path, TOML text of the value) of every override, in order.
    pub overridden: Vec<(String, String)>,
    /// Key prefixes renamed in diagnostics, (from, to): the validation of a
    /// `[[vehicles]]` entry reuses that of `[vehicle]` and `[motion]`, whose keys then
    /// read `vehicles[1].model`, `vehicles[1].motion.start`.
    renames: Vec<(String, String)>,
}

impl Ctx {
    pub fn new(origin: &str, text: &str) -> Self {
        Self {
            source: NamedSource::new(origin, Arc::from(text)),
            text_len: text.len(),
            overridden: Vec::new(),
            renames: Vec::new(),
        }
    }

    /// This context with key prefixes renamed in its diagnostics: `(from, to)` turns the
    /// path `from.key` into `to.key`, and `` `from.key` `` or `[from]` in the texts alike.
    pub fn renamed(&self, renames: Vec<(String, String)>) -> Ctx {
        Ctx { source: self.source.clone(), text_len: self.text_len, overridden: self.overridden.clone(), renames }
    }

    fn rename_path(&self, path: &str) -> String {
        for (from, to) in &self.renames {
            if path == from {
                return to.clone();
            }
            if let Some(rest) = path.strip_prefix(from.as_str())
                && rest.starts_with('.')
            {
                return format!("{to}{rest}");
            }
        }
        path.to_string()
    }

    fn rename_text(&self, text: &str) -> String {
        let mut text = text.to_string();
        for (from, to) in &self.renames {
            text = text
                .replace(&format!("`{from}."), &format!("`{to}."))
                .replace(&format!("`{from}`"), &format!("`{to}`"))
                .replace(&format!("[{from}]"), &format!("[{to}]"));
        }
        text
    }

    /// 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        let text: &str = self.source.inner();
        text.get(..offset.min(text.len())).map_or(1, |t| t.matches('\n').count() + 1)
    }

    /// The override that set `path` (or a table containing it), if any.
    fn override_of(&self, path: &str) -> Option<&(String, String)> {
        self.overridden.iter().rev().find(|(p, _)| {
            path == p
                || path.strip_prefix(p.as_str()).is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
        })
    }

    /// A diagnostic about `path`. A span outside the text (a value created by an
    /// override) is dropped; a value set by an override says so.
    pub fn error(
        &self,
        kind: ErrorKind,
        path: &str,
        span: Option<Range<usize>>,
        message: impl Into<String>,
        label: impl Into<String>,
        help: Option<String>,
    ) -> ScenarioError {
        let renamed = self.rename_path(path);
        let path = renamed.as_str();
        let mut message = self.rename_text(&message.into());
        let label = self.rename_text(&label.into());
        let help = help.map(|h| self.rename_text(&h));
        if let Some((p, v)) = self.override_of(path) {
            let shown = format!("{p} = {v}");
            let characters = shown.chars().count();
            if characters > 200 {
                // A long override (a 10 000-value list) is named, not printed whole.
                message.push_str(&format!(" (set by an override of `{}`, {} characters)", display_path(p), characters));
            } else {
                message.push_str(&format!(" (set by the override `{shown}`)"));
            }
        }
        // No message is longer than a reader can take in: a long value or key that a
        // message quotes (a 100 000-character string) is cut in the middle.
        let length = message.chars().count();
        if length > LONGEST_MESSAGE {
            let head: String = message.chars().take(LONGEST_MESSAGE / 2).collect();
            let tail: String = message.chars().skip(length - LONGEST_MESSAGE / 4).collect();
            message =
                format!("{head}… ({} characters cut) …{tail}", length - head.chars().count() - tail.chars().count());
        }
        let mut span = span.filter(|s| s.end <= self.text_len);
        // A line too long to print (a 15 MB key) is not shown: its place is told instead
        // (issue 29: miette printed the line and its underline, 30 MB, in 20 s).
        if let Some(s) = span.clone() {
            let text: &str = self.source.inner();
            let line_start = text.get(..s.start).and_then(|t| t.rfind('\n')).map_or(0, |i| i + 1);
            let line_end = text.get(s.end..).and_then(|t| t.find('\n')).map_or(text.len(), |i| s.end + i);
            if line_end - line_start > LONGEST_SHOWN_LINE {
                let line = text.get(..s.start).map_or(0, |t| t.matches('\n').count()) + 1;
                let column = text.get(line_start..s.start).map_or(0, |t| t.chars().count()) + 1;
                message.push_str(&format!(
                    " (at {}:{line}:{column}: a line of {} bytes, too long to show)",
                    self.source.name(),
                    line_end - line_start
                ));
                span = None;
            }
        }
        ScenarioError {
            inner: Box::new(ErrorInner {
                kind,
                key_path: (!path.is_empty()).then(|| path.to_string()),
                message,
                label,
                help,
                span,
                source_code: self.source.clone(),
            }),
        }
    }
}

/// Every key and value of the document with its span, for mapping a serde error span
/// back to a key path.
pub(crate) struct SpanIndex {
    entries: Vec<(String, Range<usize>)>,
}

impl SpanIndex {
    pub fn build(root: &DeTable<'_>) -> Self {
        let mut entries = Vec::new();
        index_table(root, "", &mut entries);
        Self { entries }
    }

    /// Key path of the smallest key or value whose span contains `span`.
    pub fn path_at(&self, span: &Range<usize>) -> Option<&str> {
        self.entries
            .iter()
            .filter(|(_, s)| s.start <= span.start && span.end <= s.end.max(s.start + 1))
            // Smallest span; on a tie (values created by an override share one span),
            // the deepest path.
            .min_by_key(|(p, s)| (s.end - s.start, std::cmp::Reverse(p.len())))
            .map(|(p, _)| p.as_str())
    }
}

fn join(prefix: &str, key: &str) -> String {
    // An empty quoted key (`"" = 1`) is written `""` in a key path (found by fuzzing).
    let key = if key.is_empty() { "\"\"" } else { key };
    if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") }
}

fn index_table(table: &DeTable<'_>, prefix: &str, out: &mut Vec<(String, Range<usize>)>) {
    for (key, value) in table.iter() {
        let path = join(prefix, key.get_ref());
        out.push((path.clone(), key.span()));
        index_value(value, &path, out);
    }
}

fn index_value(value: &Spanned<DeValue<'_>>, path: &str, out: &mut Vec<(String, Range<usize>)>) {
    out.push((path.to_string(), value.span()));
    match value.get_ref() {
        DeValue::Table(t) => index_table(t, path, out),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                index_value(item, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// Parse the text; a syntax error becomes a diagnostic.
pub(crate) fn parse_text<'a>(ctx: &Ctx, text: &'a str) -> Result<Spanned<DeTable<'a>>, ScenarioError> {
    DeTable::parse(text).map_err(|e| {
        let mut msg = e.message().trim().to_string();
        // toml reports `key =` followed by nothing as an unquoted string; say what it is.
        if let Some(span) = e.span() {
            let rest_of_line = text.get(span.start..).and_then(|r| r.lines().next()).unwrap_or("");
            let before = text.get(..span.start).and_then(|b| b.lines().last()).unwrap_or("");
            if before.trim_end().ends_with('=')
                && (rest_of_line.trim().is_empty() || rest_of_line.trim().starts_with('#'))
            {
                msg = "a key without a value".to_string();
            }
        }
        ctx.error(
            ErrorKind::Syntax,
            "",
            e.span(),
            format!("invalid TOML: {msg}"),
            msg,
            Some(
                "a scenario is a TOML file: `key = value` lines under `[table]` headers; \
                 strings in double quotes, arrays in brackets, e.g. `spans = [20.0, 20.0]`"
                    .to_string(),
            ),
        )
    })
}

/// Check the override paths and render their values as TOML text (kept alive by the
/// caller, because the parsed values borrow from it).
pub(crate) fn render_overrides(ctx: &Ctx, overrides: &[(String, toml::Value)]) -> Result<Vec<String>, ScenarioError> {
    let mut rendered = Vec::with_capacity(overrides.len());
    for (path, value) in overrides {
        if !schema::is_override_path(path) {
            let all = schema::override_paths();
            let help = match suggest(path, all.iter().map(String::as_str)) {
                Some(s) => format!("did you mean `{s}`?"),
                None => "an override path names one key with its tables, e.g. `motion.initial_speed`, \
                         `road.class`, `road.samples`, `road.seed`, `bridge.bearing_stiffness`, \
                         `vehicle.parameters.kf`"
                    .to_string(),
            };
            return Err(ctx.error(
                ErrorKind::BadOverride,
                path,
                None,
                format!("override of unknown path `{path}`"),
                "",
                Some(help),
            ));
        }
        if value.is_table() || value.as_array().is_some_and(|a| a.iter().any(|v| v.is_table())) {
            return Err(ctx.error(
                ErrorKind::BadOverride,
                path,
                None,
                format!("override `{path}` has a table value; overrides set one number, string, boolean or array"),
                "",
                Some("override the table's keys one at a time, e.g. `motion.braking.position`".into()),
            ));
        }
        rendered.push(value.to_string());
    }
    Ok(rendered)
}

/// Apply the overrides (already checked and rendered) to the document. Every span of
/// an overriding value is replaced by the span of the value it replaces, or by a span
/// past the end of the text (unique per override) if the key was absent.
pub(crate) fn apply_overrides<'a>(
    ctx: &mut Ctx,
    root: &mut DeTable<'a>,
    overrides: &[(String, toml::Value)],
    rendered: &'a [String],
) -> Result<(), ScenarioError> {
    for (n, ((path, _), text)) in overrides.iter().zip(rendered).enumerate() {
        let parsed = DeValue::parse(text).map_err(|e| {
            ctx.error(
                ErrorKind::BadOverride,
                path,
                None,
                format!("override `{path} = {text}` is not a TOML value: {}", e.message().trim()),
                "",
                None,
            )
        })?;
        let keys: Vec<&str> = match path.strip_prefix("vehicle.parameters.") {
            Some(name) => vec!["vehicle", "parameters", name],
            None => match crate::schema::vehicle_index(path).and_then(|(_, rest)| rest.strip_prefix(".parameters.")) {
                Some(name) => vec![&path[..path.find(']').map_or(0, |i| i + 1)], "parameters", name],
                None => path.split('.').collect(),
            },
        };
        let sentinel = ctx.text_len + 1 + n..ctx.text_len + 1 + n;
        // The road table is not created for `road.seed` / `road.samples` alone: a
        // scenario without [road] is a smooth, deterministic road, which has nothing
        // to seed or sample (so `--samples` and `--seed` are harmless on it).
        if keys.len() == 2
            && keys[0] == "road"
            && (keys[1] == "seed" || keys[1] == "samples")
            && !root.contains_key("road")
        {
            continue;
        }
        set_path(ctx, root, &keys, path, parsed.into_inner(), sentinel)?;
        ctx.overridden.push((path.clone(), text.clone()));
    }
    Ok(())
}

fn set_path<'a>(
    ctx: &Ctx,
    table: &mut DeTable<'a>,
    keys: &[&str],
    full_path: &str,
    value: DeValue<'a>,
    sentinel: Range<usize>,
) -> Result<(), ScenarioError> {
    let Some((first, rest)) = keys.split_first() else {
        return Ok(());
    };
    // `vehicles[2]`: entry 2 of the array of tables `vehicles`, which must exist.
    if let Some((index, "")) = crate::schema::vehicle_index(first) {
        let entry = match table.get_mut("vehicles").map(|v| v.get_mut()) {
            Some(DeValue::Array(items)) => items.get_mut(index).map(|v| v.get_mut()),
            _ => None,
        };
        return match entry {
            Some(DeValue::Table(inner)) => set_path(ctx, inner, rest, full_path, value, sentinel),
            _ => Err(ctx.error(
                ErrorKind::BadOverride,
                full_path,
                None,
                format!(
                    "override `{full_path}`: the scenario has no `[[vehicles]]` entry {index} (entries count from 0)"
                ),
                "",
                None,
            )),
        };
    }
    let key = Spanned::new(sentinel.clone(), Cow::Owned(first.to_string()));
    if rest.is_empty() {
        let span = table.get(*first).map(|v| v.span()).unwrap_or(sentinel);
        let value = respan(value, &span);
        table.insert(key, Spanned::new(span, value));
        return Ok(());
    }
    if !table.contains_key(*first) {
        table.insert(key, Spanned::new(sentinel.clone(), DeValue::Table(DeTable::new())));
    }
    match table.get_mut(*first).map(|v| v.get_mut()) {
        Some(DeValue::Table(inner)) => set_path(ctx, inner, rest, full_path, value, sentinel),
        _ => Err(ctx.error(
            ErrorKind::BadOverride,
            full_path,
            None,
            format!("override `{full_path}`: `{first}` in the scenario is not a table"),
            "",
            None,
        )),
    }
}

/// Give every nested value `span` (arrays only: overrides hold no tables).
fn respan<'a>(value: DeValue<'a>, span: &Range<usize>) -> DeValue<'a> {
    match value {
        DeValue::Array(array) => {
            let items: Vec<Spanned<DeValue<'a>>> =
                array.into_iter().map(|item| Spanned::new(span.clone(), respan(item.into_inner(), span))).collect();
            DeValue::Array(items.into_iter().collect())
        }
        other => other,
    }
}

/// Stage 1: deserialize the raw structs; a serde error becomes a diagnostic naming the
/// key path found from its span.
pub(crate) fn deserialize_raw(
    ctx: &Ctx,
    root: Spanned<DeTable<'_>>,
    index: &SpanIndex,
) -> Result<RawScenario, ScenarioError> {
    let deserializer = toml::de::Deserializer::from(root);
    RawScenario::deserialize(deserializer).map_err(|e| serde_error(ctx, index, &e))
}

fn serde_error(ctx: &Ctx, index: &SpanIndex, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().trim();
    let span = e.span();
    let path = span.as_ref().and_then(|s| index.path_at(s)).unwrap_or("").to_string();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        return unknown_key(ctx, &path, span, rest);
    }
    if let Some(rest) = message.strip_prefix("invalid type: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, "another type"));
        let expected = friendly_type(expected);
        let found = friendly_found(ctx, span.as_ref(), &found.replace("floating point", "float"));
        return ctx.error(
            ErrorKind::WrongType,
            &path,
            span,
            format!("`{}` has the wrong type: expected {expected}, found {found}", display_path(&path)),
            format!("expected {expected}"),
            type_help(&expected),
        );
    }
    ctx.error(
        ErrorKind::WrongType,
        &path,
        span,
        format!("`{}`: {message}", display_path(&path)),
        message.to_string(),
        None,
    )
}

/// What serde calls the value found, in the scenario's terms: a TOML date-time reaches
/// serde as a "map", and an integer beyond 64 bits as "integer `N` as i128".
fn friendly_found(ctx: &Ctx, span: Option<&Range<usize>>, found: &str) -> String {
    let written = span.and_then(|s| ctx.source.inner().get(s.clone())).map(str::trim).unwrap_or("");
    if found == "map" && written.parse::<toml::value::Datetime>().is_ok() {
        return format!("a date-time `{written}`");
    }
    if let Some(n) = found.strip_prefix("integer `").and_then(|r| r.strip_suffix("` as i128")) {
        return format!("the integer {n}, which does not fit in 64 bits");
    }
    crate::error::shortened(found).into_owned()
}

/// The longest message of a diagnostic, characters.
const LONGEST_MESSAGE: usize = 1200;

/// The longest line of a scenario that a diagnostic shows, bytes.
const LONGEST_SHOWN_LINE: usize = 1000;

/// A key path as a message shows it: "(top level)" for none, a long one [`shortened`].
fn display_path(path: &str) -> std::borrow::Cow<'_, str> {
    if path.is_empty() { "(top level)".into() } else { crate::error::shortened(path) }
}

fn unknown_key(ctx: &Ctx, path: &str, span: Option<Range<usize>>, rest: &str) -> ScenarioError {
    // rest = "spnas`, expected one of `spans`, `modes`" | "x`, expected `from`" | "x`, there are no fields"
    let (name, tail) = rest.split_once('`').unwrap_or((rest, ""));
    let name = if name.is_empty() { "\"\"" } else { name };
    let allowed: Vec<&str> = tail.split('`').enumerate().filter(|(i, _)| i % 2 == 1).map(|(_, s)| s).collect();
    let table = path.strip_suffix(name).map(|t| t.trim_end_matches('.')).unwrap_or("");
    let table = strip_index_suffix(table);
    let where_ = if table.is_empty() { "at the top level".to_string() } else { format!("in [{table}]") };
    let mut help = match suggest(name, allowed.iter().copied()) {
        Some(s) => format!("did you mean `{s}`? "),
        None => String::new(),
    };
    help.push_str(&format!("allowed keys {where_}: {}", quoted_list(&allowed)));
    let label = match suggest(name, allowed.iter().copied()) {
        Some(s) => format!("unknown key; did you mean `{s}`?"),
        None => "unknown key".to_string(),
    };
    ctx.error(
        ErrorKind::UnknownKey,
        path,
        span,
        format!("unknown key `{}` {where_}", display_path(path)),
        label,
        Some(help),
    )
}

/// `bridge.segments[2]` → `bridge.segments` (for "in [bridge.segments]").
fn strip_index_suffix(table: &str) -> String {
    let mut out = String::with_capacity(table.len());
    let mut depth = 0;
    for c in table.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

fn friendly_type(expected: &str) -> String {
    match expected {
        "f64" => "a number".to_string(),
        "i64" | "u64" | "usize" => "an integer".to_string(),
        "a boolean" | "bool" => "a boolean".to_string(),
        "a sequence" => "an array".to_string(),
        "a string" => "a string".to_string(),
        "a map" => "a table".to_string(),
        e if e.starts_with("struct ") => "a table".to_string(),
        e => e.to_string(),
    }
}

fn type_help(expected: &str) -> Option<String> {
    Some(
        match expected {
            "a number" => "write a number without quotes, e.g. `30.0` or `1.5e4` (SI units)",
            "an integer" => "write a whole number without quotes or decimal point, e.g. `20`",
            "a string" => "write the word in double quotes, e.g. `\"truck-5dof\"`",
            "an array" => "write an array in brackets, e.g. `[20.0, 20.0, 20.0]`",
            "a table" => "write a table: a `[name]` header with `key = value` lines, or `{ key = value }`",
            _ => return None,
        }
        .to_string(),
    )
}

/// One sweep axis as written: its path, the span of its key, and each value with its span.
pub(crate) struct RawSweepAxis {
    pub path: String,
    pub key_span: Range<usize>,
    /// Each value (`None` if it could not be read as a TOML value) with its span.
    pub values: Vec<(Option<toml::Value>, Range<usize>)>,
    pub array_span: Range<usize>,
    /// Some(type) if the entry is not an array.
    pub not_array: Option<&'static str>,
}

/// Read `[sweep]` from the spanned document: nested tables (`motion.initial_speed = …`)
/// and quoted dotted keys (`"motion.initial_speed" = …`) both give dotted paths.
pub(crate) fn read_sweep(root: &DeTable<'_>) -> (Option<Range<usize>>, Vec<RawSweepAxis>) {
    let mut axes = Vec::new();
    let Some(sweep) = root.get("sweep") else {
        return (None, axes);
    };
    let span = sweep.span();
    if let DeValue::Table(t) = sweep.get_ref() {
        collect_sweep(t, "", &mut axes);
    } else {
        axes.push(RawSweepAxis {
            path: String::new(),
            key_span: span.clone(),
            values: Vec::new(),
            array_span: span.clone(),
            not_array: Some(sweep.get_ref().type_str()),
        });
    }
    (Some(span), axes)
}

fn collect_sweep(table: &DeTable<'_>, prefix: &str, out: &mut Vec<RawSweepAxis>) {
    for (key, value) in table.iter() {
        let path = join(prefix, key.get_ref());
        match value.get_ref() {
            DeValue::Table(t) => collect_sweep(t, &path, out),
            DeValue::Array(items) => {
                let values = items
                    .iter()
                    .map(|item| {
                        let v = toml::Value::deserialize(toml::de::ValueDeserializer::from(item.clone())).ok();
                        (v, item.span())
                    })
                    .collect();
                out.push(RawSweepAxis {
                    path,
                    key_span: key.span(),
                    values,
                    array_span: value.span(),
                    not_array: None,
                });
            }
            other => out.push(RawSweepAxis {
                path,
                key_span: key.span(),
                values: Vec::new(),
                array_span: value.span(),
                not_array: Some(other.type_str()),
            }),
        }
    }
}
