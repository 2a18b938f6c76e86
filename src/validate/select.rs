//! Physics in the loop (`simrun plan`, unless `--no-validate`): planned
//! candidates are validated in the planner's order (ε, best first) and only
//! grasps that hold are kept, ranked by their robustness score.
//!
//! The **robustness score** of a validated grasp is the margin of its worst
//! direction: `1 − max over the six pushes of max(translation /
//! max_translation, rotation / max_rotation_deg)` — 1 when the object did not
//! move relative to the palm in any push, 0 at a limit, and a failed grasp
//! scores 0. With the protocol's noisy-pose repetitions (`noise_trials`), the
//! score is `(repetitions held + margin) / (trials + 1)`: the fraction held
//! under noise, the nominal run counted as a trial worth its margin. It is
//! measured under the protocol that validated the grasp, so it is comparable
//! between grasps of one run. Ties (equal scores) keep the planner's order (ε).
//!
//! The candidates are validated in fixed chunks (`wanted` grasps at a time,
//! whatever the thread count), and validation stops after the chunk in which
//! `wanted` grasps held: which candidates were validated, and so the result,
//! does not depend on the number of threads.

use super::{validate_all, GraspOutcome, Protocol, Validator};
use crate::synthesis::planner::PhysicsCheck;
use crate::synthesis::Grasp;
use std::collections::BTreeMap;
use std::time::Instant;

/// The robustness score of `o` under `p` (see the module docs): in [0, 1],
/// 0 for a grasp that failed or could not be validated. With noisy-pose
/// repetitions (`noise_trials` > 0) the nominal run counts as one more trial
/// worth its margin: `(held repetitions + margin) / (trials + 1)`.
pub fn robustness(o: &GraspOutcome, p: &Protocol) -> f64 {
    if !o.success || o.tests.is_empty() {
        return 0.0;
    }
    let worst = o
        .tests
        .iter()
        .map(|t| (t.translation / p.max_translation).max(t.rotation_deg / p.max_rotation_deg))
        .fold(0.0, f64::max);
    let margin = (1.0 - worst).clamp(0.0, 1.0);
    match &o.noise {
        Some(n) => (n.held as f64 + margin) / (n.trials as f64 + 1.0),
        None => margin,
    }
}

/// Why a candidate was dropped, as counted in [`PhysicsCheck::dropped`]:
/// `"failed +x"` (the first failing push, object frame), `"error: …"`.
fn drop_reason(o: &GraspOutcome) -> String {
    if let Some(e) = &o.error {
        // The message up to its first colon: a stable key to count by.
        let head = e.split(':').next().unwrap_or(e).trim();
        return format!("error: {head}");
    }
    match o.tests.iter().find(|t| !t.success) {
        Some(t) => {
            let d = t.direction;
            let (k, s) = (0..3)
                .map(|k| (k, d[k]))
                .find(|(_, v)| *v != 0.0)
                .unwrap_or((0, 1.0));
            format!(
                "failed {}{}",
                if s > 0.0 { "+" } else { "−" },
                ["x", "y", "z"][k]
            )
        }
        None => "failed".into(),
    }
}

/// What [`keep_holding`] returns.
#[derive(Debug, Clone)]
pub struct Held {
    /// The grasps that held, best score first (`rank` renumbered from 1;
    /// `robustness` set), at most `wanted`.
    pub grasps: Vec<Grasp>,
    /// Their validation outcomes, in the same order.
    pub outcomes: Vec<GraspOutcome>,
    /// The counts for the plan report.
    pub check: PhysicsCheck,
}

/// Validates `candidates` (in their order) with `v` until `wanted` held and
/// returns those, ranked by [`robustness`] (ties: candidate order); the
/// report names `v`'s drive.
pub fn keep_holding(v: &Validator, candidates: &[Grasp], wanted: usize, threads: usize) -> Held {
    keep_holding_cached(v, candidates, wanted, threads, &mut OutcomeCache::default())
}

/// Outcomes of earlier [`keep_holding_cached`] calls with one validator
/// (protocol, drive, hand, object), by grasp: a grasp's outcome depends on
/// its palm, joints, pre-grasp and ε alone — and on its place in its chunk
/// when the protocol repeats it under noise (the repetitions' seed) — so a
/// later round of `simrun plan --max-attempts`, whose candidates begin with
/// the earlier round's, validates only the new ones. A cache filled under
/// another protocol or drive is not used (it is refilled).
#[derive(Default)]
pub struct OutcomeCache {
    key: Option<String>,
    outcomes: std::collections::HashMap<String, GraspOutcome>,
}

/// What an outcome is looked up by (see [`OutcomeCache`]).
fn outcome_key(g: &Grasp, place: usize, noisy: bool) -> String {
    let palm: Vec<u64> = g.palm.iter().flatten().map(|x| x.to_bits()).collect();
    let bits = |m: &BTreeMap<String, Vec<f64>>| -> Vec<(String, Vec<u64>)> {
        m.iter()
            .map(|(k, v)| (k.clone(), v.iter().map(|x| x.to_bits()).collect()))
            .collect()
    };
    format!(
        "{palm:?} {:?} {:?} {:?} {}",
        bits(&g.joints),
        g.pregrasp.as_ref().map(bits),
        g.epsilon.map(f64::to_bits),
        if noisy { place } else { 0 }
    )
}

/// [`keep_holding`] with outcomes taken from and left in `cache`.
pub fn keep_holding_cached(
    v: &Validator,
    candidates: &[Grasp],
    wanted: usize,
    threads: usize,
    cache: &mut OutcomeCache,
) -> Held {
    let t0 = Instant::now();
    // Only verdicts are kept here: a protocol that leaves `stop_at_failure`
    // out stops each grasp at its first failed direction (the same verdicts,
    // the same six tests of every held grasp, the same first failure).
    let stopping;
    let v = if v.protocol.stop_at_failure.is_none() {
        stopping = v.clone().protocol(Protocol {
            stop_at_failure: Some(true),
            ..v.protocol.clone()
        });
        &stopping
    } else {
        v
    };
    let chunk = wanted.max(1);
    let mut held: Vec<(usize, f64, GraspOutcome)> = Vec::new();
    let mut dropped: BTreeMap<String, usize> = BTreeMap::new();
    let mut validated = 0;
    // The hand and object are the caller's (one planner run's); the
    // settings that change an outcome are these.
    let key = format!(
        "{} {:?} {:?} {} {} {:p} {:p}",
        serde_json::to_string(&v.protocol).unwrap_or_default(),
        v.drive,
        v.spec,
        v.frames_per_test,
        v.states_every,
        v.hand,
        v.object
    );
    if cache.key.as_ref() != Some(&key) {
        *cache = OutcomeCache {
            key: Some(key),
            outcomes: Default::default(),
        };
    }
    let noisy = v.protocol.noise_trials > 0;
    for (c, part) in candidates.chunks(chunk).enumerate() {
        if held.len() >= wanted {
            break;
        }
        // The chunk's outcomes: those of earlier calls as they were, the
        // others validated now (each as if in its place in the chunk).
        let keys: Vec<String> = part
            .iter()
            .enumerate()
            .map(|(i, g)| outcome_key(g, i, noisy))
            .collect();
        let mut todo: Vec<usize> = (0..part.len())
            .filter(|&i| !cache.outcomes.contains_key(&keys[i]))
            .collect();
        // Under noise an outcome depends on its place in the validated
        // list: a chunk with any new grasp is validated whole.
        if noisy && !todo.is_empty() {
            todo = (0..part.len()).collect();
        }
        let fresh: Vec<Grasp> = todo.iter().map(|&i| part[i].clone()).collect();
        for (&i, o) in todo.iter().zip(validate_all(v, &fresh, threads)) {
            cache.outcomes.insert(keys[i].clone(), o);
        }
        let outs: Vec<GraspOutcome> = keys
            .iter()
            .enumerate()
            .map(|(i, k)| {
                let mut o = cache.outcomes[k].clone();
                o.index = i;
                o
            })
            .collect();
        for (i, o) in outs.into_iter().enumerate() {
            validated += 1;
            if o.success {
                let s = robustness(&o, &v.protocol);
                held.push((c * chunk + i, s, o));
            } else {
                *dropped.entry(drop_reason(&o)).or_default() += 1;
            }
        }
    }
    held.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let surplus = held.len().saturating_sub(wanted);
    held.truncate(wanted);
    let mut grasps = Vec::new();
    let mut outcomes = Vec::new();
    for (r, (i, s, o)) in held.into_iter().enumerate() {
        let mut g = candidates[i].clone();
        g.rank = Some(r + 1);
        g.robustness = Some(s);
        grasps.push(g);
        outcomes.push(o);
    }
    let check = PhysicsCheck {
        drive: serde_json::to_value(v.drive)
            .ok()
            .and_then(|d| d.as_str().map(str::to_string))
            .unwrap_or_default(),
        drive_choice: None,
        protocol: serde_json::to_value(&v.protocol).unwrap_or_default(),
        candidates: candidates.len(),
        validated,
        held: grasps.len() + surplus,
        returned: grasps.len(),
        dropped,
        time_s: t0.elapsed().as_secs_f64(),
        rounds: Vec::new(),
    };
    Held {
        grasps,
        outcomes,
        check,
    }
}
