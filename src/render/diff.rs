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

/// One frame of a folder comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrameDiff {
    /// File name (the same in both folders).
    pub frame: String,
    /// Differing pixels (all of the first frame's when the sizes differ).
    pub differing_pixels: usize,
    /// Largest channel difference (255 when the sizes differ).
    pub max_delta: u8,
    /// Whether the frame matches within the tolerance.
    pub within: bool,
    /// The two frames have different sizes.
    pub size_mismatch: bool,
}

/// The comparison of two runs' frame folders: frames matched by file name
/// (`*.png`), per-frame results in name order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FolderDiff {
    /// Frames present in both folders.
    pub compared: usize,
    /// Frames of the first folder missing from the second.
    pub missing: Vec<String>,
    /// Frames of the second folder absent from the first.
    pub extra: Vec<String>,
    /// Frames beyond the tolerance.
    pub failing: usize,
    /// The first frame beyond the tolerance (name order).
    pub first_failing: Option<String>,
    /// The frame with the most differing pixels (and that count).
    pub worst: Option<(String, usize)>,
    /// Every compared frame.
    pub frames: Vec<FrameDiff>,
    /// No frame missing or extra and every frame within the tolerance.
    pub within: bool,
}

fn png_names(dir: &std::path::Path) -> Result<Vec<String>, super::RenderError> {
    let rd = std::fs::read_dir(dir).map_err(|e| super::RenderError::Read {
        path: dir.display().to_string(),
        message: format!("cannot read folder: {e}"),
    })?;
    let mut v: Vec<String> = rd
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    v.sort();
    Ok(v)
}

/// Compares the frame folders `a` and `b` frame by frame with `tol`. With
/// `images = Some((dir, n))` the diff images of the `n` worst failing frames
/// are written to `dir` (`diff_<frame>`).
pub fn diff_folders(
    a: &std::path::Path,
    b: &std::path::Path,
    tol: Tolerance,
    images: Option<(&std::path::Path, usize)>,
) -> Result<FolderDiff, super::RenderError> {
    let (na, nb) = (png_names(a)?, png_names(b)?);
    let set_b: std::collections::BTreeSet<&String> = nb.iter().collect();
    let set_a: std::collections::BTreeSet<&String> = na.iter().collect();
    let missing: Vec<String> = na.iter().filter(|n| !set_b.contains(n)).cloned().collect();
    let extra: Vec<String> = nb.iter().filter(|n| !set_a.contains(n)).cloned().collect();
    let mut frames = Vec::new();
    let mut kept: Vec<(usize, String, Image)> = Vec::new();
    for n in na.iter().filter(|n| set_b.contains(n)) {
        let ia = Image::load(&a.join(n))?;
        let ib = Image::load(&b.join(n))?;
        let fd = match diff(&ia, &ib, tol) {
            Ok(r) => {
                if !r.within && images.is_some() {
                    kept.push((r.differing, n.clone(), r.image));
                }
                FrameDiff {
                    frame: n.clone(),
                    differing_pixels: r.differing,
                    max_delta: r.max_delta,
                    within: r.within,
                    size_mismatch: false,
                }
            }
            Err(_) => FrameDiff {
                frame: n.clone(),
                differing_pixels: ia.width as usize * ia.height as usize,
                max_delta: 255,
                within: false,
                size_mismatch: true,
            },
        };
        frames.push(fd);
    }
    if let Some((dir, n)) = images {
        std::fs::create_dir_all(dir)
            .map_err(|e| super::RenderError::Io(format!("{}: {e}", dir.display())))?;
        kept.sort_by(|x, y| y.0.cmp(&x.0).then(x.1.cmp(&y.1)));
        for (_, name, img) in kept.into_iter().take(n) {
            img.save(&dir.join(format!("diff_{name}")))?;
        }
    }
    let failing = frames.iter().filter(|f| !f.within).count();
    let first_failing = frames.iter().find(|f| !f.within).map(|f| f.frame.clone());
    let worst = frames
        .iter()
        .filter(|f| !f.within)
        .max_by(|x, y| {
            x.differing_pixels
                .cmp(&y.differing_pixels)
                .then(y.frame.cmp(&x.frame))
        })
        .map(|f| (f.frame.clone(), f.differing_pixels));
    Ok(FolderDiff {
        compared: frames.len(),
        within: missing.is_empty() && extra.is_empty() && failing == 0,
        missing,
        extra,
        failing,
        first_failing,
        worst,
        frames,
    })
}
