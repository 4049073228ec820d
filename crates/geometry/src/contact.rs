//! Sphere–mesh contact query without double counting, plus a stable contact
//! key for tangential history.
//!
//! Rule (see docs/geometry.md):
//! 1. Candidates: triangles whose AABB meets the cube of half-side r + reach.
//! 2. For each, the closest point and its feature; a hit if the distance is
//!    below r + reach.
//! 3. Feature ownership: hits are totally ordered by (distance, feature rank
//!    face < edge < vertex, triangle id). An edge or vertex hit survives only
//!    if no other hit on a triangle sharing that edge or vertex is ordered
//!    before it. So a sphere in the Voronoi region of a shared edge/vertex is
//!    reported once, and an edge hit whose neighbour across the edge is closer
//!    (sphere over the neighbour's face) is dropped. Face hits always survive:
//!    two face hits on different faces are a legitimate concave contact.
//!    Before this step a point within 1e-6·distance of an edge or vertex is
//!    labelled with that edge or vertex, so rounding cannot split one
//!    physical contact into a "face" hit and an "edge" hit.
//! 4. Patch merge: triangles are flood-filled into smooth patches across
//!    edges whose dihedral angle is at most a threshold (default 10°, never
//!    across parts). At most one hit per patch survives (the first in the
//!    order above, i.e. the deepest); its patch id is the contact key. A
//!    contact sliding over a coplanar or nearly coplanar surface therefore
//!    keeps its key, and a concave crease flatter than the threshold gives
//!    one contact, not two.

use glam::DVec3;

use crate::{closest_point_on_triangle, Feature, TriangleBvh, TriangleMesh};

/// Default smooth-patch threshold: 10° between adjacent triangle normals.
pub const DEFAULT_SMOOTH_DIHEDRAL_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// One sphere–mesh contact, in the mesh local frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshContact {
    /// Closest point on the mesh, m.
    pub point: DVec3,
    /// Unit normal from the mesh towards the sphere centre.
    pub normal: DVec3,
    /// Signed overlap r − distance, m (negative inside the cohesive reach).
    pub overlap_m: f64,
    /// Triangle the point lies on (the owner of the feature).
    pub triangle: u32,
    /// Feature of `triangle` the point lies on.
    pub feature: Feature,
    /// Part of `triangle`.
    pub part: u16,
    /// Smooth-patch id: unique among one sphere's contacts with this mesh,
    /// unchanged while the contact slides within a smooth patch. Combine with
    /// the sphere and mesh ids to key tangential history.
    pub key: u32,
}

/// Reusable buffers for [`MeshCollider::sphere_contacts`] (one per thread).
#[derive(Clone, Debug, Default)]
pub struct MeshContactScratch {
    candidates: Vec<u32>,
    hits: Vec<Hit>,
}

#[derive(Clone, Copy, Debug)]
struct Hit {
    triangle: u32,
    point: DVec3,
    dist2: f64,
    feature: Feature,
    keep: bool,
}

impl Hit {
    #[inline]
    fn before(&self, other: &Hit) -> bool {
        (self.dist2, self.feature.rank(), self.triangle)
            < (other.dist2, other.feature.rank(), other.triangle)
    }
}

/// Relabels a closest point lying within rounding of a lower-dimensional
/// feature (an edge for a face point, a vertex for an edge or face point)
/// with that feature. Two triangles sharing an edge then claim the same edge
/// and compete in the same ownership ring, instead of one claiming "face"
/// and the other "edge" with distances that differ only in the last bits.
/// The tolerance 1e-6·distance keeps genuinely different claims apart: a
/// face point δ from the edge makes the neighbour's edge point farther by a
/// relative δ²/d² ≥ 1e-12, far above rounding. The point itself is not moved.
fn snap_feature(q: DVec3, f: Feature, v: [DVec3; 3], dist: f64) -> Feature {
    let longest = (v[1] - v[0])
        .length_squared()
        .max((v[2] - v[1]).length_squared())
        .max((v[0] - v[2]).length_squared())
        .sqrt();
    let tol = 1e-6 * dist + 1e-12 * longest;
    if let Some(k) = (0..3).find(|&k| (q - v[k]).length() <= tol) {
        return Feature::Vertex(k as u8);
    }
    if f == Feature::Face {
        for k in 0..3 {
            let (s, e) = (v[k], v[(k + 1) % 3]);
            let u = ((q - s).dot(e - s) / (e - s).length_squared()).clamp(0.0, 1.0);
            if (s + (e - s) * u - q).length() <= tol {
                return Feature::Edge(k as u8);
            }
        }
    }
    f
}

/// A mesh ready for sphere contact queries: mesh + BVH + smooth patches.
#[derive(Clone, Debug)]
pub struct MeshCollider {
    mesh: TriangleMesh,
    bvh: TriangleBvh,
    patch_of_triangle: Vec<u32>,
    patch_count: u32,
    smooth_dihedral_rad: f64,
    /// Distances below this count as "centre on the surface" (normal from the faces).
    zero_distance_m: f64,
}

impl MeshCollider {
    /// Collider with the default smooth-patch threshold.
    pub fn new(mesh: TriangleMesh) -> Self {
        Self::with_smooth_dihedral(mesh, DEFAULT_SMOOTH_DIHEDRAL_RAD)
    }

    /// Collider whose patches join edges with dihedral angle ≤ `smooth_dihedral_rad`
    /// (0 joins only exactly coplanar triangles, up to rounding).
    pub fn with_smooth_dihedral(mesh: TriangleMesh, smooth_dihedral_rad: f64) -> Self {
        let bvh = TriangleBvh::new(&mesh);
        // A tiny slack so exactly coplanar triangles join despite rounding.
        let patch_of_triangle = mesh.smooth_patches(smooth_dihedral_rad.max(1e-7));
        let patch_count = patch_of_triangle.iter().max().map_or(0, |&p| p + 1);
        let (lo, hi) = mesh.bounds();
        let zero_distance_m = 1e-14 * (hi - lo).length().max(f64::MIN_POSITIVE);
        Self {
            mesh,
            bvh,
            patch_of_triangle,
            patch_count,
            smooth_dihedral_rad,
            zero_distance_m,
        }
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }
    /// The spatial index.
    pub fn bvh(&self) -> &TriangleBvh {
        &self.bvh
    }
    /// Smooth-patch id of triangle `t`.
    pub fn patch_of(&self, t: u32) -> u32 {
        self.patch_of_triangle[t as usize]
    }
    /// Number of smooth patches.
    pub fn patch_count(&self) -> u32 {
        self.patch_count
    }
    /// The threshold the patches were built with.
    pub fn smooth_dihedral_rad(&self) -> f64 {
        self.smooth_dihedral_rad
    }

    /// Contacts of the sphere (`centre`, `radius_m`) with the mesh, for
    /// distances below `radius_m + reach_m` (`reach_m` ≥ 0 is the cohesive
    /// gap). Writes into `out` (cleared first), ordered by triangle id; no
    /// allocation once the scratch buffers have grown.
    pub fn sphere_contacts(
        &self,
        centre: DVec3,
        radius_m: f64,
        reach_m: f64,
        scratch: &mut MeshContactScratch,
        out: &mut Vec<MeshContact>,
    ) {
        out.clear();
        let cutoff = radius_m + reach_m.max(0.0);
        self.bvh
            .query_sphere(centre, cutoff, &mut scratch.candidates);
        let hits = &mut scratch.hits;
        hits.clear();
        for &t in &scratch.candidates {
            let [a, b, c] = self.mesh.triangle_vertices(t);
            // Cheap plane-distance reject before the region tests.
            if (centre - a).dot(self.mesh.normals()[t as usize]).abs() >= cutoff {
                continue;
            }
            let cp = closest_point_on_triangle(centre, a, b, c);
            let dist2 = (centre - cp.point).length_squared();
            if dist2 < cutoff * cutoff {
                hits.push(Hit {
                    triangle: t,
                    point: cp.point,
                    dist2,
                    feature: snap_feature(cp.point, cp.feature, [a, b, c], dist2.sqrt()),
                    keep: true,
                });
            }
        }
        if hits.is_empty() {
            return;
        }
        hits.sort_unstable_by_key(|h| h.triangle);

        // 3. Feature ownership among triangles sharing the edge / vertex.
        for i in 0..hits.len() {
            let ring = match hits[i].feature {
                Feature::Face => continue,
                Feature::Edge(k) => self
                    .mesh
                    .edge_triangles(self.mesh.triangle_edge(hits[i].triangle, k)),
                Feature::Vertex(k) => self
                    .mesh
                    .vertex_triangles(self.mesh.triangles()[hits[i].triangle as usize][k as usize]),
            };
            let beaten = ring.iter().any(|&u| {
                u != hits[i].triangle
                    && hits
                        .binary_search_by_key(&u, |h| h.triangle)
                        .is_ok_and(|j| hits[j].before(&hits[i]))
            });
            if beaten {
                hits[i].keep = false;
            }
        }
        // 4. One contact per smooth patch: the first in the order. Sorting keeps
        // this O(h log h) when a sphere covers many small triangles.
        hits.retain(|h| h.keep);
        let patch = &self.patch_of_triangle;
        hits.sort_unstable_by(|a, b| {
            patch[a.triangle as usize]
                .cmp(&patch[b.triangle as usize])
                .then(a.dist2.total_cmp(&b.dist2))
                .then(a.feature.rank().cmp(&b.feature.rank()))
                .then(a.triangle.cmp(&b.triangle))
        });
        hits.dedup_by(|later, first| {
            patch[later.triangle as usize] == patch[first.triangle as usize]
        });
        hits.sort_unstable_by_key(|h| h.triangle);
        for h in hits.iter() {
            let dist = h.dist2.sqrt();
            let normal = if dist > self.zero_distance_m {
                (centre - h.point) / dist
            } else {
                self.feature_normal(h.triangle, h.feature)
            };
            out.push(MeshContact {
                point: h.point,
                normal,
                overlap_m: radius_m - dist,
                triangle: h.triangle,
                feature: h.feature,
                part: self.mesh.part_of(h.triangle),
                key: self.patch_of_triangle[h.triangle as usize],
            });
        }
    }

    /// Normal used when the centre lies on the surface: the face normal, or
    /// the normalised mean of the normals around the edge/vertex (flipped to
    /// the owner's side where windings disagree).
    fn feature_normal(&self, t: u32, feature: Feature) -> DVec3 {
        let n0 = self.mesh.normals()[t as usize];
        let ring = match feature {
            Feature::Face => return n0,
            Feature::Edge(k) => self.mesh.edge_triangles(self.mesh.triangle_edge(t, k)),
            Feature::Vertex(k) => self
                .mesh
                .vertex_triangles(self.mesh.triangles()[t as usize][k as usize]),
        };
        let mut s = DVec3::ZERO;
        for &u in ring {
            let n = self.mesh.normals()[u as usize];
            s += if n.dot(n0) < 0.0 { -n } else { n };
        }
        s.try_normalize().unwrap_or(n0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MeshWarning;
    use proptest::prelude::*;

    fn contacts(c: &MeshCollider, centre: DVec3, r: f64, reach: f64) -> Vec<MeshContact> {
        let mut s = MeshContactScratch::default();
        let mut out = Vec::new();
        c.sphere_contacts(centre, r, reach, &mut s, &mut out);
        out
    }

    fn unit_box() -> MeshCollider {
        MeshCollider::new(TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::ONE).unwrap())
    }

    #[test]
    fn rolling_across_shared_edges_and_vertices_of_a_plate_is_seamless() {
        let plate = TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X, DVec3::Y, 4, 4).unwrap();
        let col = MeshCollider::new(plate);
        let (r, h) = (0.1, 0.09);
        // Paths: along the vertex row y = 0.5 (through shared vertices and along
        // shared edges), the diagonal (through valence-8 vertices and across
        // diagonal edges), and a generic slanted line.
        let paths = [
            (DVec3::new(0.15, 0.5, h), DVec3::new(0.85, 0.5, h)),
            (DVec3::new(0.15, 0.15, h), DVec3::new(0.85, 0.85, h)),
            (DVec3::new(0.2, 0.8, h), DVec3::new(0.8, 0.3, h)),
            (DVec3::new(0.5, 0.15, h), DVec3::new(0.5, 0.85, h)),
        ];
        let mut s = MeshContactScratch::default();
        let mut out = Vec::new();
        for (a, b) in paths {
            for i in 0..=1000 {
                let c = a.lerp(b, i as f64 / 1000.0);
                col.sphere_contacts(c, r, 0.0, &mut s, &mut out);
                assert_eq!(out.len(), 1, "at {c}: {out:?}");
                let k = out[0];
                assert!((k.overlap_m - (r - h)).abs() < 1e-14, "{k:?}");
                assert!((k.normal - DVec3::Z).length() < 1e-14, "{k:?}");
                assert!((k.point - DVec3::new(c.x, c.y, 0.0)).length() < 1e-14);
                assert_eq!(k.key, 0);
            }
        }
    }

    #[test]
    fn convex_box_edge_and_corner_give_one_contact() {
        let col = unit_box();
        let a = 0.05;
        let c = DVec3::new(1.0 + a, 0.5, 1.0 + a);
        let k = contacts(&col, c, 0.1, 0.0);
        assert_eq!(k.len(), 1, "{k:?}");
        assert!(matches!(k[0].feature, Feature::Edge(_)));
        assert!((k[0].normal - DVec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-14);
        assert!((k[0].overlap_m - (0.1 - a * 2f64.sqrt())).abs() < 1e-14);
        assert!((k[0].point - DVec3::new(1.0, 0.5, 1.0)).length() < 1e-14);
        let c = DVec3::splat(1.0 + a);
        let k = contacts(&col, c, 0.1, 0.0);
        assert_eq!(k.len(), 1, "{k:?}");
        assert!(matches!(k[0].feature, Feature::Vertex(_)));
        assert!((k[0].normal - DVec3::ONE.normalize()).length() < 1e-14);
        assert!((k[0].overlap_m - (0.1 - a * 3f64.sqrt())).abs() < 1e-14);
        // Also the corner at the origin, which is a vertex of a different number of triangles.
        let k = contacts(&col, DVec3::splat(-a), 0.1, 0.0);
        assert_eq!(k.len(), 1, "{k:?}");
        assert!((k[0].normal + DVec3::ONE.normalize()).length() < 1e-14);
    }

    #[test]
    fn centre_exactly_above_a_box_edge_gives_one_contact() {
        // On the boundary of a face's Voronoi region the face and the edge of
        // the neighbour are equally close; the feature-rank tie-break must
        // keep exactly one.
        let col = unit_box();
        for i in 0..=200 {
            let y = 0.05 + 0.9 * i as f64 / 200.0;
            for c in [
                DVec3::new(1.0, y, 1.05),
                DVec3::new(1.05, y, 1.0),
                DVec3::new(0.0, y, -0.05),
                DVec3::new(y, -0.05, 0.0),
                DVec3::new(y, 1.0, 1.05),
            ] {
                let k = contacts(&col, c, 0.1, 0.0);
                assert_eq!(k.len(), 1, "at {c}: {k:?}");
                assert!((k[0].overlap_m - 0.05).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn sphere_orbiting_a_box_edge_and_corner_has_one_continuous_contact() {
        let col = unit_box();
        let (r, d) = (0.1, 0.08);
        let mut prev: Option<MeshContact> = None;
        // Along the top face towards the edge x = z = 1 (at y = 0.3), a quarter
        // circle around the edge, then down the side face: distance d throughout.
        let mut path = Vec::new();
        for i in 0..=300 {
            path.push(DVec3::new(0.97 + 0.03 * i as f64 / 300.0, 0.3, 1.0 + d));
        }
        for i in 0..=2000 {
            let phi = std::f64::consts::FRAC_PI_2 * i as f64 / 2000.0;
            path.push(DVec3::new(1.0 + d * phi.sin(), 0.3, 1.0 + d * phi.cos()));
        }
        for i in 0..=300 {
            path.push(DVec3::new(1.0 + d, 0.3, 1.0 - 0.03 * i as f64 / 300.0));
        }
        for c in path {
            let k = contacts(&col, c, r, 0.0);
            assert_eq!(k.len(), 1, "at {c}: {k:?}");
            assert!(
                (k[0].overlap_m - (r - d)).abs() < 1e-12,
                "at {c}: {:?}",
                k[0]
            );
            if let Some(p) = prev {
                assert!(
                    (k[0].normal - p.normal).length() < 1e-3,
                    "normal jump at {c}"
                );
                assert!((k[0].point - p.point).length() < 2e-4, "point jump at {c}");
            }
            prev = Some(k[0]);
        }
        for i in 0..=500 {
            let t = i as f64 / 500.0;
            let dir = DVec3::new(1.0, 0.2 + t, 1.0 - t).normalize();
            let k = contacts(&col, DVec3::ONE + dir * d, r, 0.0);
            assert_eq!(k.len(), 1, "corner t {t}: {k:?}");
            assert!((k[0].overlap_m - (r - d)).abs() < 1e-12);
        }
    }

    #[test]
    fn apex_shared_by_eight_triangles_gives_one_vertex_contact() {
        // An open eight-sided pyramid: the apex is a convex vertex of valence 8.
        let mut v = vec![DVec3::new(0.0, 0.0, 0.5)];
        for k in 0..8 {
            let a = k as f64 * std::f64::consts::TAU / 8.0;
            v.push(DVec3::new(a.cos(), a.sin(), 0.0));
        }
        let t: Vec<[u32; 3]> = (0..8).map(|k| [0, 1 + k, 1 + (k + 1) % 8]).collect();
        let col = MeshCollider::new(TriangleMesh::new(v, t).unwrap());
        assert_eq!(col.patch_count(), 8);
        let apex = DVec3::new(0.0, 0.0, 0.5);
        for i in 0..200 {
            // Directions inside the apex's normal cone (tilt below the face slope complement).
            let az = i as f64 * 0.37;
            let tilt = 0.3 * (i % 10) as f64 / 10.0;
            let dir = DVec3::new(tilt.sin() * az.cos(), tilt.sin() * az.sin(), tilt.cos());
            let k = contacts(&col, apex + dir * 0.05, 0.1, 0.0);
            assert_eq!(k.len(), 1, "direction {dir}: {k:?}");
            assert!(matches!(k[0].feature, Feature::Vertex(_)));
            assert!((k[0].normal - dir).length() < 1e-12);
            assert!((k[0].overlap_m - 0.05).abs() < 1e-14);
        }
    }

    #[test]
    fn flipped_windings_do_not_change_contacts() {
        let good = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::ONE).unwrap();
        let flipped: Vec<[u32; 3]> = good
            .triangles()
            .iter()
            .enumerate()
            .map(|(i, t)| if i % 3 == 0 { [t[0], t[2], t[1]] } else { *t })
            .collect();
        let bad = TriangleMesh::new(good.vertices().to_vec(), flipped).unwrap();
        assert!(matches!(
            bad.warnings(),
            [MeshWarning::InconsistentOrientation { .. }]
        ));
        let (a, b) = (MeshCollider::new(good), MeshCollider::new(bad));
        assert_eq!(a.patch_count(), b.patch_count());
        for i in 0..500 {
            let f = i as f64;
            let c = DVec3::new(
                (f * 0.618) % 1.3 - 0.15,
                (f * 0.414) % 1.3 - 0.15,
                (f * 0.732) % 1.3 - 0.15,
            );
            let (ka, kb) = (contacts(&a, c, 0.1, 0.0), contacts(&b, c, 0.1, 0.0));
            assert_eq!(ka.len(), kb.len(), "at {c}");
            for (x, y) in ka.iter().zip(&kb) {
                assert!(
                    (x.overlap_m - y.overlap_m).abs() < 1e-14
                        && (x.normal - y.normal).length() < 1e-14
                );
            }
        }
    }

    #[test]
    fn a_seam_between_coplanar_parts_is_one_contact() {
        let a = TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X, DVec3::Y, 2, 2).unwrap();
        let b = TriangleMesh::rectangular_plate(DVec3::X, DVec3::X, DVec3::Y, 2, 2).unwrap();
        let col = MeshCollider::new(TriangleMesh::merge_parts(&[("a", &a), ("b", &b)]).unwrap());
        // on the seam's edge interior and on a seam vertex
        for centre in [DVec3::new(1.0, 0.25, 0.09), DVec3::new(1.0, 0.5, 0.09)] {
            let k = contacts(&col, centre, 0.1, 0.0);
            assert_eq!(k.len(), 1, "{centre}: {k:?}");
            assert!((k[0].overlap_m - 0.01).abs() < 1e-15);
            assert!((k[0].normal - DVec3::Z).length() < 1e-15);
        }
    }

    #[test]
    fn inside_concave_corner_touches_both_faces() {
        // Floor z = 0 and wall x = 0 (two plates, one part): a concave 90° edge.
        let floor = TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::X, DVec3::Y, 2, 2).unwrap();
        let wall = TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::Y, DVec3::Z, 2, 2).unwrap();
        let both = TriangleMesh::merge_parts(&[("floor", &floor), ("wall", &wall)]).unwrap();
        let col = MeshCollider::new(both);
        let k = contacts(&col, DVec3::new(0.05, 0.5, 0.07), 0.1, 0.0);
        assert_eq!(k.len(), 2, "{k:?}");
        let mut overlaps: Vec<f64> = k.iter().map(|c| c.overlap_m).collect();
        overlaps.sort_by(f64::total_cmp);
        assert!((overlaps[0] - 0.03).abs() < 1e-14 && (overlaps[1] - 0.05).abs() < 1e-14);
        assert_ne!(k[0].key, k[1].key);
    }

    /// Two plates folded by `fold_rad` along x = 0.5 (positive: ridge/convex, negative: valley).
    fn folded(fold_rad: f64) -> MeshCollider {
        let left =
            TriangleMesh::rectangular_plate(DVec3::ZERO, DVec3::new(0.5, 0.0, 0.0), DVec3::Y, 3, 3)
                .unwrap();
        let dir = DVec3::new(fold_rad.cos(), 0.0, -fold_rad.sin()) * 0.5;
        let right = TriangleMesh::rectangular_plate(DVec3::new(0.5, 0.0, 0.0), dir, DVec3::Y, 3, 3)
            .unwrap();
        // Same part so the patch can span the fold; shared vertices merged by position.
        let mut v = left.vertices().to_vec();
        let mut t = left.triangles().to_vec();
        let base = v.len() as u32;
        v.extend_from_slice(right.vertices());
        t.extend(right.triangles().iter().map(|tri| tri.map(|i| i + base)));
        // Weld the fold line by remapping exact duplicates.
        let mut remap: Vec<u32> = (0..v.len() as u32).collect();
        for i in 0..v.len() {
            if let Some(j) = (0..i).find(|&j| v[j] == v[i]) {
                remap[i] = remap[j];
            }
        }
        let t = t
            .into_iter()
            .map(|tri| tri.map(|i| remap[i as usize]))
            .collect();
        MeshCollider::new(TriangleMesh::new(v, t).unwrap())
    }

    #[test]
    fn nearly_coplanar_fold_keeps_one_contact_and_its_key() {
        for fold_deg in [5.0f64, -5.0] {
            let col = folded(fold_deg.to_radians());
            assert_eq!(
                col.patch_count(),
                1,
                "fold {fold_deg}° is below the 10° threshold"
            );
            let mut prev: Option<MeshContact> = None;
            let mut largest_normal_step = 0.0f64;
            for i in 0..=2000 {
                let x = 0.3 + 0.4 * i as f64 / 2000.0;
                let c = DVec3::new(x, 0.5, 0.06);
                let k = contacts(&col, c, 0.1, 0.0);
                assert_eq!(k.len(), 1, "fold {fold_deg}° x {x}: {k:?}");
                assert_eq!(k[0].key, 0);
                if let Some(p) = prev {
                    let jump: f64 = k[0].overlap_m - p.overlap_m;
                    // Step 2e-4 m along a surface inclined ≤ 5°: overlap changes by ≤ 2e-4·tan 5°.
                    assert!(jump.abs() < 2e-4 * 0.09, "overlap jump {jump} at x {x}");
                    largest_normal_step =
                        largest_normal_step.max((k[0].normal - p.normal).length());
                }
                prev = Some(k[0]);
            }
            // Ridge: the normal turns smoothly through the edge region (arc of
            // 5° over ~5 mm, steps of 2e-4 m). Valley: one switch between the two
            // face normals, a jump of 2·sin(2.5°) = 0.0872.
            if fold_deg > 0.0 {
                assert!(
                    largest_normal_step < 1e-2,
                    "ridge normal step {largest_normal_step}"
                );
            } else {
                let jump = 2.0 * (fold_deg.abs().to_radians() / 2.0).sin();
                assert!(
                    largest_normal_step <= jump + 1e-9,
                    "valley normal step {largest_normal_step}"
                );
                assert!(largest_normal_step > 0.9 * jump, "valley switch expected");
            }
        }
        // A sharp (30°) valley: two patches, two contacts at the crease.
        let col = folded((-30.0f64).to_radians());
        assert_eq!(col.patch_count(), 2);
        let k = contacts(&col, DVec3::new(0.48, 0.5, 0.06), 0.1, 0.0);
        assert_eq!(k.len(), 2, "{k:?}");
    }

    #[test]
    fn cohesive_reach_reports_negative_overlap() {
        let col = unit_box();
        let (r, reach) = (0.1, 0.02);
        let k = contacts(&col, DVec3::new(0.5, 0.5, 1.11), r, reach);
        assert_eq!(k.len(), 1);
        assert!((k[0].overlap_m + 0.01).abs() < 1e-14, "{:?}", k[0]);
        assert!(contacts(&col, DVec3::new(0.5, 0.5, 1.13), r, reach).is_empty());
        assert!(contacts(&col, DVec3::new(0.5, 0.5, 1.11), r, 0.0).is_empty());
    }

    #[test]
    fn centre_on_the_surface_uses_feature_normals() {
        let col = unit_box();
        let k = contacts(&col, DVec3::new(0.5, 0.5, 1.0), 0.1, 0.0);
        assert_eq!(k.len(), 1);
        assert!((k[0].normal - DVec3::Z).length() < 1e-15);
        assert!((k[0].overlap_m - 0.1).abs() < 1e-15);
        let k = contacts(&col, DVec3::new(1.0, 0.5, 1.0), 0.1, 0.0);
        assert_eq!(k.len(), 1, "{k:?}");
        assert!((k[0].normal - DVec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-12);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]
        #[test]
        fn rotated_box_face_region_boundaries_give_one_contact(
            ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0, angle in 0.0f64..6.3,
            y in 0.01f64..0.99, a in 0.001f64..0.09, which in 0usize..6,
        ) {
            // Centre on the plane bounding a face's Voronoi region, in a rotated
            // frame so rounding decides between "face" and "edge" labels.
            let q = glam::DQuat::from_axis_angle(
                DVec3::new(ax, ay, az).try_normalize().unwrap_or(DVec3::Z), angle);
            let t = DVec3::new(0.3, -0.7, 0.2);
            let mesh = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::ONE).unwrap().transformed(t, q);
            let col = MeshCollider::new(mesh);
            let local = [
                DVec3::new(1.0, y, 1.0 + a),
                DVec3::new(1.0 + a, y, 1.0),
                DVec3::new(y, 0.0, -a),
                DVec3::new(y, y, 1.0 + a), // over a face diagonal (coplanar edge)
                DVec3::new(1.0 + 0.7 * a, 1.0, 1.0 + 0.7 * a * y), // edge/corner region boundary
                DVec3::new(1.0, 1.0, 1.0 + a), // right above a corner
            ][which];
            let dist = (local - local.clamp(DVec3::ZERO, DVec3::ONE)).length();
            let k = contacts(&col, t + q * local, 0.1, 0.0);
            prop_assert_eq!(k.len(), 1, "{:?}", k);
            prop_assert!((k[0].overlap_m - (0.1 - dist)).abs() < 1e-12);
        }

        #[test]
        fn subdivided_plate_equals_analytic_plane(
            nu in 1u32..8, nv in 1u32..8,
            s in 0.0f64..1.0, t in 0.0f64..1.0, hf in -0.999f64..0.999,
            r in 0.01f64..0.2,
            ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0, angle in 0.0f64..6.3,
        ) {
            let rot = glam::DQuat::from_axis_angle(
                DVec3::new(ax, ay, az).try_normalize().unwrap_or(DVec3::Z), angle);
            let (eu, ev) = (rot * DVec3::new(1.3, 0.0, 0.0), rot * DVec3::new(0.0, 0.9, 0.0));
            let origin = DVec3::new(0.2, -0.4, 0.7);
            let plate = TriangleMesh::rectangular_plate(origin, eu, ev, nu, nv).unwrap();
            let n = plate.normals()[0];
            let col = MeshCollider::new(plate);
            // Keep the projection at least r inside the plate: the plane result applies.
            let (mu, mv) = (r / 1.3, r / 0.9);
            let foot = origin + eu * (mu + s * (1.0 - 2.0 * mu)) + ev * (mv + t * (1.0 - 2.0 * mv));
            let h = hf * r;
            let k = contacts(&col, foot + n * h, r, 0.0);
            prop_assert_eq!(k.len(), 1, "{:?}", k);
            prop_assert!((k[0].overlap_m - (r - h.abs())).abs() < 1e-12);
            let want_n = if h >= 0.0 { n } else { -n };
            if h.abs() > 1e-9 {
                prop_assert!((k[0].normal - want_n).length() < 1e-9, "{:?} vs {}", k[0], want_n);
            }
            prop_assert!((k[0].point - foot).length() < 1e-12);
            prop_assert_eq!(k[0].key, 0);
        }
    }
}
