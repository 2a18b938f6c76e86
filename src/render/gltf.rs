//! glTF 2.0 binary (`.glb`) scenes for any viewer (Blender, three.js,
//! `gltf-viewer`): what the frames draw — each part's mesh at its pose — as
//! nodes a viewer can turn around, with an optional node animation (the
//! poses sampled over a run). Written with `gltf-json`'s typed structs and
//! the `gltf` crate's GLB container; docs/gltf.md states the conventions.
//!
//! Conventions: one root node `grasplab` converts the world (Z up, the
//! scene's length unit) into glTF's (Y up, metres): its scale is
//! `1 / length_unit` and its rotation −90° about X. Every part is a child of
//! the root whose translation and rotation are the part's world pose in the
//! world's own frame and units, so a node's local transform reads the same
//! numbers a states file holds (docs/states.md). Meshes are in
//! the part's frame, flat-shaded (three vertices per triangle, f32), one
//! material per colour (metallic 0, roughness 0.7).

use crate::model::kinematics::Mat4;
use crate::model::TriMesh;
use gltf::json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use std::collections::BTreeMap;
use std::sync::Arc;

/// One part of a glTF scene: a mesh (its own frame) placed at `pose`.
#[derive(Debug, Clone)]
pub struct Part {
    /// Node name (a body's name: `rook`, `hand/f0/l1`, `contact 3`).
    pub name: String,
    /// The mesh, in the part's frame, world length units.
    pub mesh: Arc<TriMesh>,
    /// Linear RGB base colour.
    pub color: [f32; 3],
    /// Opacity (1: opaque; below 1 the material blends).
    pub alpha: f32,
    /// Pose at the start (world frame), and the pose whenever the file has
    /// no animation.
    pub pose: Mat4,
}

/// A node animation: `poses[k][i]` is part `i`'s pose at `times[k]`.
#[derive(Debug, Clone, Default)]
pub struct Animation {
    /// Sample times, s (increasing).
    pub times: Vec<f64>,
    /// Per sample, every part's world pose.
    pub poses: Vec<Vec<Mat4>>,
}

/// A scene to write: parts, the world's length unit, optional animation.
#[derive(Debug, Clone)]
pub struct GltfScene {
    /// Scene name (glTF `scenes[0].name`).
    pub name: String,
    /// The parts.
    pub parts: Vec<Part>,
    /// Length units per metre (100 for centimetres).
    pub length_unit: f64,
    /// Poses over time (none: a still scene).
    pub animation: Option<Animation>,
}

/// The name of the root node.
pub const ROOT: &str = "grasplab";

/// The buffer being filled: bytes, 4-aligned views.
struct Bin {
    bytes: Vec<u8>,
}

impl Bin {
    fn view(
        &mut self,
        root: &mut json::Root,
        data: &[u8],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let offset = self.bytes.len();
        self.bytes.extend_from_slice(data);
        root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(data.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            extensions: None,
            extras: Default::default(),
            name: None,
            target: target.map(Valid),
        })
    }

    /// An accessor of f32 `values` grouped as `ty`, with min/max when asked
    /// (positions and animation inputs need them).
    fn floats(
        &mut self,
        root: &mut json::Root,
        values: &[f32],
        ty: json::accessor::Type,
        bounds: bool,
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::Accessor> {
        let n = ty.multiplicity();
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(root, &data, target);
        let (min, max) = if bounds {
            let mut lo = vec![f32::INFINITY; n];
            let mut hi = vec![f32::NEG_INFINITY; n];
            for c in values.chunks(n) {
                for k in 0..n {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            (Some(json::Value::from(lo)), Some(json::Value::from(hi)))
        } else {
            (None, None)
        };
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(values.len() / n),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::F32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Valid(ty),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }
}

/// `[x, y, z]` and `[x, y, z, w]` of a rigid transform (f32, as glTF stores
/// them; `w ≥ 0` unless `near` asks for the sign closest to a previous one).
fn trs(m: &Mat4, near: Option<[f32; 4]>) -> ([f32; 3], [f32; 4]) {
    let q = crate::geom::quaternion(m).map(|v| v as f32);
    let q = match near {
        Some(p) if p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3] < 0.0 => q.map(|v| -v),
        _ => q,
    };
    ([m[0][3] as f32, m[1][3] as f32, m[2][3] as f32], q)
}

/// Flat-shaded vertex positions and normals of `m` (three per triangle).
fn flat(m: &TriMesh) -> (Vec<f32>, Vec<f32>) {
    let mut p = Vec::with_capacity(m.triangles.len() * 9);
    let mut n = Vec::with_capacity(m.triangles.len() * 9);
    for (i, t) in m.triangles.iter().enumerate() {
        let a = m.area_normal(i);
        let l = crate::geom::norm(a);
        let u = if l > 0.0 {
            a.map(|v| v / l)
        } else {
            [0.0, 0.0, 1.0]
        };
        for &v in t {
            let x = m.vertices[v as usize];
            p.extend(x.map(|c| c as f32));
            n.extend(u.map(|c| c as f32));
        }
    }
    (p, n)
}

impl GltfScene {
    /// The `.glb` bytes (the same scene gives the same bytes).
    pub fn to_glb(&self) -> Vec<u8> {
        let mut root = json::Root {
            asset: json::Asset {
                generator: Some(format!("grasplab {}", env!("CARGO_PKG_VERSION"))),
                ..Default::default()
            },
            ..Default::default()
        };
        let mut bin = Bin { bytes: Vec::new() };
        // Materials by colour, meshes by (mesh, colour): parts that share
        // both (the tower's blocks, a hand's identical links) share a mesh.
        let mut materials: BTreeMap<[u32; 4], json::Index<json::Material>> = BTreeMap::new();
        let mut meshes: Vec<(*const TriMesh, [u32; 4], json::Index<json::Mesh>)> = Vec::new();
        let mut nodes = Vec::with_capacity(self.parts.len());
        for p in &self.parts {
            let c = [p.color[0], p.color[1], p.color[2], p.alpha];
            let key = c.map(f32::to_bits);
            let material = *materials.entry(key).or_insert_with(|| {
                root.push(json::Material {
                    name: Some(format!(
                        "rgba {:.3} {:.3} {:.3} {:.3}",
                        c[0], c[1], c[2], c[3]
                    )),
                    alpha_mode: Valid(if c[3] < 1.0 {
                        json::material::AlphaMode::Blend
                    } else {
                        json::material::AlphaMode::Opaque
                    }),
                    pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                        base_color_factor: json::material::PbrBaseColorFactor(c),
                        metallic_factor: json::material::StrengthFactor(0.0),
                        roughness_factor: json::material::StrengthFactor(0.7),
                        ..Default::default()
                    },
                    double_sided: true,
                    ..Default::default()
                })
            });
            let ptr = Arc::as_ptr(&p.mesh);
            let mesh = match meshes.iter().find(|(q, c, _)| *q == ptr && *c == key) {
                Some((_, _, m)) => Some(*m),
                None if p.mesh.triangles.is_empty() => None,
                None => {
                    let (pos, nor) = flat(&p.mesh);
                    let target = Some(json::buffer::Target::ArrayBuffer);
                    let pa = bin.floats(&mut root, &pos, json::accessor::Type::Vec3, true, target);
                    let na = bin.floats(&mut root, &nor, json::accessor::Type::Vec3, false, target);
                    let mut attributes = BTreeMap::new();
                    attributes.insert(Valid(json::mesh::Semantic::Positions), pa);
                    attributes.insert(Valid(json::mesh::Semantic::Normals), na);
                    let m = root.push(json::Mesh {
                        extensions: None,
                        extras: Default::default(),
                        name: Some(p.name.clone()),
                        primitives: vec![json::mesh::Primitive {
                            attributes,
                            extensions: None,
                            extras: Default::default(),
                            indices: None,
                            material: Some(material),
                            mode: Valid(json::mesh::Mode::Triangles),
                            targets: None,
                        }],
                        weights: None,
                    });
                    meshes.push((ptr, key, m));
                    Some(m)
                }
            };
            let (t, r) = trs(&p.pose, None);
            nodes.push(root.push(json::Node {
                mesh,
                name: Some(p.name.clone()),
                translation: Some(t),
                rotation: Some(json::scene::UnitQuaternion(r)),
                ..Default::default()
            }));
        }
        let s = (1.0 / self.length_unit) as f32;
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let top = root.push(json::Node {
            name: Some(ROOT.into()),
            children: Some(nodes.clone()),
            scale: Some([s, s, s]),
            rotation: Some(json::scene::UnitQuaternion([-h, 0.0, 0.0, h])),
            ..Default::default()
        });
        root.push(json::Scene {
            extensions: None,
            extras: Default::default(),
            name: Some(self.name.clone()),
            nodes: vec![top],
        });
        if let Some(a) = self.animation.as_ref().filter(|a| !a.times.is_empty()) {
            self.animate(&mut root, &mut bin, a, &nodes);
        }
        while !bin.bytes.len().is_multiple_of(4) {
            bin.bytes.push(0);
        }
        if !bin.bytes.is_empty() {
            root.push(json::Buffer {
                byte_length: USize64::from(bin.bytes.len()),
                extensions: None,
                extras: Default::default(),
                name: None,
                uri: None,
            });
        }
        let mut text = json::serialize::to_string(&root).expect("glTF JSON serialises");
        while !text.len().is_multiple_of(4) {
            text.push(' ');
        }
        let length = 12
            + 8
            + text.len()
            + if bin.bytes.is_empty() {
                0
            } else {
                8 + bin.bytes.len()
            };
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length: length as u32,
            },
            json: std::borrow::Cow::Owned(text.into_bytes()),
            bin: (!bin.bytes.is_empty()).then_some(std::borrow::Cow::Owned(bin.bytes)),
        };
        glb.to_vec().expect("an in-memory GLB")
    }

    /// One animation `run`: per part that moves, a translation and a
    /// rotation channel, linearly interpolated between the samples.
    fn animate(
        &self,
        root: &mut json::Root,
        bin: &mut Bin,
        a: &Animation,
        nodes: &[json::Index<json::Node>],
    ) {
        let times: Vec<f32> = a.times.iter().map(|t| *t as f32).collect();
        let input = bin.floats(root, &times, json::accessor::Type::Scalar, true, None);
        let mut channels = Vec::new();
        let mut samplers = Vec::new();
        for (i, node) in nodes.iter().enumerate() {
            let mut ts = Vec::with_capacity(times.len() * 3);
            let mut rs = Vec::with_capacity(times.len() * 4);
            let mut prev: Option<[f32; 4]> = None;
            for k in 0..times.len() {
                let (t, r) = trs(&a.poses[k][i], prev);
                prev = Some(r);
                ts.extend(t);
                rs.extend(r);
            }
            let still = |v: &[f32], n: usize| v.chunks(n).all(|c| c == &v[..n]);
            if still(&ts, 3) && still(&rs, 4) {
                continue;
            }
            let channels_of: [(json::animation::Property, Vec<f32>, json::accessor::Type); 2] = [
                (
                    json::animation::Property::Translation,
                    ts,
                    json::accessor::Type::Vec3,
                ),
                (
                    json::animation::Property::Rotation,
                    rs,
                    json::accessor::Type::Vec4,
                ),
            ];
            for (path, values, ty) in channels_of {
                let output = bin.floats(root, &values, ty, false, None);
                let sampler = json::Index::new(samplers.len() as u32);
                samplers.push(json::animation::Sampler {
                    extensions: None,
                    extras: Default::default(),
                    input,
                    interpolation: Valid(json::animation::Interpolation::Linear),
                    output,
                });
                channels.push(json::animation::Channel {
                    sampler,
                    target: json::animation::Target {
                        extensions: None,
                        extras: Default::default(),
                        node: *node,
                        path: Valid(path),
                    },
                    extensions: None,
                    extras: Default::default(),
                });
            }
        }
        if !channels.is_empty() {
            root.push(json::Animation {
                extensions: None,
                extras: Default::default(),
                channels,
                name: Some("run".into()),
                samplers,
            });
        }
    }

    /// Writes the `.glb` to `path` atomically.
    pub fn write(&self, path: &std::path::Path) -> Result<(), crate::error::IoError> {
        crate::error::write_file_in_new_dir(path, &self.to_glb())
    }
}

/// The hand at `state` as parts named as its physics bodies are
/// (`hand/palm`, `hand/<finger>/<link index>`): the palm grey and each
/// finger in `colors` cycled by finger (one colour: every part in it).
pub fn hand_parts(
    hand: &crate::model::hand::Hand,
    state: &crate::model::hand::HandState,
    colors: &[[f32; 3]],
) -> Vec<Part> {
    let mut parts = vec![Part {
        name: "hand/palm".into(),
        mesh: Arc::new(hand.palm.mesh.clone()),
        color: super::grasp::HAND,
        alpha: 1.0,
        pose: state.palm,
    }];
    for (f, (fin, q)) in hand.fingers.iter().zip(&state.joints).enumerate() {
        let color = colors[f % colors.len().max(1)];
        for (k, fr) in fin.frames(&state.palm, q).iter().enumerate() {
            parts.push(Part {
                name: format!("hand/{}/{k}", fin.name),
                mesh: Arc::new(fin.links[k].mesh.clone()),
                color,
                alpha: 1.0,
                pose: *fr,
            });
        }
    }
    parts
}

/// Markers of contacts (object frame, at `object_pose`): a ball per point
/// (`contact/<k>`, radius `size`/40) and, with `cones`, the friction cone of
/// coefficient `mu` opening outward from the point (`cone/<k>`, height
/// `size`/8, 35 % opaque), `size` being the scene's size (its bounding-box diagonal).
pub fn contact_parts(
    overlays: &[super::grasp::Overlay],
    object_pose: &Mat4,
    mu: f64,
    size: f64,
    cones: bool,
) -> Vec<Part> {
    use crate::model::kinematics::{mul, translation};
    let r = size / 40.0;
    let h = size / 8.0;
    let ball = Arc::new(TriMesh::uv_sphere(r, 12, 6));
    let cone_mesh = Arc::new(cone(mu * h, h, 24));
    let mut parts = Vec::new();
    for (k, o) in overlays.iter().enumerate() {
        let p = crate::geom::transform_point(object_pose, o.p);
        let n = crate::geom::transform_vector(object_pose, o.n);
        parts.push(Part {
            name: format!("contact/{k}"),
            mesh: ball.clone(),
            color: super::grasp::CONTACT,
            alpha: 1.0,
            pose: translation(p[0], p[1], p[2]),
        });
        if cones {
            // +z of the cone along −n: out of the object.
            if let Ok(f) = crate::mechanics::ContactFrame::new(n.map(|v| -v), None) {
                let z = n.map(|v| -v);
                let frame = [
                    [f.t1[0], f.t2[0], z[0], 0.0],
                    [f.t1[1], f.t2[1], z[1], 0.0],
                    [f.t1[2], f.t2[2], z[2], 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                ];
                parts.push(Part {
                    name: format!("cone/{k}"),
                    mesh: cone_mesh.clone(),
                    color: super::grasp::CONE,
                    alpha: 0.35,
                    pose: mul(&translation(p[0], p[1], p[2]), &frame),
                });
            }
        }
    }
    parts
}

/// The diagonal of the bounding box of `parts` at their poses (1 when empty).
pub fn size_of(parts: &[Part]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in parts {
        for v in &p.mesh.vertices {
            let x = crate::geom::transform_point(&p.pose, *v);
            for k in 0..3 {
                lo[k] = lo[k].min(x[k]);
                hi[k] = hi[k].max(x[k]);
            }
        }
    }
    if lo[0] > hi[0] {
        return 1.0;
    }
    crate::geom::norm(crate::geom::sub(hi, lo)).max(1e-12)
}

/// A cone of `height` along +z from its apex at the origin, opening to
/// `radius` (a friction cone's picture), `segments` sides, closed at the base.
pub fn cone(radius: f64, height: f64, segments: u32) -> TriMesh {
    let n = segments.max(3);
    let mut vertices = vec![[0.0, 0.0, 0.0], [0.0, 0.0, height]];
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        vertices.push([radius * a.cos(), radius * a.sin(), height]);
    }
    let mut triangles = Vec::with_capacity(2 * n as usize);
    for i in 0..n {
        let (a, b) = (2 + i, 2 + (i + 1) % n);
        triangles.push([0, b, a]);
        triangles.push([1, a, b]);
    }
    TriMesh {
        vertices,
        triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kinematics::{mul, rot_axis, translation};

    fn scene(animated: bool) -> GltfScene {
        let cube = Arc::new(TriMesh::cuboid(2.0, 2.0, 2.0));
        let p0 = translation(1.0, 2.0, 3.0);
        let p1 = mul(&translation(1.0, 2.0, 5.0), &rot_axis([0.0, 0.0, 1.0], 1.0));
        GltfScene {
            name: "t".into(),
            parts: vec![
                Part {
                    name: "a".into(),
                    mesh: cube.clone(),
                    color: [1.0, 0.0, 0.0],
                    alpha: 1.0,
                    pose: p0,
                },
                Part {
                    name: "b".into(),
                    mesh: cube,
                    color: [1.0, 0.0, 0.0],
                    alpha: 1.0,
                    pose: p0,
                },
            ],
            length_unit: 100.0,
            animation: animated.then(|| Animation {
                times: vec![0.0, 0.5],
                poses: vec![vec![p0, p0], vec![p1, p0]],
            }),
        }
    }

    #[test]
    fn a_glb_reads_back_with_its_nodes_shared_mesh_and_animation() {
        let bytes = scene(true).to_glb();
        assert_eq!(
            bytes,
            scene(true).to_glb(),
            "the same scene, the same bytes"
        );
        let g = gltf::Gltf::from_slice(&bytes).expect("a valid glTF");
        let doc = &g.document;
        assert_eq!(doc.meshes().count(), 1, "same mesh and colour share a mesh");
        let root = doc.nodes().find(|n| n.name() == Some(ROOT)).unwrap();
        let (_, r, s) = root.transform().decomposed();
        assert!((s[0] - 0.01).abs() < 1e-7 && (r[0] + 0.5f32.sqrt()).abs() < 1e-6);
        let a = doc.nodes().find(|n| n.name() == Some("a")).unwrap();
        assert_eq!(a.transform().decomposed().0, [1.0, 2.0, 3.0]);
        let anim = doc.animations().next().expect("an animation");
        // Only the part that moves is animated.
        assert_eq!(anim.channels().count(), 2);
        let blob = g.blob.as_deref().unwrap();
        for ch in anim.channels() {
            assert_eq!(ch.target().node().name(), Some("a"));
            let rd = ch.reader(|_| Some(blob));
            match rd.read_outputs().unwrap() {
                gltf::animation::util::ReadOutputs::Translations(t) => {
                    let t: Vec<_> = t.collect();
                    assert_eq!(t, vec![[1.0, 2.0, 3.0], [1.0, 2.0, 5.0]]);
                }
                gltf::animation::util::ReadOutputs::Rotations(r) => {
                    let r: Vec<_> = r.into_f32().collect();
                    assert!((r[1][2] - 0.5f32.sin()).abs() < 1e-6, "{r:?}");
                }
                _ => panic!("unexpected channel"),
            }
        }
        assert!(scene(false).to_glb().len() < bytes.len());
    }

    #[test]
    fn cones_open_along_z() {
        let c = cone(1.0, 2.0, 8);
        assert_eq!(c.triangles.len(), 16);
        assert!(c.is_closed());
        assert!(c.signed_volume() > 0.0, "outward triangles");
        // π r² h / 3 for the octagonal base's area 2√2 r².
        assert!((c.signed_volume() - 2.0 * 2f64.sqrt() * 2.0 / 3.0).abs() < 1e-9);
    }
}
