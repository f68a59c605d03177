//! Tables with a CSV copy and an HTML rendering.

use crate::html::escape;

/// A table of text cells. Numbers are formatted by the caller (see [`crate::format_number`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Identifier: the HTML anchor and the CSV file name `<id>.csv` (use letters, digits, `-`, `_`).
    pub id: String,
    /// What the table shows.
    pub caption: String,
    /// Column headings, with units, e.g. "Speed (m/s)".
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with its column headings.
    pub fn new(id: impl Into<String>, caption: impl Into<String>, header: Vec<String>) -> Self {
        Self { id: id.into(), caption: caption.into(), header, rows: Vec::new() }
    }

    /// Appends a row.
    pub fn with_row(mut self, row: Vec<String>) -> Self {
        self.rows.push(row);
        self
    }

    /// The table as RFC 4180 CSV: the header line, then one line per row, `\n` line ends; cells
    /// with a comma, quote or line break are quoted.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for row in std::iter::once(&self.header).chain(&self.rows) {
            let cells: Vec<String> = row.iter().map(|c| csv_cell(&crate::tidy_numbers(c))).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// The table for the report: a numbered caption above it with a link to the CSV copy, inside
    /// a `<figure id="<id>">`; the table scrolls sideways when too wide.
    pub(crate) fn report_html(&self, prefix: &str, csv_href: &str) -> String {
        let mut out = format!("<figure class=\"table\" id=\"{}\">\n<figcaption>", escape(&self.id));
        let caption = match crate::report::own_number(&self.caption) {
            Some((_, rest)) => crate::report::capitalized(rest),
            None => self.caption.clone(),
        };
        out.push_str(&format!("<strong>{}</strong> {}", escape(prefix), escape(&caption)));
        out.push_str(&format!(" <a class=\"file\" href=\"{}\">CSV</a></figcaption>\n", escape(csv_href)));
        out.push_str("<div class=\"table-wrap\">\n<table>\n");
        self.push_body(&mut out);
        out.push_str("</table>\n</div>\n");
        if self.rows.iter().flatten().any(|c| c.trim_end().ends_with(INVALID_MARK)) {
            out.push_str(&format!("<p class=\"note\">{INVALID_MARK} {}</p>\n", escape(INVALID_NOTE)));
        }
        out.push_str("</figure>\n");
        out
    }

    /// The table as an HTML `<table>` with its caption. Empty cells and cells that read as a
    /// non-finite number ("NaN", "inf") show as "—"; numeric columns are right-aligned.
    pub fn to_html(&self) -> String {
        let mut out = format!("<table id=\"{}\">\n<caption>{}</caption>\n", escape(&self.id), escape(&self.caption));
        self.push_body(&mut out);
        out.push_str("</table>\n");
        out
    }

    fn push_body(&self, out: &mut String) {
        let columns = self.rows.iter().map(Vec::len).chain(std::iter::once(self.header.len())).max().unwrap_or(0);
        // A column is numeric when every cell that is not empty or non-finite reads as a number.
        let numeric: Vec<bool> = (0..columns)
            .map(|i| {
                let mut cells = self
                    .rows
                    .iter()
                    .filter_map(|r| r.get(i))
                    .filter(|c| !c.trim().is_empty() && !is_non_finite_text(c));
                let mut any = false;
                let all = cells.all(|c| {
                    any = true;
                    looks_numeric(c)
                });
                any && all
            })
            .collect();
        out.push_str("<thead><tr>");
        for (i, &is_numeric) in numeric.iter().enumerate() {
            let h = self.header.get(i).map(String::as_str).unwrap_or("");
            let class = if is_numeric { " class=\"num\"" } else { "" };
            out.push_str(&format!("<th scope=\"col\"{class}>{}</th>", escape(h)));
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            out.push_str("<tr>");
            for (i, &is_numeric) in numeric.iter().enumerate() {
                out.push_str(&html_cell(row.get(i).map(String::as_str).unwrap_or(""), is_numeric));
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n");
    }
}

/// The mark of a cell outside the model's validity (the caller appends it to the cell's text).
pub const INVALID_MARK: char = '\u{2020}';
/// The note under a table with marked cells.
pub const INVALID_NOTE: &str = "More than 5 % of this cell's samples lift a wheel off the deck: the always-in-contact model does not hold there, and the value is outside its validity.";

/// Cell text for HTML: escaped, with no line break inside "a ± b" or around the en dash of a
/// range "a–b" (so a cell breaks only between its parts, e.g. before "(0.110–0.279)").
fn cell_text(cell: &str) -> String {
    let text = escape(&crate::tidy_numbers(cell))
        .replace(" ± ", "\u{a0}±\u{a0}")
        .replace(&format!(" {INVALID_MARK}"), &format!("\u{a0}{INVALID_MARK}"))
        .replace("(linear ", "(linear\u{a0}");
    // An interval "[a, b]" never breaks inside its brackets, and a string of signs ("−−+",
    // a trend's sign at each level) never breaks between them (a browser may break after "−").
    let mut out = String::with_capacity(text.len());
    let mut bracket = 0usize;
    let sign = |c: char| matches!(c, '+' | '\u{2212}');
    let mut previous = ' ';
    for c in text.chars() {
        if (sign(previous) && (sign(c) || c == '0')) || (previous == '0' && sign(c)) {
            out.push('\u{2060}');
        }
        previous = c;
        match c {
            '[' => bracket += 1,
            ']' => bracket = bracket.saturating_sub(1),
            _ => {}
        }
        if c == '–' {
            out.push_str("\u{2060}–\u{2060}");
        } else if c == ' ' && bracket > 0 {
            out.push('\u{a0}');
        } else {
            out.push(c);
        }
    }
    out
}

fn csv_cell(cell: &str) -> String {
    if cell.contains([',', '"', '\n', '\r']) { format!("\"{}\"", cell.replace('"', "\"\"")) } else { cell.to_string() }
}

/// True for text that spells a non-finite number: nan, inf, infinity (any case, any sign).
fn is_non_finite_text(text: &str) -> bool {
    let t = text.trim().trim_start_matches(['+', '-', '\u{2212}']).to_ascii_lowercase();
    matches!(t.as_str(), "nan" | "inf" | "infinity")
}

fn looks_numeric(text: &str) -> bool {
    let t = text.trim().trim_start_matches(['+', '-', '\u{2212}']);
    t.starts_with(|c: char| c.is_ascii_digit() || c == '.')
        && t.chars().all(|c| !c.is_alphabetic() || c == 'e' || c == 'E')
}

fn html_cell(cell: &str, numeric_column: bool) -> String {
    if cell.trim().is_empty() {
        "<td class=\"none\">\u{2014}</td>".to_string()
    } else if is_non_finite_text(cell) {
        "<td class=\"none\" title=\"not a finite number\">\u{2014}</td>".to_string()
    } else {
        let mut classes = Vec::new();
        if numeric_column {
            classes.push("num");
        }
        if cell.trim_end().ends_with(INVALID_MARK) {
            classes.push("invalid");
        }
        let class = if classes.is_empty() { String::new() } else { format!(" class=\"{}\"", classes.join(" ")) };
        let title = if cell.trim_end().ends_with(INVALID_MARK) {
            " title=\"outside the model's validity: more than 5 % of samples lift off\""
        } else {
            ""
        };
        format!("<td{class}{title}>{}</td>", cell_text(cell))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_only_when_needed() {
        let t = Table::new("t", "c", vec!["a".into(), "b, c".into()]).with_row(vec!["1".into(), "say \"hi\"".into()]);
        assert_eq!(t.to_csv(), "a,\"b, c\"\n1,\"say \"\"hi\"\"\"\n");
    }

    #[test]
    fn html_hides_empty_and_non_finite_cells() {
        let t = Table::new("t", "c", vec!["a".into(), "b".into(), "c".into()]).with_row(vec!["NaN".into(), "".into()]);
        let html = t.to_html();
        assert_eq!(html.matches("\u{2014}").count(), 3, "{html}");
        assert!(!html.contains("NaN"));
    }
}
