//! Triangle meshes (thesis §6.3 "Solid"): STL loading and writing, validation
//! (non-finite vertices, degenerate triangles, closedness), and generators for
//! the thesis objects that have closed-form shapes.
//!
//! Units are the file's (the thesis objects are in centimetre-like units); the
//! mesh lives in its own object frame.

use crate::util::write_atomic;
use std::collections::HashMap;
use std::path::Path;

/// Refuse meshes with more triangles than this (absurd input).
pub const MAX_TRIANGLES: usize = 5_000_000;

/// An indexed triangle mesh; triangles are counter-clockwise seen from outside.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// A mesh that could not be loaded; each variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read or parsed as STL.
    #[error("{file}: cannot read STL: {msg}")]
    Read {
        /// File name.
        file: String,
        /// Reason.
        msg: String,
    },
    /// A text mesh format (COLLADA) that does not parse, at a line.
    #[error("{file}:{line}: cannot read {format}: {msg}")]
    Parse {
        /// File name.
        file: String,
        /// The format.
        format: &'static str,
        /// One-based line.
        line: u32,
        /// Reason.
        msg: String,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{file}: triangle {triangle} has a non-finite vertex")]
    NonFinite {
        /// File name.
        file: String,
        /// Zero-based triangle index.
        triangle: usize,
    },
    /// No triangles.
    #[error("{file}: the mesh has zero triangles")]
    Empty {
        /// File name.
        file: String,
    },
    /// More than [`MAX_TRIANGLES`].
    #[error("{file}: {count} triangles exceeds the limit of {MAX_TRIANGLES}")]
    TooLarge {
        /// File name.
        file: String,
        /// Triangle count.
        count: usize,
    },
}

impl TriMesh {
    /// Axis-aligned bounding box `(min, max)`; zeros for an empty mesh.
    pub fn bbox(&self) -> ([f64; 3], [f64; 3]) {
        if self.vertices.is_empty() {
            return ([0.0; 3], [0.0; 3]);
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        (lo, hi)
    }

    fn tri(&self, t: &[u32; 3]) -> [[f64; 3]; 3] {
        [
            self.vertices[t[0] as usize],
            self.vertices[t[1] as usize],
            self.vertices[t[2] as usize],
        ]
    }

    /// Unnormalised normal `(b − a) × (c − a)` of triangle `i` (length = twice the area).
    pub fn area_normal(&self, i: usize) -> [f64; 3] {
        let [a, b, c] = self.tri(&self.triangles[i]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    }

    /// Twice the area of triangle `i`.
    pub fn double_area(&self, i: usize) -> f64 {
        let n = self.area_normal(i);
        crate::geom::norm(n)
    }

    /// Number of degenerate triangles: repeated vertex indices or area below
    /// `1e-12 ·` (bounding-box diagonal)².
    pub fn degenerate_count(&self) -> usize {
        self.degenerate_mask().iter().filter(|&&d| d).count()
    }

    fn degenerate_mask(&self) -> Vec<bool> {
        let (lo, hi) = self.bbox();
        let diag2: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum();
        (0..self.triangles.len())
            .map(|i| {
                let t = self.triangles[i];
                t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || self.double_area(i) <= 2e-12 * diag2
            })
            .collect()
    }

    /// Closed (watertight, consistently oriented): every directed edge appears
    /// exactly once and its reverse exactly once.
    pub fn is_closed(&self) -> bool {
        let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        !self.triangles.is_empty()
            && edges
                .iter()
                .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    /// Directed edges without their reverse (or used more than once): 0 for a
    /// closed mesh, the length of its holes' borders otherwise.
    pub fn open_edge_count(&self) -> usize {
        let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        edges
            .iter()
            .filter(|(&(a, b), &n)| n != 1 || edges.get(&(b, a)) != Some(&1))
            .count()
    }

    /// Whether the mesh is closed and convex: its volume within 0.1 % of
    /// its convex hull's (parry's hull).
    pub fn is_convex(&self) -> bool {
        let v = self.signed_volume().abs();
        let pts: Vec<parry3d_f64::math::Vector> = self
            .vertices
            .iter()
            .map(|p| parry3d_f64::math::Vector::new(p[0], p[1], p[2]))
            .collect();
        match parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&pts) {
            Some(h) => {
                let hv = parry3d_f64::shape::Shape::mass_properties(&h, 1.0).mass();
                self.is_closed() && hv > 0.0 && (hv - v).abs() <= 1e-3 * hv
            }
            None => false,
        }
    }

    /// Signed enclosed volume (positive for outward-oriented closed meshes).
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = self.tri(t);
                (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]))
                    / 6.0
            })
            .sum()
    }

    /// Centroid of the enclosed solid (closed meshes; the vertex mean when the
    /// volume is zero).
    pub fn centroid(&self) -> [f64; 3] {
        let mut c = [0.0; 3];
        let mut v = 0.0;
        for t in &self.triangles {
            let [a, b, d] = self.tri(t);
            let vol = (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0])
                + a[2] * (b[0] * d[1] - b[1] * d[0]))
                / 6.0;
            for k in 0..3 {
                c[k] += vol * (a[k] + b[k] + d[k]) / 4.0;
            }
            v += vol;
        }
        if v.abs() > 1e-300 {
            c.map(|x| x / v)
        } else if self.vertices.is_empty() {
            [0.0; 3]
        } else {
            let n = self.vertices.len() as f64;
            [0, 1, 2].map(|k| self.vertices.iter().map(|p| p[k]).sum::<f64>() / n)
        }
    }

    /// Loads a binary or ASCII STL, welding bit-identical vertices, scaling by
    /// `scale`. Errors name the file and, for bad vertices, the triangle.
    pub fn load_stl(path: &Path, scale: f64) -> Result<Self, MeshError> {
        let file = path.display().to_string();
        let rd = |msg: String| MeshError::Read {
            file: file.clone(),
            msg,
        };
        let mut f = std::fs::File::open(path).map_err(|e| rd(e.to_string()))?;
        let len = f.metadata().map(|m| m.len()).unwrap_or(0);
        if len >= 84 && len <= 84 + 50 * MAX_TRIANGLES as u64 {
            // Binary header check for absurd counts before stl_io allocates.
            use std::io::{Read, Seek, SeekFrom};
            let mut hdr = [0u8; 84];
            if f.read_exact(&mut hdr).is_ok() && !hdr.starts_with(b"solid") {
                let n = u32::from_le_bytes([hdr[80], hdr[81], hdr[82], hdr[83]]) as usize;
                if n > MAX_TRIANGLES {
                    return Err(MeshError::TooLarge { file, count: n });
                }
            }
            f.seek(SeekFrom::Start(0)).map_err(|e| rd(e.to_string()))?;
        }
        let mut reader = std::io::BufReader::new(f);
        let iter = stl_io::create_stl_reader(&mut reader).map_err(|e| rd(e.to_string()))?;
        let mut mesh = TriMesh::default();
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        for (i, tri) in iter.enumerate() {
            let tri = tri.map_err(|e| rd(format!("triangle {i}: {e}")))?;
            if i >= MAX_TRIANGLES {
                return Err(MeshError::TooLarge { file, count: i + 1 });
            }
            let mut ids = [0u32; 3];
            for (k, v) in tri.vertices.iter().enumerate() {
                let p = [
                    v.0[0] as f64 * scale,
                    v.0[1] as f64 * scale,
                    v.0[2] as f64 * scale,
                ];
                if p.iter().any(|x| !x.is_finite()) {
                    return Err(MeshError::NonFinite { file, triangle: i });
                }
                let key = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()];
                let next = mesh.vertices.len() as u32;
                ids[k] = *index.entry(key).or_insert_with(|| {
                    mesh.vertices.push(p);
                    next
                });
            }
            mesh.triangles.push(ids);
        }
        if mesh.triangles.is_empty() {
            return Err(MeshError::Empty { file });
        }
        Ok(mesh)
    }

    /// Loads a mesh by extension: `.stl` (binary or ASCII), `.obj` (all
    /// objects of the file merged, polygons triangulated) or COLLADA `.dae`
    /// (the visual scene's instanced meshes placed by their nodes, in metres
    /// by its `<unit>`: [`super::collada`]), scaled by `scale`.
    pub fn load(path: &Path, scale: f64) -> Result<Self, MeshError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let mut m = match ext.as_str() {
            "stl" => Self::load_stl(path, scale),
            "obj" => Self::load_obj(path, scale),
            "dae" => super::collada::load(path, scale),
            _ => Err(MeshError::Read {
                file: path.display().to_string(),
                msg: format!("unknown mesh extension {ext:?} (expected .stl, .obj or .dae)"),
            }),
        }?;
        m.orient_outward();
        Ok(m)
    }

    /// Reverses every triangle of a closed mesh wound inward (negative signed
    /// volume), so inside tests and back-face culling see outward faces.
    /// Returns whether it flipped.
    pub fn orient_outward(&mut self) -> bool {
        if self.is_closed() && self.signed_volume() < 0.0 {
            for t in &mut self.triangles {
                t.swap(1, 2);
            }
            true
        } else {
            false
        }
    }

    /// [`TriMesh::load`], then places the mesh by `pose` (object frame → world).
    pub fn load_placed(
        path: &Path,
        scale: f64,
        pose: &crate::model::Mat4,
    ) -> Result<Self, MeshError> {
        let mut m = Self::load(path, scale)?;
        m.transform(pose);
        Ok(m)
    }

    /// Loads a Wavefront OBJ with `tobj` (faces triangulated, all models merged).
    pub fn load_obj(path: &Path, scale: f64) -> Result<Self, MeshError> {
        let file = path.display().to_string();
        let opts = tobj::LoadOptions {
            triangulate: true,
            single_index: false,
            ignore_points: true,
            ignore_lines: true,
        };
        let (models, _) = tobj::load_obj(path, &opts).map_err(|e| MeshError::Read {
            file: file.clone(),
            msg: e.to_string(),
        })?;
        let mut mesh = TriMesh::default();
        for m in &models {
            let base = mesh.vertices.len() as u32;
            let pos = &m.mesh.positions;
            for (i, c) in pos.chunks_exact(3).enumerate() {
                let p = [
                    c[0] as f64 * scale,
                    c[1] as f64 * scale,
                    c[2] as f64 * scale,
                ];
                if p.iter().any(|x| !x.is_finite()) {
                    // Name the first triangle that uses the vertex (or the vertex itself).
                    let tri = m.mesh.indices.iter().position(|&k| k as usize == i);
                    let triangle = mesh.triangles.len() + tri.map_or(0, |t| t / 3);
                    return Err(MeshError::NonFinite { file, triangle });
                }
                mesh.vertices.push(p);
            }
            let nv = (pos.len() / 3) as u32;
            for (t, c) in m.mesh.indices.chunks_exact(3).enumerate() {
                if c.iter().any(|&k| k >= nv) {
                    return Err(MeshError::Read {
                        file,
                        msg: format!(
                            "triangle {t} of object {:?}: vertex index out of range",
                            m.name
                        ),
                    });
                }
                mesh.triangles.push([base + c[0], base + c[1], base + c[2]]);
            }
            if mesh.triangles.len() > MAX_TRIANGLES {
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

    /// Applies the rigid (or scaling) transform `t` to every vertex.
    pub fn transform(&mut self, t: &crate::model::Mat4) {
        for v in &mut self.vertices {
            let p = *v;
            *v = [0, 1, 2].map(|r| t[r][0] * p[0] + t[r][1] * p[1] + t[r][2] * p[2] + t[r][3]);
        }
    }

    /// Appends `other`'s vertices and triangles (a disjoint union).
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }

    /// Removes the degenerate triangles (see [`TriMesh::degenerate_count`]);
    /// returns how many were dropped. Vertices are kept.
    pub fn drop_degenerate(&mut self) -> usize {
        let before = self.triangles.len();
        let mask = self.degenerate_mask();
        let mut k = mask.iter();
        self.triangles.retain(|_| !*k.next().unwrap());
        before - self.triangles.len()
    }

    /// Writes a binary STL atomically (temporary file, then rename).
    pub fn write_stl(&self, path: &Path) -> std::io::Result<()> {
        let tris: Vec<stl_io::Triangle> = self
            .triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let [a, b, c] = self.tri(t);
                let n = self.area_normal(i);
                let l = self.double_area(i).max(f64::MIN_POSITIVE);
                let f = |p: [f64; 3]| stl_io::Vector::new([p[0] as f32, p[1] as f32, p[2] as f32]);
                stl_io::Triangle {
                    normal: f([n[0] / l, n[1] / l, n[2] / l]),
                    vertices: [f(a), f(b), f(c)],
                }
            })
            .collect();
        let mut buf = Vec::with_capacity(84 + 50 * tris.len());
        stl_io::write_stl(&mut buf, tris.iter())?;
        write_atomic(path, &buf)
    }

    /// A UV sphere of `radius` centred at the origin: `segments` around,
    /// `rings` latitude bands (closed, outward, `2·segments·(rings−1)` triangles).
    pub fn uv_sphere(radius: f64, segments: u32, rings: u32) -> Self {
        let mut m = TriMesh::default();
        m.vertices.push([0.0, 0.0, radius]);
        for r in 1..rings {
            let th = std::f64::consts::PI * r as f64 / rings as f64;
            for s in 0..segments {
                let ph = 2.0 * std::f64::consts::PI * s as f64 / segments as f64;
                m.vertices.push([
                    radius * th.sin() * ph.cos(),
                    radius * th.sin() * ph.sin(),
                    radius * th.cos(),
                ]);
            }
        }
        m.vertices.push([0.0, 0.0, -radius]);
        let south = m.vertices.len() as u32 - 1;
        let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
        for s in 0..segments {
            m.triangles.push([0, ring(1, s), ring(1, s + 1)]);
            m.triangles
                .push([south, ring(rings - 1, s + 1), ring(rings - 1, s)]);
        }
        for r in 1..rings - 1 {
            for s in 0..segments {
                let (a, b, c, d) = (
                    ring(r, s),
                    ring(r, s + 1),
                    ring(r + 1, s),
                    ring(r + 1, s + 1),
                );
                m.triangles.push([a, c, d]);
                m.triangles.push([a, d, b]);
            }
        }
        m
    }

    /// An axis-aligned box of size `(sx, sy, sz)` centred at the origin (12 triangles).
    pub fn cuboid(sx: f64, sy: f64, sz: f64) -> Self {
        let (x, y, z) = (sx / 2.0, sy / 2.0, sz / 2.0);
        let mut m = TriMesh::default();
        for i in 0..8u32 {
            m.vertices.push([
                if i & 1 != 0 { x } else { -x },
                if i & 2 != 0 { y } else { -y },
                if i & 4 != 0 { z } else { -z },
            ]);
        }
        // Faces as quads (counter-clockwise from outside), split into two triangles.
        for q in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            m.triangles.push([q[0], q[1], q[2]]);
            m.triangles.push([q[0], q[2], q[3]]);
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_shapes_are_closed_outward_and_sized() {
        let s = TriMesh::uv_sphere(4.0, 60, 31);
        assert_eq!(s.triangles.len(), 3600);
        assert!(s.is_closed() && s.degenerate_count() == 0);
        let v = 4.0 / 3.0 * std::f64::consts::PI * 64.0;
        assert!(s.signed_volume() > 0.98 * v && s.signed_volume() < v);
        let b = TriMesh::cuboid(6.0, 32.0, 8.0);
        assert!(b.is_closed() && b.degenerate_count() == 0);
        assert!((b.signed_volume() - 6.0 * 32.0 * 8.0).abs() < 1e-9);
        let (lo, hi) = b.bbox();
        assert_eq!((lo, hi), ([-3.0, -16.0, -4.0], [3.0, 16.0, 4.0]));
        let mut open = b.clone();
        open.triangles.pop();
        assert!(!open.is_closed());
        // An inward-wound closed mesh is turned outward; an outward one is left alone.
        let mut inward = TriMesh::uv_sphere(2.0, 12, 6);
        for t in &mut inward.triangles {
            t.swap(0, 1);
        }
        assert!(inward.signed_volume() < 0.0);
        assert!(inward.orient_outward());
        assert!(inward.signed_volume() > 0.0);
        assert!(!inward.orient_outward());
    }
}
