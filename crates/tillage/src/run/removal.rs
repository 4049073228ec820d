//! The bed's bodies that the implement occupies at its start pose, removed
//! before the run. In the in-bed reading the deeper tines start inside the
//! bed, as when a particle factory fills the bin around the geometry; a body
//! that overlaps a tine (or has its centre inside one) would otherwise start
//! with an overlap the engine refuses, or be shot out of the bed.

use dem::clump::NO_CLUMP;
use dem::sim::Scene;
use dem::Simulation;
use geometry::{closest_point_on_triangle, TriangleBvh, TriangleMesh};
use glam::DVec3;

use crate::implement_tool::ImplementMesh;
use crate::kinematics::Schedule;

/// How much of the bed was removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Removed {
    pub bodies: usize,
    pub spheres: usize,
}

/// Whether the sphere (centre `p`, radius `r`) touches the closed mesh or
/// lies inside it.
fn overlaps(mesh: &TriangleMesh, bvh: &TriangleBvh, p: DVec3, r: f64, buf: &mut Vec<u32>) -> bool {
    bvh.query_sphere(p, r, buf);
    for &t in buf.iter() {
        let [a, b, c] = mesh.triangle_vertices(t);
        if (closest_point_on_triangle(p, a, b, c).point - p).length_squared() < r * r {
            return true;
        }
    }
    inside(mesh, bvh, p, buf)
}

/// Parity of the crossings of a ray from `p` along +z (slightly tilted so it
/// does not run along an edge of the axis-aligned faces).
fn inside(mesh: &TriangleMesh, bvh: &TriangleBvh, p: DVec3, buf: &mut Vec<u32>) -> bool {
    let (_, hi) = bvh.bounds();
    if p.z > hi.z {
        return false;
    }
    let d = DVec3::new(1.234e-4, 2.345e-4, 1.0).normalize();
    let len = hi.z - p.z + 1.0;
    let end = p + d * len;
    bvh.query_aabb(p.min(end), p.max(end), buf);
    let mut crossings = 0;
    for &t in buf.iter() {
        let [a, b, c] = mesh.triangle_vertices(t);
        // Möller–Trumbore
        let e1 = b - a;
        let e2 = c - a;
        let h = d.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-14 {
            continue;
        }
        let f = 1.0 / det;
        let s = p - a;
        let u = f * s.dot(h);
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let v = f * d.dot(q);
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        if f * e2.dot(q) > 0.0 {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// Drop from `scene` (built by `bed::scene_of(sim)`, same body order) every
/// body with a member sphere that overlaps the implement at the schedule's
/// start pose.
pub fn remove_overlapping(
    sim: &Simulation,
    scene: &mut Scene,
    implement: &ImplementMesh,
    schedule: &Schedule,
) -> Removed {
    let mesh = implement.mesh.transformed(
        schedule.start_pose.position_m,
        schedule.start_pose.orientation,
    );
    let bvh = TriangleBvh::new(&mesh);
    let p = &sim.particles;
    let mut drop_clump = vec![false; sim.clumps.len()];
    let mut drop_free = Vec::new();
    let mut buf = Vec::new();
    let mut removed = Removed::default();
    for k in 0..p.len() {
        let free = p.clump[k] == NO_CLUMP;
        if !free && drop_clump[p.clump[k] as usize] {
            continue;
        }
        if overlaps(&mesh, &bvh, p.position_m[k], p.radius_m[k], &mut buf) {
            if free {
                drop_free.push(k);
            } else {
                drop_clump[p.clump[k] as usize] = true;
            }
        }
    }
    // scene.spheres lists the free spheres in store order
    let free_order: Vec<usize> = (0..p.len()).filter(|&k| p.clump[k] == NO_CLUMP).collect();
    let mut keep_sphere = free_order.iter().map(|k| !drop_free.contains(k));
    scene.spheres.retain(|_| keep_sphere.next().unwrap_or(true));
    removed.bodies += drop_free.len();
    removed.spheres += drop_free.len();
    // scene.clumps lists the clumps in set-up order (`bed::scene_of`)
    let mut order = sim.clumps.setup_order().into_iter();
    scene.clumps.retain(|_| {
        let c = order.next().expect("one scene clump per clump");
        let keep = !drop_clump[c];
        if !keep {
            removed.bodies += 1;
            removed.spheres += sim.clumps.members_of(c).len();
        }
        keep
    });
    removed
}
