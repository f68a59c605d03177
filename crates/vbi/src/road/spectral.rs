//! Spectral estimates for checks and reports: Welch's averaged periodogram.

use realfft::RealFftPlanner;

use crate::error::VbiError;

/// A one-sided PSD estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct PsdEstimate {
    /// Frequencies k/(N·Δ), k = 0..=N/2, in cycles per unit of the sample spacing
    /// (cycles/m for a profile, Hz for a time series).
    pub frequency: Vec<f64>,
    /// One-sided PSD at each frequency, (signal unit)²·(spacing unit).
    pub density: Vec<f64>,
    /// Number of segments averaged.
    pub segments: usize,
}

/// Welch's method: Hann-windowed segments of `segment_length` samples (even, ≥ 4) with
/// 50 % overlap, each detrended by its mean, periodograms averaged. `spacing` is the
/// sample spacing (m or s). The density is one-sided and scaled so that its integral
/// over frequency is the signal's variance (`2·|X_k|²·Δ/Σw²` for 0 < k < N/2).
pub fn welch_psd(signal: &[f64], spacing: f64, segment_length: usize) -> Result<PsdEstimate, VbiError> {
    if segment_length < 4 || segment_length & 1 == 1 {
        return Err(VbiError::Road(format!("Welch segment length must be even and ≥ 4, got {segment_length}")));
    }
    if signal.len() < segment_length {
        return Err(VbiError::Road(format!("Welch needs at least {segment_length} samples, got {}", signal.len())));
    }
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(VbiError::Road(format!("sample spacing must be > 0, got {spacing}")));
    }
    let n = segment_length;
    let window: Vec<f64> = (0..n)
        .map(|i| {
            let s = (std::f64::consts::PI * i as f64 / n as f64).sin();
            s * s
        })
        .collect();
    let window_power: f64 = window.iter().map(|w| w * w).sum();
    let plan = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut input = plan.make_input_vec();
    let mut output = plan.make_output_vec();
    let half = n / 2;
    let mut density = vec![0.0; half + 1];
    let hop = n / 2;
    let mut segments = 0;
    let mut begin = 0;
    while begin + n <= signal.len() {
        let chunk = &signal[begin..begin + n];
        let mean = chunk.iter().sum::<f64>() / n as f64;
        for ((x, &s), &w) in input.iter_mut().zip(chunk).zip(&window) {
            *x = (s - mean) * w;
        }
        plan.process(&mut input, &mut output).map_err(|e| VbiError::Road(format!("FFT failed: {e}")))?;
        for (d, c) in density.iter_mut().zip(&output) {
            *d += c.norm_sqr();
        }
        segments += 1;
        begin += hop;
    }
    let scale = spacing / (window_power * segments as f64);
    for (k, d) in density.iter_mut().enumerate() {
        *d *= if k == 0 || k == half { scale } else { 2.0 * scale };
    }
    let frequency = (0..=half).map(|k| k as f64 / (n as f64 * spacing)).collect();
    Ok(PsdEstimate { frequency, density, segments })
}
