//! Stage 2: raw structs → validated domain types, with diagnostics naming the key
//! path, the value and what is allowed.

pub(crate) mod bridge;
pub(crate) mod motion;
pub(crate) mod road;
pub(crate) mod traffic;
pub(crate) mod vehicle;

use std::ops::Range;

use crate::document::Ctx;
use crate::error::{ErrorKind, ScenarioError, ScenarioWarning, fmt_number, quoted_list, suggest};
use crate::raw::S;

pub(crate) type Res<T> = Result<T, ScenarioError>;

/// Lower bound of a quantity.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Lower {
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// ≥ the value.
    AtLeast(f64),
    /// ≥ −max.
    Symmetric,
}

/// A physical quantity: its name, unit, lower bound and largest plausible value.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quantity {
    pub what: &'static str,
    pub unit: &'static str,
    pub lower: Lower,
    pub max: f64,
    /// Why values above `max` are refused, when it is not physical absurdity.
    pub why_max: Option<&'static str>,
    /// Why values below the lower bound are refused, when it is not plain physics.
    pub why_min: Option<&'static str>,
}

pub(crate) const fn q(what: &'static str, unit: &'static str, lower: Lower, max: f64) -> Quantity {
    Quantity { what, unit, lower, max, why_max: None, why_min: None }
}

impl Quantity {
    /// The same quantity with a specific reason for its upper limit.
    pub const fn because(self, why_max: &'static str) -> Quantity {
        Quantity { why_max: Some(why_max), ..self }
    }

    /// The same quantity with a specific reason for its lower limit.
    pub const fn because_low(self, why_min: &'static str) -> Quantity {
        Quantity { why_min: Some(why_min), ..self }
    }
}

impl Quantity {
    /// "> 0 and ≤ 5000 m".
    pub fn allowed(&self) -> String {
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        let max = fmt_number(self.max);
        match self.lower {
            Lower::Positive => format!("> 0 and ≤ {max}{unit}"),
            Lower::NonNegative => format!("≥ 0 and ≤ {max}{unit}"),
            Lower::AtLeast(a) => format!("≥ {} and ≤ {max}{unit}", fmt_number(a)),
            Lower::Symmetric => format!("between -{max} and {max}{unit}"),
        }
    }
}

/// Warnings collected during validation.
#[derive(Default)]
pub(crate) struct Warnings(pub Vec<ScenarioWarning>);

impl Warnings {
    pub fn push(&mut self, ctx: &Ctx, path: &str, span: Option<Range<usize>>, message: String, help: Option<String>) {
        let inner = ctx.error(ErrorKind::InvalidValue, path, span, message, "here", help);
        self.0.push(ScenarioWarning { inner });
    }
}

impl Ctx {
    /// Check `x` (written at `path`, `span`) against `quantity`.
    pub fn check(&self, path: &str, span: Range<usize>, x: f64, quantity: &Quantity) -> Res<f64> {
        let shown = fmt_number(x);
        let what = quantity.what;
        if !x.is_finite() {
            return Err(self.error(
                ErrorKind::InvalidValue,
                path,
                Some(span),
                format!("`{path}` = {shown} is not a finite number: {what} must be {}", quantity.allowed()),
                "not a finite number",
                Some("nan and inf are valid TOML but not valid here; give a finite number".into()),
            ));
        }
        let too_low = match quantity.lower {
            Lower::Positive => x <= 0.0,
            Lower::NonNegative => x < 0.0,
            Lower::AtLeast(a) => x < a,
            Lower::Symmetric => x < -quantity.max,
        };
        if too_low {
            let label = match quantity.lower {
                Lower::Positive => "must be > 0".to_string(),
                Lower::NonNegative => "must be ≥ 0".to_string(),
                Lower::AtLeast(a) => format!("must be ≥ {}", fmt_number(a)),
                Lower::Symmetric => format!("must be ≥ -{}", fmt_number(quantity.max)),
            };
            return Err(self.error(
                ErrorKind::InvalidValue,
                path,
                Some(span),
                format!("`{path}` = {shown} is out of range: {what} must be {}", quantity.allowed()),
                label,
                quantity.why_min.map(str::to_string),
            ));
        }
        if x > quantity.max {
            return Err(self.error(
                ErrorKind::InvalidValue,
                path,
                Some(span),
                format!("`{path}` = {shown} is out of range: {what} must be {}", quantity.allowed()),
                if quantity.why_max.is_some() { "too large" } else { "implausibly large" },
                Some(match quantity.why_max {
                    Some(why) => why.to_string(),
                    None => format!(
                        "values above {}{} are physically absurd for this key; check the units (SI: m, kg, N, s)",
                        fmt_number(quantity.max),
                        if quantity.unit.is_empty() { String::new() } else { format!(" {}", quantity.unit) }
                    ),
                }),
            ));
        }
        Ok(x)
    }

    /// Check a spanned number.
    pub fn num(&self, path: &str, value: &S<f64>, quantity: &Quantity) -> Res<f64> {
        self.check(path, value.span(), *value.get_ref(), quantity)
    }

    /// Check an optional number, or take its default.
    pub fn num_or(&self, path: &str, value: Option<&S<f64>>, default: f64, quantity: &Quantity) -> Res<f64> {
        match value {
            Some(v) => self.num(path, v, quantity),
            None => Ok(default),
        }
    }

    /// Check an optional number.
    pub fn opt_num(&self, path: &str, value: Option<&S<f64>>, quantity: &Quantity) -> Res<Option<f64>> {
        value.map(|v| self.num(path, v, quantity)).transpose()
    }

    /// Check an integer in `[min, max]`.
    pub fn int(&self, path: &str, value: &S<i64>, min: i64, max: i64, what: &str) -> Res<i64> {
        let x = *value.get_ref();
        if x < min || x > max {
            let allowed = if max == i64::MAX {
                format!("a whole number ≥ {min}")
            } else {
                format!("a whole number from {min} to {max}")
            };
            return Err(self.error(
                ErrorKind::InvalidValue,
                path,
                Some(value.span()),
                format!("`{path}` = {x} is out of range: {what} must be {allowed}"),
                if x < min { format!("must be ≥ {min}") } else { format!("must be ≤ {max}") },
                None,
            ));
        }
        Ok(x)
    }

    /// One of the allowed words (exact, or up to case); otherwise an error with the
    /// nearest word suggested.
    pub fn word<'w>(&self, path: &str, value: &S<String>, allowed: &[&'w str]) -> Res<&'w str> {
        let v = value.get_ref();
        if let Some(w) = allowed.iter().find(|w| **w == v.as_str() || w.eq_ignore_ascii_case(v)) {
            return Ok(w);
        }
        let suggestion = suggest(v, allowed.iter().copied());
        let mut help = match suggestion {
            Some(s) => format!("did you mean \"{s}\"? "),
            None => String::new(),
        };
        help.push_str(&format!("allowed: {}", quoted_list(allowed)));
        Err(self.error(
            ErrorKind::InvalidValue,
            path,
            Some(value.span()),
            format!("`{path}` = \"{v}\" is not one of the allowed values {}", quoted_list(allowed)),
            match suggestion {
                Some(s) => format!("unknown value; did you mean \"{s}\"?"),
                None => "unknown value".to_string(),
            },
            Some(help),
        ))
    }

    /// An optional word, or its default.
    pub fn word_or<'w>(
        &self,
        path: &str,
        value: Option<&S<String>>,
        allowed: &[&'w str],
        default: &'w str,
    ) -> Res<&'w str> {
        match value {
            Some(v) => self.word(path, v, allowed),
            None => Ok(default),
        }
    }

    /// An optional word of `table` (matched as by [`Ctx::word`]) as its value, or
    /// `default` if the key is absent: the file's words become typed values here.
    pub fn choice_or<T: Copy>(
        &self,
        path: &str,
        value: Option<&S<String>>,
        table: &[(&'static str, T)],
        default: T,
    ) -> Res<T> {
        let Some(value) = value else {
            return Ok(default);
        };
        let names: Vec<&'static str> = table.iter().map(|(name, _)| *name).collect();
        let word = self.word(path, value, &names)?;
        Ok(table.iter().find(|(name, _)| *name == word).map_or(default, |(_, t)| *t))
    }

    /// A required key is missing from the table at `table_span`.
    pub fn missing(
        &self,
        path: &str,
        table_span: Option<Range<usize>>,
        message: String,
        help: String,
    ) -> ScenarioError {
        self.error(ErrorKind::MissingKey, path, table_span, message, format!("`{path}` is missing here"), Some(help))
    }

    /// Two keys contradict each other.
    pub fn conflict(
        &self,
        path: &str,
        span: Option<Range<usize>>,
        message: String,
        label: &str,
        help: String,
    ) -> ScenarioError {
        self.error(ErrorKind::Conflict, path, span, message, label, Some(help))
    }
}

/// A number, or a `[start, end]` pair for a tapered segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Ends {
    Constant(f64),
    Taper(f64, f64),
}

impl Ends {
    pub fn start(self) -> f64 {
        match self {
            Self::Constant(c) => c,
            Self::Taper(a, _) => a,
        }
    }
    pub fn end(self) -> f64 {
        match self {
            Self::Constant(c) => c,
            Self::Taper(_, b) => b,
        }
    }
    pub fn is_tapered(self) -> bool {
        matches!(self, Self::Taper(..))
    }
    /// Value at t ∈ [0, 1] (linear).
    pub fn at(self, t: f64) -> f64 {
        self.start() + t * (self.end() - self.start())
    }
}

fn value_as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn type_name(v: &toml::Value) -> &'static str {
    v.type_str()
}

impl Ctx {
    /// A number or a `[start, end]` pair of numbers, each checked against `quantity`.
    pub fn ends(&self, path: &str, value: &S<toml::Value>, quantity: &Quantity) -> Res<Ends> {
        let span = value.span();
        let wrong = |found: String| {
            self.error(
                ErrorKind::WrongType,
                path,
                Some(span.clone()),
                format!("`{path}` has the wrong type: expected a number or a [start, end] pair of numbers, found {found}"),
                "expected a number or [start, end]",
                Some(format!(
                    "{} {}: write one number for a uniform segment, or [start, end] for a linear taper from `from` to `to`",
                    quantity.what,
                    if quantity.unit.is_empty() { String::new() } else { format!("({})", quantity.unit) }
                )),
            )
        };
        match value.get_ref() {
            toml::Value::Array(items) => {
                if items.len() != 2 {
                    return Err(wrong(format!("an array of {} values", items.len())));
                }
                let mut pair = [0.0; 2];
                for (k, item) in items.iter().enumerate() {
                    let Some(x) = value_as_number(item) else {
                        return Err(wrong(format!("an array holding a {}", type_name(item))));
                    };
                    pair[k] = self.check(&format!("{path}[{k}]"), span.clone(), x, quantity)?;
                }
                Ok(Ends::Taper(pair[0], pair[1]))
            }
            other => match value_as_number(other) {
                Some(x) => Ok(Ends::Constant(self.check(path, span.clone(), x, quantity)?)),
                None => Err(wrong(format!("{} {}", type_name(other), other))),
            },
        }
    }
}
