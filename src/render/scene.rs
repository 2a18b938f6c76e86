//! What the renderer is handed and gives back: the backend choice, the
//! camera, the items and scene to draw (world frame, z up, the scene's length
//! units), the error type and the RGBA image.

use crate::model::kinematics::Mat4;
use crate::model::TriMesh;
use std::path::Path;

/// Which graphics backend to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// Vulkan if an adapter exists (lavapipe on CPU machines), else GL.
    Auto,
    /// Vulkan only.
    Vulkan,
    /// OpenGL (ES) only (llvmpipe on CPU machines).
    Gl,
}

impl Backend {
    /// Parses `auto | vulkan | gl`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Some(Self::Auto),
            "vulkan" | "vk" => Some(Self::Vulkan),
            "gl" | "gles" | "opengl" => Some(Self::Gl),
            _ => None,
        }
    }

    /// `chosen` if given (e.g. `--backend`), else `WGPU_BACKEND`, else auto.
    pub fn from_env(chosen: Option<Backend>) -> Result<Self, RenderError> {
        if let Some(b) = chosen {
            return Ok(b);
        }
        match std::env::var("WGPU_BACKEND").ok() {
            None => Ok(Self::Auto),
            Some(s) => Self::parse(&s).ok_or_else(|| {
                RenderError::Setup(format!(
                    "WGPU_BACKEND: unknown backend {s:?} (expected auto, vulkan or gl)"
                ))
            }),
        }
    }
}

/// A perspective camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position (world).
    pub eye: [f64; 3],
    /// Point looked at (world).
    pub target: [f64; 3],
    /// Up direction (world).
    pub up: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_y_deg: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

/// One thing to draw: a mesh placed by a pose, in a colour. `kind` says how it is lit.
#[derive(Debug, Clone)]
pub struct Item {
    /// Mesh in its own frame (shared: a scene is cheap to build every frame).
    pub mesh: std::sync::Arc<TriMesh>,
    /// Pose of the mesh frame in the world.
    pub pose: Mat4,
    /// Linear RGB in [0, 1].
    pub color: [f32; 3],
    /// Lit body, or an unlit overlay (contacts, normals, cone edges).
    pub unlit: bool,
}

/// What to draw: owned (meshes shared), so it can cross the frame writer's channel.
#[derive(Debug, Clone)]
pub struct RenderScene {
    /// Items.
    pub items: Vec<Item>,
    /// Camera.
    pub camera: Camera,
    /// Direction the key light travels (world), need not be unit.
    pub light_dir: [f64; 3],
    /// Ground plane height (z) and colour; `None` for no ground.
    pub ground: Option<(f64, [f32; 3])>,
    /// Grid spacing on the ground.
    pub grid: f64,
    /// Background colour.
    pub background: [f32; 3],
    /// Shadows on.
    pub shadows: bool,
    /// 4× multisampling.
    pub msaa: bool,
}

/// A rendering failure.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter or device.
    #[error("{0}")]
    Setup(String),
    /// Rendering or readback failed.
    #[error("render failed: {0}")]
    Gpu(String),
    /// Writing the PNG failed.
    #[error("{0}")]
    Io(String),
    /// An image file could not be read.
    #[error("{path}: cannot read image: {message}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
    /// Two frames to compare have different sizes.
    #[error("sizes differ: {}×{} vs {}×{}", a.0, a.1, b.0, b.1)]
    SizeMismatch {
        /// Width and height of the first.
        a: (u32, u32),
        /// Width and height of the second.
        b: (u32, u32),
    },
}

/// An RGBA8 image, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width · height · 4` bytes.
    pub rgba: Vec<u8>,
}

impl Image {
    /// PNG bytes (deterministic: same pixels, same bytes).
    pub fn png(&self) -> Result<Vec<u8>, RenderError> {
        let mut out = Vec::new();
        // Fast deflate: ≈4× faster than the default level on frames like ours, still lossless.
        let enc = image::codecs::png::PngEncoder::new_with_quality(
            &mut out,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::Sub,
        );
        use image::ImageEncoder;
        enc.write_image(
            &self.rgba,
            self.width,
            self.height,
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| RenderError::Io(format!("PNG encoding: {e}")))?;
        Ok(out)
    }

    /// Writes a PNG atomically (temporary file, then rename).
    pub fn save(&self, path: &Path) -> Result<(), RenderError> {
        let bytes = self.png()?;
        crate::util::write_atomic(path, &bytes)
            .map_err(|e| RenderError::Io(format!("{}: {e}", path.display())))
    }

    /// Loads a PNG as RGBA8.
    pub fn load(path: &Path) -> Result<Self, RenderError> {
        let img = image::open(path).map_err(|e| RenderError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let rgba = img.to_rgba8();
        Ok(Image {
            width: rgba.width(),
            height: rgba.height(),
            rgba: rgba.into_raw(),
        })
    }
}
