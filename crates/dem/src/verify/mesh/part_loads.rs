//! Loads per named tool part and the torque about the reference point.

use glam::DVec3;

use geometry::TriangleMesh;

use crate::particles::SphereSpec;
use crate::sim::{Scene, Simulation};
use crate::tool::ToolSpec;
use crate::verify::check::Check;

use super::fixtures::{config, equilibrium_overlap, plate_tool, sphere_and_steel, sphere_mass};

/// Loads per tool part and torque about the reference point: a plate made of
/// two named parts (left x < 0, right x > 0, 4 × 8 cells each) with the
/// reference point at (0.01, 0.02, 0.03); one sphere rests at its Hertz
/// equilibrium on each part (radii 10 and 7 mm). Each part must carry the
/// weight of its own sphere, the parts must sum to the tool load, and the
/// torque must be Σ (contact point − reference) × (−m g ẑ) (gravity −z, 200 steps).
pub fn mesh_part_loads() -> Vec<Check> {
    let (e, mu, g) = (0.5, 0.5, 9.81);
    let table = sphere_and_steel(e, mu);
    let pp = *table.pair(0, 1);
    let half = |x0: f64| {
        TriangleMesh::rectangular_plate(
            DVec3::new(x0, -0.05, 0.0),
            DVec3::new(0.05, 0.0, 0.0),
            DVec3::new(0.0, 0.1, 0.0),
            4,
            8,
        )
        .expect("valid half plate")
    };
    let (left, right) = (half(-0.05), half(0.0));
    let mesh = TriangleMesh::merge_parts(&[("left", &left), ("right", &right)])
        .expect("valid two-part plate");
    let reference = DVec3::new(0.01, 0.02, 0.03);
    let spheres: Vec<SphereSpec> = [(-0.0213, 0.0117, 0.010), (0.0171, -0.0282, 0.007)]
        .iter()
        .map(|&(x, y, r)| {
            let w = sphere_mass(2500.0, r) * g;
            let d = equilibrium_overlap(pp.effective_modulus_pa, r, w);
            SphereSpec::at(DVec3::new(x, y, r - d), r, 0)
        })
        .collect();
    let mut sim = Simulation::from_scene(
        config(None, -DVec3::Z * g, 5e-4),
        table,
        Scene {
            spheres: spheres.clone(),
            tools: vec![ToolSpec {
                reference_point_local_m: reference,
                ..plate_tool(mesh, vec![])
            }],
            ..Scene::default()
        },
    )
    .expect("valid part-load scene");
    sim.run(200).expect("stable resting spheres");
    let t = &sim.tools[0];
    let weight = |k: usize| sphere_mass(2500.0, spheres[k].radius_m) * g;
    let mut expected_torque = DVec3::ZERO;
    for k in 0..spheres.len() {
        let x = sim.particles.position_m[sim.index_of(k as u32)];
        expected_torque += (DVec3::new(x.x, x.y, 0.0) - reference).cross(-DVec3::Z * weight(k));
    }
    let sum: DVec3 = t.part_loads.iter().map(|l| l.force_n).sum();
    let sum_torque: DVec3 = t.part_loads.iter().map(|l| l.torque_nm).sum();
    vec![
        Check::rel(
            "mesh_part_loads_left",
            "downward force on part 'left' = weight of the sphere resting on it",
            "N",
            weight(0),
            -t.part_loads[0].force_n.z,
            1e-6,
        ),
        Check::rel(
            "mesh_part_loads_right",
            "downward force on part 'right' = weight of the sphere resting on it",
            "N",
            weight(1),
            -t.part_loads[1].force_n.z,
            1e-6,
        ),
        Check::abs(
            "mesh_part_loads_sum",
            "|Σ part forces − tool force| + |Σ part torques − tool torque| (relative to the tool's)",
            "1",
            0.0,
            (sum - t.load.force_n).length() / t.load.force_n.length()
                + (sum_torque - t.load.torque_nm).length() / t.load.torque_nm.length(),
            1e-12,
        ),
        Check::abs(
            "mesh_part_loads_torque",
            "|tool torque − Σ (contact point − reference) × (−W ẑ)| / |expected|",
            "1",
            0.0,
            (t.load.torque_nm - expected_torque).length() / expected_torque.length(),
            1e-6,
        ),
        Check::abs(
            "mesh_part_loads_contacts",
            "contacts on (left, right) = (1, 1), encoded 10·left + right",
            "1",
            11.0,
            (10 * t.part_loads[0].contacts + t.part_loads[1].contacts) as f64,
            0.0,
        ),
    ]
}
