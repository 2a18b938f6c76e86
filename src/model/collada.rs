//! COLLADA (`.dae`) triangle meshes, as ROS description packages ship them
//! for URDF links (e.g. the Robotiq 2F-85's collision meshes).
//!
//! Read here, on `roxmltree`, rather than with a COLLADA crate: the crates
//! that exist validate the whole document against the 1.4.1 schema and refuse
//! files real exporters write (MeshLab's `<created>` is not an ISO date), while
//! a collision mesh needs only the geometry, the node transforms and the unit.
//!
//! What is read: `<asset><unit meter>` (applied as a scale), the scene's
//! visual scene (`<scene><instance_visual_scene>`, else the first one) with
//! its node tree — `<matrix>`, `<translate>`, `<rotate>` (degrees), `<scale>`
//! composed in document order, `<instance_geometry>`, `<instance_node>` of
//! `<library_nodes>` — and each instanced `<mesh>`'s `<triangles>`,
//! `<polylist>`, `<polygons>`, `<trifans>` and `<tristrips>` (polygons, fans
//! and strips triangulated; vertex positions from the `VERTEX` input's
//! `POSITION` source with its accessor's stride and offset). A document with
//! no visual scene gives every geometry untransformed. Lines and points carry
//! no surface and are skipped, as the OBJ reader skips them.
//! `<up_axis>` is ignored, as ROS does (`geometric_shapes` resets the root
//! transform assimp derives from it): URDF meshes are authored in the link's
//! frame whatever the exporter wrote there. Errors name the file and line.

use super::mesh::{MeshError, TriMesh};
use super::Mat4;
use roxmltree::{Document, Node};
use std::collections::HashMap;
use std::path::Path;

/// A parse failure at a node (its line is looked up when the error is made).
struct At<'a, 'i> {
    doc: &'a Document<'i>,
    file: &'a str,
}

impl At<'_, '_> {
    fn err(&self, n: Node, msg: impl Into<String>) -> MeshError {
        MeshError::Parse {
            file: self.file.to_string(),
            format: "COLLADA",
            line: self.doc.text_pos_at(n.range().start).row,
            msg: msg.into(),
        }
    }
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.tag_name().name() == name)
}

fn children<'a, 'i: 'a>(n: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
    n.children().filter(move |c| c.tag_name().name() == name)
}

/// The numbers of an element's text (`<float_array>`, `<matrix>`, `<p>`).
fn numbers<T: std::str::FromStr>(at: &At, n: Node) -> Result<Vec<T>, MeshError> {
    n.text()
        .unwrap_or("")
        .split_ascii_whitespace()
        .map(|w| {
            w.parse::<T>().map_err(|_| {
                at.err(
                    n,
                    format!("<{}>: {w:?} is not a number", n.tag_name().name()),
                )
            })
        })
        .collect()
}

/// `#id` → `id`.
fn local_ref<'s>(at: &At, n: Node, attr: &str, v: Option<&'s str>) -> Result<&'s str, MeshError> {
    match v.and_then(|s| s.strip_prefix('#')) {
        Some(id) => Ok(id),
        None => Err(at.err(
            n,
            format!(
                "<{}> {attr}: expected a local reference \"#id\", found {:?}",
                n.tag_name().name(),
                v.unwrap_or("")
            ),
        )),
    }
}

/// A node's own transform: its transform elements composed in order.
fn node_transform(at: &At, node: Node) -> Result<Mat4, MeshError> {
    let mut m = super::kinematics::IDENTITY;
    for c in node.children().filter(|c| c.is_element()) {
        let v: Vec<f64> = match c.tag_name().name() {
            "matrix" | "translate" | "rotate" | "scale" | "lookat" | "skew" => numbers(at, c)?,
            _ => continue,
        };
        let want = |k: usize| -> Result<(), MeshError> {
            if v.len() == k {
                Ok(())
            } else {
                Err(at.err(
                    c,
                    format!(
                        "<{}> needs {k} numbers, has {}",
                        c.tag_name().name(),
                        v.len()
                    ),
                ))
            }
        };
        let t: Mat4 = match c.tag_name().name() {
            "matrix" => {
                want(16)?;
                // Row-major, column vectors (COLLADA 1.4.1 §5.76).
                [
                    [v[0], v[1], v[2], v[3]],
                    [v[4], v[5], v[6], v[7]],
                    [v[8], v[9], v[10], v[11]],
                    [v[12], v[13], v[14], v[15]],
                ]
            }
            "translate" => {
                want(3)?;
                super::kinematics::translation(v[0], v[1], v[2])
            }
            "scale" => {
                want(3)?;
                [
                    [v[0], 0.0, 0.0, 0.0],
                    [0.0, v[1], 0.0, 0.0],
                    [0.0, 0.0, v[2], 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                ]
            }
            "rotate" => {
                want(4)?;
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if !(n > 0.0) {
                    return Err(at.err(c, "<rotate> axis has zero length"));
                }
                super::kinematics::rot_axis([v[0] / n, v[1] / n, v[2] / n], v[3].to_radians())
            }
            other => {
                return Err(at.err(c, format!("<{other}> transforms are not supported")));
            }
        };
        m = super::kinematics::mul(&m, &t);
    }
    Ok(m)
}

/// One `<source>`: its floats and the accessor's layout.
struct Source {
    floats: Vec<f64>,
    stride: usize,
    offset: usize,
    count: usize,
}

fn read_source(at: &At, s: Node) -> Result<Source, MeshError> {
    let arr = child(s, "float_array").ok_or_else(|| at.err(s, "<source> has no <float_array>"))?;
    let floats: Vec<f64> = numbers(at, arr)?;
    let acc = child(s, "technique_common").and_then(|t| child(t, "accessor"));
    let attr = |n: Node, k: &str, d: usize| -> Result<usize, MeshError> {
        match n.attribute(k) {
            None => Ok(d),
            Some(v) => v
                .parse()
                .map_err(|_| at.err(n, format!("<accessor> {k}={v:?} is not a count"))),
        }
    };
    let (stride, offset, count) = match acc {
        Some(a) => (
            attr(a, "stride", 1)?,
            attr(a, "offset", 0)?,
            attr(a, "count", 0)?,
        ),
        None => (3, 0, floats.len() / 3),
    };
    let count = match acc.and_then(|a| a.attribute("count")) {
        Some(_) => count,
        None => floats.len().saturating_sub(offset) / stride.max(1),
    };
    if stride < 3 || offset + stride * count > floats.len() + (stride - 3) {
        return Err(at.err(
            s,
            format!(
                "<source>: accessor (count {count}, stride {stride}, offset {offset}) does not fit its {} floats as 3-D points",
                floats.len()
            ),
        ));
    }
    Ok(Source {
        floats,
        stride,
        offset,
        count,
    })
}

/// The triangles of one geometry's mesh, as (positions, triangles) in the
/// geometry's frame.
type Part = (Vec<[f64; 3]>, Vec<[u32; 3]>);

fn read_mesh(at: &At, geometry: Node) -> Result<Part, MeshError> {
    let mesh = match child(geometry, "mesh") {
        Some(m) => m,
        // convex_mesh / spline: no triangles to take.
        None => return Ok((Vec::new(), Vec::new())),
    };
    let mut sources = HashMap::new();
    for s in children(mesh, "source") {
        if let Some(id) = s.attribute("id") {
            sources.insert(id, s);
        }
    }
    let vertices =
        child(mesh, "vertices").ok_or_else(|| at.err(mesh, "<mesh> has no <vertices>"))?;
    let pos_input = children(vertices, "input")
        .find(|i| i.attribute("semantic") == Some("POSITION"))
        .ok_or_else(|| at.err(vertices, "<vertices> has no POSITION input"))?;
    let pos_id = local_ref(at, pos_input, "source", pos_input.attribute("source"))?;
    let src_node = *sources.get(pos_id).ok_or_else(|| {
        at.err(
            pos_input,
            format!("source \"#{pos_id}\" is not in this <mesh>"),
        )
    })?;
    let src = read_source(at, src_node)?;
    let positions: Vec<[f64; 3]> = (0..src.count)
        .map(|i| {
            let b = src.offset + i * src.stride;
            [src.floats[b], src.floats[b + 1], src.floats[b + 2]]
        })
        .collect();
    let n = positions.len() as u32;
    let mut tris: Vec<[u32; 3]> = Vec::new();
    for prim in mesh.children().filter(|c| c.is_element()) {
        let kind = prim.tag_name().name();
        if !matches!(
            kind,
            "triangles" | "polylist" | "polygons" | "trifans" | "tristrips"
        ) {
            continue;
        }
        // Index tuples are as wide as the largest input offset + 1; the
        // VERTEX input's slot is the position index.
        let mut width = 1;
        let mut vslot = None;
        for i in children(prim, "input") {
            let off: usize = i
                .attribute("offset")
                .unwrap_or("0")
                .parse()
                .map_err(|_| at.err(i, "<input> offset is not a count"))?;
            width = width.max(off + 1);
            if i.attribute("semantic") == Some("VERTEX") {
                vslot = Some(off);
            }
        }
        let vslot = vslot.ok_or_else(|| at.err(prim, format!("<{kind}> has no VERTEX input")))?;
        let corners = |p: Node| -> Result<Vec<u32>, MeshError> {
            let idx: Vec<u32> = numbers(at, p)?;
            if !idx.len().is_multiple_of(width) {
                return Err(at.err(
                    p,
                    format!(
                        "<p> has {} indices, not a multiple of the {width} inputs",
                        idx.len()
                    ),
                ));
            }
            let v: Vec<u32> = idx.chunks_exact(width).map(|c| c[vslot]).collect();
            if let Some(bad) = v.iter().find(|&&k| k >= n) {
                return Err(at.err(
                    p,
                    format!("<p>: vertex index {bad} out of range ({n} positions)"),
                ));
            }
            Ok(v)
        };
        let fan = |v: &[u32], tris: &mut Vec<[u32; 3]>| {
            for k in 1..v.len().saturating_sub(1) {
                tris.push([v[0], v[k], v[k + 1]]);
            }
        };
        match kind {
            "triangles" => {
                if let Some(p) = child(prim, "p") {
                    let v = corners(p)?;
                    if !v.len().is_multiple_of(3) {
                        return Err(at.err(
                            p,
                            format!("<triangles>: {} corners is not a multiple of 3", v.len()),
                        ));
                    }
                    tris.extend(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                }
            }
            "polylist" => {
                let counts: Vec<usize> = match child(prim, "vcount") {
                    Some(vc) => numbers(at, vc)?,
                    None => Vec::new(),
                };
                let v = match child(prim, "p") {
                    Some(p) => corners(p)?,
                    None => Vec::new(),
                };
                if counts.iter().sum::<usize>() != v.len() {
                    return Err(at.err(
                        prim,
                        format!(
                            "<polylist>: <vcount> sums to {} corners, <p> has {}",
                            counts.iter().sum::<usize>(),
                            v.len()
                        ),
                    ));
                }
                let mut start = 0;
                for c in counts {
                    fan(&v[start..start + c], &mut tris);
                    start += c;
                }
            }
            "polygons" | "trifans" => {
                if let Some(ph) = child(prim, "ph") {
                    return Err(at.err(ph, "<ph> (polygons with holes) is not supported"));
                }
                for p in children(prim, "p") {
                    fan(&corners(p)?, &mut tris);
                }
            }
            _ => {
                for p in children(prim, "p") {
                    let v = corners(p)?;
                    for k in 0..v.len().saturating_sub(2) {
                        // Alternate the winding so every strip triangle faces the same way.
                        tris.push(if k % 2 == 0 {
                            [v[k], v[k + 1], v[k + 2]]
                        } else {
                            [v[k + 1], v[k], v[k + 2]]
                        });
                    }
                }
            }
        }
    }
    Ok((positions, tris))
}

/// Reads `path`, scaled by `scale` after the file's own unit.
pub fn load(path: &Path, scale: f64) -> Result<TriMesh, MeshError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| MeshError::Read {
        file: file.clone(),
        msg: e.to_string(),
    })?;
    let doc = Document::parse(&text).map_err(|e| MeshError::Parse {
        file: file.clone(),
        format: "COLLADA",
        line: e.pos().row,
        msg: e.to_string(),
    })?;
    let at = At {
        doc: &doc,
        file: &file,
    };
    let root = doc.root_element();
    if root.tag_name().name() != "COLLADA" {
        return Err(at.err(
            root,
            format!(
                "the root element is <{}>, not <COLLADA>",
                root.tag_name().name()
            ),
        ));
    }
    let unit = match child(root, "asset").and_then(|a| child(a, "unit")) {
        Some(u) => match u.attribute("meter").map(str::parse::<f64>) {
            None => 1.0,
            Some(Ok(m)) if m > 0.0 && m.is_finite() => m,
            Some(_) => return Err(at.err(u, "<unit> meter must be a positive number")),
        },
        None => 1.0,
    };
    let mut by_id: HashMap<&str, Node> = HashMap::new();
    for n in root.descendants().filter(|n| n.is_element()) {
        if let Some(id) = n.attribute("id") {
            by_id.insert(id, n);
        }
    }
    let find = |n: Node, attr: &str, want: &str| -> Result<Node, MeshError> {
        let id = local_ref(&at, n, attr, n.attribute(attr))?;
        match by_id.get(id) {
            Some(t) if t.tag_name().name() == want => Ok(*t),
            _ => Err(at.err(n, format!("no <{want}> with id \"{id}\""))),
        }
    };
    // (geometry, placement) for every instance.
    let mut instances: Vec<(Node, Mat4)> = Vec::new();
    let scene = match child(root, "scene").and_then(|s| child(s, "instance_visual_scene")) {
        Some(i) => Some(find(i, "url", "visual_scene")?),
        None => root
            .descendants()
            .find(|n| n.tag_name().name() == "visual_scene"),
    };
    match scene {
        Some(vs) => {
            // Depth-first over the node tree; instance_node may repeat a subtree.
            let mut stack: Vec<(Node, Mat4, usize)> = children(vs, "node")
                .map(|n| (n, super::kinematics::IDENTITY, 0))
                .collect();
            stack.reverse();
            while let Some((node, parent, depth)) = stack.pop() {
                if depth > 64 {
                    return Err(at.err(
                        node,
                        "nodes nested more than 64 deep (an <instance_node> cycle?)",
                    ));
                }
                let m = super::kinematics::mul(&parent, &node_transform(&at, node)?);
                let mut next = Vec::new();
                for c in node.children().filter(|c| c.is_element()) {
                    match c.tag_name().name() {
                        "instance_geometry" => instances.push((find(c, "url", "geometry")?, m)),
                        "instance_node" => next.push((find(c, "url", "node")?, m, depth + 1)),
                        "node" => next.push((c, m, depth + 1)),
                        _ => {}
                    }
                }
                stack.extend(next.into_iter().rev());
            }
        }
        None => {
            for g in root
                .descendants()
                .filter(|n| n.tag_name().name() == "geometry")
            {
                instances.push((g, super::kinematics::IDENTITY));
            }
        }
    }
    let mut parts: HashMap<roxmltree::NodeId, Part> = HashMap::new();
    let mut mesh = TriMesh::default();
    let s = unit * scale;
    for (g, m) in instances {
        if let std::collections::hash_map::Entry::Vacant(e) = parts.entry(g.id()) {
            e.insert(read_mesh(&at, g)?);
        }
        let (pos, tris) = &parts[&g.id()];
        let base = mesh.vertices.len() as u32;
        for p in pos {
            let q: [f64; 3] = std::array::from_fn(|i| {
                (m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3]) * s
            });
            if q.iter().any(|x| !x.is_finite()) {
                let t = tris
                    .iter()
                    .position(|t| t.iter().any(|&k| pos[k as usize] == *p));
                return Err(MeshError::NonFinite {
                    file,
                    triangle: mesh.triangles.len() + t.unwrap_or(0),
                });
            }
            mesh.vertices.push(q);
        }
        mesh.triangles
            .extend(tris.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
        if mesh.triangles.len() > super::mesh::MAX_TRIANGLES {
            return Err(MeshError::TooLarge {
                file,
                count: mesh.triangles.len(),
            });
        }
    }
    if mesh.triangles.is_empty() {
        return Err(MeshError::Empty { file });
    }
    Ok(mesh)
}
