//! The momentum balance checked on the ploughing bed of spheres and clumps
//! with a moving tool (the bed itself is built in `verify::scenes`).

use glam::DVec3;

use crate::sim::Simulation;
use crate::tool::{Axis, MotionSegment};
use crate::verify::check::Check;
use crate::verify::scenes::ploughing_scene;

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
