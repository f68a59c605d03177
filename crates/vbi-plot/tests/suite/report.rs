//! The HTML report: self-contained, every figure and table present and linked, inline SVGs
//! well-formed, no empty or non-finite table cell shown.

use vbi_plot::{Chart, Figure, Report, Section, Series, Table, render_html, write_report};

fn chart(title: &str) -> Chart {
    let x: Vec<f64> = (0..50).map(|i| i as f64).collect();
    let y: Vec<f64> = x.iter().map(|v| (v * 0.2).cos()).collect();
    Chart::new(title, "Time (s)", "Deflection (mm, positive down)").with_series(Series::new("probe 1", x, y))
}

fn sample_report() -> Report {
    let table_with_holes = Table::new(
        "impact_factors",
        "Impact factors (mean ± sem)",
        vec!["Speed (m/s)".into(), "Impact factor (–)".into(), "Note".into()],
    )
    .with_row(vec!["10".into(), "0.061".into(), "".into()])
    .with_row(vec!["20".into(), "NaN".into(), "lift-off".into()])
    .with_row(vec!["30".into(), "-inf".into(), "Inf".into()])
    .with_row(vec!["40".into()]);
    let modes = Table::new("modes", "Natural frequencies", vec!["Mode".into(), "ω (rad/s)".into()])
        .with_row(vec!["1".into(), "38.98".into()]);
    Report {
        title: "Run <report> & more".into(),
        subtitle: "example 1, 20 m/s".into(),
        sections: vec![
            Section::new("Time histories")
                .with_paragraph("The impact factor <em>I</em> at midspan.")
                .with_figure(Figure::from_chart("deflection", "Deflection at midspan.", &chart("Deflection")).unwrap())
                .with_figure(Figure::from_chart("forces", "Contact forces.", &chart("Forces")).unwrap())
                .with_table(table_with_holes),
            Section::new("Bridge").with_table(modes),
        ],
    }
}

/// The inline `<svg …>…</svg>` documents of a page.
fn inline_svgs(html: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find("<svg") {
        let end = rest[start..].find("</svg>").expect("unclosed <svg>") + start + "</svg>".len();
        out.push(&rest[start..end]);
        rest = &rest[end..];
    }
    out
}

/// Text of every `<td>` cell.
fn cells(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find("<td") {
        let open_end = rest[start..].find('>').expect("unclosed <td") + start + 1;
        let close = rest[open_end..].find("</td>").expect("no </td>") + open_end;
        out.push(rest[open_end..close].to_string());
        rest = &rest[close..];
    }
    out
}

#[test]
fn every_figure_and_table_is_there_with_its_file_link() {
    let report = sample_report();
    let html = render_html(&report);
    for id in ["deflection", "forces", "impact_factors", "modes"] {
        assert!(html.contains(&format!("id=\"{id}\"")), "no element with id {id}");
    }
    assert!(html.contains("href=\"deflection.png\"") && html.contains("href=\"forces.png\""), "PNG links");
    assert!(html.contains("href=\"impact_factors.csv\"") && html.contains("href=\"modes.csv\""), "CSV links");
    assert!(html.contains("Fig. 2.") && html.contains("Table 2."), "numbering through the report");
    // Table of contents links to each section.
    assert!(html.contains("href=\"#section-1\"") && html.contains("href=\"#section-2\""));
    assert!(html.contains("id=\"section-1\"") && html.contains("id=\"section-2\""));
    // Title escaped, paragraph HTML kept.
    assert!(html.contains("Run &lt;report&gt; &amp; more"));
    assert!(html.contains("<em>I</em>"));
}

#[test]
fn inline_svgs_parse_as_xml() {
    let html = render_html(&sample_report());
    let svgs = inline_svgs(&html);
    assert_eq!(svgs.len(), 2, "one inline SVG per figure");
    for svg in svgs {
        let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("inline SVG is not XML: {e}"));
        assert_eq!(doc.root_element().attribute("role"), Some("img"));
    }
}

#[test]
fn no_table_cell_is_empty_or_non_finite() {
    let html = render_html(&sample_report());
    let cells = cells(&html);
    // 4 rows × 3 columns + 1 row × 2 columns; short rows are padded.
    assert_eq!(cells.len(), 14);
    for c in &cells {
        let t = c.trim().to_ascii_lowercase();
        assert!(!t.is_empty(), "empty cell");
        assert!(!t.contains("nan") && !t.contains("inf"), "non-finite cell '{c}'");
    }
}

#[test]
fn page_loads_nothing_from_elsewhere() {
    let html = render_html(&sample_report());
    for forbidden in ["<script", "<link", "@import", "url(", "src=\"http", "href=\"http"] {
        assert!(!html.contains(forbidden), "the page must be self-contained: found {forbidden}");
    }
    // The only absolute URL is the SVG namespace name, which nothing fetches.
    let without_namespace = html.replace("http://www.w3.org/2000/svg", "");
    assert!(!without_namespace.contains("http://") && !without_namespace.contains("https://"));
}

#[test]
fn write_report_writes_page_and_csv_copies() {
    let dir = tempfile::tempdir().expect("tempdir");
    let report = sample_report();
    let written = write_report(&report, dir.path()).expect("write");
    assert_eq!(written.len(), 3);
    let page = std::fs::read_to_string(dir.path().join("index.html")).expect("index.html");
    assert_eq!(page, render_html(&report));
    // The CSV copy reads back to the same cells (raw values, including the empty and NaN ones).
    let table = &report.sections[0].tables[0];
    let mut reader =
        csv::ReaderBuilder::new().flexible(true).from_path(dir.path().join("impact_factors.csv")).expect("csv");
    let header: Vec<String> = reader.headers().expect("header").iter().map(String::from).collect();
    assert_eq!(header, table.header);
    let rows: Vec<Vec<String>> =
        reader.records().map(|r| r.expect("record").iter().map(String::from).collect()).collect();
    assert_eq!(rows, table.rows);
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

/// Issue 15: the report read "Table 3. Table 2: …". A caption that carries its own (the
/// paper's) number keeps it as its label; the other figures and tables are numbered S1, S2, …
/// so that no two labels read alike.
#[test]
fn issue_15_paper_numbers_are_labels_and_the_rest_are_numbered_apart() {
    let report = Report {
        title: "t".into(),
        subtitle: String::new(),
        sections: vec![
            Section::new("s")
                .with_figure(Figure::from_chart("f1", "Fig. 6(a): the paper's figure", &chart("a")).unwrap())
                .with_figure(Figure::from_chart("f2", "A figure of our own", &chart("b")).unwrap())
                .with_table(Table::new("t1", "Overview of the findings", vec!["a".into()]).with_row(vec!["1".into()]))
                .with_table(Table::new("t2", "Table 2: impact factor", vec!["a".into()]).with_row(vec!["1".into()]))
                .with_table(Table::new("t3", "Table 3 (Average road) under two scalings", vec!["a".into()])),
        ],
    };
    let html = render_html(&report);
    for wanted in [
        "<strong>Fig. 6(a).</strong> The paper&#39;s figure",
        "<strong>Fig. S1.</strong> A figure of our own",
        "<strong>Table S1.</strong> Overview of the findings",
        "<strong>Table 2.</strong> Impact factor",
        // "Table 3 (…) under …" does not give itself a number: no ": " after it.
        "<strong>Table S2.</strong> Table 3 (Average road)",
    ] {
        assert!(html.contains(wanted), "missing {wanted}");
    }
    assert!(!html.contains("Table 2: "), "the number is not repeated");
}

/// Issue 15: a cell with more than 5 % lift-off is marked, and the table says what the mark means.
#[test]
fn issue_15_marked_cells_are_flagged_with_a_note() {
    let mark = vbi_plot::INVALID_MARK;
    let t = Table::new("t", "c", vec!["v0".into(), "I".into()])
        .with_row(vec!["5".into(), "0.305 ± 0.031".into()])
        .with_row(vec!["15".into(), format!("0.988 ± 0.120 {mark}")]);
    let html = render_html(&Report { sections: vec![Section::new("s").with_table(t)], ..Report::default() });
    assert!(html.contains("<td class=\"num invalid\""), "{html}");
    assert!(html.contains("samples lift a wheel off the deck"), "the note under the table");
    // "a ± b" and the mark never break across lines.
    assert!(html.contains("0.305\u{a0}±\u{a0}0.031"));
    assert!(html.contains(&format!("0.120\u{a0}{mark}")));
    // A table without marks has no note.
    let plain = render_html(&sample_report());
    assert!(!plain.contains("samples lift a wheel off the deck"));
}

/// Issue 15: tables were clipped on the right at every window width. They scroll inside
/// their own box, with the first column sticky, and the page is wide enough for them.
#[test]
fn issue_15_tables_scroll_in_their_own_box_with_a_sticky_first_column() {
    let html = render_html(&sample_report());
    assert!(html.contains(".table-wrap { overflow-x: auto;"));
    assert!(html.contains("th:first-child, td:first-child { position: sticky; left: 0;"));
    assert!(!html.contains("max-width: 1100px"));
}
