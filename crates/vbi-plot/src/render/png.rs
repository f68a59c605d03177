//! PNG output: averaging the supersampled image and encoding it.

use crate::error::PlotError;

/// Averages each `scale × scale` block of an RGB image of `size × scale` pixels.
pub(super) fn downsample(rgb: &[u8], size: (u32, u32), scale: u32) -> Vec<u8> {
    let (w, h, k) = (size.0 as usize, size.1 as usize, scale as usize);
    let big_w = w * k;
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    for dx in 0..k {
                        sum += rgb[((y * k + dy) * big_w + x * k + dx) * 3 + c] as u32;
                    }
                }
                out[(y * w + x) * 3 + c] = ((sum + (k * k / 2) as u32) / (k * k) as u32) as u8;
            }
        }
    }
    out
}

/// 8-bit RGB PNG bytes of an image of `width × height` pixels.
pub(super) fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| PlotError::Png(e.to_string()))?;
        writer.write_image_data(rgb).map_err(|e| PlotError::Png(e.to_string()))?;
        writer.finish().map_err(|e| PlotError::Png(e.to_string()))?;
    }
    Ok(bytes)
}
