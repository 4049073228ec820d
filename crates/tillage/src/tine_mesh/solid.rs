//! A small boundary-representation builder: a solid given as planar polygon
//! faces over shared vertices, triangulated face by face (ear clipping) into a
//! [`TriangleMesh`]. The tines are built this way so that every edge of the
//! result is shared by exactly two triangles by construction: a vertex that
//! lies on the edge of a neighbouring face (a T-junction) is listed in that
//! face's loop too, and the ear test refuses triangles with a vertex on their
//! boundary.

use glam::DVec3;

use geometry::TriangleMesh;

use super::TineMeshError;

/// Planar faces over a shared vertex list.
#[derive(Debug, Default, Clone)]
pub(crate) struct Solid {
    vertices: Vec<DVec3>,
    /// Each face: its vertex loop and a direction it must face (outwards).
    faces: Vec<(Vec<u32>, DVec3)>,
}

impl Solid {
    /// Adds a vertex; returns its index.
    pub(crate) fn vertex(&mut self, p: DVec3) -> u32 {
        self.vertices.push(p);
        self.vertices.len() as u32 - 1
    }

    /// Adds a planar face. `outward` only has to point to the outside half
    /// space of the face: the loop is reversed when its winding disagrees.
    pub(crate) fn face(&mut self, vertex_loop: &[u32], outward: DVec3) {
        self.faces.push((vertex_loop.to_vec(), outward));
    }

    /// Triangulates every face; outward normals, one part named `part`.
    pub(crate) fn into_mesh(self, part: &str) -> Result<TriangleMesh, TineMeshError> {
        let mut triangles = Vec::new();
        for (k, (lp, outward)) in self.faces.iter().enumerate() {
            let pts: Vec<DVec3> = lp.iter().map(|&i| self.vertices[i as usize]).collect();
            let normal = newell_normal(&pts);
            let mut order: Vec<usize> = (0..lp.len()).collect();
            if normal.dot(*outward) < 0.0 {
                order.reverse();
            }
            let n = if normal.dot(*outward) < 0.0 {
                -normal
            } else {
                normal
            };
            let (e1, e2) = plane_basis(n);
            let flat: Vec<[f64; 2]> = order
                .iter()
                .map(|&i| [pts[i].dot(e1), pts[i].dot(e2)])
                .collect();
            let tris = ear_clip(&flat).ok_or_else(|| {
                TineMeshError::Construction(format!(
                    "{part}: face {k} ({} vertices) could not be triangulated (not a simple polygon)",
                    lp.len()
                ))
            })?;
            for t in tris {
                triangles.push(t.map(|i| lp[order[i]]));
            }
        }
        let count = triangles.len();
        TriangleMesh::with_parts(
            self.vertices,
            triangles,
            vec![0; count],
            vec![part.to_string()],
            part,
        )
        .map_err(|e| TineMeshError::Construction(e.to_string()))
    }
}

/// Newell's normal of a polygon loop (unit; counter-clockwise about it).
fn newell_normal(p: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n.normalize()
}

/// Two unit vectors with `e1 × e2 = n`.
fn plane_basis(n: DVec3) -> (DVec3, DVec3) {
    let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let e1 = helper.cross(n).normalize();
    let e2 = n.cross(e1);
    (e1, e2)
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Ear clipping of a counter-clockwise simple polygon. An ear must be
/// strictly convex and hold no other vertex inside or on its boundary, so
/// collinear runs (T-junction vertices) never give zero-area triangles.
fn ear_clip(p: &[[f64; 2]]) -> Option<Vec<[usize; 3]>> {
    let scale = p
        .iter()
        .flat_map(|q| q.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-12);
    let eps = 1e-12 * scale * scale;
    let mut idx: Vec<usize> = (0..p.len()).collect();
    let mut out = Vec::with_capacity(p.len().saturating_sub(2));
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&i| {
            let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            if cross(p[a], p[b], p[c]) <= eps {
                return false;
            }
            !idx.iter().any(|&j| {
                j != a
                    && j != b
                    && j != c
                    && cross(p[a], p[b], p[j]) >= -eps
                    && cross(p[b], p[c], p[j]) >= -eps
                    && cross(p[c], p[a], p[j]) >= -eps
            })
        })?;
        let (a, b, c) = (idx[(ear + m - 1) % m], idx[ear], idx[(ear + 1) % m]);
        out.push([a, b, c]);
        idx.remove(ear);
    }
    if idx.len() == 3 && cross(p[idx[0]], p[idx[1]], p[idx[2]]) > eps {
        out.push([idx[0], idx[1], idx[2]]);
        Some(out)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinear_vertices_give_no_slivers() {
        // a rectangle with two extra vertices on its top edge
        let p = [
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 1.0],
            [3.0, 1.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ];
        let t = ear_clip(&p).unwrap();
        assert_eq!(t.len(), 4);
        let area: f64 = t
            .iter()
            .map(|t| {
                let c = cross(p[t[0]], p[t[1]], p[t[2]]);
                assert!(c > 1e-9);
                0.5 * c
            })
            .sum();
        assert!((area - 4.0).abs() < 1e-12);
    }

    #[test]
    fn a_clockwise_loop_is_refused() {
        assert!(ear_clip(&[[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]).is_none());
    }
}
