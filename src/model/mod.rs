//! Hands and objects (thesis §5.2 a, §6.3–6.6): Denavit–Hartenberg kinematics
//! with universal joints ([`kinematics`]), triangle meshes and their loaders
//! ([`mesh`]), link geometry ([`shape`]), hands from RON hand files, URDF or
//! MJCF ([`hand`], [`urdf`], [`mjcf`]) and the generators of the thesis hands and objects
//! ([`generate`]).

pub mod generate;
pub mod hand;
pub mod kinematics;
pub mod mesh;
pub mod mjcf;
pub mod shape;
pub mod urdf;

pub use hand::{Coupling, Finger, Hand, HandFile, HandState, JointProfile};
pub use kinematics::{Chain, DhRow, Joint, JointKind, Mat4};
pub use mesh::{MeshError, TriMesh};
pub use shape::{ConvexPiece, ConvexShape, LinkGeometry, Piece, Pose, Shape};
