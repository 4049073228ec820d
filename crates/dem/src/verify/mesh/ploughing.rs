//! The ploughing bed of spheres and clumps with a moving tool, and the
//! momentum balance checked on it.

use glam::{DQuat, DVec3};
use rand::RngExt;
use rand::SeedableRng;

use geometry::{ClumpTemplate, TriangleMesh};

use crate::clump::ClumpSpec;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{Scene, SimConfig, Simulation};
use crate::tool::{Axis, MotionSegment, Pose, ToolSpec};
use crate::verify::Check;
use crate::wall::box_walls;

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

/// Momentum balance with a tool ploughing a bed of spheres and clumps:
/// velocity Verlet gives p_{n+1} = p_n + dt/2 (F_n + F_{n+1}) exactly (up to
/// rounding) for the external force F = M g + Σ walls − Σ tools, so over any
/// interval Δp = trapezoidal impulse. Error scale: |J_gravity| + |J_walls| + |J_tools|.
/// Two motions: ploughing (translation at 0.5 m/s) and turning in place about
/// the tool's centre at 3 rad/s about z (rows `momentum_tools_rotating_*`; it
/// sweeps 0.3 rad, as far as it can without running into the x_min wall, and
/// touches no clump).
pub fn momentum_tools() -> Vec<Check> {
    let centre = DVec3::new(0.01, 0.04, 0.03);
    let mut rows = momentum_rows(
        "momentum_tools",
        ploughing_scene(
            vec![MotionSegment::translate_until(DVec3::X * 0.5, Axis::X, 0.2)],
            0.004,
            DVec3::ZERO,
        ),
        true,
    );
    rows.extend(momentum_rows(
        "momentum_tools_rotating",
        ploughing_scene(
            vec![MotionSegment {
                linear_velocity_m_per_s: DVec3::ZERO,
                angular_velocity_rad_per_s: DVec3::Z * 3.0,
                end: crate::tool::SegmentEnd::Duration { seconds: 1.0 },
            }],
            0.004,
            centre,
        ),
        false,
    ));
    rows
}

/// Balance rows of one run of 1200 steps (0.1 s) of a ploughing scene.
fn momentum_rows(prefix: &str, mut sim: Simulation, need_clump: bool) -> Vec<Check> {
    let dt = sim.dt_s;
    let steps = 1200usize;
    let mut p = vec![sim.momentum_kg_m_per_s()];
    let mut parts = vec![(
        sim.total_mass_kg() * sim.config.gravity_m_per_s2,
        -sim.wall_force_n.iter().copied().sum::<DVec3>(),
        -sim.tools[0].load.force_n,
    )];
    let mut tool_contact_steps = 0usize;
    let mut clump_tool_contact = false;
    for _ in 0..steps {
        sim.step_once().expect("stable ploughing");
        p.push(sim.momentum_kg_m_per_s());
        parts.push((
            sim.total_mass_kg() * sim.config.gravity_m_per_s2,
            -sim.wall_force_n.iter().copied().sum::<DVec3>(),
            -sim.tools[0].load.force_n,
        ));
        tool_contact_steps += (sim.tools[0].load.contacts > 0) as usize;
        // a clump member touching the tool: its candidate entry is a member sphere in contact
        if !clump_tool_contact {
            let tool = &sim.tools[0];
            clump_tool_contact = tool.history.iter().any(|h| {
                let k = sim.index_of(h.particle_id);
                sim.particles.clump[k] != crate::clump::NO_CLUMP
            });
        }
    }
    let mut rows = Vec::new();
    for (label, a, b) in [("whole", 0usize, steps), ("window", 300, 900)] {
        let (mut jg, mut jw, mut jt) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
        for n in a..b {
            jg += 0.5 * dt * (parts[n].0 + parts[n + 1].0);
            jw += 0.5 * dt * (parts[n].1 + parts[n + 1].1);
            jt += 0.5 * dt * (parts[n].2 + parts[n + 1].2);
        }
        let dp = p[b] - p[a];
        let scale = jg.length() + jw.length() + jt.length();
        rows.push(Check::abs(
            &format!("{prefix}_{label}"),
            &format!(
                "|Δp − (J_gravity + J_walls − J_tools)| / (|J_g|+|J_w|+|J_t|), steps {a}..{b}"
            ),
            "1",
            0.0,
            (dp - (jg + jw + jt)).length() / scale,
            1e-9,
        ));
        if label == "window" {
            rows.push(Check::abs(
                &format!("{prefix}_tool_impulse_significant"),
                &format!(
                    "1 if |J_tools| > 1e-6 of the error scale in the window, 1000 × the tolerance, so a lost tool impulse fails the balance (here {:.2e})",
                    jt.length() / scale
                ),
                "1",
                1.0,
                (jt.length() > 1e-6 * scale) as u8 as f64,
                0.0,
            ));
        }
    }
    rows.push(Check::abs(
        &format!("{prefix}_contacts_present"),
        &format!(
            "1 if the tool touched particles in ≥ 10 % of the steps (here {tool_contact_steps} of {steps}){} (here {clump_tool_contact})",
            if need_clump { " and a clump member among them" } else { "; clump members touched" }
        ),
        "1",
        1.0,
        (tool_contact_steps * 10 >= steps && (clump_tool_contact || !need_clump)) as u8 as f64,
        0.0,
    ));
    rows
}

/// Descend 3 mm at 0.3 m/s (from z = 7 mm), then advance at 0.5 m/s until x = 0.15 m (the
/// schedule of the determinism checks, see `verify::clump`).
pub(crate) fn descend_then_advance() -> Vec<MotionSegment> {
    vec![
        MotionSegment::translate_until(DVec3::new(0.0, 0.0, -0.3), Axis::Z, 0.004),
        MotionSegment::translate_until(DVec3::new(0.5, 0.0, 0.0), Axis::X, 0.15),
    ]
}
