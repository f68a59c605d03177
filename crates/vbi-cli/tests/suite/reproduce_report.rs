//! `vbi reproduce` writes a complete, self-contained report (issue 5's structure check;
//! issue 11's computed comparisons, load-transfer and entry-state tables).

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
            // v0, a, stationary, paper, inside, non-stationary, paper, inside, spatial
            assert_eq!(f.len(), 9, "{t}: {row}");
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
                // "reproduced (p05–p95)", "modelling-choice (…)": the class of the paper's
                // single realization against the spread of our single samples.
                let class = f[col].split(" (").next().unwrap();
                assert!(CLASSES.contains(&class), "{t}: {}", f[col]);
                assert!(f[col].contains('–'), "{t}: {}", f[col]);
            }
        }
    }
    assert_eq!(per_model, [27, 27, 27]);
    assert!(dir.join("table5.csv").is_file());

    // Issue 11: the new tables and section, and no agreement claim untied to numbers.
    for id in [
        "comparisons",
        "fig12_phase",
        "deceleration",
        "tables24_trends",
        "tables24_contrast",
        "table5_trends",
        "fig12_rise_time",
        "load_transfer",
        "entry_state",
    ] {
        assert!(ids.contains(id), "table {id} missing");
        assert!(dir.join(format!("{id}.csv")).is_file(), "{id}.csv missing");
    }
    assert!(html.contains("Beyond the paper — the vehicle&#39;s state at entry"), "entry-state section missing");
    check_comparisons(&dir);
    check_conclusions(&html);
    check_figure_validity(&dir);
    check_phase_split(&dir);
    check_load_transfer(&dir);
    check_entry_state(&dir);
    check_claims(&html);
    check_trend_levels(&dir);
    check_numbering(&html);
    check_lift_off_marks(&dir, &html);
    check_traffic(&dir, &html, &ids);
    check_layout_in_chromium(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The five classes of a comparison with the paper (issue 27).
const CLASSES: [&str; 5] = ["reproduced", "paper-error", "modelling-choice", "unexplained", "unresolved"];

/// Issue 27: trends are compared by value, with the ratio of the slopes and its interval,
/// and the speed trends are computed under both entry states.
fn check_trend_levels(dir: &std::path::Path) {
    for file in ["tables24_trends.csv", "table5_trends.csv"] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        for r in text.lines().skip(1).map(split_csv) {
            assert_eq!(r.len(), 9, "{file}: {r:?}");
            assert!(CLASSES.contains(&r[6].as_str()), "{file}: {r:?}");
            assert!(
                r[3].contains("ratio to the paper's") || r[4].trim_start_matches(['+', '-']) == "0.0000",
                "{file}: {r:?}"
            );
            let chance: f64 = r[5].parse().unwrap();
            assert!((0.0..=1.0).contains(&chance), "{file}: {r:?}");
        }
    }
    let text = std::fs::read_to_string(dir.join("tables24_trends.csv")).unwrap();
    let speed: Vec<Vec<String>> =
        text.lines().skip(1).map(split_csv).filter(|r| r[0].starts_with("I against v0")).collect();
    assert_eq!(speed.len(), 6, "three tables × two time-domain models");
    for r in &speed {
        assert!(r[7].contains("equilibrium entry: ") && r[7].contains("ratio"), "{r:?}");
    }
}

/// Issue 15: "Table 3. Table 2: …". The paper's tables and figures are labelled with their
/// own numbers, the report's own ones S1, S2, …, and no label is followed by a second one.
fn check_numbering(html: &str) {
    for label in [
        "<strong>Table 2.</strong>",
        "<strong>Table 5.</strong>",
        "<strong>Fig. 12.</strong>",
        "<strong>Table S1.</strong>",
    ] {
        assert!(html.contains(label), "missing label {label}");
    }
    for prefix in ["</strong> Table ", "</strong> Fig. "] {
        let mut rest = html;
        while let Some(i) = rest.find(prefix) {
            let after = &rest[i + prefix.len()..];
            // "Table 2: …" or "Fig. 6(a): …" right after a label is a second number.
            let digits = after.bytes().take_while(u8::is_ascii_digit).count();
            let mut tail = &after[digits..];
            if tail.starts_with('(') {
                tail = tail.find(')').map(|j| &tail[j + 1..]).unwrap_or(tail);
            }
            let head: String = after.chars().take(16).collect();
            assert!(!(digits > 0 && tail.starts_with(':')), "a label followed by a second number: …{prefix}{head}…");
            rest = after;
        }
    }
}

/// Issue 15: a cell where more than 5 % of the samples lift off is marked as outside the
/// model's validity. The unilateral-contact table lists the cells with the most lift-off;
/// when one is above 5 %, the report's tables carry the mark and the note.
fn check_lift_off_marks(dir: &std::path::Path, html: &str) {
    let text = std::fs::read_to_string(dir.join("unilateral_contact.csv")).unwrap();
    let worst = text
        .lines()
        .skip(1)
        .map(split_csv)
        .map(|r| r[1].trim_end_matches(" %").parse::<f64>().unwrap())
        .fold(0.0f64, f64::max);
    let marked = ["table2", "table3", "table4", "table5", "fig12_table", "entry_state"]
        .iter()
        .any(|t| std::fs::read_to_string(dir.join(format!("{t}.csv"))).unwrap().contains('\u{2020}'));
    if worst > 5.0 {
        assert!(marked, "a cell with {worst} % lift-off and no mark");
        assert!(html.contains("samples lift a wheel off the deck"), "the marks' note is missing");
    }
}

/// Issue 15: tables were clipped on the right. In headless Chromium, at 1400 and 1024 px,
/// no table is wider than its box (scripts/check-report-layout.sh); skipped, with the reason
/// printed, when Chromium is not installed.
fn check_layout_in_chromium(dir: &std::path::Path) {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check-report-layout.sh");
    let out = Command::new("bash").arg(&script).arg(dir.join("index.html")).args(["1400", "1024"]).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => assert!(stdout.contains("overflowing=0"), "{stdout}"),
        Some(77) => eprintln!("report layout check skipped: {}", stderr.trim()),
        _ => panic!("report layout check failed:\n{stdout}{stderr}"),
    }
}

/// Issue 13: the several-vehicles section, with two trucks' mean I at every spacing beside
/// the single truck, and the braking comparison (checked within the one reproduce run above,
/// so that it adds no second run to CI).
fn check_traffic(dir: &std::path::Path, html: &str, ids: &HashSet<String>) {
    assert!(html.contains("Beyond the paper — several vehicles"), "several-vehicles section missing");
    for id in ["traffic_impact_against_spacing", "traffic_deflection_against_spacing", "traffic_braking_deflection"] {
        assert!(ids.contains(id), "figure {id} missing");
        assert!(dir.join(format!("{id}.png")).is_file() && dir.join(format!("{id}.svg")).is_file(), "{id} copies");
    }
    for id in ["traffic_spacing", "traffic_braking"] {
        assert!(ids.contains(id), "table {id} missing");
        assert!(dir.join(format!("{id}.csv")).is_file(), "{id}.csv missing");
    }
    let text = std::fs::read_to_string(dir.join("traffic_spacing.csv")).unwrap();
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(split_csv).collect();
    let spacings: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(spacings, ["6", "10", "15", "20", "30", "45", "single truck"]);
    for r in &rows {
        // "0.305 ± 0.031", R_sm, R_dm (mm)
        let mean: f64 = r[1].split_whitespace().next().unwrap().parse().unwrap();
        let r_sm: f64 = r[2].parse().unwrap();
        let r_dm: f64 = r[3].parse().unwrap();
        assert!(mean.is_finite() && r_sm > 0.0 && r_dm > 0.0, "{r:?}");
        // I = R_dm/R_sm − 1 per sample, so the mean I is the mean R_dm over R_sm, less 1.
        assert!((mean - (r_dm / r_sm - 1.0)).abs() < 2e-3, "{r:?}");
    }
    for r in &rows[..6] {
        assert!(["higher", "lower", "no difference within the intervals"].contains(&r[5].as_str()), "{r:?}");
    }
    let text = std::fs::read_to_string(dir.join("traffic_braking.csv")).unwrap();
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(split_csv).collect();
    assert_eq!(rows.len(), 2, "the single truck and the pair");
    for r in &rows {
        assert!(["raises I", "lowers I", "no difference within the intervals"].contains(&r[6].as_str()), "{r:?}");
    }
}

/// Issue 27: every comparison with the paper is in comparisons.csv with columns
/// comparison, class, ours, paper, rule, and one of the five classes; the paper errors
/// cite the model notes.
fn check_comparisons(dir: &std::path::Path) {
    let text = std::fs::read_to_string(dir.join("comparisons.csv")).unwrap();
    assert!(text.starts_with("comparison,class,ours,paper,rule\n"), "{}", &text[..80.min(text.len())]);
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(split_csv).collect();
    assert!(rows.len() >= 60, "{} comparisons", rows.len());
    for r in &rows {
        assert_eq!(r.len(), 5, "{r:?}");
        assert!(CLASSES.contains(&r[1].as_str()), "{r:?}");
        assert!(r[2].chars().any(|c| c.is_ascii_digit()), "a comparison without our number: {r:?}");
        assert!(!r[4].is_empty(), "a comparison without its rule: {r:?}");
        if r[1] == "paper-error" {
            assert!(r[4].contains("model notes §"), "a paper error without its section: {r:?}");
        }
    }
    for wanted in [
        "I against a, Table 4",
        "I against v0, Table 4",
        "Fig. 12 at 2/5 L, non-stationary inputs: I against the rise time",
        "Example 1, maximum mid-span deflection",
    ] {
        assert!(rows.iter().any(|r| r[0].starts_with(wanted)), "no comparison {wanted}");
    }
    // The tables' class columns agree with comparisons.csv, row by row.
    for (table, name) in [("table2.csv", "Table 2"), ("table4.csv", "Table 4")] {
        let text = std::fs::read_to_string(dir.join(table)).unwrap();
        for row in text.lines().skip(1).map(split_csv) {
            for (col, model) in [(4usize, "stationary"), (7, "non-stationary")] {
                let key = format!("{name}, v0 = {} m/s, a = {} m/s², {model} inputs", row[0], row[1]);
                let found = rows.iter().find(|r| r[0].starts_with(&key)).unwrap_or_else(|| panic!("{key}"));
                assert!(
                    row[col].starts_with(&found[1]),
                    "{key}: table says {}, comparisons.csv {}",
                    row[col],
                    found[1]
                );
            }
        }
    }
}

/// Issue 27: the report opens with its conclusions: at most 8 computed sentences on the
/// rise time, the braking position, the deceleration, the acceleration, the speed, the
/// road class, the entry state and contact, and the design codes, each with numbers.
fn check_conclusions(html: &str) {
    let start = html.find("What braking and acceleration do to this bridge</h2>").expect("conclusions section");
    let first_section = html.find("<section").unwrap();
    assert!(
        start > first_section && start < html[first_section..].find("</section>").unwrap() + first_section,
        "the conclusions come first"
    );
    let body = &html[start..start + html[start..].find("</section>").unwrap()];
    let items: Vec<&str> = body.split("<li>").skip(1).map(|x| x.split("</li>").next().unwrap()).collect();
    assert!(!items.is_empty() && items.len() <= 8, "{} conclusions", items.len());
    for topic in [
        "Rise time",
        "Braking position",
        "Deceleration",
        "Acceleration",
        "Speed",
        "Road class",
        "Entry state and contact",
        "Design codes",
    ] {
        let item = items
            .iter()
            .find(|i| i.contains(&format!("<b>{topic}:</b>")))
            .unwrap_or_else(|| panic!("no conclusion on {topic}"));
        assert!(item.chars().filter(char::is_ascii_digit).count() >= 4, "{topic}: {item}");
        assert!(
            item.contains("Fig. ") || item.contains("Table") || item.contains("table"),
            "{topic} names no figure or table: {item}"
        );
    }
}

/// Issue 27: every figure has a CSV copy of its data with a `valid` column, and no
/// figure draws a value outside the model's validity (†) as an ordinary point: each
/// linear-contact value marked † in Fig. 10's and Fig. 12's tables is drawn only as an
/// invalid point (valid = false, a hollow marker), and no valid point of its curve.
fn check_figure_validity(dir: &std::path::Path) {
    for id in ["fig2ab", "fig5", "fig6a", "fig6b", "fig7", "fig9a", "fig10", "fig12"] {
        let text = std::fs::read_to_string(dir.join(format!("{id}.csv"))).unwrap();
        assert!(text.starts_with("series,x,y,lower,upper,valid\n"), "{id}.csv");
        for r in text.lines().skip(1).map(split_csv) {
            assert!(r[5] == "true" || r[5] == "false", "{id}: {r:?}");
            if r[0].contains("linear contact") && r[0].contains("invalid") && !r[2].is_empty() {
                assert_eq!(r[5], "false", "{id}: an invalid value drawn as valid: {r:?}");
            }
            if r[5] == "false" {
                assert!(r[0].contains("invalid"), "{id}: an unnamed invalid series: {r:?}");
            }
        }
    }
    // (figure, table, x column, the table's columns that the figure draws as invalid
    // points, the figure's series names for them)
    let fig12_series = ["non-stationary, rise 0.6 s", "non-stationary, rise 0.3 s", "non-stationary, rise 0.0 s"];
    for (figure, table, columns, names) in [
        ("fig12", "fig12_table", vec![2usize, 4, 6], fig12_series.to_vec()),
        ("fig10", "fig10_table", vec![1usize, 2, 3], vec!["stationary", "non-stationary", "spatial"]),
    ] {
        let points: Vec<Vec<String>> = std::fs::read_to_string(dir.join(format!("{figure}.csv")))
            .unwrap()
            .lines()
            .skip(1)
            .map(split_csv)
            .collect();
        let text = std::fs::read_to_string(dir.join(format!("{table}.csv"))).unwrap();
        for row in text.lines().skip(1).map(split_csv) {
            let x: f64 = row[0].parse().unwrap();
            for (col, name) in columns.iter().zip(&names) {
                let cell = &row[*col];
                // The primary (unilateral) value never carries the mark.
                let primary = cell.split(" (linear").next().unwrap();
                assert!(!primary.contains('\u{2020}'), "{table}: a † primary value {cell}");
                let Some(linear) = cell.split("(linear ").nth(1) else { continue };
                if !linear.contains('\u{2020}') {
                    continue;
                }
                let value: f64 = linear.split_whitespace().next().unwrap().parse().unwrap();
                let at_x =
                    |r: &Vec<String>| r[1].parse::<f64>().is_ok_and(|v| (v - x).abs() < 1e-9) && !r[2].is_empty();
                let drawn: Vec<&Vec<String>> = points
                    .iter()
                    .filter(|r| {
                        r[0].starts_with(&format!("{name}:"))
                            && r[0].contains("linear contact")
                            && at_x(r)
                            && (r[2].parse::<f64>().unwrap() - value).abs() < 6e-4
                    })
                    .collect();
                assert!(!drawn.is_empty(), "{figure}: the invalid value {value} of {name} at {x} is not drawn");
                assert!(drawn.iter().all(|r| r[5] == "false"), "{figure}: {name} at {x}: {drawn:?}");
            }
        }
    }
}

/// Issue 27: Fig. 12's phase split. For each braking position and rise time, the share of
/// samples that peak after the stop is a percentage, and I up to the stop is never larger
/// than I over the whole run (each sample's run to the stop is the first part of its run).
fn check_phase_split(dir: &std::path::Path) {
    let phase: Vec<Vec<String>> =
        std::fs::read_to_string(dir.join("fig12_phase.csv")).unwrap().lines().skip(1).map(split_csv).collect();
    assert_eq!(phase.len(), 33, "11 braking positions × 3 rise times");
    let mean = |cell: &str| cell.split_whitespace().next().unwrap().parse::<f64>().unwrap();
    let mut stopping = 0;
    for p in &phase {
        let Ok(share) = p[2].trim_end_matches(" %").parse::<f64>() else { continue };
        stopping += 1;
        assert!((0.0..=100.0).contains(&share), "{p:?}");
        assert!(mean(&p[5]) <= mean(&p[6]) + 1e-9, "I up to the stop above the whole run's: {p:?}");
    }
    assert!(stopping > 0, "no braking cell stops");
}

/// Load transfer on against off: the three rise times with the paper's two values.
fn check_load_transfer(dir: &std::path::Path) {
    let text = std::fs::read_to_string(dir.join("load_transfer.csv")).unwrap();
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(split_csv).collect();
    assert_eq!(rows.len(), 3, "rise times 0.6, 0.3, 0.0");
    let rises: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(rises, ["0.6", "0.3", "0.0"]);
    assert_eq!(rows[0][7], "0.347");
    assert_eq!(rows[2][7], "0.668");
    for r in &rows {
        // smooth on, smooth off: deterministic; load transfer raises the smooth-road I.
        let on: f64 = r[1].parse().unwrap();
        let off: f64 = r[2].parse().unwrap();
        assert!(on > off, "{r:?}");
        for col in [3, 4] {
            let mean: f64 = r[col].split_whitespace().next().unwrap().parse().unwrap();
            assert!(mean.is_finite() && mean > 0.0, "{r:?}");
        }
    }
}

/// Entry state: 3 speeds × 2 inputs, equilibrium against stationary.
fn check_entry_state(dir: &std::path::Path) {
    let text = std::fs::read_to_string(dir.join("entry_state.csv")).unwrap();
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(split_csv).collect();
    assert_eq!(rows.len(), 6);
    for r in &rows {
        assert!(["5", "10", "15"].contains(&r[0].as_str()), "{r:?}");
        assert!(["non-stationary", "spatial"].contains(&r[1].as_str()), "{r:?}");
        let z: f64 = r[5].parse().unwrap();
        assert!(z.is_finite(), "{r:?}");
    }
}

/// No paragraph claims agreement with the paper without numbers: the old hard-coded
/// claims are gone, and every paragraph that says "match", "agree", "consistent" or
/// "same trend" carries numbers.
fn check_claims(html: &str) {
    for old in [
        "the two methods agree",
        "the trends of the impact factor with road class, speed and acceleration",
        "The dotted lines lie on the band edges",
        "The ordering of the classes, speeds and accelerations is unchanged",
    ] {
        assert!(!html.contains(old), "hard-coded claim left: {old}");
    }
    let mut rest = html;
    while let Some(i) = rest.find("<p>") {
        let end = rest[i..].find("</p>").unwrap() + i;
        let p = &rest[i + 3..end];
        rest = &rest[end..];
        let lower = p.to_lowercase();
        if ["match", "agree", "consistent", "same trend"].iter().any(|w| lower.contains(w)) {
            assert!(p.chars().any(|c| c.is_ascii_digit()), "an agreement claim without numbers: {p}");
        }
    }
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
