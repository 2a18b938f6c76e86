//! Hands and objects (thesis §6.3–6.6). So far: Denavit–Hartenberg kinematics
//! with universal joints ([`kinematics`]); hand files, meshes and loaders follow.

pub mod kinematics;
pub mod mesh;

pub use kinematics::{Chain, DhRow, JointKind, Mat4};
pub use mesh::{MeshError, TriMesh};
