//! The planning stage of a scene run: every `Synthesize` action runs the
//! two-stage planner in-process before simulating (a grasp depends only on the
//! models), on the compiled object mesh, with floors and `avoid` bodies as
//! obstacles.

use super::load::Scene;
use super::task::{self, Action, StoredGrasp};
use crate::error::LoadError;
use crate::geom::Mat4;
use crate::model::shape::LinkGeometry;
use crate::model::TriMesh;
use crate::synthesis::planner::{ApproachCone, Planner};
use crate::synthesis::report::ReportContext;
use crate::synthesis::scene::{cone_spec, floor_obstacle, resolve_profiles, search_order};
use crate::synthesis::{plan, Grasp, GraspReport, PlanInput};

fn err(file: &str, place: &str, msg: impl std::fmt::Display) -> LoadError {
    LoadError::new(file, place, msg)
}

/// Runs every `Synthesize` action (before simulating: a grasp depends only on
/// the models) and returns the stored grasps; the automatic planner uses
/// every core (its results do not depend on the thread count).
pub fn synthesize(scene: &Scene) -> Result<Vec<StoredGrasp>, LoadError> {
    synthesize_on(scene, crate::util::default_threads())
}

/// [`synthesize`] with the automatic planner on `threads` threads.
pub fn synthesize_on(scene: &Scene, threads: usize) -> Result<Vec<StoredGrasp>, LoadError> {
    let file = scene.file.as_str();
    let s = &scene.spec;
    let hand = scene.hand.as_ref();
    let mut out: Vec<StoredGrasp> = Vec::new();
    for (i, a) in s.tasks.iter().enumerate() {
        let Action::Synthesize {
            name,
            object,
            palm,
            planner,
            from_above_deg,
            search_order: names,
            contact,
            floor,
            avoid,
            profiles,
        } = a
        else {
            continue;
        };
        let place = format!("tasks[{i}] Synthesize {name:?}");
        let hand = hand.ok_or_else(|| err(file, &place, "the scene has no hand"))?;
        if out.iter().any(|g| &g.name == name) {
            return Err(err(file, &place, "a grasp of this name exists already"));
        }
        let b = scene
            .bodies
            .iter()
            .find(|b| &b.spec.name == object)
            .ok_or_else(|| err(file, &place, format!("no body named {object:?}")))?;
        let mesh = &b.shape.mesh;
        let (spec, mu) =
            cone_spec(hand, contact.as_ref()).map_err(|e| e.under(&place).in_file(file))?;
        let mut obstacles: Vec<(Mat4, LinkGeometry)> =
            floor.map(floor_obstacle).into_iter().collect();
        let to_object = crate::model::kinematics::inverse(&b.spec.pose.matrix());
        for n in avoid {
            let o = scene
                .bodies
                .iter()
                .find(|o| &o.spec.name == n)
                .ok_or_else(|| err(file, &place, format!("avoid: no body named {n:?}")))?;
            let g = LinkGeometry {
                collision: o.shape.pieces.clone(),
                mesh: TriMesh::default(),
            };
            let pose = crate::model::kinematics::mul(&to_object, &o.spec.pose.matrix());
            obstacles.push((pose, g));
        }
        // The palm, order and profiles: given, or the automatic planner's
        // best grasp (its two-stage result kept).
        let (palm_m, order, profiles, auto) = match palm {
            Some(palm) => {
                if planner.is_some() || from_above_deg.is_some() {
                    return Err(err(
                        file,
                        &place,
                        "planner and from_above_deg are settings of the automatic planner: leave out palm to use it",
                    ));
                }
                let order = search_order(hand, names).map_err(|e| e.under(&place).in_file(file))?;
                let profiles =
                    resolve_profiles(hand, profiles).map_err(|e| e.under(&place).in_file(file))?;
                (palm.matrix(), order, profiles, None)
            }
            None => {
                if !names.is_empty() || !profiles.is_empty() {
                    return Err(err(
                        file,
                        &place,
                        "the automatic planner (no palm given) chooses the finger order and open posture itself: leave out search_order and profiles",
                    ));
                }
                if let Some(d) = from_above_deg {
                    if !(0.0..=180.0).contains(d) {
                        return Err(err(
                            file,
                            &format!("{place}.from_above_deg"),
                            "must be in [0, 180] degrees",
                        ));
                    }
                }
                let mut settings = planner.as_deref().cloned().unwrap_or_default();
                let body = b.spec.pose.matrix();
                if let Some(d) = from_above_deg {
                    if settings.approach_cone.is_some() {
                        return Err(err(
                            file,
                            &place,
                            "give from_above_deg or planner.approach_cone, not both",
                        ));
                    }
                    // World +z in the object frame: the palm comes from there.
                    settings.approach_cone = Some(ApproachCone {
                        dir: [body[2][0], body[2][1], body[2][2]],
                        max_deg: *d,
                    });
                }
                settings
                    .check()
                    .map_err(|e| e.under("planner").under(&place).in_file(file))?;
                let p = Planner::new(hand, mesh)
                    .object_name(object.clone())
                    .contact(spec, mu)
                    .obstacles(obstacles.clone())
                    .settings(settings);
                let rep = p.run(threads).map_err(|e| err(file, &place, e))?;
                // With from_above_deg the approach cone already keeps every
                // palm within it (the palm approaches along the inward normal
                // of its sample): the best-ranked grasp is the one.
                let Some(g) = rep.grasps.first() else {
                    return Err(err(
                        file,
                        &place,
                        format!(
                            "the automatic planner found no usable grasp: {} attempts, {} reached force closure{}",
                            rep.attempts,
                            rep.force_closure_attempts,
                            from_above_deg
                                .map(|d| format!(" (palms within from_above_deg {d}° of straight down)"))
                                .unwrap_or_default()
                        ),
                    ));
                };
                let (order, mut profiles) = (rep.order.clone(), rep.profiles.clone());
                // A finger the planner restarted at its opening limits (its
                // open posture was inside the object) closes from there.
                if let Some(pre) = &g.pregrasp {
                    for (f, ps) in hand.fingers.iter().zip(profiles.iter_mut()) {
                        for (p, v) in ps.iter_mut().zip(&pre[&f.name]) {
                            p.start = *v;
                        }
                    }
                }
                let g = g.clone();
                (*g.palm, order, profiles, Some((g, rep)))
            }
        };
        let input = PlanInput {
            hand,
            object: mesh,
            object_pose: crate::model::kinematics::IDENTITY,
            palm: palm_m,
            order,
            profiles,
            spec,
            mu,
            torque_scale: crate::mechanics::TorqueScale::MaxRadius,
            search: Default::default(),
            volume: false,
            obstacles,
            clear_closing: false,
        };
        let (grasp, planned) = match auto {
            Some((g, rep)) => (g, Some(rep)),
            None => {
                let r = plan(&input).map_err(|e| err(file, &place, e))?;
                if let Some(f) = &r.failure {
                    return Err(err(file, &place, format!("no force-closure grasp: {f}")));
                }
                (Grasp::from_result(hand, input.palm, r, spec, mu), None)
            }
        };
        let r = grasp
            .result
            .as_deref()
            .expect("a planned grasp keeps its result");
        let open: Vec<Vec<f64>> = input
            .profiles
            .iter()
            .map(|p| p.iter().map(|j| j.start).collect())
            .collect();
        let squeeze = match s.motion.grip {
            None => task::SqueezeReport {
                value: s.motion.squeeze,
                rule: "motion.squeeze",
                mass: None,
                load: None,
                epsilon: None,
                grip_needed: None,
            },
            Some(rule) => {
                let eps = r.stages.last().map(|st| st.epsilon).unwrap_or(0.0);
                if !(eps > 0.0) {
                    return Err(err(
                        file,
                        &place,
                        "motion.grip needs a grasp with ε > 0 to derive the squeeze",
                    ));
                }
                let mass = b.spec.density * mesh.signed_volume().abs();
                let c = mesh.centroid();
                let f = mass * (crate::geom::norm(s.world.gravity) + s.motion.max_accel);
                // Worst case: the force along the direction that maximises its
                // torque about the origin, |c| · f.
                let tau = crate::geom::norm(c) * f / r.torque_scale;
                let load = (f * f + tau * tau).sqrt();
                let needed = rule.safety * load / eps;
                task::SqueezeReport {
                    value: needed / (rule.stiffness * mass),
                    rule: "motion.grip",
                    mass: Some(mass),
                    load: Some(load),
                    epsilon: Some(eps),
                    grip_needed: Some(needed),
                }
            }
        };
        let squeezed = crate::model::squeeze::squeezed(hand, &open, &r.final_joints, squeeze.value);
        let report = GraspReport::new(
            &ReportContext {
                scene: name,
                hand,
                object,
                triangles: mesh.triangles.len(),
                palm_in_object: &input.palm,
                order: &input.order,
                spec,
                mu,
                thesis: None,
            },
            r,
        );
        out.push(StoredGrasp {
            name: name.clone(),
            object: object.clone(),
            spec,
            squeezed,
            open,
            grasp,
            report,
            squeeze,
            planned,
        });
    }
    Ok(out)
}
