//! The mesh against the analytic plane: a bounce at a face, an edge and two
//! vertices, and a sphere rolling or sliding across shared edges and vertices.

use glam::{DQuat, DVec3};

use geometry::{Feature, MeshContactScratch};

use crate::particles::SphereSpec;
use crate::sim::Simulation;
use crate::tool::Pose;
use crate::verify::check::Check;
use crate::wall::Wall;

use super::fixtures::{
    config, equilibrium_overlap, floor_wall, plane_and_mesh, plate, sphere_and_steel, sphere_mass,
    Comparison,
};

/// A sphere bouncing (zero gravity, normal impact at 1 m/s, e = 0.5) on a
/// static plate of 4 × 4 cells at a face interior, an edge and two vertices
/// (valence 4 and 8), against the plane.
pub fn mesh_plane_bounce() -> Vec<Check> {
    let (e, r, v) = (0.5, 0.01, 1.0);
    let table = sphere_and_steel(e, 0.3);
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let (_, _, tc) = crate::verify::scenes::hertz_impact(pp.effective_modulus_pa, r, m, v);
    let dt = tc / 1000.0;
    // first touch inside a step, not at a step boundary: with gap = 3 v dt the
    // overlap after three steps is ±1e-18 m by rounding, and the Hertz dashpot
    // (∝ δ^{1/4} δ̇) turns that into a force of 2e-4 of the peak in one run and
    // none in the other (seen with the tilted pose)
    let gap = 3.37 * v * dt;
    let steps = ((gap / v + 1.5 * tc) / dt).ceil() as u64;
    let cfg = config(Some(dt), DVec3::ZERO, 0.1 * r);
    // plate [−0.05, 0.05]², cell 25 mm: vertex (0, 0) and (0.025, 0); the last
    // case places the plate by a rotated and translated pose (plane normal q·z)
    let tilted = Pose {
        position_m: DVec3::new(0.01, -0.02, 0.03),
        orientation: DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.5),
    };
    let mut rows = Vec::new();
    for (label, x, y, pose) in [
        ("face", 0.0123, 0.0071, Pose::at(DVec3::ZERO)),
        ("edge", 0.0125, 0.0, Pose::at(DVec3::ZERO)),
        ("vertex_a", 0.0, 0.0, Pose::at(DVec3::ZERO)),
        ("vertex_b", 0.025, 0.0, Pose::at(DVec3::ZERO)),
        ("tilted_pose_face", 0.0123, 0.0071, tilted),
        ("tilted_pose_vertex", 0.025, 0.0, tilted),
    ] {
        let normal = pose.orientation * DVec3::Z;
        let s = SphereSpec {
            velocity_m_per_s: -normal * v,
            ..SphereSpec::at(pose.to_world(DVec3::new(x, y, r + gap)), r, 0)
        };
        let wall = Wall::plane("floor", pose.position_m, normal, 1);
        let (mut plane, mut mesh) =
            plane_and_mesh(&cfg, &table, s, plate(0.05, 4), pose, wall, vec![]);
        let mut cmp = Comparison::default();
        cmp.sample(&plane, &mesh, normal);
        for _ in 0..steps {
            plane.step_once().expect("stable plane bounce");
            mesh.step_once().expect("stable mesh bounce");
            cmp.sample(&plane, &mesh, normal);
        }
        let e_plane = plane.particles.velocity_m_per_s[0].dot(normal) / v;
        let e_mesh = mesh.particles.velocity_m_per_s[0].dot(normal) / v;
        let n = format!("mesh_plane_bounce_{label}");
        rows.push(Check::abs(
            &format!("{n}_force_history"),
            "max_k |F_n,mesh − F_n,plane| / max_k F_n,plane over the bounce (4×4-cell plate)",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ));
        rows.push(Check::rel(
            &format!("{n}_restitution_vs_plane"),
            "rebound ratio on the mesh / rebound ratio on the plane",
            "1",
            e_plane,
            e_mesh,
            1e-6,
        ));
        rows.push(Check::abs(
            &format!("{n}_restitution"),
            "rebound restitution on the mesh (input e = 0.5)",
            "1",
            e,
            e_mesh,
            1e-3,
        ));
        rows.push(Check::abs(
            &format!("{n}_max_contacts"),
            "most sphere–tool contacts in one step (1: no double count)",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ));
    }
    rows
}

/// Where along the run the mesh contact sat: distinct owning triangles, and
/// samples whose closest point is on an edge or on a vertex.
#[derive(Default)]
struct FeatureTally {
    triangles: Vec<u32>,
    edge_samples: usize,
    vertex_samples: usize,
}

impl FeatureTally {
    fn sample(&mut self, mesh: &Simulation, scratch: &mut MeshContactScratch) {
        let t = &mesh.tools[0];
        let x = t.pose.to_local(mesh.particles.position_m[0]);
        let mut found = Vec::new();
        t.collider()
            .sphere_contacts(x, mesh.particles.radius_m[0], 0.0, scratch, &mut found);
        for c in &found {
            if !self.triangles.contains(&c.triangle) {
                self.triangles.push(c.triangle);
            }
            match c.feature {
                Feature::Face => {}
                Feature::Edge(_) => self.edge_samples += 1,
                Feature::Vertex(_) => self.vertex_samples += 1,
            }
        }
    }
}

/// A sphere in contact throughout on a plate of 40 × 40 cells (2.5 mm, the
/// sphere radius is 10 mm), against the plane: rolling from rest under a
/// gravity tilted 20° along the path (the static tangential spring then
/// carries 2/7 m g sin θ across every edge and vertex), on a path through
/// vertices at slope 1/2 and along the shared diagonals; and sliding into
/// rolling (horizontal plate, v₀ = 0.3 m/s, no spin).
pub fn mesh_shared_edges() -> Vec<Check> {
    let (e, mu, r, g) = (0.5, 0.5, 0.01, 9.81);
    let table = sphere_and_steel(e, mu);
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let h = 0.1 / 40.0;
    let theta = 20.0f64.to_radians();
    let mut rows = Vec::new();
    let cases: [(&str, DVec3, DVec3, bool); 3] = [
        (
            "rolling_oblique",
            DVec3::new(-16.0 * h, -18.0 * h, 0.0),
            DVec3::new(2.0, 1.0, 0.0).normalize(),
            true,
        ),
        (
            "rolling_diagonal",
            DVec3::new(-16.0 * h, -16.0 * h, 0.0),
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            true,
        ),
        (
            "sliding_oblique",
            DVec3::new(-16.0 * h, -18.0 * h, 0.0),
            DVec3::new(2.0, 1.0, 0.0).normalize(),
            false,
        ),
    ];
    for (label, start, dir, tilted) in cases {
        let (gravity, normal_load, v0) = if tilted {
            (
                (dir * theta.sin() - DVec3::Z * theta.cos()) * g,
                m * g * theta.cos(),
                DVec3::ZERO,
            )
        } else {
            (-DVec3::Z * g, m * g, dir * 0.3)
        };
        let delta = equilibrium_overlap(pp.effective_modulus_pa, r, normal_load);
        let s = SphereSpec {
            velocity_m_per_s: v0,
            ..SphereSpec::at(start + DVec3::Z * (r - delta), r, 0)
        };
        let cfg = config(None, gravity, 0.05 * r);
        let (mut plane, mut mesh) = plane_and_mesh(
            &cfg,
            &table,
            s,
            plate(0.05, 40),
            Pose::at(DVec3::ZERO),
            floor_wall(),
            vec![],
        );
        let dt = plane.dt_s;
        let duration = if tilted { 0.12 } else { 0.08 };
        let steps = (duration / dt).ceil() as u64;
        let mut cmp = Comparison::default();
        let mut tally = FeatureTally::default();
        let mut scratch = MeshContactScratch::default();
        cmp.sample(&plane, &mesh, DVec3::Z);
        tally.sample(&mesh, &mut scratch);
        // rolling acceleration along the path over the second half (stick reached)
        let mut mid: Option<(f64, f64)> = None;
        for k in 0..steps {
            plane.step_once().expect("stable plane roll");
            mesh.step_once().expect("stable mesh roll");
            cmp.sample(&plane, &mesh, DVec3::Z);
            tally.sample(&mesh, &mut scratch);
            if k == steps / 2 {
                mid = Some((mesh.time_s, mesh.particles.velocity_m_per_s[0].dot(dir)));
            }
        }
        let n = format!("mesh_shared_edges_{label}");
        let total = steps as f64 + 1.0;
        rows.push(Check::abs(
            &format!("{n}_max_contacts"),
            "most sphere–tool contacts in one step (1: shared edges/vertices never double-counted)",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ));
        rows.push(Check::abs(
            &format!("{n}_steps_in_contact"),
            "fraction of steps with a sphere–tool contact (the sphere never loses the mesh)",
            "1",
            1.0,
            cmp.steps_in_contact as f64 / total,
            0.0,
        ));
        rows.push(Check::abs(
            &format!("{n}_normal_force"),
            "max_k |F_n,mesh − F_n,plane| / max_k F_n,plane (no force jump at edges/vertices)",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ));
        rows.push(Check::abs(
            &format!("{n}_friction_force"),
            "max_k |F_t,mesh − F_t,plane| / max_k |F_t,plane| (tangential history survives the crossings)",
            "1",
            0.0,
            cmp.tangential_diff_n / cmp.tangential_peak_n,
            1e-6,
        ));
        // the path really crossed shared features: several triangles, edge and vertex samples
        rows.push(Check::abs(
            &format!("{n}_crossings_present"),
            &format!(
                "1 if the contact crossed into ≥ 6 triangles and sat on a shared edge or vertex at some step (here {} triangles, {} edge and {} vertex samples)",
                tally.triangles.len(),
                tally.edge_samples,
                tally.vertex_samples
            ),
            "1",
            1.0,
            (tally.triangles.len() >= 6 && tally.edge_samples + tally.vertex_samples > 0) as u8
                as f64,
            0.0,
        ));
        if tilted {
            let (t1, v1) = mid.expect("mid-run sample");
            let a = (mesh.particles.velocity_m_per_s[0].dot(dir) - v1) / (mesh.time_s - t1);
            rows.push(Check::rel(
                &format!("{n}_rolling_acceleration"),
                "acceleration along the path on the mesh, second half = 5/7 g sin θ (rolling, tan θ < 3.5 μ)",
                "m/s2",
                5.0 / 7.0 * g * theta.sin(),
                a,
                0.01,
            ));
        } else {
            let v = mesh.particles.velocity_m_per_s[0].dot(dir);
            rows.push(Check::rel(
                &format!("{n}_rolling_speed"),
                "speed after sliding into rolling on the mesh = 5/7 v0",
                "m/s",
                5.0 / 7.0 * 0.3,
                v,
                0.01,
            ));
        }
    }
    rows
}
