//! What a run did, body by body and step by step: one [`Observation`] of a
//! world (every body's pose and velocity, the hand's palm and joints, the
//! contact forces on each hand link), and [`States`], a run's observations
//! written as JSON Lines or as a NumPy `.npz` archive (docs/states.md).
//!
//! Frames and units are the world's: poses in the world frame, lengths in
//! the world's length unit (the scene's: cm for the thesis scenes, m for
//! URDF/MJCF validation worlds), seconds, radians, forces in
//! mass·length/s². Quaternions are `[x, y, z, w]` (glTF's and scipy's order)
//! with `w ≥ 0`.

use super::hand::SimHand;
use super::World;
use crate::model::kinematics::{origin, Mat4};
use std::path::Path;

/// The state of a world at one moment (world frame, world units).
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Simulated time, s.
    pub time: f64,
    /// Every body's name, in id order (a scene's bodies first, then the
    /// hand's `hand/palm`, `hand/<finger>/<link>`, and with the actuated
    /// drive the collider-less `hand/base`).
    pub names: Vec<String>,
    /// Every body's world pose.
    pub poses: Vec<Mat4>,
    /// Every body's linear velocity, length/s.
    pub linear_velocity: Vec<[f64; 3]>,
    /// Every body's angular velocity, rad/s.
    pub angular_velocity: Vec<[f64; 3]>,
    /// Per finger (the hand's order): its name and actuated joint values now
    /// (the actuated drive reads the multibody; the kinematic drive has
    /// exactly the command).
    pub joints: Vec<(String, Vec<f64>)>,
    /// Per finger: the commanded joint values (limits and couplings applied).
    pub joint_targets: Vec<(String, Vec<f64>)>,
    /// The palm pose commanded.
    pub palm: Option<Mat4>,
    /// The hand's links with collision pieces (`palm`, `<finger>/<link>`).
    pub links: Vec<String>,
    /// Per link: the normal contact force on it from every body that is not
    /// the hand's, in the last step (mass·length/s², world).
    pub contact_forces: Vec<[f64; 3]>,
    /// The same forces by touching body: `(link index, body id, force)` for
    /// every link–body pair in contact (non-zero force), links in order.
    pub contacts: Vec<(usize, usize, [f64; 3])>,
}

/// Ids of `hand`'s bodies (palm, links, bases), sorted; empty without a hand.
pub fn hand_ids(hand: Option<&SimHand>) -> Vec<usize> {
    let Some(h) = hand else {
        return Vec::new();
    };
    let mut ids: Vec<usize> = h.names.iter().map(|(_, id)| *id).collect();
    ids.extend(h.palm);
    ids.extend(&h.bases);
    ids.extend(h.links.iter().flatten().flatten());
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// Ids of `world`'s bodies not in `hand_ids` (sorted, as [`hand_ids`] gives).
pub fn other_ids(world: &World, hand_ids: &[usize]) -> Vec<usize> {
    (0..world.bodies.len())
        .filter(|i| hand_ids.binary_search(i).is_err())
        .collect()
}

/// Observes `world` now: every body, and the hand's joints and link contact
/// forces from `others` (the ids of the bodies that are not the hand's).
pub fn observe(world: &World, hand: Option<&SimHand>, others: &[usize]) -> Observation {
    let w = world;
    let n = w.bodies.len();
    let (lin, ang): (Vec<_>, Vec<_>) = (0..n).map(|i| w.velocity(i)).unzip();
    let mut o = Observation {
        time: w.time,
        names: w.bodies.iter().map(|b| b.name.clone()).collect(),
        poses: (0..n).map(|i| w.pose(i)).collect(),
        linear_velocity: lin,
        angular_velocity: ang,
        joints: Vec::new(),
        joint_targets: Vec::new(),
        palm: None,
        links: Vec::new(),
        contact_forces: Vec::new(),
        contacts: Vec::new(),
    };
    if let Some(h) = hand {
        let names = h.hand.fingers.iter().map(|f| f.name.clone());
        o.joints = names.clone().zip(h.joint_values(w)).collect();
        o.joint_targets = names.zip(h.state.joints.clone()).collect();
        o.palm = Some(h.state.palm);
        for (l, (name, id)) in h.names.iter().enumerate() {
            o.links.push(name.clone());
            let mut total = [0.0; 3];
            for &b in others {
                let f = w.contact_force_on(*id, &[b]);
                if f != [0.0; 3] {
                    o.contacts.push((l, b, f));
                    for k in 0..3 {
                        total[k] += f[k];
                    }
                }
            }
            o.contact_forces.push(total);
        }
    }
    o
}

/// What every line of a states file shares (its header).
#[derive(Debug, Clone, PartialEq)]
pub struct StatesHeader {
    /// What was run (a scene's name, or `grasp 3 +x` for a validation test).
    pub source: String,
    /// The world's length unit per metre (100: centimetres).
    pub length_unit: f64,
    /// Physics step, s.
    pub dt: f64,
    /// Steps between samples.
    pub every: u64,
    /// Gravity at the start, length/s².
    pub gravity: [f64; 3],
    /// Named moments of the run by step (`closed`, `push` for a validation
    /// test; none for a scene).
    pub events: Vec<(String, u64)>,
}

/// A run's observations in order, with the step each was taken at.
#[derive(Debug, Clone, PartialEq)]
pub struct States {
    /// What the samples share.
    pub header: StatesHeader,
    /// `(step, observation)`, steps increasing.
    pub samples: Vec<(u64, Observation)>,
}

/// The file format a states path asks for: NumPy `.npz` when it ends in
/// `.npz`, else JSON Lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatesFormat {
    /// One JSON object per line: the header, then one per sample.
    JsonLines,
    /// A zip of `.npy` arrays (`numpy.load`).
    Npz,
}

impl StatesFormat {
    /// The format `path`'s extension asks for.
    pub fn of(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("npz") => StatesFormat::Npz,
            _ => StatesFormat::JsonLines,
        }
    }
}

pub use crate::geom::quaternion;

impl States {
    /// An empty record.
    pub fn new(header: StatesHeader) -> Self {
        States {
            header,
            samples: Vec::new(),
        }
    }

    /// Records `o`, taken after `step` steps.
    pub fn push(&mut self, step: u64, o: Observation) {
        self.samples.push((step, o));
    }

    /// Writes the record to `path` atomically, in the format its extension
    /// asks for ([`StatesFormat::of`]).
    pub fn write(&self, path: &Path) -> Result<(), crate::error::IoError> {
        let bytes = match StatesFormat::of(path) {
            StatesFormat::JsonLines => self.to_jsonl(),
            StatesFormat::Npz => self.to_npz(),
        };
        crate::error::write_file_in_new_dir(path, &bytes)
    }

    /// Body names, links and fingers (from the first sample; the same in
    /// every sample of a run).
    fn layout(&self) -> (Vec<String>, Vec<String>, Vec<(String, usize)>) {
        match self.samples.first() {
            Some((_, o)) => (
                o.names.clone(),
                o.links.clone(),
                o.joints.iter().map(|(n, q)| (n.clone(), q.len())).collect(),
            ),
            None => Default::default(),
        }
    }

    /// The header as JSON (the first line of a JSON Lines file; the
    /// `header` entry of an `.npz`, as text).
    pub fn header_json(&self) -> serde_json::Value {
        use serde_json::json;
        let h = &self.header;
        let (bodies, links, fingers) = self.layout();
        json!({
            "format": "grasplab-states",
            "version": 1,
            "source": h.source,
            "frame": "world",
            "length_unit": h.length_unit,
            "dt": h.dt,
            "every": h.every,
            "gravity": h.gravity,
            "events": h.events.iter().map(|(n, s)| json!({"name": n, "step": s})).collect::<Vec<_>>(),
            "quaternion": "xyzw",
            "bodies": bodies,
            "links": links,
            "fingers": fingers.iter().map(|(n, d)| json!({"name": n, "dof": d})).collect::<Vec<_>>(),
            "samples": self.samples.len(),
        })
    }

    /// The JSON Lines text: a header line, then one line per sample.
    pub fn to_jsonl(&self) -> Vec<u8> {
        use serde_json::json;
        let header = self.header_json();
        let mut out = String::new();
        out.push_str(&header.to_string());
        out.push('\n');
        for (step, o) in &self.samples {
            let rows =
                |v: &[(String, Vec<f64>)]| v.iter().map(|(_, q)| q.clone()).collect::<Vec<_>>();
            let line = json!({
                "step": step,
                "time": o.time,
                "position": o.poses.iter().map(origin).collect::<Vec<_>>(),
                "quaternion": o.poses.iter().map(quaternion).collect::<Vec<_>>(),
                "linear_velocity": o.linear_velocity,
                "angular_velocity": o.angular_velocity,
                "palm_position": o.palm.as_ref().map(origin),
                "palm_quaternion": o.palm.as_ref().map(quaternion),
                "joints": rows(&o.joints),
                "joint_targets": rows(&o.joint_targets),
                "link_force": o.contact_forces,
                "contacts": o.contacts.iter().map(|(l, b, f)| json!([l, b, f[0], f[1], f[2]])).collect::<Vec<_>>(),
            });
            out.push_str(&line.to_string());
            out.push('\n');
        }
        out.into_bytes()
    }

    /// The `.npz` archive (stored, not compressed, like `numpy.savez`):
    /// `header (1,)` (the JSON header as text), `time (T,)`, `step (T,)`, `body_names (B,)`, `position (T,B,3)`,
    /// `quaternion (T,B,4)`, `linear_velocity`/`angular_velocity (T,B,3)`,
    /// and with a hand `palm_position (T,3)`, `palm_quaternion (T,4)`,
    /// `joint_names (J,)` (`finger/index`), `joints`/`joint_targets (T,J)`,
    /// `link_names (L,)`, `link_force (T,L,3)` and `contacts (K,6)` (rows of
    /// sample, link, body, fx, fy, fz). Strings are fixed-width Unicode
    /// (`<U`), numbers little-endian f64/i64: `numpy.load` reads every array
    /// without `allow_pickle`.
    pub fn to_npz(&self) -> Vec<u8> {
        let (bodies, links, fingers) = self.layout();
        let t = self.samples.len();
        let b = bodies.len();
        let mut arrays: Vec<(&str, Npy)> =
            vec![("header", Npy::strings(&[self.header_json().to_string()]))];
        let all = |f: &dyn Fn(&Observation) -> Vec<f64>| -> Vec<f64> {
            self.samples.iter().flat_map(|(_, o)| f(o)).collect()
        };
        arrays.push(("time", Npy::f64(vec![t], all(&|o| vec![o.time]))));
        arrays.push((
            "step",
            Npy::i64(
                vec![t],
                self.samples.iter().map(|(s, _)| *s as i64).collect(),
            ),
        ));
        arrays.push(("body_names", Npy::strings(&bodies)));
        arrays.push((
            "position",
            Npy::f64(
                vec![t, b, 3],
                all(&|o| o.poses.iter().flat_map(origin).collect()),
            ),
        ));
        arrays.push((
            "quaternion",
            Npy::f64(
                vec![t, b, 4],
                all(&|o| o.poses.iter().flat_map(quaternion).collect()),
            ),
        ));
        arrays.push((
            "linear_velocity",
            Npy::f64(
                vec![t, b, 3],
                all(&|o| o.linear_velocity.iter().flatten().copied().collect()),
            ),
        ));
        arrays.push((
            "angular_velocity",
            Npy::f64(
                vec![t, b, 3],
                all(&|o| o.angular_velocity.iter().flatten().copied().collect()),
            ),
        ));
        let has_hand = self.samples.iter().any(|(_, o)| o.palm.is_some());
        if has_hand {
            let j: usize = fingers.iter().map(|(_, d)| d).sum();
            let l = links.len();
            let palm = |o: &Observation| o.palm.unwrap_or(crate::model::kinematics::IDENTITY);
            arrays.push((
                "palm_position",
                Npy::f64(vec![t, 3], all(&|o| origin(&palm(o)).to_vec())),
            ));
            arrays.push((
                "palm_quaternion",
                Npy::f64(vec![t, 4], all(&|o| quaternion(&palm(o)).to_vec())),
            ));
            let names: Vec<String> = fingers
                .iter()
                .flat_map(|(n, d)| (0..*d).map(move |i| format!("{n}/{i}")))
                .collect();
            arrays.push(("joint_names", Npy::strings(&names)));
            let flat = |v: &[(String, Vec<f64>)]| v.iter().flat_map(|(_, q)| q.clone()).collect();
            arrays.push(("joints", Npy::f64(vec![t, j], all(&|o| flat(&o.joints)))));
            arrays.push((
                "joint_targets",
                Npy::f64(vec![t, j], all(&|o| flat(&o.joint_targets))),
            ));
            arrays.push(("link_names", Npy::strings(&links)));
            arrays.push((
                "link_force",
                Npy::f64(
                    vec![t, l, 3],
                    all(&|o| o.contact_forces.iter().flatten().copied().collect()),
                ),
            ));
            let rows: Vec<f64> = self
                .samples
                .iter()
                .enumerate()
                .flat_map(|(s, (_, o))| {
                    o.contacts.iter().flat_map(move |(l, b, f)| {
                        [s as f64, *l as f64, *b as f64, f[0], f[1], f[2]]
                    })
                })
                .collect();
            arrays.push(("contacts", Npy::f64(vec![rows.len() / 6, 6], rows)));
        }
        npz(&arrays)
    }
}

/// One array of an `.npz`: its `.npy` dtype, shape and little-endian bytes.
///
/// Written by hand: the `.npy` format is a 10-byte preamble and a Python
/// dict literal (NEP 1); the crates that write it pull in `ndarray` for
/// what is a few lines here.
struct Npy {
    descr: String,
    shape: Vec<usize>,
    data: Vec<u8>,
}

impl Npy {
    fn f64(shape: Vec<usize>, v: Vec<f64>) -> Self {
        debug_assert_eq!(shape.iter().product::<usize>(), v.len());
        Npy {
            descr: "<f8".into(),
            shape,
            data: v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }

    fn i64(shape: Vec<usize>, v: Vec<i64>) -> Self {
        Npy {
            descr: "<i8".into(),
            shape,
            data: v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }

    /// Fixed-width UTF-32 strings (`<U{n}`, n the longest name in chars).
    fn strings(v: &[String]) -> Self {
        let n = v
            .iter()
            .map(|s| s.chars().count())
            .max()
            .unwrap_or(0)
            .max(1);
        let mut data = Vec::with_capacity(v.len() * n * 4);
        for s in v {
            let mut k = 0;
            for c in s.chars() {
                data.extend((c as u32).to_le_bytes());
                k += 1;
            }
            data.extend(std::iter::repeat_n(0u8, (n - k) * 4));
        }
        Npy {
            descr: format!("<U{n}"),
            shape: vec![v.len()],
            data,
        }
    }

    /// The `.npy` file (format version 1.0, header padded to 64 bytes).
    fn bytes(&self) -> Vec<u8> {
        let shape = match self.shape.len() {
            1 => format!("({},)", self.shape[0]),
            _ => format!(
                "({})",
                self.shape
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        let mut header = format!(
            "{{'descr': '{}', 'fortran_order': False, 'shape': {shape}, }}",
            self.descr
        );
        let total = 10 + header.len() + 1;
        header.push_str(&" ".repeat((64 - total % 64) % 64));
        header.push('\n');
        let mut out = Vec::with_capacity(10 + header.len() + self.data.len());
        out.extend(b"\x93NUMPY\x01\x00");
        out.extend((header.len() as u16).to_le_bytes());
        out.extend(header.as_bytes());
        out.extend(&self.data);
        out
    }
}

/// The `.npz` archive of `arrays` (`NAME.npy` entries, stored, dated
/// 1980-01-01 so the same arrays give the same bytes).
fn npz(arrays: &[(&str, Npy)]) -> Vec<u8> {
    use std::io::Write;
    let mut zw = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .last_modified_time(zip::DateTime::default())
        .large_file(false);
    for (name, a) in arrays {
        let bytes = a.bytes();
        let o = if bytes.len() > u32::MAX as usize / 2 {
            opts.large_file(true)
        } else {
            opts
        };
        zw.start_file(format!("{name}.npy"), o)
            .expect("an in-memory zip entry");
        zw.write_all(&bytes).expect("writing to memory");
    }
    zw.finish().expect("an in-memory zip").into_inner()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_headers_are_aligned_and_say_the_shape() {
        let a = Npy::f64(vec![2, 3], vec![0.0; 6]).bytes();
        assert_eq!(&a[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([a[8], a[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        let h = std::str::from_utf8(&a[10..10 + hl]).unwrap();
        assert!(h.contains("'shape': (2, 3)"), "{h}");
        assert!(h.ends_with('\n'));
        assert_eq!(a.len(), 10 + hl + 48);
        let s = Npy::strings(&["ab".into(), "ü".into()]);
        assert_eq!(s.descr, "<U2");
        assert_eq!(s.data.len(), 2 * 2 * 4);
        assert_eq!(&s.data[8..12], &(0xFC_u32).to_le_bytes());
    }

    #[test]
    fn quaternions_have_w_non_negative_and_match_the_rotation() {
        use crate::model::kinematics::rot_axis;
        let m = rot_axis([0.0, 0.0, 1.0], 3.0);
        let q = quaternion(&m);
        assert!(q[3] >= 0.0);
        // A turn of 3 rad about z: (0, 0, sin 1.5, cos 1.5).
        assert!((q[2] - 1.5f64.sin()).abs() < 1e-12 && (q[3] - 1.5f64.cos()).abs() < 1e-12);
        let m = rot_axis([0.0, 0.0, 1.0], -3.5);
        let q = quaternion(&m);
        assert!(
            q[3] >= 0.0 && (q[2] + (-1.75f64).sin()).abs() < 1e-12,
            "{q:?}"
        );
    }
}
