//! Validation of a [`BridgeSpec`] and generation of the FE mesh (node positions,
//! element → segment map, support nodes).

use super::{BridgeSpec, DampingModel, Segment};
use crate::error::VbiError;

fn err(msg: impl Into<String>) -> VbiError {
    VbiError::Bridge(msg.into())
}

/// A checked spec: the geometry in a form the assembly can use directly.
#[derive(Debug, Clone)]
pub(crate) struct Mesh {
    /// Node positions, m, strictly increasing, first 0 and last = total length.
    pub nodes: Vec<f64>,
    /// For every element, the index (into `segments`) of the segment containing it.
    pub element_segment: Vec<usize>,
    /// Node index of each support, left to right.
    pub support_nodes: Vec<usize>,
    /// Support positions, m.
    pub support_positions: Vec<f64>,
    /// The spec's segments, sorted by their start.
    pub segments: Vec<Segment>,
}

/// Checks everything that can be checked before assembly (sections are checked at the
/// Gauss points during assembly) and builds the mesh.
pub(crate) fn validate_and_mesh(spec: &BridgeSpec) -> Result<Mesh, VbiError> {
    if spec.spans.is_empty() {
        return Err(err("at least one span is needed"));
    }
    for (i, &span) in spec.spans.iter().enumerate() {
        if !(span.is_finite() && span > 0.0) {
            return Err(err(format!("span {} has length {span} m; span lengths must be positive and finite", i + 1)));
        }
    }
    if spec.supports.len() != spec.spans.len() + 1 {
        return Err(err(format!(
            "{} span(s) need {} supports, {} given",
            spec.spans.len(),
            spec.spans.len() + 1,
            spec.supports.len()
        )));
    }
    for (i, support) in spec.supports.iter().enumerate() {
        if let Some(k) = support.vertical_stiffness.filter(|k| !(k.is_finite() && *k >= 0.0)) {
            return Err(err(format!(
                "support {} has vertical stiffness {k} N/m; it must be finite and >= 0 \
                 (omit it for a rigid support)",
                i + 1
            )));
        }
        if let Some(k) = support.rotational_stiffness.filter(|k| !(k.is_finite() && *k >= 0.0)) {
            return Err(err(format!(
                "support {} has rotational stiffness {k} N·m/rad; it must be finite and >= 0",
                i + 1
            )));
        }
    }
    if spec.elements_per_span == 0 {
        return Err(err("elements_per_span must be at least 1"));
    }
    if spec.modes == 0 {
        return Err(err("at least one mode must be kept (modes = 0)"));
    }
    validate_damping(&spec.damping, spec.modes)?;

    let length: f64 = spec.spans.iter().sum();
    let tol = 1e-9 * length;
    let segments = validate_segments(&spec.segments, length, tol)?;

    // Support positions and the regular nodes of each span.
    let mut support_positions = Vec::with_capacity(spec.supports.len());
    let mut x = 0.0;
    support_positions.push(0.0);
    for &span in &spec.spans {
        x += span;
        support_positions.push(x);
    }
    // The last support sits exactly at the total length used everywhere else.
    if let Some(last) = support_positions.last_mut() {
        *last = length;
    }

    // Interior segment boundaries (the ends of all segments but the last).
    let boundaries: Vec<f64> = segments[..segments.len() - 1].iter().map(|s| s.to).collect();

    let mut nodes = Vec::new();
    let mut support_nodes = Vec::with_capacity(spec.supports.len());
    for (span_index, &span) in spec.spans.iter().enumerate() {
        let x0 = support_positions[span_index];
        let x1 = support_positions[span_index + 1];
        let n = spec.elements_per_span;
        let h = span / n as f64;
        // Regular nodes 0..=n of this span; `fixed` marks nodes that must not move.
        let mut span_nodes: Vec<(f64, bool)> = (0..=n)
            .map(|j| {
                let xj = if j == n { x1 } else { x0 + j as f64 * h };
                (xj, j == 0 || j == n)
            })
            .collect();
        for &b in boundaries.iter().filter(|&&b| b > x0 + tol && b < x1 - tol) {
            let j = ((b - x0) / h).round() as usize;
            let j = j.min(n);
            let (xj, fixed) = span_nodes[j];
            if (b - xj).abs() <= tol {
                // Already a node: mark it as a boundary so that it stays put.
                span_nodes[j] = (xj, true);
            } else if !fixed && (b - xj).abs() < 0.25 * h {
                // Move the nearest regular node rather than create a tiny element that
                // would inflate the top of the spectrum (elements stay within 0.75–1.25 h).
                span_nodes[j] = (b, true);
            } else {
                span_nodes.push((b, true));
            }
        }
        span_nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
        let start = if span_index == 0 { 0 } else { 1 };
        if span_index == 0 {
            support_nodes.push(0);
        }
        for &(xj, _) in &span_nodes[start..] {
            nodes.push(xj);
        }
        support_nodes.push(nodes.len() - 1);
    }
    for pair in nodes.windows(2) {
        if pair[1] - pair[0] <= tol {
            return Err(err(format!(
                "two mesh nodes coincide near x = {:.6} m (segment boundaries closer than \
                 the tolerance {tol:.3e} m)",
                pair[0]
            )));
        }
    }

    // Element → segment, by the element's midpoint.
    let starts: Vec<f64> = segments.iter().map(|s| s.from).collect();
    let element_segment = nodes
        .windows(2)
        .map(|pair| {
            let mid = 0.5 * (pair[0] + pair[1]);
            starts.partition_point(|&s| s <= mid).saturating_sub(1)
        })
        .collect();

    Ok(Mesh { nodes, element_segment, support_nodes, support_positions, segments })
}

fn validate_damping(damping: &DampingModel, modes: usize) -> Result<(), VbiError> {
    let check = |what: &str, z: f64| {
        if z.is_finite() && (0.0..1.0).contains(&z) {
            Ok(())
        } else {
            Err(err(format!("{what} damping ratio {z} must lie in [0, 1)")))
        }
    };
    match damping {
        DampingModel::Rayleigh { ratio } => check("Rayleigh", *ratio),
        DampingModel::Modal { ratios } => {
            if ratios.len() != 1 && ratios.len() != modes {
                return Err(err(format!(
                    "{} modal damping ratios given for {modes} modes; give one value for all \
                     modes or one per mode",
                    ratios.len()
                )));
            }
            ratios.iter().enumerate().try_for_each(|(i, &z)| check(&format!("mode {}", i + 1), z))
        }
    }
}

/// Sorted copy of the segments, checked to tile [0, length] within `tol`.
fn validate_segments(segments: &[Segment], length: f64, tol: f64) -> Result<Vec<Segment>, VbiError> {
    if segments.is_empty() {
        return Err(err(format!("no section segments given; they must cover the deck [0, {length}] m")));
    }
    for s in segments {
        if !(s.from.is_finite() && s.to.is_finite()) || s.to <= s.from {
            return Err(err(format!("segment [{}, {}] m is empty or not finite (need from < to)", s.from, s.to)));
        }
    }
    let mut sorted = segments.to_vec();
    sorted.sort_by(|a, b| a.from.total_cmp(&b.from));
    let first = &sorted[0];
    if first.from.abs() > tol {
        return Err(err(format!("segments start at x = {} m; they must start at the left end x = 0", first.from)));
    }
    let last = &sorted[sorted.len() - 1];
    if (last.to - length).abs() > tol {
        return Err(err(format!(
            "segments end at x = {} m; they must end at the deck's right end x = {length} m",
            last.to
        )));
    }
    for pair in sorted.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        if b.from > a.to + tol {
            return Err(err(format!("gap between segments: nothing covers ({}, {}) m", a.to, b.from)));
        }
        if b.from < a.to - tol {
            return Err(err(format!("segments overlap on ({}, {}) m", b.from, a.to.min(b.to))));
        }
    }
    Ok(sorted)
}
