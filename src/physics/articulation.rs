//! Articulations: links joined by rapier multibody joints (the actuated
//! hand), their motors and coordinates.

use super::World;
use crate::geom::pose_of;
use crate::model::kinematics::Mat4;
use rapier3d_f64::prelude::*;

impl World {
    /// Joins `child` to `parent` by a joint of a rapier multibody (reduced
    /// coordinates: the chain cannot come apart), with a position servo on
    /// its coordinate. The bodies' poses follow from the coordinates: call
    /// [`World::place_articulations`] once every joint is added.
    pub fn articulate(&mut self, parent: usize, child: usize, j: &ArticulationJoint) -> bool {
        let locked = match j.kind {
            crate::model::kinematics::JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
            crate::model::kinematics::JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            crate::model::kinematics::JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
        };
        let mut b = GenericJointBuilder::new(locked)
            .local_frame1(pose_of(&j.frame1))
            .local_frame2(pose_of(&j.frame2))
            .contacts_enabled(false);
        if let Some(axis) = j.axis() {
            b = b
                .limits(axis, [j.limits.0, j.limits.1])
                .motor_model(axis, MotorModel::ForceBased)
                .motor_position(axis, j.start, j.stiffness, j.damping)
                .motor_max_force(axis, j.max_force);
        }
        let (hp, hc) = (self.bodies[parent].handle, self.bodies[child].handle);
        let Some(handle) = self.world.multibody_joints.insert(hp, hc, b.build(), true) else {
            return false;
        };
        if let Some((mb, link)) = self.world.multibody_joints.get_mut(handle) {
            mb.set_self_contacts_enabled(false);
            if j.axis().is_some() {
                if let Some(l) = mb.link_mut(link) {
                    l.joint.apply_displacement(&[j.start]);
                }
                // The new link's one degree of freedom is the last one.
                if let Some(a) = mb.armature_mut().as_mut_slice().last_mut() {
                    *a = j.armature;
                }
                if let Some(f) = mb.frictions_mut().as_mut_slice().last_mut() {
                    *f = j.friction.max(0.0);
                }
                // rapier gives every angular coordinate a viscous damping of
                // 0.1 in world units (N·m·s/rad in a metre-kilogram world,
                // 1e-8 of that in a centimetre-gram one); the servo's damping
                // is the joint's only damping here.
                if let Some(d) = mb.damping_mut().as_mut_slice().last_mut() {
                    *d = 0.0;
                }
            }
        }
        true
    }

    /// Welds body `b` to body `a` where they are now (a rapier impulse joint
    /// locking all six axes): a kinematic `a` drags a dynamic `b` along with
    /// the velocity it moves at (the carried root of an actuated hand).
    pub fn weld(&mut self, a: usize, b: usize) {
        let (pa, pb) = (self.pose(a), self.pose(b));
        let rel = crate::model::kinematics::mul(&crate::model::kinematics::inverse(&pa), &pb);
        let j = FixedJointBuilder::new()
            .local_frame1(pose_of(&rel))
            .local_frame2(Pose::IDENTITY)
            .contacts_enabled(false);
        let (ha, hb) = (self.bodies[a].handle, self.bodies[b].handle);
        self.world.impulse_joints.insert(ha, hb, j.build(), true);
    }

    /// Places every articulated body from its joint coordinates (after
    /// [`World::articulate`]).
    pub fn place_articulations(&mut self) {
        let w = &mut self.world;
        let roots: Vec<RigidBodyHandle> = w
            .multibody_joints
            .multibodies()
            .map(|m| m.root().rigid_body_handle())
            .collect();
        for r in roots {
            if let Some(link) = w.multibody_joints.rigid_body_link(r).copied() {
                if let Some(mb) = w.multibody_joints.get_multibody_mut(link.multibody) {
                    mb.forward_kinematics(&w.bodies, true);
                    mb.update_rigid_bodies(&mut w.bodies, true);
                }
            }
        }
    }

    /// Sets the servo target of the joint that attaches articulated body
    /// `child` to its parent (its coordinate: radians or length units).
    pub fn set_joint_target(&mut self, child: usize, target: f64, j: &ArticulationJoint) {
        let Some(axis) = j.axis() else { return };
        let h = MultibodyJointHandle(self.bodies[child].handle.0);
        if let Some((mb, link)) = self.world.multibody_joints.get_mut(h) {
            if let Some(l) = mb.link_mut(link) {
                l.joint
                    .data
                    .set_motor_position(axis, target, j.stiffness, j.damping);
            }
        }
    }

    /// The coordinate of the joint attaching articulated body `child`.
    pub fn joint_coordinate(&self, child: usize) -> f64 {
        let h = MultibodyJointHandle(self.bodies[child].handle.0);
        match self.world.multibody_joints.get(h) {
            Some((mb, link)) => {
                let j = &mb.link(link).expect("link of a joint").joint;
                let c = j.coords();
                if j.data.locked_axes.contains(JointAxesMask::LIN_X) {
                    c[3]
                } else {
                    c[0]
                }
            }
            None => 0.0,
        }
    }
}

/// A joint of an articulation (rapier multibody) with a position servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArticulationJoint {
    /// Revolute (about the frames' x axis), prismatic (along it) or fixed.
    pub kind: crate::model::kinematics::JointKind,
    /// The joint frame in the parent body's frame (x: the motion axis).
    pub frame1: Mat4,
    /// The joint frame in the child body's frame at coordinate 0.
    pub frame2: Mat4,
    /// Limits of the coordinate.
    pub limits: (f64, f64),
    /// Initial coordinate (and servo target).
    pub start: f64,
    /// Servo stiffness (force or torque per unit of coordinate error).
    pub stiffness: f64,
    /// Servo damping (force or torque per unit of coordinate rate).
    pub damping: f64,
    /// Largest servo force or torque (the actuator's effort limit).
    pub max_force: f64,
    /// Reflected rotor inertia added to the coordinate's mass (MuJoCo's
    /// `armature`): mass·length² (revolute) or mass (prismatic).
    pub armature: f64,
    /// Dry friction of the coordinate (MuJoCo's `frictionloss`, rapier's
    /// multibody joint friction): the largest torque (mass·length²/s²) or
    /// force (mass·length/s²) with which it resists motion; 0: none.
    pub friction: f64,
}

impl ArticulationJoint {
    fn axis(&self) -> Option<JointAxis> {
        match self.kind {
            crate::model::kinematics::JointKind::Revolute => Some(JointAxis::AngX),
            crate::model::kinematics::JointKind::Prismatic => Some(JointAxis::LinX),
            crate::model::kinematics::JointKind::Fixed => None,
        }
    }
}
