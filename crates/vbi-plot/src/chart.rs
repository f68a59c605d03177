//! Plain-data description of a chart: what to draw, not how.

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LineStyle {
    /// A continuous line (default).
    #[default]
    Solid,
    /// A dashed line.
    Dashed,
    /// A dotted line.
    Dotted,
    /// A marker at each point, no line (for scattered or sparse data).
    Markers,
    /// A line through the points with a marker at each (for a few computed points, e.g. a sweep).
    LineMarkers,
    /// A dashed line with a marker at each point.
    DashedMarkers,
    /// A dotted line with a marker at each point.
    DottedMarkers,
    /// A hollow marker at each point, no line: values outside the model's validity, drawn so
    /// that they never read as ordinary points (name them so in the label).
    HollowMarkers,
    /// A dashed line with a hollow marker at each point (an invalid curve; see
    /// [`LineStyle::HollowMarkers`]).
    DashedHollowMarkers,
}

impl LineStyle {
    /// True for the styles that draw a marker at each point.
    pub fn has_markers(self) -> bool {
        matches!(
            self,
            LineStyle::Markers
                | LineStyle::LineMarkers
                | LineStyle::DashedMarkers
                | LineStyle::DottedMarkers
                | LineStyle::HollowMarkers
                | LineStyle::DashedHollowMarkers
        )
    }

    /// True for the styles that mark values outside the model's validity (hollow markers).
    pub fn is_hollow(self) -> bool {
        matches!(self, LineStyle::HollowMarkers | LineStyle::DashedHollowMarkers)
    }

    /// The same kind of marks with a dash pattern: `dash` 0 keeps the style, 1 dashes it, 2 dots it
    /// (for more curves than [`PALETTE`] has colours).
    pub fn with_dash(self, dash: usize) -> LineStyle {
        let markers = self.has_markers();
        match (dash % 3, markers) {
            (0, _) => self,
            (_, true) if self.is_hollow() => LineStyle::DashedHollowMarkers,
            (1, false) => LineStyle::Dashed,
            (1, true) => LineStyle::DashedMarkers,
            (_, false) => LineStyle::Dotted,
            (_, true) => LineStyle::DottedMarkers,
        }
    }
}

/// The colour and style of curve `n` of a family of curves of one base style: the [`PALETTE`]'s
/// eight colours first, then the same colours dashed, then dotted, so that no two curves of a
/// chart look alike up to 24 curves.
pub fn curve_look(n: usize, base: LineStyle) -> (usize, LineStyle) {
    (n % PALETTE.len(), base.with_dash(n / PALETTE.len()))
}

/// One curve: `y` against `x`. Points where either value is not finite are skipped and break the line.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Abscissae, in the unit of the chart's x label.
    pub x: Vec<f64>,
    /// Ordinates, in the unit of the chart's y label; same length as `x`.
    pub y: Vec<f64>,
    /// How the curve is drawn (default [`LineStyle::Solid`]).
    pub style: LineStyle,
    /// Index into [`PALETTE`] (taken modulo its length); `None` picks the next colour in order.
    pub color: Option<usize>,
}

impl Series {
    /// A solid series with an automatic colour.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self { label: label.into(), x, y, style: LineStyle::Solid, color: None }
    }

    /// Sets the line style.
    pub fn with_style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }

    /// Sets the palette index of the colour.
    pub fn with_color(mut self, color: usize) -> Self {
        self.color = Some(color);
        self
    }
}

/// A shaded region between `lower` and `upper` (e.g. mean ± std), drawn beneath the series.
/// Points where any of `x`, `lower`, `upper` is not finite are skipped and split the region.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Band {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Abscissae, in the unit of the chart's x label.
    pub x: Vec<f64>,
    /// Lower edge, in the unit of the chart's y label; same length as `x`.
    pub lower: Vec<f64>,
    /// Upper edge, in the unit of the chart's y label; same length as `x`.
    pub upper: Vec<f64>,
    /// Index into [`PALETTE`]; `None` picks a colour by the band's position in the chart.
    pub color: Option<usize>,
}

impl Band {
    /// A band with an automatic colour.
    pub fn new(label: impl Into<String>, x: Vec<f64>, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        Self { label: label.into(), x, lower, upper, color: None }
    }

    /// The band `centre ± half_width` (e.g. mean ± 1.96·sem).
    pub fn around(label: impl Into<String>, x: Vec<f64>, centre: &[f64], half_width: &[f64]) -> Self {
        let lower = centre.iter().zip(half_width).map(|(c, h)| c - h).collect();
        let upper = centre.iter().zip(half_width).map(|(c, h)| c + h).collect();
        Self::new(label, x, lower, upper)
    }

    /// Sets the palette index of the colour.
    pub fn with_color(mut self, color: usize) -> Self {
        self.color = Some(color);
        self
    }
}

/// A 2-D chart. Build it with [`Chart::new`] and the `with_*` helpers.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Label of the x axis: quantity and unit, e.g. "Front-axle position (m)".
    pub x_label: String,
    /// Label of the y axis: quantity and unit, e.g. "Deflection (mm, positive down)".
    pub y_label: String,
    /// Curves, drawn in order over the bands.
    pub series: Vec<Series>,
    /// Shaded regions, drawn in order under the curves.
    pub bands: Vec<Band>,
    /// Fixed x range (min, max); `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (min, max); `None` fits the data with a small margin, rounded to ticks.
    pub y_range: Option<(f64, f64)>,
    /// Image width, px (default 900).
    pub width: u32,
    /// Image height, px (default 500).
    pub height: u32,
    /// Draw the y axis increasing downwards (default false).
    pub invert_y: bool,
    /// Names of categories on the x axis: when not empty, x = i stands for `x_categories[i]`
    /// and the ticks are these names (default empty: a numeric axis).
    pub x_categories: Vec<String>,
}

impl Default for Chart {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            bands: Vec::new(),
            x_range: None,
            y_range: None,
            width: 900,
            height: 500,
            invert_y: false,
            x_categories: Vec::new(),
        }
    }
}

impl Chart {
    /// An empty 900×500 chart with a title and axis labels (quantity and unit).
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Self::default() }
    }

    /// Adds a series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a band.
    pub fn with_band(mut self, band: Band) -> Self {
        self.bands.push(band);
        self
    }

    /// Fixes the x range.
    pub fn with_x_range(mut self, min: f64, max: f64) -> Self {
        self.x_range = Some((min, max));
        self
    }

    /// Fixes the y range.
    pub fn with_y_range(mut self, min: f64, max: f64) -> Self {
        self.y_range = Some((min, max));
        self
    }

    /// Sets the image size, px.
    pub fn with_size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// Draws the y axis increasing downwards.
    pub fn with_inverted_y(mut self, invert: bool) -> Self {
        self.invert_y = invert;
        self
    }

    /// Makes the x axis categorical: x = i is labelled `categories[i]`.
    pub fn with_x_categories(mut self, categories: Vec<String>) -> Self {
        self.x_categories = categories;
        self
    }

    /// The chart's data as RFC 4180 CSV, one row per point: `series` (the legend text, or
    /// "series N" / "band N" for unlabelled ones), `x`, `y` (a series' value), `lower` and
    /// `upper` (a band's edges), and `valid`: false for the points of series drawn with
    /// hollow markers ([`LineStyle::is_hollow`], values outside the model's validity), true
    /// for every other point. Values are in the units of the axis labels; a non-finite value
    /// is written as an empty field.
    pub fn to_csv(&self) -> String {
        fn value(v: f64) -> String {
            if v.is_finite() { format!("{v}") } else { String::new() }
        }
        fn quoted(text: &str) -> String {
            if text.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", text.replace('"', "\"\""))
            } else {
                text.to_string()
            }
        }
        let mut out = String::from("series,x,y,lower,upper,valid\n");
        for (n, s) in self.series.iter().enumerate() {
            let name = if s.label.is_empty() { format!("series {}", n + 1) } else { s.label.clone() };
            let valid = !s.style.is_hollow();
            for (x, y) in s.x.iter().zip(&s.y) {
                out.push_str(&format!("{},{},{},,,{valid}\n", quoted(&name), value(*x), value(*y)));
            }
        }
        for (n, b) in self.bands.iter().enumerate() {
            let name = if b.label.is_empty() { format!("band {}", n + 1) } else { b.label.clone() };
            for ((x, lower), upper) in b.x.iter().zip(&b.lower).zip(&b.upper) {
                out.push_str(&format!("{},{},,{},{},true\n", quoted(&name), value(*x), value(*lower), value(*upper)));
            }
        }
        out
    }

    /// True when no series or band has a single finite point.
    pub fn is_empty(&self) -> bool {
        let series_empty =
            self.series.iter().all(|s| s.x.iter().zip(&s.y).all(|(x, y)| !(x.is_finite() && y.is_finite())));
        let bands_empty = self.bands.iter().all(|b| {
            b.x.iter().zip(&b.lower).zip(&b.upper).all(|((x, l), u)| !(x.is_finite() && l.is_finite() && u.is_finite()))
        });
        series_empty && bands_empty
    }
}

/// The Okabe–Ito colour-blind-safe palette as RGB, ordered for lines on white: blue, vermillion,
/// bluish green, orange, reddish purple, sky blue, black, yellow (yellow last: it is faint on white).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0x00, 0x72, 0xB2),
    (0xD5, 0x5E, 0x00),
    (0x00, 0x9E, 0x73),
    (0xE6, 0x9F, 0x00),
    (0xCC, 0x79, 0xA7),
    (0x56, 0xB4, 0xE9),
    (0x00, 0x00, 0x00),
    (0xF0, 0xE4, 0x42),
];

/// The palette colour of an index (taken modulo the palette length).
pub fn palette_color(index: usize) -> (u8, u8, u8) {
    PALETTE[index % PALETTE.len()]
}
