//! The error where the floors meet: a scene run (and the other top-level
//! calls: experiments, golden frames) can fail in any floor below, and this
//! enum joins their errors.

/// Any error of the library's top-level calls (scenes, experiments, golden
/// frames): the floors' own errors, converted where they meet.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Refused input (file, place, message).
    #[error(transparent)]
    Load(#[from] crate::error::LoadError),
    /// A mesh that could not be read.
    #[error(transparent)]
    Mesh(#[from] crate::model::MeshError),
    /// Synthesis failed on valid input (e.g. a hull computation).
    #[error(transparent)]
    Plan(#[from] crate::synthesis::PlanError),
    /// Rendering failed (no adapter, GPU, PNG).
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    /// A file or folder could not be written.
    #[error(transparent)]
    Io(#[from] crate::error::IoError),
}

impl From<crate::model::ModelError> for Error {
    fn from(e: crate::model::ModelError) -> Self {
        match e {
            crate::model::ModelError::Load(e) => Error::Load(e),
            crate::model::ModelError::Mesh(e) => Error::Mesh(e),
            crate::model::ModelError::Io(e) => Error::Io(e),
        }
    }
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Error::Io(crate::error::IoError::new(path, source))
    }
}
