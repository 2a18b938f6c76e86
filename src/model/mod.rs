//! Hands and objects (thesis §5.2 a, §6.3–6.6): Denavit–Hartenberg kinematics
//! with universal joints ([`kinematics`]), triangle meshes and their loaders
//! ([`mesh`]), link geometry ([`shape`]), hands from RON hand files, URDF or
//! MJCF ([`hand`], [`urdf`], [`mjcf`]) and the generators of the thesis hands and objects
//! ([`generate`]).

pub mod collada;
pub mod generate;
pub mod hand;
pub mod kinematics;
pub mod mesh;
pub mod mjcf;
pub mod shape;
pub mod squeeze;
pub mod urdf;

pub use hand::{AngleUnit, Coupling, Finger, Hand, HandFile, HandState, JointProfile, LoadOptions};
pub use kinematics::{Chain, DhRow, Joint, JointKind, Mat4};
pub use mesh::{MeshError, TriMesh};
pub use shape::{ConvexPiece, ConvexShape, LinkGeometry, Piece, Pose, Shape};

/// An error of loading models: refused hand or scene input, an unreadable
/// mesh, or a file that could not be written (generated objects and hands).
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// Refused input (file, place, message).
    #[error(transparent)]
    Load(#[from] crate::error::LoadError),
    /// A mesh that could not be read.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A file or folder could not be written.
    #[error(transparent)]
    Io(#[from] crate::error::IoError),
}
