//! # grasplab
//!
//! A grasping toolkit: contact models and the 6-D wrench space, force closure by
//! ray shooting, the largest-ball quality, and (in later modules) hands, objects,
//! grasp synthesis, physics and rendering. See README.md.

pub mod cli;
pub mod convex;
pub mod mechanics;
pub mod util;
