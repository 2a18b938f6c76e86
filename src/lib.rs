//! # grasplab
//!
//! A grasping toolkit: contact models and the 6-D wrench space, force closure by
//! ray shooting, the largest-ball quality, and (in later modules) hands, objects,
//! grasp synthesis, physics and rendering. See README.md.

// Numeric kernels index several arrays in lockstep (clearer than zipped
// iterators), and `!(x > t)` is used on purpose so that NaN fails the test.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod convex;
pub mod mechanics;
pub mod util;
