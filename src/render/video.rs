//! Animated previews of a frame folder (`simrun run SCENE --video OUT`): an
//! animated GIF written with the `image` crate (frames subsampled to at most
//! `max_frames`, scaled to at most `max_width` pixels wide, looping), or an
//! MP4 through `ffmpeg` (libx264, every frame) when it is installed. Written
//! to a temporary file and renamed, so a failed encode leaves nothing half
//! written.

use std::path::{Path, PathBuf};

/// Why a preview could not be written: the file (or `ffmpeg`) and what went wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what}: {message}")]
pub struct VideoError {
    /// The file or folder, or `ffmpeg`.
    pub what: String,
    /// What went wrong.
    pub message: String,
}

impl VideoError {
    fn at(path: &Path, message: impl std::fmt::Display) -> Self {
        VideoError {
            what: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

/// The `frame_*.png` files of `dir`, sorted.
pub fn frame_files(dir: &Path) -> Result<Vec<PathBuf>, VideoError> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| VideoError::at(dir, format!("cannot read: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "png")
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("frame_"))
        })
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(VideoError::at(dir, "no frame_*.png to make a video of"));
    }
    Ok(v)
}

fn tmp_of(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    out.with_file_name(crate::util::temp_name(&name))
}

/// Writes the frames of `dir` (taken at `fps` per simulated second) to `out`:
/// `.gif` (at most `max_frames` frames, at most `max_width` wide) or `.mp4`
/// (ffmpeg). Returns the number of frames written.
pub fn write_video(
    dir: &Path,
    out: &Path,
    fps: f64,
    max_frames: usize,
    max_width: u32,
) -> Result<usize, VideoError> {
    let files = frame_files(dir)?;
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let tmp = tmp_of(out);
    let res = match ext.as_str() {
        "gif" => gif(&files, &tmp, fps, max_frames.max(1), max_width.max(16)),
        "mp4" => mp4(dir, &tmp, fps, files.len()),
        _ => Err(VideoError::at(out, "the video must end in .gif or .mp4")),
    };
    match res {
        Ok(n) => std::fs::rename(&tmp, out)
            .map(|_| n)
            .map_err(|e| VideoError::at(out, e)),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn gif(
    files: &[PathBuf],
    tmp: &Path,
    fps: f64,
    max_frames: usize,
    max_width: u32,
) -> Result<usize, VideoError> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame};
    let stride = files.len().div_ceil(max_frames);
    let ms = (1000.0 * stride as f64 / fps.max(1e-3)).round().max(10.0) as u32;
    let f = std::fs::File::create(tmp).map_err(|e| VideoError::at(tmp, e))?;
    let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(f), 10);
    enc.set_repeat(Repeat::Infinite)
        .map_err(|e| VideoError::at(tmp, e))?;
    let mut n = 0;
    for p in files.iter().step_by(stride) {
        let img = image::open(p).map_err(|e| VideoError::at(p, e))?.to_rgba8();
        let img = if img.width() > max_width {
            let h = (img.height() as u64 * max_width as u64 / img.width() as u64).max(1) as u32;
            image::imageops::resize(&img, max_width, h, image::imageops::FilterType::Triangle)
        } else {
            img
        };
        enc.encode_frame(Frame::from_parts(
            img,
            0,
            0,
            Delay::from_numer_denom_ms(ms, 1),
        ))
        .map_err(|e| VideoError::at(tmp, e))?;
        n += 1;
    }
    Ok(n)
}

fn mp4(dir: &Path, tmp: &Path, fps: f64, n: usize) -> Result<usize, VideoError> {
    let o = std::process::Command::new("ffmpeg")
        .args(["-loglevel", "error", "-y", "-framerate"])
        .arg(format!("{fps}"))
        .arg("-i")
        .arg(dir.join("frame_%06d.png"))
        .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4"])
        .arg(tmp)
        .output()
        .map_err(|e| VideoError {
            what: "ffmpeg".into(),
            message: format!("cannot run ({e}); install ffmpeg or write a .gif"),
        })?;
    if !o.status.success() {
        return Err(VideoError {
            what: "ffmpeg".into(),
            message: format!("failed: {}", String::from_utf8_lossy(&o.stderr).trim()),
        });
    }
    Ok(n)
}
