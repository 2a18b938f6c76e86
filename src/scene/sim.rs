//! A task scene stepped by the caller's own control loop (the thesis's last
//! future-work item, §8.2: control design tools coupled to the simulation).
//!
//! [`Simulation::new`] builds what [`super::run`] builds (the world, the
//! synthesized grasps, the hand with the scene's `hand.drive`), then the
//! caller alternates [`Simulation::command`] (a palm pose and joint targets),
//! [`Simulation::step`] and [`Simulation::observe`] (body poses and
//! velocities, joint values, per-link contact forces), and may draw the
//! world with [`Simulation::render`]. With `tasks` the scene's own task list
//! drives the hand instead, exactly as `simrun run` does.
//!
//! Frames and units are the scene's (world frame, its length unit, seconds,
//! radians). The same calls give the same numbers: nothing here is random.

use super::load::Scene;
use super::run::{add_hand, build_world, camera, picture, start_controller, DrawItem};
use super::task::Controller;
use super::Error;
use crate::model::hand::HandState;
use crate::model::kinematics::Mat4;
use crate::physics::hand::{Drive, SimHand};
use crate::physics::World;
use crate::render::{Backend, Image, Renderer};

/// A scene being stepped by its caller.
pub struct Simulation {
    scene: Scene,
    world: World,
    hand: Option<SimHand>,
    items: Vec<DrawItem>,
    ctrl: Option<Controller>,
    /// The hand command held until the next [`Simulation::command`].
    target: Option<HandState>,
    renderer: Option<Renderer>,
    stopped: Option<String>,
    hand_ids: Vec<usize>,
    others: Vec<usize>,
}

pub use crate::physics::states::Observation;

/// A command or step the simulation refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SimError {
    /// The scene's tasks drive the hand.
    #[error("the scene's tasks drive the hand (made with tasks=true)")]
    TasksDrive,
    /// There is no hand to command.
    #[error("the scene has no hand")]
    NoHand,
    /// A palm pose with a NaN or infinite entry.
    #[error("palm: not finite")]
    PalmNotFinite,
    /// A finger name the hand does not have.
    #[error("joint_targets[{name:?}]: no such finger (the hand has {known:?})")]
    UnknownFinger {
        /// The name given.
        name: String,
        /// The hand's fingers.
        known: Vec<String>,
    },
    /// A joint list of the wrong length.
    #[error("joint_targets[{name:?}]: {given} values for {dof} joints")]
    JointCount {
        /// Finger.
        name: String,
        /// Values given.
        given: usize,
        /// Actuated joints.
        dof: usize,
    },
    /// A NaN or infinite joint target.
    #[error("joint_targets[{name:?}][{index}]: not finite")]
    NotFinite {
        /// Finger.
        name: String,
        /// Joint index.
        index: usize,
    },
    /// The watchdog stopped the simulation (why).
    #[error("the simulation was stopped: {0}")]
    Stopped(String),
}

impl Simulation {
    /// Builds the scene's world, grasps and hand, and checks the start as
    /// `simrun run` does (bad input: an error naming the file and place).
    /// With `tasks`, the scene's task list drives the hand on every step;
    /// else the hand holds its initial state until commanded.
    pub fn new(scene: Scene, tasks: bool) -> Result<Self, Error> {
        let (mut world, mut items) = build_world(&scene)?;
        let grasps = super::grasps::synthesize(&scene)?;
        let hand = add_hand(&scene, &mut world, &grasps, &mut items)?;
        let ctrl = start_controller(&scene, &world, grasps, hand.is_some() || !tasks)?;
        let hand_ids = crate::physics::states::hand_ids(hand.as_ref());
        let others = crate::physics::states::other_ids(&world, &hand_ids);
        let target = hand.as_ref().map(|h| h.state.clone());
        Ok(Simulation {
            scene,
            world,
            hand,
            items,
            ctrl: tasks.then_some(ctrl),
            target,
            renderer: None,
            stopped: None,
            hand_ids,
            others,
        })
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The world (read-only: bodies, time, steps).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The hand in the world, if the scene has one.
    pub fn hand(&self) -> Option<&SimHand> {
        self.hand.as_ref()
    }

    /// The hand's drive (`None` without a hand).
    pub fn drive(&self) -> Option<Drive> {
        self.scene.spec.hand.as_ref().map(|h| h.drive)
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.world.time
    }

    /// Whether the scene's task list is done (false when the caller drives).
    pub fn tasks_done(&self) -> bool {
        self.ctrl.as_ref().is_some_and(|c| c.done())
    }

    /// Commands the hand from the next step on: the palm pose (world;
    /// `None` keeps the last) and joint targets per finger name (fingers not
    /// named keep theirs). The kinematic drive reaches the command at the
    /// end of the next step (so a controller commands small increments); the
    /// actuated drive's servos pull toward it within their effort limits.
    /// Values are clamped into the joint limits. The error names the finger
    /// or value.
    pub fn command(
        &mut self,
        palm: Option<Mat4>,
        joints: &[(String, Vec<f64>)],
    ) -> Result<(), SimError> {
        if self.ctrl.is_some() {
            return Err(SimError::TasksDrive);
        }
        let (Some(h), Some(t)) = (&self.hand, &mut self.target) else {
            return Err(SimError::NoHand);
        };
        let mut next = t.clone();
        if let Some(p) = palm {
            if p.iter().flatten().any(|v| !v.is_finite()) {
                return Err(SimError::PalmNotFinite);
            }
            next.palm = p;
        }
        for (name, q) in joints {
            let f = h.hand.finger(name).ok_or_else(|| SimError::UnknownFinger {
                name: name.clone(),
                known: h.hand.fingers.iter().map(|f| f.name.clone()).collect(),
            })?;
            let dof = h.hand.fingers[f].dof();
            if q.len() != dof {
                return Err(SimError::JointCount {
                    name: name.clone(),
                    given: q.len(),
                    dof,
                });
            }
            if let Some(i) = q.iter().position(|v| !v.is_finite()) {
                return Err(SimError::NotFinite {
                    name: name.clone(),
                    index: i,
                });
            }
            next.joints[f] = q.clone();
        }
        *t = crate::physics::hand::clamp_state(&h.hand, next);
        Ok(())
    }

    /// Advances `n` steps of the scene's `dt`, the hand driven by the last
    /// command (or by the tasks). A step the watchdog stops (NaN, a body out
    /// of bounds, a runaway speed) ends the simulation: this and every later
    /// call return the reason.
    pub fn step(&mut self, n: u64) -> Result<(), SimError> {
        for _ in 0..n {
            if let Some(s) = &self.stopped {
                return Err(SimError::Stopped(s.clone()));
            }
            if let Some(h) = self.hand.as_mut() {
                let state = match self.ctrl.as_mut() {
                    Some(c) => c.next(&self.world, h, self.scene.spec.world.dt, self.world.time),
                    None => self.target.clone().expect("a hand has a target"),
                };
                h.drive(&mut self.world, state);
            }
            if let Err(e) = self.world.step() {
                let s = e.to_string();
                self.stopped = Some(s.clone());
                return Err(SimError::Stopped(s));
            }
            if let (Some(c), Some(h)) = (self.ctrl.as_mut(), &self.hand) {
                c.observe(&self.world, h);
            }
        }
        Ok(())
    }

    /// The state now (see [`Observation`]).
    pub fn observe(&self) -> Observation {
        crate::physics::states::observe(&self.world, self.hand.as_ref(), &self.others)
    }

    /// Ids of the hand's bodies (sorted).
    pub fn hand_ids(&self) -> &[usize] {
        &self.hand_ids
    }

    /// A picture of the world now from the scene's camera, `size` pixels
    /// (the renderer starts on the first call: software Vulkan/GL where
    /// there is no GPU).
    pub fn render(&mut self, size: (u32, u32)) -> Result<Image, Error> {
        if self.renderer.is_none() {
            self.renderer = Some(Renderer::new(Backend::from_env(None)?)?);
        }
        let r = self.renderer.as_ref().expect("just made");
        let scene = picture(&self.items, &self.world, camera(&self.scene, size));
        Ok(r.render(&scene)?)
    }
}
