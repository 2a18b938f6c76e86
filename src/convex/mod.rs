//! Convex geometry in N dimensions (thesis §4.1–4.4). No grasp vocabulary here:
//! points, support mappings, GJK distance, ray shooting, hyperplanes, hulls.

pub mod gjk;
pub mod hull;
pub mod hyperplane;
pub mod linalg;
pub mod ray;
pub mod support;

pub use gjk::{gjk_distance, GjkOptions, GjkResult};
pub use hull::{
    convex_hull, largest_ball, nearest_facets, BallResult, Facet, Hull, HullError, HullOptions,
};
pub use hyperplane::{Halfspace, Hyperplane};
pub use linalg::rank;
pub use ray::{ray_shoot, ray_shoot_capped, RayResult, RAY_MAX_ITER};
pub use support::{PointSet, SupportMap};
