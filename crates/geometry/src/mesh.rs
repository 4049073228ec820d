//! Indexed triangle mesh in f64 with the topology the contact query needs:
//! per-triangle unit normals and areas, unique edges with edge→triangle and
//! vertex→triangle adjacency, named parts, and smooth-patch labelling.
//! Construction repairs what can be repaired (drops zero-area and duplicate
//! triangles, unused vertices) and reports surface defects as warnings.

use std::fmt;

use glam::{DQuat, DVec3};

use crate::MeshError;

/// A surface defect found while building a mesh. Returned, never printed.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MeshWarning {
    /// Zero-area triangles (height below 1e-12 of the longest edge) were removed.
    DegenerateTrianglesDropped { count: usize },
    /// Triangles repeating the vertex set of an earlier triangle were removed.
    DuplicateTrianglesDropped { count: usize },
    /// Edges used by only one triangle: the surface is open (fine for a tool shell).
    OpenSurface { boundary_edges: usize },
    /// Shared edges traversed in the same direction by both triangles: the
    /// winding (hence the normal) flips across them.
    InconsistentOrientation { edges: usize },
    /// Edges shared by more than two triangles.
    NonManifoldEdges { edges: usize },
    /// Closed, consistently wound surface with negative enclosed volume: the
    /// normals point inwards.
    InwardNormals,
    /// STL facet normals that disagree (negative dot product) with the
    /// right-hand winding; the winding is used.
    StoredNormalsDisagree { triangles: usize },
}

impl fmt::Display for MeshWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DegenerateTrianglesDropped { count } => {
                write!(f, "{count} zero-area triangle(s) dropped")
            }
            Self::DuplicateTrianglesDropped { count } => {
                write!(f, "{count} duplicate triangle(s) dropped")
            }
            Self::OpenSurface { boundary_edges } => {
                write!(f, "open surface: {boundary_edges} boundary edge(s)")
            }
            Self::InconsistentOrientation { edges } => write!(
                f,
                "inconsistent normal orientation across {edges} shared edge(s)"
            ),
            Self::NonManifoldEdges { edges } => {
                write!(
                    f,
                    "{edges} non-manifold edge(s) (shared by more than two triangles)"
                )
            }
            Self::InwardNormals => write!(f, "closed surface with inward-pointing normals"),
            Self::StoredNormalsDisagree { triangles } => write!(
                f,
                "{triangles} stored facet normal(s) disagree with the vertex winding (winding used)"
            ),
        }
    }
}

/// Triangle mesh in its local frame (metres), f64 throughout. Serde support
/// is for checkpoints written by this crate (deserialising skips validation).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct TriangleMesh {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<DVec3>,
    areas: Vec<f64>,
    /// Global edge id of edge k (vertex k → vertex (k+1)%3) of each triangle.
    triangle_edges: Vec<[u32; 3]>,
    /// Sorted vertex pair of each unique edge.
    edge_vertices: Vec<[u32; 2]>,
    edge_tri_offsets: Vec<u32>,
    edge_tri_list: Vec<u32>,
    vertex_tri_offsets: Vec<u32>,
    vertex_tri_list: Vec<u32>,
    part_of_triangle: Vec<u16>,
    part_names: Vec<String>,
    warnings: Vec<MeshWarning>,
}

/// Relative height below which a triangle counts as zero-area.
const DEGENERATE_RELATIVE_HEIGHT: f64 = 1e-12;

impl TriangleMesh {
    /// Builds a one-part mesh (part name `"mesh"`) from vertex and index arrays.
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        let n = triangles.len();
        Self::with_parts(vertices, triangles, vec![0; n], vec!["mesh".into()], "mesh")
    }

    /// Builds a mesh with a part id per triangle (`part_of_triangle[t]` indexes
    /// `part_names`). `origin` names the source in error messages.
    pub fn with_parts(
        vertices: Vec<DVec3>,
        triangles: Vec<[u32; 3]>,
        part_of_triangle: Vec<u16>,
        part_names: Vec<String>,
        origin: &str,
    ) -> Result<Self, MeshError> {
        Self::build(
            vertices,
            triangles,
            part_of_triangle,
            part_names,
            origin,
            Vec::new(),
        )
    }

    pub(crate) fn build(
        vertices: Vec<DVec3>,
        triangles: Vec<[u32; 3]>,
        part_of_triangle: Vec<u16>,
        part_names: Vec<String>,
        origin: &str,
        mut warnings: Vec<MeshWarning>,
    ) -> Result<Self, MeshError> {
        let origin_s = || origin.to_string();
        if triangles.is_empty() {
            return Err(MeshError::NoTriangles { origin: origin_s() });
        }
        if part_of_triangle.len() != triangles.len() {
            return Err(MeshError::InvalidParts {
                origin: origin_s(),
                message: format!(
                    "{} part ids for {} triangles",
                    part_of_triangle.len(),
                    triangles.len()
                ),
            });
        }
        if let Some(&p) = part_of_triangle
            .iter()
            .find(|&&p| p as usize >= part_names.len())
        {
            return Err(MeshError::InvalidParts {
                origin: origin_s(),
                message: format!("part id {p} but only {} part name(s)", part_names.len()),
            });
        }
        for (i, v) in vertices.iter().enumerate() {
            if let Some(value) = v.to_array().into_iter().find(|x| !x.is_finite()) {
                return Err(MeshError::NonFinite {
                    origin: origin_s(),
                    location: format!("vertex {i}"),
                    value,
                });
            }
        }
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::IndexOutOfRange {
                    origin: origin_s(),
                    triangle: t,
                    index,
                    vertex_count: vertices.len(),
                });
            }
        }

        // Drop zero-area triangles.
        let input_count = triangles.len();
        let mut kept: Vec<([u32; 3], u16)> = Vec::with_capacity(input_count);
        for (tri, &part) in triangles.iter().zip(&part_of_triangle) {
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            let twice_area = (b - a).cross(c - a).length();
            let longest2 = (b - a)
                .length_squared()
                .max((c - b).length_squared())
                .max((a - c).length_squared());
            if twice_area > DEGENERATE_RELATIVE_HEIGHT * longest2 {
                kept.push((*tri, part));
            }
        }
        let degenerate = input_count - kept.len();
        if kept.is_empty() {
            return Err(MeshError::ZeroArea {
                origin: origin_s(),
                count: input_count,
            });
        }
        if degenerate > 0 {
            warnings.push(MeshWarning::DegenerateTrianglesDropped { count: degenerate });
        }
        drop(triangles);
        drop(part_of_triangle);

        // Drop duplicates (same vertex set, any winding): they would double every contact.
        let mut order: Vec<u32> = (0..kept.len() as u32).collect();
        let sorted_key = |t: u32| {
            let mut k = kept[t as usize].0;
            k.sort_unstable();
            k
        };
        order.sort_unstable_by_key(|&t| (sorted_key(t), t));
        let mut is_dup = vec![false; kept.len()];
        for w in order.windows(2) {
            if sorted_key(w[0]) == sorted_key(w[1]) {
                is_dup[w[1] as usize] = true;
            }
        }
        drop(order);
        let duplicates = is_dup.iter().filter(|&&d| d).count();
        if duplicates > 0 {
            warnings.push(MeshWarning::DuplicateTrianglesDropped { count: duplicates });
            let mut i = 0;
            kept.retain(|_| {
                i += 1;
                !is_dup[i - 1]
            });
        }
        drop(is_dup);

        // Compact unused vertices.
        let mut remap = vec![u32::MAX; vertices.len()];
        let mut new_vertices = Vec::new();
        for (tri, _) in kept.iter_mut() {
            for i in tri.iter_mut() {
                if remap[*i as usize] == u32::MAX {
                    remap[*i as usize] = new_vertices.len() as u32;
                    new_vertices.push(vertices[*i as usize]);
                }
                *i = remap[*i as usize];
            }
        }
        drop(remap);
        drop(vertices);
        new_vertices.shrink_to_fit();
        let vertices = new_vertices;
        let triangles: Vec<[u32; 3]> = kept.iter().map(|k| k.0).collect();
        let part_of_triangle: Vec<u16> = kept.iter().map(|k| k.1).collect();
        drop(kept);

        let mut normals = Vec::with_capacity(triangles.len());
        let mut areas = Vec::with_capacity(triangles.len());
        for tri in &triangles {
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            let n = (b - a).cross(c - a);
            let len = n.length();
            normals.push(n / len);
            areas.push(0.5 * len);
        }

        // Unique edges by sorting (no hash map: memory stays ~16 bytes per half-edge).
        let mut half_edges: Vec<(u64, u32)> = Vec::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
                half_edges.push((key, (t as u32) * 3 + k as u32));
            }
        }
        half_edges.sort_unstable();
        let mut triangle_edges = vec![[0u32; 3]; triangles.len()];
        let mut edge_vertices = Vec::new();
        let mut edge_tri_offsets = vec![0u32];
        let mut edge_tri_list = Vec::with_capacity(half_edges.len());
        let (mut boundary, mut non_manifold, mut inconsistent) = (0, 0, 0);
        let mut i = 0;
        while i < half_edges.len() {
            let key = half_edges[i].0;
            let mut j = i;
            while j < half_edges.len() && half_edges[j].0 == key {
                j += 1;
            }
            let edge = edge_vertices.len() as u32;
            edge_vertices.push([(key >> 32) as u32, key as u32]);
            for &(_, he) in &half_edges[i..j] {
                let (t, k) = ((he / 3) as usize, (he % 3) as usize);
                triangle_edges[t][k] = edge;
                edge_tri_list.push(t as u32);
            }
            edge_tri_offsets.push(edge_tri_list.len() as u32);
            match j - i {
                1 => boundary += 1,
                2 => {
                    let dir = |he: u32| {
                        let (t, k) = ((he / 3) as usize, (he % 3) as usize);
                        triangles[t][k] < triangles[t][(k + 1) % 3]
                    };
                    if dir(half_edges[i].1) == dir(half_edges[i + 1].1) {
                        inconsistent += 1;
                    }
                }
                _ => non_manifold += 1,
            }
            i = j;
        }
        drop(half_edges);

        let mut vertex_tri_offsets = vec![0u32; vertices.len() + 1];
        for tri in &triangles {
            for &v in tri {
                vertex_tri_offsets[v as usize + 1] += 1;
            }
        }
        for v in 0..vertices.len() {
            vertex_tri_offsets[v + 1] += vertex_tri_offsets[v];
        }
        let mut fill = vertex_tri_offsets.clone();
        let mut vertex_tri_list = vec![0u32; 3 * triangles.len()];
        for (t, tri) in triangles.iter().enumerate() {
            for &v in tri {
                vertex_tri_list[fill[v as usize] as usize] = t as u32;
                fill[v as usize] += 1;
            }
        }

        if boundary > 0 {
            warnings.push(MeshWarning::OpenSurface {
                boundary_edges: boundary,
            });
        }
        if inconsistent > 0 {
            warnings.push(MeshWarning::InconsistentOrientation {
                edges: inconsistent,
            });
        }
        if non_manifold > 0 {
            warnings.push(MeshWarning::NonManifoldEdges {
                edges: non_manifold,
            });
        }
        let mesh = Self {
            vertices,
            triangles,
            normals,
            areas,
            triangle_edges,
            edge_vertices,
            edge_tri_offsets,
            edge_tri_list,
            vertex_tri_offsets,
            vertex_tri_list,
            part_of_triangle,
            part_names,
            warnings,
        };
        let closed_consistent = boundary == 0 && non_manifold == 0 && inconsistent == 0;
        let mut mesh = mesh;
        if closed_consistent && mesh.enclosed_volume() < 0.0 {
            mesh.warnings.push(MeshWarning::InwardNormals);
        }
        Ok(mesh)
    }

    /// Closed axis-aligned box with outward normals (12 triangles).
    pub fn axis_aligned_box(min: DVec3, max: DVec3) -> Result<Self, MeshError> {
        let c = |i: u32| {
            DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        let vertices: Vec<DVec3> = (0..8).map(c).collect();
        // Corner i has bits (x, y, z); each quad listed counter-clockwise seen from outside.
        let quads: [[u32; 4]; 6] = [
            [0, 2, 3, 1], // z = min
            [4, 5, 7, 6], // z = max
            [0, 1, 5, 4], // y = min
            [2, 6, 7, 3], // y = max
            [0, 4, 6, 2], // x = min
            [1, 3, 7, 5], // x = max
        ];
        let mut triangles = Vec::with_capacity(12);
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        Self::new(vertices, triangles)
    }

    /// Flat rectangular plate `origin + s·edge_u + t·edge_v`, s, t ∈ [0, 1],
    /// split into `cells_u × cells_v` cells of two triangles each (diagonals
    /// alternate in a checkerboard so vertices have valence 4 and 8). The
    /// normal is `edge_u × edge_v` normalised.
    pub fn rectangular_plate(
        origin: DVec3,
        edge_u: DVec3,
        edge_v: DVec3,
        cells_u: u32,
        cells_v: u32,
    ) -> Result<Self, MeshError> {
        if cells_u == 0 || cells_v == 0 {
            return Err(MeshError::InvalidParts {
                origin: "rectangular_plate".into(),
                message: format!("cells_u = {cells_u}, cells_v = {cells_v}: both must be ≥ 1"),
            });
        }
        let mut vertices = Vec::with_capacity(((cells_u + 1) * (cells_v + 1)) as usize);
        for j in 0..=cells_v {
            for i in 0..=cells_u {
                vertices.push(
                    origin
                        + edge_u * (i as f64 / cells_u as f64)
                        + edge_v * (j as f64 / cells_v as f64),
                );
            }
        }
        let id = |i: u32, j: u32| j * (cells_u + 1) + i;
        let mut triangles = Vec::with_capacity((2 * cells_u * cells_v) as usize);
        for j in 0..cells_v {
            for i in 0..cells_u {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if (i + j) % 2 == 0 {
                    triangles.push([a, b, c]);
                    triangles.push([a, c, d]);
                } else {
                    triangles.push([a, b, d]);
                    triangles.push([b, c, d]);
                }
            }
        }
        Self::new(vertices, triangles)
    }

    /// Concatenates meshes as named parts of one mesh (part `i` is `parts[i]`,
    /// all of whose own parts are folded into it). Vertices at exactly the same
    /// position in different parts are joined, so a seam between parts is a
    /// shared edge like any other: a sphere on it gets one contact, not one
    /// per part (the contact's part is its owner triangle's).
    pub fn merge_parts(parts: &[(&str, &TriangleMesh)]) -> Result<Self, MeshError> {
        let mut vertices: Vec<DVec3> = Vec::new();
        let mut triangles = Vec::new();
        let mut part_of = Vec::new();
        let mut names = Vec::new();
        let mut index_of = std::collections::HashMap::new();
        let mut remap = Vec::new();
        for (p, (name, mesh)) in parts.iter().enumerate() {
            remap.clear();
            for v in &mesh.vertices {
                // exact position (+0.0 and −0.0 are the same point)
                let key = (*v + DVec3::ZERO).to_array().map(f64::to_bits);
                let k = *index_of.entry(key).or_insert_with(|| {
                    vertices.push(*v);
                    vertices.len() as u32 - 1
                });
                remap.push(k);
            }
            triangles.extend(mesh.triangles.iter().map(|t| t.map(|i| remap[i as usize])));
            part_of.extend(std::iter::repeat_n(p as u16, mesh.triangles.len()));
            names.push(name.to_string());
        }
        Self::with_parts(vertices, triangles, part_of, names, "merged mesh")
    }

    /// Vertex positions (local frame).
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }
    /// Vertex indices of each triangle (counter-clockwise about its normal).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Unit normal of each triangle (right-hand rule on the winding).
    pub fn normals(&self) -> &[DVec3] {
        &self.normals
    }
    /// Area of each triangle, m².
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
    /// Number of unique edges.
    pub fn edge_count(&self) -> usize {
        self.edge_vertices.len()
    }
    /// The three vertex positions of triangle `t`.
    #[inline]
    pub fn triangle_vertices(&self, t: u32) -> [DVec3; 3] {
        self.triangles[t as usize].map(|i| self.vertices[i as usize])
    }
    /// Global id of edge `k` (vertex k → vertex (k+1)%3) of triangle `t`.
    #[inline]
    pub fn triangle_edge(&self, t: u32, k: u8) -> u32 {
        self.triangle_edges[t as usize][k as usize]
    }
    /// Sorted vertex pair of edge `e`.
    pub fn edge_vertices(&self, e: u32) -> [u32; 2] {
        self.edge_vertices[e as usize]
    }
    /// Triangles sharing edge `e` (1 on a boundary, 2 inside, more if non-manifold).
    #[inline]
    pub fn edge_triangles(&self, e: u32) -> &[u32] {
        let (a, b) = (
            self.edge_tri_offsets[e as usize] as usize,
            self.edge_tri_offsets[e as usize + 1] as usize,
        );
        &self.edge_tri_list[a..b]
    }
    /// Triangles using vertex `v`.
    #[inline]
    pub fn vertex_triangles(&self, v: u32) -> &[u32] {
        let (a, b) = (
            self.vertex_tri_offsets[v as usize] as usize,
            self.vertex_tri_offsets[v as usize + 1] as usize,
        );
        &self.vertex_tri_list[a..b]
    }
    /// Part id of triangle `t` (index into [`Self::part_names`]).
    #[inline]
    pub fn part_of(&self, t: u32) -> u16 {
        self.part_of_triangle[t as usize]
    }
    /// Part id of every triangle.
    pub fn part_ids(&self) -> &[u16] {
        &self.part_of_triangle
    }
    /// Names of the parts.
    pub fn part_names(&self) -> &[String] {
        &self.part_names
    }
    /// Defects found while building (repairs made, open edges, orientation, …).
    pub fn warnings(&self) -> &[MeshWarning] {
        &self.warnings
    }

    /// Total surface area, m² (sum of exact triangle areas).
    pub fn total_area(&self) -> f64 {
        self.areas.iter().sum()
    }

    /// Area-weighted centroid of the surface (exact for the triangulated surface).
    pub fn area_centroid(&self) -> DVec3 {
        let mut s = DVec3::ZERO;
        for (t, &a) in self.areas.iter().enumerate() {
            let [p, q, r] = self.triangle_vertices(t as u32);
            s += (p + q + r) * (a / 3.0);
        }
        s / self.total_area()
    }

    /// Signed volume enclosed by the surface (divergence theorem), m³.
    /// Meaningful only for closed, consistently wound meshes; positive when the
    /// normals point outwards.
    pub fn enclosed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// Centroid of the enclosed solid (closed, consistently wound meshes only).
    pub fn volume_centroid(&self) -> DVec3 {
        let mut s = DVec3::ZERO;
        let mut v = 0.0;
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.vertices[i as usize]);
            let vt = a.dot(b.cross(c)) / 6.0;
            v += vt;
            s += (a + b + c) * (vt / 4.0);
        }
        s / v
    }

    /// Axis-aligned bounds `(min, max)` of the vertices.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        self.vertices.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        )
    }

    /// Vertices placed in the world by `world = translation + rotation · local`,
    /// written into `out` (cleared first) so output frames reuse one buffer.
    pub fn world_vertices_into(&self, translation: DVec3, rotation: DQuat, out: &mut Vec<DVec3>) {
        out.clear();
        out.extend(self.vertices.iter().map(|&v| translation + rotation * v));
    }

    /// A copy of the mesh placed in the world by `translation + rotation · local`
    /// (normals rotated, topology shared by value).
    pub fn transformed(&self, translation: DVec3, rotation: DQuat) -> TriangleMesh {
        let mut m = self.clone();
        for v in &mut m.vertices {
            *v = translation + rotation * *v;
        }
        for n in &mut m.normals {
            *n = (rotation * *n).normalize();
        }
        m
    }

    /// Labels triangles with smooth-patch ids: flood fill across manifold edges
    /// of the same part whose dihedral angle (between the two normals, with a
    /// flipped winding accounted for) is at most `max_dihedral_rad`. Patch ids
    /// are numbered in order of their lowest triangle id, so they depend only
    /// on the mesh.
    pub fn smooth_patches(&self, max_dihedral_rad: f64) -> Vec<u32> {
        let cos_max = max_dihedral_rad.cos();
        let mut patch = vec![u32::MAX; self.triangles.len()];
        let mut stack = Vec::new();
        let mut next = 0u32;
        for seed in 0..self.triangles.len() {
            if patch[seed] != u32::MAX {
                continue;
            }
            patch[seed] = next;
            stack.push(seed as u32);
            while let Some(t) = stack.pop() {
                for k in 0..3u8 {
                    let e = self.triangle_edge(t, k);
                    let tris = self.edge_triangles(e);
                    if tris.len() != 2 {
                        continue;
                    }
                    let u = if tris[0] == t { tris[1] } else { tris[0] };
                    if patch[u as usize] != u32::MAX || self.part_of(u) != self.part_of(t) {
                        continue;
                    }
                    let sign = if self.same_direction_on_edge(t, u, e) {
                        -1.0
                    } else {
                        1.0
                    };
                    let cos = sign * self.normals[t as usize].dot(self.normals[u as usize]);
                    if cos >= cos_max {
                        patch[u as usize] = next;
                        stack.push(u);
                    }
                }
            }
            next += 1;
        }
        patch
    }

    /// A copy whose windings agree across every manifold edge of each
    /// connected component (flood fill from the lowest triangle id), with
    /// closed components turned outward (positive enclosed volume). Returns
    /// the mesh and the number of triangles flipped. Non-orientable components
    /// keep an `InconsistentOrientation` warning. Contacts do not need this
    /// (the query is two-sided); volumes and output normals do.
    pub fn oriented_consistently(&self) -> Result<(TriangleMesh, usize), MeshError> {
        let n = self.triangles.len();
        let mut flip = vec![false; n];
        let mut seen = vec![false; n];
        let mut stack = Vec::new();
        let mut component = Vec::new();
        for seed in 0..n {
            if seen[seed] {
                continue;
            }
            seen[seed] = true;
            stack.push(seed as u32);
            component.clear();
            let mut closed = true;
            while let Some(t) = stack.pop() {
                component.push(t);
                for k in 0..3u8 {
                    let e = self.triangle_edge(t, k);
                    let tris = self.edge_triangles(e);
                    if tris.len() != 2 {
                        closed = false;
                        continue;
                    }
                    let u = if tris[0] == t { tris[1] } else { tris[0] };
                    if !seen[u as usize] {
                        seen[u as usize] = true;
                        flip[u as usize] = flip[t as usize] ^ self.same_direction_on_edge(t, u, e);
                        stack.push(u);
                    }
                }
            }
            if closed {
                let volume: f64 = component
                    .iter()
                    .map(|&t| {
                        let [a, b, c] = self.triangle_vertices(t);
                        let v = a.dot(b.cross(c)) / 6.0;
                        if flip[t as usize] {
                            -v
                        } else {
                            v
                        }
                    })
                    .sum();
                if volume < 0.0 {
                    for &t in &component {
                        flip[t as usize] = !flip[t as usize];
                    }
                }
            }
        }
        let triangles: Vec<[u32; 3]> = self
            .triangles
            .iter()
            .zip(&flip)
            .map(|(t, &f)| if f { [t[0], t[2], t[1]] } else { *t })
            .collect();
        let flipped = flip.iter().filter(|&&f| f).count();
        let mesh = Self::with_parts(
            self.vertices.clone(),
            triangles,
            self.part_of_triangle.clone(),
            self.part_names.clone(),
            "reoriented mesh",
        )?;
        Ok((mesh, flipped))
    }

    /// True when triangles `t` and `u` traverse their shared edge `e` in the
    /// same direction (inconsistent winding).
    fn same_direction_on_edge(&self, t: u32, u: u32, e: u32) -> bool {
        let dir = |tri: u32| {
            let k = (0..3)
                .find(|&k| self.triangle_edges[tri as usize][k] == e)
                .unwrap();
            let v = self.triangles[tri as usize];
            v[k] < v[(k + 1) % 3]
        };
        dir(t) == dir(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_is_closed_outward_with_exact_area_volume_centroid() {
        let (lo, hi) = (DVec3::new(-1.0, 0.5, 2.0), DVec3::new(2.0, 1.5, 4.5));
        let m = TriangleMesh::axis_aligned_box(lo, hi).unwrap();
        assert!(m.warnings().is_empty(), "{:?}", m.warnings());
        assert_eq!((m.triangle_count(), m.edge_count()), (12, 18));
        let d = hi - lo;
        let area = 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
        assert!((m.total_area() - area).abs() < 1e-12 * area);
        assert!((m.enclosed_volume() - d.x * d.y * d.z).abs() < 1e-12);
        assert!((m.volume_centroid() - (lo + hi) / 2.0).length() < 1e-12);
        assert!((m.area_centroid() - (lo + hi) / 2.0).length() < 1e-12);
        let centre = (lo + hi) / 2.0;
        for t in 0..12u32 {
            let [a, b, c] = m.triangle_vertices(t);
            let out = (a + b + c) / 3.0 - centre;
            assert!(
                m.normals()[t as usize].dot(out) > 0.0,
                "triangle {t} points inwards"
            );
        }
        assert_eq!(
            m.smooth_patches(1e-6).iter().max(),
            Some(&5),
            "six faces, six patches"
        );
    }

    #[test]
    fn plate_topology_and_patches() {
        let m =
            TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X * 2.0, DVec3::Y, 4, 3).unwrap();
        assert_eq!(m.triangle_count(), 24);
        assert_eq!(
            m.warnings(),
            &[MeshWarning::OpenSurface { boundary_edges: 14 }]
        );
        assert!((m.total_area() - 2.0).abs() < 1e-14);
        assert!(m.normals().iter().all(|n| (*n - DVec3::Z).length() < 1e-15));
        assert!(m.smooth_patches(1e-3).iter().all(|&p| p == 0));
        // Every interior edge has exactly two triangles.
        let interior = (0..m.edge_count() as u32)
            .filter(|&e| m.edge_triangles(e).len() == 2)
            .count();
        assert_eq!(interior + 14, m.edge_count());
    }

    #[test]
    fn repairs_and_warnings() {
        let v = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(9.0, 9.0, 9.0), // unused
        ];
        // t0 ok; t1 shares edge 1-2 with flipped winding (same direction 1→2);
        // t2 duplicate of t0 with other winding; t3 collinear (zero area); t4 repeats index.
        let t = vec![[0, 1, 2], [1, 2, 3], [2, 1, 0], [0, 1, 4], [1, 1, 3]];
        let m = TriangleMesh::new(v, t).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.vertices().len(), 4, "unused vertices compacted");
        let w = m.warnings();
        assert!(
            w.contains(&MeshWarning::DegenerateTrianglesDropped { count: 2 }),
            "{w:?}"
        );
        assert!(
            w.contains(&MeshWarning::DuplicateTrianglesDropped { count: 1 }),
            "{w:?}"
        );
        assert!(
            w.contains(&MeshWarning::InconsistentOrientation { edges: 1 }),
            "{w:?}"
        );
        // Coplanar despite the flipped winding: one patch.
        assert!(m.smooth_patches(1e-6).iter().all(|&p| p == 0));
    }

    #[test]
    fn non_manifold_and_inward_are_reported() {
        let v = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            DVec3::new(1.0, 1.0, -1.0),
        ];
        let m = TriangleMesh::new(v, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap();
        assert!(m
            .warnings()
            .contains(&MeshWarning::NonManifoldEdges { edges: 1 }));
        let b = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::ONE).unwrap();
        let flipped: Vec<[u32; 3]> = b.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
        let inv = TriangleMesh::new(b.vertices().to_vec(), flipped).unwrap();
        assert_eq!(inv.warnings(), &[MeshWarning::InwardNormals]);
    }

    #[test]
    fn reorientation_fixes_flipped_and_inward_windings() {
        let b = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::new(2.0, 1.0, 1.0)).unwrap();
        let mixed: Vec<[u32; 3]> = b
            .triangles()
            .iter()
            .enumerate()
            .map(|(i, t)| if i % 4 == 1 { [t[0], t[2], t[1]] } else { *t })
            .collect();
        let m = TriangleMesh::new(b.vertices().to_vec(), mixed).unwrap();
        assert!(matches!(
            m.warnings(),
            [MeshWarning::InconsistentOrientation { .. }]
        ));
        let (fixed, flipped) = m.oriented_consistently().unwrap();
        assert!(fixed.warnings().is_empty(), "{:?}", fixed.warnings());
        assert_eq!(flipped, 3);
        assert!((fixed.enclosed_volume() - 2.0).abs() < 1e-14);
        let inward: Vec<[u32; 3]> = b.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
        let (fixed, flipped) = TriangleMesh::new(b.vertices().to_vec(), inward)
            .unwrap()
            .oriented_consistently()
            .unwrap();
        assert_eq!(flipped, 12);
        assert!(fixed.warnings().is_empty());
        assert_eq!(fixed.normals(), b.normals());
        // An open plate keeps its seed orientation.
        let plate = TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X, DVec3::Y, 3, 3).unwrap();
        assert_eq!(plate.oriented_consistently().unwrap().1, 0);
    }

    #[test]
    fn bad_input_errors() {
        let e = TriangleMesh::new(vec![DVec3::ZERO], vec![]).unwrap_err();
        assert!(e.to_string().contains("no triangles"), "{e}");
        let e = TriangleMesh::new(vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0], vec![[0, 1, 2]])
            .unwrap_err();
        assert!(e.to_string().contains("total area is zero"), "{e}");
        let e = TriangleMesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::new(0.0, f64::NAN, 0.0)],
            vec![[0, 1, 2]],
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("vertex 2") && e.to_string().contains("NaN"),
            "{e}"
        );
        let e = TriangleMesh::new(vec![DVec3::ZERO, DVec3::X], vec![[0, 1, 2]]).unwrap_err();
        assert!(e.to_string().contains("references vertex 2"), "{e}");
    }

    #[test]
    fn transform_moves_vertices_and_normals() {
        let m = TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X, DVec3::Y, 1, 1).unwrap();
        let q = DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2);
        let w = m.transformed(DVec3::new(0.0, 0.0, 1.0), q);
        assert!((w.normals()[0] - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-15);
        let mut buf = Vec::new();
        m.world_vertices_into(DVec3::new(0.0, 0.0, 1.0), q, &mut buf);
        assert_eq!(buf, w.vertices());
        assert!((w.area_centroid() - DVec3::new(0.5, 0.0, 1.5)).length() < 1e-15);
        let m2 = TriangleMesh::merge_parts(&[("a", &m), ("b", &w)]).unwrap();
        assert_eq!(m2.part_names(), &["a".to_string(), "b".to_string()]);
        assert_eq!(m2.part_ids(), &[0, 0, 1, 1]);
        // w is m turned up and lifted by 1: no common vertex, nothing joined
        assert_eq!(m2.vertices().len(), 8);
    }

    #[test]
    fn merged_parts_share_their_seam() {
        let a = TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X, DVec3::Y, 2, 2).unwrap();
        let b = TriangleMesh::rectangular_plate(DVec3::X, DVec3::X, DVec3::Y, 2, 2).unwrap();
        let m = TriangleMesh::merge_parts(&[("a", &a), ("b", &b)]).unwrap();
        // 9 + 9 vertices, the 3 on the seam x = 1 joined
        assert_eq!(m.vertices().len(), 15);
        let interior = |m: &TriangleMesh| {
            (0..m.edge_count() as u32)
                .filter(|&e| m.edge_triangles(e).len() == 2)
                .count()
        };
        let single =
            TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X * 2.0, DVec3::Y, 4, 2).unwrap();
        assert_eq!(
            interior(&m),
            interior(&single),
            "the seam edges are interior edges"
        );
        assert!(
            m.warnings().is_empty()
                || m.warnings()
                    .iter()
                    .all(|w| !w.to_string().contains("non-manifold"))
        );
    }
}
