//! Diagnostics of scenario files: errors and warnings that point into the TOML text.
//!
//! Every message names the key path (e.g. `bridge.spans[1]`), the value found and what
//! is allowed; the label underlines the value in the file; the help says how to fix it.

use std::fmt;
use std::ops::Range;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, Severity, SourceCode};

/// What went wrong, in broad classes (the CLI maps them to exit codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The text is not valid TOML.
    Syntax,
    /// A value has the wrong TOML type (a string where a number is expected …).
    WrongType,
    /// A key that the schema does not know (often a misspelling).
    UnknownKey,
    /// A required key is missing.
    MissingKey,
    /// A value is out of range, not finite, or not one of the allowed words.
    InvalidValue,
    /// Keys that contradict each other (both `class` and `coefficient`, a segment gap …).
    Conflict,
    /// An override (`--set`, `--samples`, a sweep axis) names an unknown path or has a
    /// value that cannot be used.
    BadOverride,
    /// The validated scenario could not be turned into a model (the numerics refused it).
    Build,
    /// The numerics failed for a reason that is not the input's fault.
    Numerics,
}

impl ErrorKind {
    /// Short machine-readable code shown by miette, e.g. `scenario::unknown_key`.
    pub fn code(self) -> &'static str {
        match self {
            Self::Syntax => "scenario::syntax",
            Self::WrongType => "scenario::wrong_type",
            Self::UnknownKey => "scenario::unknown_key",
            Self::MissingKey => "scenario::missing_key",
            Self::InvalidValue => "scenario::invalid_value",
            Self::Conflict => "scenario::conflict",
            Self::BadOverride => "scenario::bad_override",
            Self::Build => "scenario::build",
            Self::Numerics => "scenario::numerics",
        }
    }
}

/// Why a scenario was rejected: one diagnostic pointing at the offending key.
///
/// Implements [`miette::Diagnostic`] (source code, a labelled span, help) and
/// [`std::fmt::Display`] (the one-line message).
#[derive(Clone)]
pub struct ScenarioError {
    // Boxed: errors travel through every `Result` of the validation.
    pub(crate) inner: Box<ErrorInner>,
}

#[derive(Clone)]
pub(crate) struct ErrorInner {
    pub(crate) kind: ErrorKind,
    pub(crate) key_path: Option<String>,
    pub(crate) message: String,
    pub(crate) label: String,
    pub(crate) help: Option<String>,
    pub(crate) span: Option<Range<usize>>,
    pub(crate) source_code: NamedSource<Arc<str>>,
}

impl ScenarioError {
    /// The class of the error.
    pub fn kind(&self) -> ErrorKind {
        self.inner.kind
    }

    /// True if the scenario (the user's input) is at fault; false only for
    /// [`ErrorKind::Numerics`].
    pub fn is_input_error(&self) -> bool {
        self.inner.kind != ErrorKind::Numerics
    }

    /// Dotted key path of the offending value, e.g. `bridge.spans[1]`, when known.
    pub fn key_path(&self) -> Option<&str> {
        self.inner.key_path.as_deref()
    }

    /// The one-line message (same as `Display`).
    pub fn message(&self) -> &str {
        &self.inner.message
    }

    /// The help text, if any.
    pub fn help_text(&self) -> Option<&str> {
        self.inner.help.as_deref()
    }

    /// Byte range of the offending text in the scenario source, when it has one (a
    /// value set by an override has none).
    pub fn span(&self) -> Option<Range<usize>> {
        self.inner.span.clone()
    }

    /// Name of the scenario file (the `origin` given to the parser).
    pub fn origin(&self) -> &str {
        self.inner.source_code.name()
    }

    /// The diagnostic rendered as plain Unicode text without colours (stable; used by
    /// the snapshot tests and for logs).
    pub fn render_plain(&self) -> String {
        render_plain(self)
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.inner.message)
    }
}

impl fmt::Debug for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ScenarioError")
            .field("kind", &self.inner.kind)
            .field("key_path", &self.inner.key_path)
            .field("message", &self.inner.message)
            .field("help", &self.inner.help)
            .field("span", &self.inner.span)
            .field("origin", &self.inner.source_code.name())
            .finish()
    }
}

impl std::error::Error for ScenarioError {}

impl Diagnostic for ScenarioError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.inner.kind.code()))
    }

    fn severity(&self) -> Option<Severity> {
        Some(Severity::Error)
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.help.as_ref().map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.inner.source_code)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let span = self.inner.span.clone()?;
        Some(Box::new(std::iter::once(LabeledSpan::new_primary_with_span(Some(self.inner.label.clone()), span))))
    }
}

/// Something legal but doubtful in a scenario (e.g. a conditionally stable Newmark β,
/// or `samples` on a deterministic road). Same shape as [`ScenarioError`], with
/// severity *warning*.
#[derive(Clone)]
pub struct ScenarioWarning {
    pub(crate) inner: ScenarioError,
}

impl ScenarioWarning {
    /// Dotted key path the warning is about.
    pub fn key_path(&self) -> Option<&str> {
        self.inner.key_path()
    }

    /// The one-line message.
    pub fn message(&self) -> &str {
        self.inner.message()
    }

    /// The warning rendered as plain Unicode text without colours.
    pub fn render_plain(&self) -> String {
        render_plain(self)
    }
}

impl fmt::Display for ScenarioWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.inner.message())
    }
}

impl fmt::Debug for ScenarioWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ScenarioWarning")
            .field("key_path", &self.inner.key_path())
            .field("message", &self.inner.message())
            .finish()
    }
}

impl std::error::Error for ScenarioWarning {}

impl Diagnostic for ScenarioWarning {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new("scenario::warning"))
    }

    fn severity(&self) -> Option<Severity> {
        Some(Severity::Warning)
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.help()
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.inner.source_code()
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        self.inner.labels()
    }
}

/// Render any diagnostic with miette's graphical handler, Unicode, no colour, 100
/// columns: stable text for snapshots and logs.
pub fn render_plain(diagnostic: &dyn Diagnostic) -> String {
    let handler = miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .with_width(100)
        .with_links(false);
    let mut out = String::new();
    if handler.render_report(&mut out, diagnostic).is_err() {
        out = diagnostic.to_string();
    }
    out
}

/// The closest candidate to `word`, if it is close enough to be a plausible typo
/// (Damerau–Levenshtein distance, case-insensitive, at most 1 for short words and a
/// third of the length for longer ones; names of one or two letters only up to case).
pub(crate) fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = word.to_ascii_lowercase();
    let mut best: Option<(usize, &str)> = None;
    let word_len = word.chars().count();
    for candidate in candidates {
        let candidate_len = candidate.chars().count();
        let longest = candidate_len.max(word_len);
        // One- and two-letter names (`E`, `I`, `l1`, `kf`) only match up to case.
        let limit = if longest <= 2 { 0 } else { (longest / 3).max(1) };
        // The distance is at least the difference of the lengths: a word far longer than
        // every candidate is never compared (issue 29: a 15 MB unknown key took 23 s).
        if word_len.abs_diff(candidate_len) > limit {
            continue;
        }
        let distance = strsim::damerau_levenshtein(&lower, &candidate.to_ascii_lowercase());
        if distance <= limit && best.is_none_or(|(d, _)| distance < d) {
            best = Some((distance, candidate));
        }
    }
    best.map(|(_, c)| c)
}

/// `text` as a message shows it: cut to its first 60 characters, with its length, when
/// longer than 120 (a 15 MB key or a 100 000-character value is not printed whole).
pub fn shortened(text: &str) -> std::borrow::Cow<'_, str> {
    let length = text.chars().count();
    if length > 120 {
        format!("{}… ({length} characters)", text.chars().take(60).collect::<String>()).into()
    } else {
        text.into()
    }
}

/// "`a`, `b` or `c`".
pub(crate) fn quoted_list(items: &[&str]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("`{s}`")).collect();
    match quoted.len() {
        0 => String::new(),
        1 => quoted[0].clone(),
        n => format!("{} or {}", quoted[..n - 1].join(", "), quoted[n - 1]),
    }
}

/// A number as a user would write it in TOML: `nan`, `inf`, `1e20`, `0.005`, `30`.
pub(crate) fn fmt_number(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".to_string() } else { "-inf".to_string() }
    } else if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_find_typos_and_case() {
        let keys = ["spans", "modes", "elements_per_span", "E", "I"];
        assert_eq!(suggest("spnas", keys), Some("spans"));
        assert_eq!(suggest("elements_per_spam", keys), Some("elements_per_span"));
        assert_eq!(suggest("e", keys), Some("E"));
        assert_eq!(suggest("colour", keys), None);
    }

    #[test]
    fn numbers_are_shown_as_toml() {
        assert_eq!(fmt_number(f64::NAN), "nan");
        assert_eq!(fmt_number(f64::NEG_INFINITY), "-inf");
        assert_eq!(fmt_number(1e20), "1e20");
        assert_eq!(fmt_number(0.005), "0.005");
        assert_eq!(fmt_number(30.0), "30");
        assert_eq!(fmt_number(1e5), "1e5");
        assert_eq!(fmt_number(99999.0), "99999");
    }
}
