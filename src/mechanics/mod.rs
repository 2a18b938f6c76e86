//! Grasp mechanics (thesis Ch. 3): contact models, friction cones, the grasp map,
//! the 6-D wrench space, force closure and the largest-ball quality.
//!
//! Knows nothing of meshes, hands or scenes: a grasp here is a list of
//! [`Contact`]s in object coordinates.

pub mod contact;
pub mod json;
pub mod quality;
pub mod samples;
pub mod wrench;

pub use contact::{cone_edges, ConeSpec, Contact, ContactFrame, ContactModel, FrameError};
pub use quality::{evaluate, force_closure, ForceClosure, Quality, QualityOptions};
pub use wrench::{grasp_map, TorqueScale, WrenchGroup, WrenchSet, WrenchSpace};
