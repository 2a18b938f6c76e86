//! A kinematically driven hand in a [`World`]: the palm and every finger link
//! is a kinematic position-based body whose colliders are the link's convex
//! collision pieces (the same [`LinkGeometry`] the planner sweeps and the
//! renderer draws). Each step the program sets a [`HandState`] (palm pose and
//! joint values, clamped into the joint limits) and forward kinematics places
//! every link for the end of the step; the solver then pushes dynamic bodies,
//! so a held object is held by contact friction alone.

use super::{BodyKind, Material, World};
use crate::model::hand::{Hand, HandState};
use crate::model::kinematics::{mul, Mat4};

/// The hand's bodies in a world.
pub struct SimHand {
    /// The model.
    pub hand: Hand,
    /// Body id of the palm (`None` when the palm has no collision pieces).
    pub palm: Option<usize>,
    /// Body id per finger and link (`None` for links without collision pieces).
    pub links: Vec<Vec<Option<usize>>>,
    /// The state last commanded (limits and couplings applied).
    pub state: HandState,
    /// Every hand body id with its link name (`"palm"`, `"<finger>/<link>"`),
    /// named once here rather than on every grip readout.
    pub names: Vec<(String, usize)>,
}

impl SimHand {
    /// Adds the hand's bodies to `world` at `state` (body names `prefix/palm`,
    /// `prefix/<finger>/<link>`).
    pub fn add(
        world: &mut World,
        hand: Hand,
        state: HandState,
        prefix: &str,
        material: Material,
    ) -> Result<Self, super::PhysicsError> {
        let state = clamp_state(&hand, state);
        let palm = if hand.palm.collision.is_empty() {
            None
        } else {
            Some(world.add_pieces(
                &format!("{prefix}/palm"),
                &hand.palm.collision,
                &state.palm,
                BodyKind::Kinematic,
                material,
            )?)
        };
        let frames = hand.frames(&state);
        let mut links = Vec::new();
        for (f, fin) in hand.fingers.iter().enumerate() {
            let mut ids = Vec::new();
            for (l, g) in fin.links.iter().enumerate() {
                ids.push(if g.collision.is_empty() {
                    None
                } else {
                    Some(world.add_pieces(
                        &format!("{prefix}/{}/{l}", fin.name),
                        &g.collision,
                        &frames[f][l],
                        BodyKind::Kinematic,
                        material,
                    )?)
                });
            }
            links.push(ids);
        }
        let mut names: Vec<(String, usize)> =
            palm.map(|p| ("palm".into(), p)).into_iter().collect();
        for (f, ids) in links.iter().enumerate() {
            for (l, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    names.push((format!("{}/{l}", hand.fingers[f].name), *id));
                }
            }
        }
        Ok(SimHand {
            hand,
            palm,
            links,
            state,
            names,
        })
    }

    /// Commands `state` (clamped into the joint limits, couplings applied) for
    /// the end of the next step.
    pub fn drive(&mut self, world: &mut World, state: HandState) {
        self.state = clamp_state(&self.hand, state);
        if let Some(p) = self.palm {
            world.set_kinematic(p, &self.state.palm);
        }
        let frames = self.hand.frames(&self.state);
        for (f, ids) in self.links.iter().enumerate() {
            for (l, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    world.set_kinematic(*id, &frames[f][l]);
                }
            }
        }
    }

    /// Normal contact force of every hand body on body `object` in the last
    /// step, by link name (zero forces left out).
    pub fn grip(&self, world: &World, object: usize) -> Vec<(String, f64)> {
        self.names
            .iter()
            .filter_map(|(n, id)| {
                let f = world.contact_force(*id, object);
                (f > 0.0).then(|| (n.clone(), f))
            })
            .collect()
    }

    /// The world pose of `object` relative to the palm body (palm⁻¹ · object).
    pub fn relative(&self, world: &World, object: usize) -> Mat4 {
        let palm = match self.palm {
            Some(p) => world.pose(p),
            None => self.state.palm,
        };
        mul(
            &crate::model::kinematics::inverse(&palm),
            &world.pose(object),
        )
    }
}

/// `state` with every joint clamped into its limits and couplings applied.
pub fn clamp_state(hand: &Hand, mut state: HandState) -> HandState {
    for (f, q) in state.joints.iter_mut().enumerate() {
        for (v, l) in q.iter_mut().zip(hand.fingers[f].limits()) {
            *v = v.clamp(l.0, l.1);
        }
    }
    hand.apply_couplings(&mut state);
    state
}
