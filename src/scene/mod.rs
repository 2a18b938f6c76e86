//! Task scenes (`scenes/*.ron`): a world, bodies, generators of repeated
//! bodies, a camera and frame settings, and checks at the end. Run by
//! `simrun run SCENE.ron --out DIR` (the same as `simrun SCENE.ron`): frames in
//! `DIR/frames/`, verdicts in `DIR/result.json`, exit 0 only when every check
//! passes. A scene may hold a hand (kinematically driven, see
//! [`crate::physics::hand`]) and a task list ([`task::Action`]): grasps
//! synthesized in-process, palm and finger motions, pick-and-place.
//!
//! Files: [`spec`] the file format; [`load`] compiles a file once into a
//! [`Scene`]; [`grasps`] the planning stage; [`task`] the task controller;
//! [`run`] the stage loop; [`checks`] the verdicts.

pub mod actions;
pub mod checks;
pub mod error;
pub mod grasps;
pub mod load;
mod motion;
pub mod result;
pub mod run;
pub mod sim;
pub mod spec;
pub mod task;
pub mod template;

pub use checks::{matches, CheckResult};
pub use error::Error;
pub use load::{CompiledShape, Scene, SceneBody};
pub use result::SceneResult;
pub use run::{run, RunOptions};
pub use sim::{Observation, SimError, Simulation};
pub use spec::{BodySpec, CameraSpec, Check, FrameSpec, Generator, HandSpec, TaskScene, WorldSpec};
