//! # grasplab
//!
//! A grasping toolkit: contact models and the 6-D wrench space, force closure by
//! ray shooting, the largest-ball quality, and (in later modules) hands, objects,
//! grasp synthesis, physics and rendering. See README.md.
//!
//! Two antipodal contacts on a sphere of radius 2: with point contacts with
//! friction the grasp cannot resist spin about the contact axis (rank 5, not
//! force closure); soft fingers close it.
//!
//! ```
//! use grasplab::mechanics::{evaluate, ConeSpec, Contact, ContactModel, QualityOptions, TorqueScale, WrenchSpace};
//! let c = |x: f64| Contact { p: [x, 0.0, 0.0], n: [-x.signum(), 0.0, 0.0], t: None, mu: 0.5, gamma: 0.2 };
//! let grasp = [c(2.0), c(-2.0)];
//! let eval = |model| {
//!     let spec = ConeSpec { model, edges: 8, q: 2 };
//!     let ws = WrenchSpace::new(&grasp, spec, [0.0; 3], TorqueScale::MaxRadius, None).unwrap();
//!     evaluate(&ws, QualityOptions::default()).unwrap()
//! };
//! let pf = eval(ContactModel::Pf);
//! assert!(!pf.force_closure && pf.rank == 5 && pf.epsilon == 0.0);
//! let soft = eval(ContactModel::SfcE);
//! assert!(soft.force_closure && soft.epsilon > 0.0 && soft.torque_scale_used == 2.0);
//! ```

// Numeric kernels index several arrays in lockstep (clearer than zipped
// iterators), and `!(x > t)` is used on purpose so that NaN fails the test.
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod batch;
pub mod collision;
pub mod convex;
pub mod error;
pub mod finite;
pub mod geom;
pub mod mechanics;
pub mod model;
pub mod physics;
pub mod render;
pub mod scene;
pub mod synthesis;
pub mod util;
pub mod validate;
