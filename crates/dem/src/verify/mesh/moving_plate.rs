//! Friction from a translating mesh plate: slip, stick time and rolling speed.

use glam::DVec3;

use geometry::TriangleMesh;

use crate::particles::SphereSpec;
use crate::sim::Simulation;
use crate::tool::{MotionSegment, Pose};
use crate::verify::check::Check;
use crate::wall::Wall;

use super::fixtures::{
    config, equilibrium_overlap, floor_wall, plane_and_mesh, sphere_and_steel, sphere_mass,
    Comparison,
};

/// A sphere at rest on a plate that translates at V = 0.5 m/s along x from
/// t = 0 (μ = 0.3, gravity −z). Slip: friction μ m g on the sphere, so
/// v(t) = μ g t and, from the angular impulse R·μ m g t = (2/5) m R² ω,
/// ω(t) = (5/2) μ g t/R; the contact point moves at v + Rω = (7/2) μ g t and
/// reaches the plate speed at t* = 2V/(7 μ g), when the centre moves at 2V/7
/// and the sphere rolls on the plate without slip (no force afterwards).
pub fn mesh_moving_plate() -> Vec<Check> {
    let (e, mu, r, g, speed) = (0.5, 0.3, 0.01, 9.81, 0.5);
    let table = sphere_and_steel(e, mu);
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let delta = equilibrium_overlap(pp.effective_modulus_pa, r, m * g);
    let s = SphereSpec::at(DVec3::new(0.0, 0.0, r - delta), r, 0);
    let cfg = config(None, -DVec3::Z * g, 0.05 * r);
    let t_stick = 2.0 * speed / (7.0 * mu * g);
    // plate [−0.2, 0.05] × [−0.05, 0.05] moving +x: the sphere stays on it
    let mesh = TriangleMesh::rectangular_plate(
        DVec3::new(-0.2, -0.05, 0.0),
        DVec3::new(0.25, 0.0, 0.0),
        DVec3::new(0.0, 0.1, 0.0),
        50,
        20,
    )
    .expect("valid plate");
    // the same on a plane wall whose surface moves at V (a belt): same forces
    let belt = Wall {
        velocity_m_per_s: DVec3::X * speed,
        ..floor_wall()
    };
    let (mut plane, mut sim) = plane_and_mesh(
        &cfg,
        &table,
        s,
        mesh,
        Pose::at(DVec3::ZERO),
        belt,
        vec![MotionSegment::translate_for(DVec3::X * speed, 1.0)],
    );
    let mut cmp = Comparison::default();
    cmp.sample(&plane, &sim, DVec3::Z);
    let slip = |sim: &Simulation| {
        let p = &sim.particles;
        let vcp = p.velocity_m_per_s[0] + p.angular_velocity_rad_per_s[0].cross(-r * DVec3::Z);
        speed - vcp.x
    };
    let (t1, t2) = (0.2 * t_stick, 0.8 * t_stick);
    let (mut v1, mut v2) = (None, None);
    let mut stick: Option<f64> = None;
    let mut prev = (sim.time_s, slip(&sim));
    let end = 3.0 * t_stick;
    while sim.time_s < end {
        sim.step_once().expect("stable moving plate");
        plane.step_once().expect("stable belt");
        cmp.sample(&plane, &sim, DVec3::Z);
        let now = (sim.time_s, slip(&sim));
        if v1.is_none() && now.0 >= t1 {
            v1 = Some((now.0, sim.particles.velocity_m_per_s[0].x));
        }
        if v2.is_none() && now.0 >= t2 {
            v2 = Some((now.0, sim.particles.velocity_m_per_s[0].x));
        }
        if stick.is_none() && now.1 <= 0.0 {
            stick = Some(prev.0 + (now.0 - prev.0) * prev.1 / (prev.1 - now.1));
        }
        prev = now;
    }
    let ((ta, va), (tb, vb)) = (v1.expect("sample 1"), v2.expect("sample 2"));
    vec![
        Check::rel(
            "mesh_moving_plate_slip_acceleration",
            "sphere acceleration while slipping on the translating plate = mu g",
            "m/s2",
            mu * g,
            (vb - va) / (tb - ta),
            0.01,
        ),
        Check::rel(
            "mesh_moving_plate_stick_time",
            "time until the contact point moves with the plate = 2V/(7 mu g)",
            "s",
            t_stick,
            stick.unwrap_or(f64::NAN),
            0.01,
        ),
        Check::abs(
            "mesh_moving_plate_final_slip",
            "|V − v_contact| / V at 3 t* (rolling on the plate, no slip)",
            "1",
            0.0,
            slip(&sim).abs() / speed,
            1e-3,
        ),
        Check::rel(
            "mesh_moving_plate_final_speed",
            "centre speed at 3 t* = 2V/7 (rolling without slip on the plate)",
            "m/s",
            2.0 / 7.0 * speed,
            sim.particles.velocity_m_per_s[0].x,
            0.01,
        ),
        Check::abs(
            "mesh_moving_plate_normal_force_vs_belt",
            "max_k |F_n,plate − F_n,belt| / max_k F_n,belt (plane wall with surface velocity V)",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ),
        Check::abs(
            "mesh_moving_plate_friction_force_vs_belt",
            "max_k |F_t,plate − F_t,belt| / max_k |F_t,belt|",
            "1",
            0.0,
            cmp.tangential_diff_n / cmp.tangential_peak_n,
            1e-6,
        ),
        Check::abs(
            "mesh_moving_plate_max_contacts",
            "most sphere–tool contacts in one step while the plate moves under the sphere",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ),
    ]
}
