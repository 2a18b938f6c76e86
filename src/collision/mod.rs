//! Continuous collision detection of finger sweeps (thesis §4.5) and the
//! recursive CCD search (Alg. 4.3).
//!
//! * [`ConvexBody`] — a link's convex collision pieces as parry shapes, in the
//!   link frame; [`Target`] — the object, a BVH triangle mesh placed in the world
//!   (closed and outward-oriented, so inside-ness is decidable; a convex one is
//!   queried as a solid by GJK on its hull, [`hull_walk`]); [`Environment`]
//!   — obstacles (palm, placed fingers) as convex bodies in the world.
//! * [`sweep`] — the CCDTest: bodies rotated about one joint axis, a conservative
//!   advancement specialised to rotation, finished by bisection on intersection
//!   tests (see the function doc); [`sweep_path`] the same for any motion with
//!   a speed bound (a leader joint turning its coupled followers). parry's `cast_shapes_nonlinear` is not used:
//!   it missed or reported late contacts on ≈0.5 % of wide sweeps and is
//!   10–100× slower (`shared/guide/dependency-facts.md`).
//! * [`search`] — `findContactPoints` over every joint of a finger.
//!
//! Frames: world unless stated; contacts are reported in object coordinates
//! with INWARD normals (into the object), the convention of `mechanics`.
//!
//! Files, one concern each (in the manner of parry's `query/`):
//! [`body`] convex bodies, [`obstacle`] the obstacle trait and counters,
//! [`target`] the object mesh and its queries, [`hull_walk`] a convex
//! object's support map, [`hull_support`] a link hull's, [`gjk`] parry's GJK loop with early stops, [`environment`] convex
//! obstacles, [`patches`] flat-patch reduction, [`sweep`] the CCDTest,
//! [`search`] the recursive search. Pose conversions live in [`crate::geom`].

pub mod body;
pub mod environment;
mod gjk;
pub mod hull_support;
pub mod hull_walk;
pub mod obstacle;
pub mod patches;
pub mod search;
pub mod sweep;
pub mod target;

pub use body::{ConvexBody, Piece};
pub use environment::Environment;
pub use obstacle::{Counters, Obstacle};
pub use patches::MAX_PATCH_CORNERS;
pub use sweep::{sweep, sweep_path, Hinge, SweepFlag, SweepOptions, SweepResult};
pub use target::{Target, TargetError};
