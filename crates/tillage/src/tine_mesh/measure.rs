//! Reading a tine's dimensions back from its mesh: closedness (edges,
//! winding, volume), plane sections, a circle fit to the fillet's vertices and
//! the inclination of the faces at the tip. Used by the tests (Table 1 must
//! come back out of the mesh) and by `soilbin tools export` to print what was
//! built.

use glam::DVec3;
use serde::Serialize;

use geometry::TriangleMesh;

/// Whether a mesh bounds a solid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Closedness {
    pub triangles: usize,
    pub edges: usize,
    /// Edges used by one triangle only.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Shared edges that both triangles traverse in the same direction.
    pub inconsistent_edges: usize,
    /// Enclosed volume, positive for outward normals, m³.
    pub volume_m3: f64,
}

impl Closedness {
    /// Closed, two-manifold, consistently wound, outward.
    pub fn is_watertight(&self) -> bool {
        self.boundary_edges == 0
            && self.non_manifold_edges == 0
            && self.inconsistent_edges == 0
            && self.volume_m3 > 0.0
    }
}

/// Counts every edge's triangles and the winding across it.
pub fn closedness(mesh: &TriangleMesh) -> Closedness {
    let tris = mesh.triangles();
    let runs_forward = |t: u32, a: u32, b: u32| {
        let tri = tris[t as usize];
        (0..3).any(|k| tri[k] == a && tri[(k + 1) % 3] == b)
    };
    let (mut boundary, mut non_manifold, mut inconsistent) = (0, 0, 0);
    for e in 0..mesh.edge_count() as u32 {
        let users = mesh.edge_triangles(e);
        let [a, b] = mesh.edge_vertices(e);
        match users.len() {
            1 => boundary += 1,
            2 => {
                if runs_forward(users[0], a, b) == runs_forward(users[1], a, b) {
                    inconsistent += 1;
                }
            }
            _ => non_manifold += 1,
        }
    }
    Closedness {
        triangles: mesh.triangle_count(),
        edges: mesh.edge_count(),
        boundary_edges: boundary,
        non_manifold_edges: non_manifold,
        inconsistent_edges: inconsistent,
        volume_m3: mesh.enclosed_volume(),
    }
}

/// Bounds `(min, max)` of the mesh's section by the horizontal plane at
/// height `z_m` (every triangle edge crossing or lying in it), or `None`.
pub fn section_bounds(mesh: &TriangleMesh, z_m: f64) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut any = false;
    let mut add = |p: DVec3| {
        lo = lo.min(p);
        hi = hi.max(p);
        any = true;
    };
    for t in 0..mesh.triangle_count() as u32 {
        let v = mesh.triangle_vertices(t);
        for k in 0..3 {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            if a.z == z_m {
                add(a);
            }
            if (a.z - z_m) * (b.z - z_m) < 0.0 {
                add(a + (b - a) * ((z_m - a.z) / (b.z - a.z)));
            }
        }
    }
    any.then_some((lo, hi))
}

/// Least-squares circle (Kåsa fit) through points; returns centre, radius
/// and the RMS distance of the points from the circle.
pub fn fit_circle(points: &[[f64; 2]]) -> ([f64; 2], f64, f64) {
    // x² + y² + D x + E y + F = 0, normal equations in (D, E, F); centred for conditioning
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0] / n, b + p[1] / n));
    let mut m = [[0.0f64; 3]; 3];
    let mut rhs = [0.0f64; 3];
    for p in points {
        let (x, y) = (p[0] - mx, p[1] - my);
        let row = [x, y, 1.0];
        let q = -(x * x + y * y);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += row[i] * row[j];
            }
            rhs[i] += row[i] * q;
        }
    }
    let s = solve3(m, rhs);
    let (cx, cy) = (-0.5 * s[0], -0.5 * s[1]);
    let r = (cx * cx + cy * cy - s[2]).sqrt();
    let rms = (points
        .iter()
        .map(|p| {
            let d = ((p[0] - mx - cx).powi(2) + (p[1] - my - cy).powi(2)).sqrt() - r;
            d * d
        })
        .sum::<f64>()
        / n)
        .sqrt();
    ([cx + mx, cy + my], r, rms)
}

fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap_or(c);
        m.swap(c, p);
        b.swap(c, p);
        let pivot = m[c];
        for r in c + 1..3 {
            let f = m[r][c] / pivot[c];
            for (x, p) in m[r].iter_mut().zip(pivot).skip(c) {
                *x -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|k| m[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / m[r][r];
    }
    x
}

/// Angle to the horizontal of the faces at vertex `v` whose normal points
/// up (`upward`) or down, ignoring the flanks (|n_y| > 0.5); the mean over
/// those faces, degrees, and how many there were.
pub fn face_angle_at_vertex_deg(mesh: &TriangleMesh, v: u32, upward: bool) -> Option<(f64, usize)> {
    let normals = mesh.normals();
    let angles: Vec<f64> = mesh
        .vertex_triangles(v)
        .iter()
        .map(|&t| normals[t as usize])
        .filter(|n| n.y.abs() < 0.5 && if upward { n.z > 0.0 } else { n.z < 0.0 })
        .map(|n| n.z.abs().clamp(-1.0, 1.0).acos().to_degrees())
        .collect();
    (!angles.is_empty()).then(|| {
        (
            angles.iter().sum::<f64>() / angles.len() as f64,
            angles.len(),
        )
    })
}

/// The vertex that is foremost (largest x), then lowest, then leftmost.
fn tip_vertex(mesh: &TriangleMesh) -> u32 {
    let v = mesh.vertices();
    (0..v.len())
        .max_by(|&i, &j| {
            (v[i].x, -v[i].z, v[i].y)
                .partial_cmp(&(v[j].x, -v[j].z, v[j].y))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(0) as u32
}

/// Dimensions of a broken-line tine read from its mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BrokenLineMeasures {
    /// Lateral extent, m (Table 1 W_B).
    pub thickness_m: f64,
    /// Fore-aft extent of the section half-way up the vertical run, m (t_B).
    pub shank_width_m: f64,
    /// Length of the vertical run of the leading edge, m (h_B plus the top extension).
    pub vertical_run_m: f64,
    /// Circle fitted to the leading-edge vertices between the tip face and the vertical run, m (R).
    pub fillet_radius_m: f64,
    /// RMS distance of those vertices from the fitted circle, m.
    pub fillet_fit_rms_m: f64,
    pub fillet_vertices: usize,
    /// Upward face at the tip to the horizontal, degrees (θ_B).
    pub penetration_angle_deg: f64,
    /// Height of the shank's top above the tip, m.
    pub height_m: f64,
    /// Lowest point's height relative to the tip, m (0: the tip is the lowest point).
    pub lowest_below_tip_m: f64,
}

/// Leading-edge (outline-front) vertices on the left face, sorted by height.
fn leading_edge(mesh: &TriangleMesh) -> Vec<DVec3> {
    let (lo, hi) = mesh.bounds();
    let tol = 1e-9 * (hi - lo).length();
    let mut front: Vec<DVec3> = mesh
        .vertices()
        .iter()
        .copied()
        .filter(|v| (v.y - hi.y).abs() <= tol)
        .filter(|v| section_bounds(mesh, v.z).is_some_and(|(_, h)| h.x <= v.x + tol))
        .collect();
    front.sort_by(|a, b| a.z.total_cmp(&b.z));
    front
}

/// Measures a broken-line tine (tip at the origin, x forward, z up).
pub fn broken_line(mesh: &TriangleMesh) -> BrokenLineMeasures {
    let (lo, hi) = mesh.bounds();
    let tol = 1e-9 * (hi - lo).length();
    let front = leading_edge(mesh);
    let top = *front.last().expect("a mesh has vertices");
    // the vertical run: leading-edge vertices straight below the top one
    let run: Vec<&DVec3> = front
        .iter()
        .filter(|v| (v.x - top.x).abs() <= tol)
        .collect();
    let run_bottom = run.first().map_or(top.z, |v| v.z);
    let (slo, shi) = section_bounds(mesh, 0.5 * (run_bottom + top.z)).unwrap_or((lo, hi));
    // fillet: from the tip face's top (second leading vertex) to the run's bottom
    let fillet: Vec<[f64; 2]> = front
        .iter()
        .skip(1)
        .filter(|v| v.z <= run_bottom + tol)
        .map(|v| [v.x, v.z])
        .collect();
    let (_, radius, rms) = fit_circle(&fillet);
    let tip = tip_vertex(mesh);
    let tip_z = mesh.vertices()[tip as usize].z;
    BrokenLineMeasures {
        thickness_m: hi.y - lo.y,
        shank_width_m: shi.x - slo.x,
        vertical_run_m: top.z - run_bottom,
        fillet_radius_m: radius,
        fillet_fit_rms_m: rms,
        fillet_vertices: fillet.len(),
        penetration_angle_deg: face_angle_at_vertex_deg(mesh, tip, true).map_or(f64::NAN, |a| a.0),
        height_m: hi.z - tip_z,
        lowest_below_tip_m: tip_z - lo.z,
    }
}

/// Dimensions of a winged auxiliary tine read from its mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AuxiliaryMeasures {
    /// Lateral extent of the shank's section at 3/4 of the height, m (W_A).
    pub thickness_m: f64,
    /// Fore-aft extent of the same section, m (t_A).
    pub shank_width_m: f64,
    /// Lateral extent of the leading edge (the section at the tip's height), m (J_A).
    pub tip_width_m: f64,
    /// From the leading edge along the share's underside to the wing root, m (tip length).
    pub tip_length_m: f64,
    /// Lateral extent of the whole tine, m (I_A).
    pub wing_span_m: f64,
    /// Share's underside at the tip to the horizontal, degrees (θ_A).
    pub penetration_angle_deg: f64,
    /// Share's upper face behind the bevel to the horizontal, degrees.
    pub share_top_angle_deg: f64,
    pub height_m: f64,
    pub lowest_below_tip_m: f64,
}

/// Measures a winged auxiliary tine (leading edge through the origin).
pub fn winged_auxiliary(mesh: &TriangleMesh) -> AuxiliaryMeasures {
    let (lo, hi) = mesh.bounds();
    let tol = 1e-9 * (hi - lo).length();
    let z_shank = lo.z + 0.75 * (hi.z - lo.z);
    let (slo, shi) = section_bounds(mesh, z_shank).unwrap_or((lo, hi));
    let (elo, ehi) = section_bounds(mesh, lo.z).unwrap_or((lo, hi));
    let tip = tip_vertex(mesh);
    let verts = mesh.vertices();
    let t = verts[tip as usize];
    // the underside at the tip: its normal, then the other underside vertex on the tip's flank
    let normals = mesh.normals();
    let under = mesh
        .vertex_triangles(tip)
        .iter()
        .map(|&k| normals[k as usize])
        .find(|n| n.y.abs() < 0.5 && n.z < 0.0);
    let tip_length = under.map_or(f64::NAN, |n| {
        verts
            .iter()
            .filter(|v| (v.y - t.y).abs() <= tol && (**v - t).dot(n).abs() <= tol)
            .map(|v| (*v - t).length())
            .fold(0.0, f64::max)
    });
    // the upper face: triangles facing up whose normal is closest to the underside's reversed
    let share_top = under.map_or(f64::NAN, |n| {
        normals
            .iter()
            .filter(|m| m.dot(-n) > 1.0 - 1e-9)
            .map(|m| m.z.clamp(-1.0, 1.0).acos().to_degrees())
            .next()
            .unwrap_or(f64::NAN)
    });
    AuxiliaryMeasures {
        thickness_m: shi.y - slo.y,
        shank_width_m: shi.x - slo.x,
        tip_width_m: ehi.y - elo.y,
        tip_length_m: tip_length,
        wing_span_m: hi.y - lo.y,
        penetration_angle_deg: face_angle_at_vertex_deg(mesh, tip, false).map_or(f64::NAN, |a| a.0),
        share_top_angle_deg: share_top,
        height_m: hi.z - t.z,
        lowest_below_tip_m: t.z - lo.z,
    }
}
