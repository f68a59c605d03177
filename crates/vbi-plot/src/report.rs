//! The self-contained HTML report: one page, inline CSS and SVG, links to CSV and PNG copies.

use std::path::{Path, PathBuf};

use crate::chart::Chart;
use crate::error::PlotError;
use crate::fsio::write_atomic;
use crate::html::escape;
use crate::render::render_svg;
use crate::table::Table;

/// A figure of the report: an inline SVG and the file name of its PNG copy.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Identifier: the HTML anchor (letters, digits, `-`, `_`).
    pub id: String,
    /// What the figure shows (plain text).
    pub caption: String,
    /// The SVG document, inlined into the page.
    pub svg: String,
    /// File name of the PNG copy, relative to the page, e.g. "deflection.png".
    pub png_file: String,
}

impl Figure {
    /// A figure drawn from a chart, with the PNG copy named `<id>.png` (write that file with
    /// [`crate::write_chart_files`] into the report's directory).
    pub fn from_chart(id: impl Into<String>, caption: impl Into<String>, chart: &Chart) -> Result<Self, PlotError> {
        let id = id.into();
        let png_file = format!("{id}.png");
        Ok(Self { id, caption: caption.into(), svg: render_svg(chart)?, png_file })
    }
}

/// A section of the report: its text, then its figures, then its tables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// Paragraphs; each may contain simple inline HTML (`<em>`, `<code>`, `<sub>`, …), inserted as is.
    pub paragraphs: Vec<String>,
    /// Figures, numbered through the whole report.
    pub figures: Vec<Figure>,
    /// Tables, numbered through the whole report.
    pub tables: Vec<Table>,
}

impl Section {
    /// An empty section.
    pub fn new(heading: impl Into<String>) -> Self {
        Self { heading: heading.into(), ..Self::default() }
    }

    /// Appends a paragraph (may contain simple inline HTML).
    pub fn with_paragraph(mut self, paragraph: impl Into<String>) -> Self {
        self.paragraphs.push(paragraph.into());
        self
    }

    /// Appends a figure.
    pub fn with_figure(mut self, figure: Figure) -> Self {
        self.figures.push(figure);
        self
    }

    /// Appends a table.
    pub fn with_table(mut self, table: Table) -> Self {
        self.tables.push(table);
        self
    }
}

/// A report: a title, a subtitle and sections.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Title (plain text).
    pub title: String,
    /// Subtitle (plain text), e.g. the scenario and the date of the run.
    pub subtitle: String,
    /// Sections, in order.
    pub sections: Vec<Section>,
}

/// Percent-encodes a relative file name for an `href` (keeps letters, digits and `-._~/`).
fn href(file: &str) -> String {
    let mut out = String::new();
    for b in file.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The SVG prepared for inlining: no XML prolog or doctype, and an accessible name.
fn inline_svg(svg: &str, label: &str) -> String {
    let mut body = svg.trim_start();
    if body.starts_with("<?xml") {
        body = body.find("?>").map(|i| body[i + 2..].trim_start()).unwrap_or(body);
    }
    if body.starts_with("<!DOCTYPE") {
        body = body.find('>').map(|i| body[i + 1..].trim_start()).unwrap_or(body);
    }
    match body.strip_prefix("<svg") {
        Some(rest) => format!("<svg role=\"img\" aria-label=\"{}\"{rest}", escape(label)),
        None => body.to_string(),
    }
}

const CSS: &str = r#"
:root { color-scheme: light; }
* { box-sizing: border-box; }
body { margin: 0; background: #f4f5f7; color: #1d1f23;
  font: 16px/1.55 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; }
.wrap { max-width: 1400px; margin: 0 auto; padding: 0 24px; }
header.top { background: #fff; border-bottom: 1px solid #dde0e4; padding: 28px 0 22px; }
h1 { font-size: 28px; line-height: 1.25; margin: 0 0 6px; }
.subtitle { color: #50555c; margin: 0; }
nav.toc { background: #fff; border: 1px solid #dde0e4; border-radius: 6px; padding: 12px 22px 10px; margin: 24px 0; }
nav.toc h2 { font-size: 13px; letter-spacing: .08em; text-transform: uppercase; color: #50555c; margin: 0 0 4px; border: 0; padding: 0; }
nav.toc ol { margin: 0; padding-left: 22px; columns: 2; column-gap: 40px; }
nav.toc a { color: #0b5cad; text-decoration: none; }
nav.toc a:hover { text-decoration: underline; }
nav.toc .count { color: #7a8088; font-size: 13px; }
section { background: #fff; border: 1px solid #dde0e4; border-radius: 6px; padding: 6px 28px 18px; margin: 0 0 24px; }
section > h2 { font-size: 21px; margin: 14px 0 10px; padding-bottom: 6px; border-bottom: 1px solid #eceef1; }
p { margin: 8px 0; max-width: 78ch; }
code { font-size: 14px; background: #f1f3f5; padding: 1px 4px; border-radius: 3px; }
figure { margin: 18px 0 22px; }
.plot svg { display: block; width: 100%; max-width: 900px; height: auto; margin: 0 auto; }
figcaption { font-size: 14.5px; color: #3d4248; max-width: 900px; margin: 6px auto 0; }
figure.table figcaption { margin: 0 0 8px; max-width: none; }
.table-wrap { overflow-x: auto; max-width: 100%; }
table { border-collapse: separate; border-spacing: 0; font-size: 14px; font-variant-numeric: tabular-nums; margin: 0 auto 0 0; }
caption { caption-side: top; text-align: left; font-size: 14.5px; color: #3d4248; padding: 0 0 6px; }
th, td { padding: 5px 6px; border-bottom: 1px solid #e4e7ea; vertical-align: top; }
th { overflow-wrap: normal; hyphens: manual; min-width: 3.5em; }
th:first-child, td:first-child { position: sticky; left: 0; z-index: 1; background: #fff; box-shadow: 1px 0 0 #e4e7ea; }
th:first-child { background: #f0f2f4; }
tbody tr:nth-child(even) td:first-child { background: #fafbfc; }
th.num { text-align: right; }
th { background: #f0f2f4; text-align: left; font-weight: 600; border-bottom: 1px solid #cfd4d9; }
td.num { text-align: right; }
td.invalid { color: #8a4b00; }
p.note { font-size: 13.5px; color: #50555c; margin: 6px 0 0; }
td.none { text-align: center; color: #8a9096; }
tbody tr:nth-child(even) { background: #fafbfc; }
a.file { font-size: 12.5px; color: #0b5cad; border: 1px solid #c6d3e3; border-radius: 4px; padding: 0 6px; margin-left: 6px; text-decoration: none; white-space: nowrap; }
a.file:hover { background: #eef4fb; }
footer { color: #7a8088; font-size: 13px; padding: 0 0 28px; }
@media (max-width: 900px) { .wrap { padding: 0 10px; } section { padding: 6px 14px 14px; } th, td { padding: 4px 5px; font-size: 13px; } }
@media print { body { background: #fff; } section, nav.toc { border: 0; padding: 0; } a.file { display: none; } }
"#;

/// Renders the report as one self-contained HTML page: inline CSS, inline SVG figures, a table of
/// contents, figures and tables numbered through the report, each table linked to its CSV copy
/// `<id>.csv` and each figure to its PNG copy. Nothing is loaded from elsewhere, so the file opens
/// offline on its own (the CSV and PNG copies are only links).
pub fn render_html(report: &Report) -> String {
    let mut out = String::with_capacity(64 * 1024);
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!("<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n", escape(&report.title)));
    out.push_str("<header class=\"top\"><div class=\"wrap\">\n");
    out.push_str(&format!("<h1>{}</h1>\n", escape(&report.title)));
    if !report.subtitle.is_empty() {
        out.push_str(&format!("<p class=\"subtitle\">{}</p>\n", escape(&report.subtitle)));
    }
    out.push_str("</div></header>\n<main class=\"wrap\">\n");

    if !report.sections.is_empty() {
        out.push_str("<nav class=\"toc\" aria-label=\"Contents\"><h2>Contents</h2><ol>\n");
        for (i, s) in report.sections.iter().enumerate() {
            let mut counts = Vec::new();
            if !s.figures.is_empty() {
                counts.push(plural(s.figures.len(), "figure"));
            }
            if !s.tables.is_empty() {
                counts.push(plural(s.tables.len(), "table"));
            }
            let counts = if counts.is_empty() {
                String::new()
            } else {
                format!(" <span class=\"count\">({})</span>", counts.join(", "))
            };
            out.push_str(&format!("<li><a href=\"#section-{}\">{}</a>{counts}</li>\n", i + 1, escape(&s.heading)));
        }
        out.push_str("</ol></nav>\n");
    }

    // A caption that starts with its own number ("Table 2: …", "Fig. 6(a): …", the paper's)
    // keeps it; the others are numbered through the report, with an S (Fig. S1, Table S1)
    // when some captions carry numbers of their own, so that the two never read alike.
    let named = report.sections.iter().any(|s| {
        s.figures.iter().any(|f| own_number(&f.caption).is_some())
            || s.tables.iter().any(|t| own_number(&t.caption).is_some())
    });
    let series = if named { "S" } else { "" };
    let (mut figure_number, mut table_number) = (0, 0);
    for (i, s) in report.sections.iter().enumerate() {
        out.push_str(&format!("<section id=\"section-{}\">\n<h2>{}</h2>\n", i + 1, escape(&s.heading)));
        for p in &s.paragraphs {
            out.push_str(&format!("<p>{}</p>\n", crate::tidy_numbers(p)));
        }
        for f in &s.figures {
            let (label, caption) = match own_number(&f.caption) {
                Some((label, rest)) => (format!("{label}."), capitalized(rest)),
                None => {
                    figure_number += 1;
                    (format!("Fig. {series}{figure_number}."), f.caption.clone())
                }
            };
            out.push_str(&format!("<figure id=\"{}\">\n<div class=\"plot\">\n", escape(&f.id)));
            out.push_str(&inline_svg(&f.svg, &f.caption));
            out.push_str(&format!(
                "\n</div>\n<figcaption><strong>{}</strong> {}",
                escape(&label),
                escape(&crate::tidy_numbers(&caption))
            ));
            if !f.png_file.is_empty() {
                out.push_str(&format!(" <a class=\"file\" href=\"{}\">PNG</a>", escape(&href(&f.png_file))));
            }
            out.push_str("</figcaption>\n</figure>\n");
        }
        for t in &s.tables {
            let label = match own_number(&t.caption) {
                Some((label, _)) => format!("{label}."),
                None => {
                    table_number += 1;
                    format!("Table {series}{table_number}.")
                }
            };
            out.push_str(&t.report_html(&label, &href(&format!("{}.csv", t.id))));
        }
        out.push_str("</section>\n");
    }
    out.push_str("</main>\n<footer class=\"wrap\">Made by vbi. Figures are inline SVG; the PNG and CSV links point to copies beside this page.</footer>\n</body>\n</html>\n");
    out
}

/// The number a caption gives itself, and the rest: "Table 2: impact factor" → ("Table 2",
/// "impact factor"); "Fig. 6(a): …" → ("Fig. 6(a)", "…"). Only "Table N" and "Fig. N", with an
/// optional parenthesised part such as "(a, b)", directly followed by ": ".
pub(crate) fn own_number(caption: &str) -> Option<(&str, &str)> {
    let rest = caption.strip_prefix("Table ").or_else(|| caption.strip_prefix("Fig. "))?;
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return None;
    }
    let mut after = &rest[digits..];
    if let Some(paren) = after.strip_prefix('(') {
        let close = paren.find(')')?;
        if paren[..close].contains(':') {
            return None;
        }
        after = &paren[close + 1..];
    }
    let body = after.strip_prefix(": ")?;
    let label = &caption[..caption.len() - after.len()];
    Some((label, body))
}

/// The text with its first letter in upper case ("impact factor" → "Impact factor").
pub(crate) fn capitalized(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 { format!("1 {word}") } else { format!("{n} {word}s") }
}

/// Writes `<dir>/index.html` and each table's `<dir>/<id>.csv` atomically (creating `dir`);
/// returns the paths written. The figures' PNG copies are the caller's (see
/// [`crate::write_chart_files`]).
pub fn write_report(report: &Report, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io { path: dir.to_path_buf(), source })?;
    let mut written = Vec::new();
    for t in report.sections.iter().flat_map(|s| &s.tables) {
        let path = dir.join(format!("{}.csv", t.id));
        write_atomic(&path, t.to_csv().as_bytes())?;
        written.push(path);
    }
    let index = dir.join("index.html");
    write_atomic(&index, render_html(report).as_bytes())?;
    written.push(index);
    Ok(written)
}
