//! Frame comparison (`simrun diff`). Metric: a pixel differs when its largest
//! channel difference (of R, G, B, A, 0–255) exceeds `threshold`; two frames
//! match when at most `max_pixels` pixels differ. Defaults (threshold 8, 16
//! pixels) pass the measured Vulkan-vs-GL differences (1–8 pixels off by one at
//! 640×480) and fail when a body moves by one pixel: its whole outline changes.

use super::Image;

/// Tolerance of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Per-pixel channel difference that counts (exclusive).
    pub threshold: u8,
    /// Most differing pixels allowed.
    pub max_pixels: usize,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self {
            threshold: 8,
            max_pixels: 16,
        }
    }
}

/// The outcome of comparing two frames.
#[derive(Debug, Clone, PartialEq)]
pub struct DiffReport {
    /// Pixels whose largest channel difference exceeds the threshold.
    pub differing: usize,
    /// `differing / (width · height)`.
    pub fraction: f64,
    /// Largest channel difference anywhere.
    pub max_delta: u8,
    /// Whether the frames match within the tolerance.
    pub within: bool,
    /// An image: the first frame dimmed, differing pixels red.
    pub image: Image,
}

/// Compares two frames of the same size (`Err` when the sizes differ).
pub fn diff(a: &Image, b: &Image, tol: Tolerance) -> Result<DiffReport, super::RenderError> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(super::RenderError::SizeMismatch {
            a: (a.width, a.height),
            b: (b.width, b.height),
        });
    }
    let mut differing = 0;
    let mut max_delta = 0u8;
    let mut out = Vec::with_capacity(a.rgba.len());
    for (pa, pb) in a.rgba.chunks_exact(4).zip(b.rgba.chunks_exact(4)) {
        let d = (0..4).map(|k| pa[k].abs_diff(pb[k])).max().unwrap();
        max_delta = max_delta.max(d);
        if d > tol.threshold {
            differing += 1;
            out.extend_from_slice(&[255, 0, 0, 255]);
        } else {
            let g = ((pa[0] as u32 + pa[1] as u32 + pa[2] as u32) / 6) as u8;
            out.extend_from_slice(&[g, g, g, 255]);
        }
    }
    let total = (a.width as usize * a.height as usize).max(1);
    Ok(DiffReport {
        differing,
        fraction: differing as f64 / total as f64,
        max_delta,
        within: differing <= tol.max_pixels,
        image: Image {
            width: a.width,
            height: a.height,
            rgba: out,
        },
    })
}
