//! `vbi reproduce` writes a complete, self-contained report (issue 5's structure check).

use std::collections::HashSet;
use std::process::Command;

fn vbi() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vbi"))
}

/// Every `href="..."` and `src="..."` value of the page.
fn links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for key in ["href=\"", "src=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(key) {
            rest = &rest[i + key.len()..];
            let end = rest.find('"').unwrap();
            out.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    out
}

/// The text of every `<td>` cell.
fn cells(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find("<td") {
        rest = &rest[i..];
        let open_end = rest.find('>').unwrap();
        let close = rest.find("</td>").unwrap();
        out.push(rest[open_end + 1..close].trim().to_string());
        rest = &rest[close..];
    }
    out
}

/// One reproduce run with few samples, checked for structure: every figure and table the
/// page links exists beside it, every inline SVG and SVG copy parses as XML, no table
/// cell is empty, NaN or infinite, the page loads nothing from outside, and Tables 2–4
/// have all 27 cells for each of the three input models plus the paper's values.
#[test]
fn reproduce_writes_a_complete_self_contained_report() {
    let dir = std::env::temp_dir().join(format!("vbi-reproduce-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = vbi().args(["reproduce", "--samples", "16", "--quiet", "--out"]).arg(&dir).output().unwrap();
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();

    // Links resolve to files beside the page (or to anchors in it); nothing external.
    let ids: HashSet<String> = html
        .match_indices(" id=\"")
        .map(|(i, _)| {
            let rest = &html[i + 5..];
            rest[..rest.find('"').unwrap()].to_string()
        })
        .collect();
    for link in links(&html) {
        if let Some(anchor) = link.strip_prefix('#') {
            assert!(ids.contains(anchor), "dangling anchor #{anchor}");
        } else if link.starts_with("http://www.w3.org/") {
            // An SVG namespace, not a reference.
        } else {
            assert!(!link.contains("://"), "external reference {link}");
            assert!(dir.join(&link).is_file(), "missing file {link}");
        }
    }
    assert!(!html.contains("<script"), "the report must not need scripts");

    // Inline SVGs parse as XML; every figure of the paper's list is there with copies.
    let mut svgs = 0;
    let mut rest = html.as_str();
    while let Some(i) = rest.find("<svg") {
        let end = rest[i..].find("</svg>").unwrap() + i + "</svg>".len();
        roxmltree::Document::parse(&rest[i..end]).expect("inline SVG parses");
        svgs += 1;
        rest = &rest[end..];
    }
    for id in
        ["fig2ab", "fig2cd", "fig3a", "fig3b", "fig5", "fig6a", "fig6b", "fig7", "fig9a", "fig9b", "fig10", "fig12"]
    {
        assert!(ids.contains(id), "figure {id} missing");
        assert!(dir.join(format!("{id}.png")).is_file(), "{id}.png missing");
        let svg = std::fs::read_to_string(dir.join(format!("{id}.svg"))).unwrap();
        roxmltree::Document::parse(&svg).expect("SVG copy parses");
    }
    assert!(svgs >= 12, "{svgs} inline SVGs");

    // No empty, NaN or infinite table cell.
    let all = cells(&html);
    assert!(all.len() > 300, "{} cells", all.len());
    for c in &all {
        let lower = c.to_lowercase();
        assert!(!c.is_empty(), "empty cell");
        assert!(!lower.contains("nan") && !lower.contains("inf"), "bad cell {c}");
    }

    // Tables 2–4: 9 rows each × (stationary, non-stationary, spatial) = 27 cells per model
    // over the three tables, each with the paper's values beside them.
    let mut per_model = [0usize; 3];
    for t in ["table2", "table3", "table4"] {
        let text = std::fs::read_to_string(dir.join(format!("{t}.csv"))).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows.len(), 10, "{t}: header + 9 rows");
        for row in &rows[1..] {
            let f = split_csv(row);
            // v0, a, stationary, paper, inside, non-stationary, paper, inside, spatial, difference
            assert_eq!(f.len(), 10, "{t}: {row}");
            for (k, col) in [(0usize, 2usize), (1, 5), (2, 8)] {
                let mean: f64 = f[col].split_whitespace().next().unwrap().parse().unwrap();
                assert!(mean.is_finite());
                per_model[k] += 1;
            }
            for col in [3, 6] {
                let paper: f64 = f[col].parse().unwrap();
                assert!(paper > 0.0 && paper < 1.0, "paper value {paper}");
            }
            for col in [4, 7] {
                assert!(f[col] == "yes" || f[col] == "no");
            }
        }
    }
    assert_eq!(per_model, [27, 27, 27]);
    assert!(dir.join("table5.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// RFC 4180 fields of one line.
fn split_csv(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}
