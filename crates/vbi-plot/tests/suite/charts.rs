//! SVG and PNG output of charts: well-formed, the requested size, the caller's text, robust to
//! non-finite and missing data.

use vbi_plot::{Band, Chart, LineStyle, PALETTE, PlotError, Series, render_grid_svg, render_png, render_svg};

fn sample_chart() -> Chart {
    let x: Vec<f64> = (0..=300).map(|i| i as f64 * 0.1).collect();
    let y: Vec<f64> = x.iter().map(|v| (v * 0.3).sin()).collect();
    let lower: Vec<f64> = y.iter().map(|v| v - 0.2).collect();
    let upper: Vec<f64> = y.iter().map(|v| v + 0.2).collect();
    Chart::new("Midspan deflection & <friends>", "Front-axle position (m)", "Deflection (mm, positive down)")
        .with_band(Band::new("± 1 std", x.clone(), lower, upper).with_color(0))
        .with_series(Series::new("mean", x.clone(), y.clone()).with_color(0))
        .with_series(
            Series::new("dashed", x.clone(), y.iter().map(|v| 0.5 * v).collect()).with_style(LineStyle::Dashed),
        )
}

/// All text content of the SVG's `<text>` elements, trimmed.
fn texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants().filter(|n| n.has_tag_name("text")).map(|n| n.text().unwrap_or("").trim().to_string()).collect()
}

fn text_node<'a>(doc: &'a roxmltree::Document, content: &str) -> roxmltree::Node<'a, 'a> {
    doc.descendants()
        .find(|n| n.has_tag_name("text") && n.text().map(str::trim) == Some(content))
        .unwrap_or_else(|| panic!("no <text> '{content}' in {:?}", texts(doc)))
}

fn attr_f64(node: roxmltree::Node, name: &str) -> f64 {
    node.attribute(name).unwrap_or_else(|| panic!("no attribute {name}")).parse().expect("number")
}

#[test]
fn svg_is_xml_of_the_requested_size_with_title_and_axis_labels() {
    let chart = sample_chart().with_size(900, 500);
    let svg = render_svg(&chart).expect("render");
    let doc = roxmltree::Document::parse(&svg).expect("SVG must be well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("width"), Some("900"));
    assert_eq!(root.attribute("height"), Some("500"));
    let all = texts(&doc);
    // The title's '&' and '<' arrive as text, not as broken markup.
    for wanted in
        ["Midspan deflection & <friends>", "Front-axle position (m)", "Deflection (mm, positive down)", "mean"]
    {
        assert!(all.iter().any(|t| t == wanted), "missing '{wanted}' in {all:?}");
    }
}

#[test]
fn axis_labels_are_at_least_14_px_at_900_by_500() {
    // The brief asks for readable axis labels: ≥ 14 px at 900×500; tick labels too.
    let svg = render_svg(&sample_chart()).expect("render");
    let doc = roxmltree::Document::parse(&svg).expect("xml");
    let x_label = text_node(&doc, "Front-axle position (m)");
    assert!(attr_f64(x_label, "font-size") >= 14.0, "x label {} px", attr_f64(x_label, "font-size"));
    let tick = text_node(&doc, "10");
    assert!(attr_f64(tick, "font-size") >= 14.0, "tick label {} px", attr_f64(tick, "font-size"));
}

#[test]
fn tick_labels_have_no_floating_point_noise() {
    // y spans 0..0.3: 6·0.05 = 0.30000000000000004 in f64 must print as "0.30".
    let x = vec![0.0, 1.0, 2.0, 3.0];
    let y = vec![0.0, 0.1, 0.2, 0.3];
    let chart =
        Chart::new("noise", "Time (s)", "Amplitude (m)").with_series(Series::new("s", x, y)).with_y_range(0.0, 0.3);
    let svg = render_svg(&chart).expect("render");
    let doc = roxmltree::Document::parse(&svg).expect("xml");
    let all = texts(&doc);
    // Seven ticks, 0.05 apart (issue 15: about 5–8 labels per axis), all with two decimals.
    for label in ["0.00", "0.05", "0.10", "0.15", "0.20", "0.25", "0.30"] {
        assert!(all.contains(&label.to_string()), "missing tick '{label}' in {all:?}");
    }
    for t in &all {
        assert!(!t.contains("0000") && !t.contains("9999"), "noisy tick label '{t}'");
    }
}

#[test]
fn inverted_y_puts_small_values_on_top() {
    let chart = Chart::new("inverted", "Time (s)", "Depth (m)")
        .with_series(Series::new("d", vec![0.0, 1.0], vec![0.0, 10.0]))
        .with_y_range(0.0, 10.0)
        .with_inverted_y(true);
    let svg = render_svg(&chart).expect("render");
    let doc = roxmltree::Document::parse(&svg).expect("xml");
    // Tick labels are drawn at their value's height; "0" must be above (smaller y) "10".
    let y_of = |label: &str| {
        doc.descendants()
            .filter(|n| n.has_tag_name("text") && n.text().map(str::trim) == Some(label))
            .map(|n| attr_f64(n, "y"))
            .fold(f64::NAN, f64::min)
    };
    assert!(y_of("0") < y_of("10"), "0 at y = {}, 10 at y = {}", y_of("0"), y_of("10"));
}

#[test]
fn non_finite_values_are_skipped_and_empty_series_give_a_note() {
    let with_gaps = Chart::new("gaps", "Time (s)", "Force (kN)")
        .with_series(Series::new("a", vec![0.0, 1.0, f64::NAN, 3.0, 4.0], vec![1.0, f64::INFINITY, 2.0, 3.0, -1.0]))
        .with_band(Band::new("b", vec![0.0, 1.0, 2.0], vec![f64::NAN, 0.0, 0.5], vec![1.0, 1.0, f64::NEG_INFINITY]))
        .with_series(Series::new("empty", vec![], vec![]));
    let svg = render_svg(&with_gaps).expect("NaN/inf must not fail the render");
    roxmltree::Document::parse(&svg).expect("xml");
    assert!(!svg.contains("NaN") && !svg.contains("inf"), "non-finite numbers leaked into the SVG");
    assert!(svg.contains("empty (no data)"), "the legend should say that a series has no data");
    render_png(&with_gaps).expect("png");

    let empty =
        Chart::new("nothing", "Time (s)", "Force (kN)").with_series(Series::new("x", vec![f64::NAN], vec![1.0]));
    let svg = render_svg(&empty).expect("render");
    let doc = roxmltree::Document::parse(&svg).expect("xml");
    assert!(texts(&doc).iter().any(|t| t == "No data to plot"));
    let no_series = Chart::new("no series", "Time (s)", "Force (kN)");
    assert!(render_svg(&no_series).expect("render").contains("No data to plot"));
}

#[test]
fn legend_moves_away_from_the_data() {
    // y = x² on [0, 1] fills the upper right corner and leaves the upper left empty, so the
    // legend should sit on the left half.
    let x: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
    let y: Vec<f64> = x.iter().map(|v| v * v).collect();
    let chart = Chart::new("parabola", "x (m)", "y (m)").with_series(Series::new("legend-entry", x, y));
    let svg = render_svg(&chart).expect("render");
    let doc = roxmltree::Document::parse(&svg).expect("xml");
    let label = text_node(&doc, "legend-entry");
    assert!(attr_f64(label, "x") < 450.0, "legend text at x = {}", attr_f64(label, "x"));
}

#[test]
fn mismatched_lengths_are_an_error_not_a_panic() {
    let chart = Chart::new("bad", "x", "y").with_series(Series::new("s", vec![0.0, 1.0], vec![0.0]));
    match render_svg(&chart) {
        Err(PlotError::InvalidChart { reason, .. }) => {
            assert!(reason.contains("2 x values but 1 y values"), "{reason}")
        }
        other => panic!("expected InvalidChart, got {other:?}"),
    }
    let zero = Chart::new("zero", "x", "y").with_size(0, 100);
    assert!(matches!(render_png(&zero), Err(PlotError::InvalidChart { .. })));
    let bad_range = Chart::new("range", "x", "y").with_x_range(1.0, 1.0);
    assert!(matches!(render_svg(&bad_range), Err(PlotError::InvalidChart { .. })));
}

/// Reads width and height from the IHDR chunk, which must follow the 8-byte signature.
fn ihdr_size(png: &[u8]) -> (u32, u32) {
    assert!(png.len() > 33, "PNG too short");
    assert_eq!(&png[12..16], b"IHDR", "first chunk must be IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&png[16..20]), be(&png[20..24]))
}

#[test]
fn png_has_signature_and_requested_size_and_decodes() {
    let chart = sample_chart().with_size(640, 360);
    let png_bytes = render_png(&chart).expect("render");
    assert_eq!(&png_bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(ihdr_size(&png_bytes), (640, 360));

    // Decode it fully: the pixels must include the series colour (palette 0, Okabe–Ito blue),
    // up to anti-aliasing, and the background must be white.
    let decoder = png::Decoder::new(std::io::Cursor::new(&png_bytes));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("png data");
    assert_eq!((info.width, info.height), (640, 360));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixels: Vec<(u8, u8, u8)> = buf[..info.buffer_size()].chunks(3).map(|c| (c[0], c[1], c[2])).collect();
    assert_eq!(pixels[0], (255, 255, 255), "white background");
    let (r, g, b) = PALETTE[0];
    let near = |p: &(u8, u8, u8)| {
        (p.0 as i32 - r as i32).abs() <= 12
            && (p.1 as i32 - g as i32).abs() <= 12
            && (p.2 as i32 - b as i32).abs() <= 12
    };
    let blue = pixels.iter().filter(|p| near(p)).count();
    assert!(blue > 300, "only {blue} pixels of the series colour");
}

#[test]
fn grid_puts_panels_side_by_side() {
    let a = sample_chart();
    let mut b = sample_chart();
    b.title = "second panel".into();
    let mut c = sample_chart();
    c.title = "third panel".into();
    let svg = render_grid_svg(&[a, b, c], 2).expect("grid");
    let doc = roxmltree::Document::parse(&svg).expect("xml");
    assert_eq!(doc.root_element().attribute("width"), Some("1800"));
    assert_eq!(doc.root_element().attribute("height"), Some("1000"));
    let all = texts(&doc);
    for title in ["Midspan deflection & <friends>", "second panel", "third panel"] {
        assert!(all.iter().any(|t| t == title), "missing {title}");
    }
}

#[test]
fn categorical_axis_labels_ticks_with_the_names() {
    let chart = Chart::new("classes", "Road class", "Impact factor (–)")
        .with_series(Series::new("I", vec![0.0, 1.0, 2.0], vec![0.1, 0.2, 0.3]).with_style(LineStyle::Markers))
        .with_x_categories(vec!["A".into(), "B".into(), "C".into()]);
    let svg = render_svg(&chart).expect("render");
    let doc = roxmltree::Document::parse(&svg).expect("xml");
    let all = texts(&doc);
    for name in ["A", "B", "C"] {
        assert!(all.iter().any(|t| t == name), "missing category {name} in {all:?}");
    }
}
