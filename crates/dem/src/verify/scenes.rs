//! Scenes and closed forms that several check files share: the Hertz impact
//! of two bodies and the ploughing bed with its tool schedule. A leaf of
//! `verify`: the check files import it, it imports none of them, so a check
//! that borrows another's scene does not depend on that check's file.

use glam::{DQuat, DVec3};
use rand::RngExt;
use rand::SeedableRng;

use geometry::{ClumpTemplate, TriangleMesh};

use crate::clump::ClumpSpec;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{Scene, SimConfig, Simulation};
use crate::tool::{Axis, MotionSegment, Pose, ToolSpec};
use crate::wall::box_walls;

/// Hertz impact: (δ_max, F_max, t_c) for approach speed v.
pub(crate) fn hertz_impact(e_star: f64, r_star: f64, m_star: f64, v: f64) -> (f64, f64, f64) {
    let d = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let f = 4.0 / 3.0 * e_star * r_star.sqrt() * d.powf(1.5);
    let t = 2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2);
    (d, f, t)
}

/// Seed of the random parts of the ploughing scene (lattice jitter, clump orientations).
const SEED: u64 = 20261213;

/// A bed for the tool checks: a jittered lattice of 5-mm spheres on the floor
/// of an open box (0.24 × 0.10 m), a layer of two- and three-sphere clumps
/// above it, and a box tool (0.02 × 0.08 × 0.06 m) moving with `segments`
/// from its start at x = 0.0155..0.0355 (no particle starts within 2 mm of it). Soil-like
/// particles (E = 1e7 Pa), steel walls and tool, e = 0.5, μ = 0.5.
pub(crate) fn ploughing_scene(
    segments: Vec<MotionSegment>,
    tool_z_m: f64,
    reference_point_local_m: DVec3,
) -> Simulation {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(SEED);
    let r = 0.005;
    let inter = Interaction {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    };
    let table = MaterialTable::new(
        vec![
            Material::new("soil_like", 2500.0, 1e7, 0.3),
            Material::new("steel", 7850.0, 2e11, 0.3),
        ],
        inter,
    );
    let (lo, hi) = (DVec3::ZERO, DVec3::new(0.24, 0.10, 0.20));
    // front face 7.5 mm before the centres of the lattice column at x = 43 mm:
    // that column is kept and touched within a few mm of travel
    let tool_lo = DVec3::new(0.0155, 0.01, tool_z_m);
    let tool_size = DVec3::new(0.02, 0.08, 0.06);
    let clear = |x: DVec3, reach: f64| {
        let d = (tool_lo - x)
            .max(x - (tool_lo + tool_size))
            .max(DVec3::ZERO);
        d.length() > reach + 0.002
    };
    let mut spheres = Vec::new();
    for k in 0..3 {
        for j in 0..7 {
            for i in 0..19 {
                let jitter = DVec3::new(
                    rng.random_range(-0.5e-3..0.5e-3),
                    rng.random_range(-0.5e-3..0.5e-3),
                    rng.random_range(0.0..0.4e-3),
                );
                let x = DVec3::new(
                    0.007 + 0.012 * i as f64,
                    0.008 + 0.012 * j as f64,
                    0.0055 + 0.012 * k as f64,
                ) + jitter;
                if clear(x, r) {
                    spheres.push(SphereSpec::at(x, r, 0));
                }
            }
        }
    }
    let templates = vec![
        ClumpTemplate::new(&[
            (DVec3::new(-3.5e-3, 0.0, 0.0), r),
            (DVec3::new(3.5e-3, 0.0, 0.0), r),
        ])
        .expect("valid two-sphere template"),
        ClumpTemplate::new(&[
            (DVec3::ZERO, r),
            (DVec3::new(5e-3, 0.0, 0.0), 0.8 * r),
            (DVec3::new(0.0, 4e-3, 2e-3), 0.7 * r),
        ])
        .expect("valid three-sphere template"),
    ];
    let mut clumps = Vec::new();
    for j in 0..3 {
        for i in 0..9 {
            let x = DVec3::new(0.012 + 0.025 * i as f64, 0.02 + 0.03 * j as f64, 0.047);
            let t = (i + j) % 2;
            if !clear(x, templates[t].bounding_radius_m) {
                continue;
            }
            let q = DQuat::from_euler(
                glam::EulerRot::ZYX,
                rng.random_range(0.0..std::f64::consts::TAU),
                rng.random_range(-1.5..1.5),
                rng.random_range(0.0..std::f64::consts::TAU),
            );
            clumps.push(ClumpSpec {
                velocity_m_per_s: DVec3::new(0.0, 0.0, -0.5),
                ..ClumpSpec::at(t, x, q, 0)
            });
        }
    }
    let tool = ToolSpec {
        name: "blade".into(),
        mesh: TriangleMesh::axis_aligned_box(DVec3::ZERO, tool_size).expect("valid box"),
        material: 1,
        pose: Pose::at(tool_lo),
        reference_point_local_m,
        segments,
    };
    let cfg = SimConfig {
        skin_m: 0.2 * r,
        ..SimConfig::default()
    };
    Simulation::from_scene(
        cfg,
        table,
        Scene {
            spheres,
            clump_templates: templates,
            clumps,
            walls: box_walls(lo, hi, 1, true),
            tools: vec![tool],
        },
    )
    .expect("valid ploughing scene")
}

/// Descend 3 mm at 0.3 m/s (from z = 7 mm), then advance at 0.5 m/s until x = 0.15 m (the
/// schedule of the determinism checks, see `verify::clump`).
pub(crate) fn descend_then_advance() -> Vec<MotionSegment> {
    vec![
        MotionSegment::translate_until(DVec3::new(0.0, 0.0, -0.3), Axis::Z, 0.004),
        MotionSegment::translate_until(DVec3::new(0.5, 0.0, 0.0), Axis::X, 0.15),
    ]
}
