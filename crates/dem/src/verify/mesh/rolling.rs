//! EDEM's constant rolling torque through a mesh, against the plane.

use glam::DVec3;

use crate::material::Interaction;
use crate::particles::SphereSpec;
use crate::tool::Pose;
use crate::verify::check::Check;

use super::fixtures::{
    config, equilibrium_overlap, floor_wall, plane_and_mesh, plate, sphere_and_steel, sphere_mass,
    Comparison,
};

/// EDEM's constant rolling torque through a mesh: a sphere rolling without
/// slip (v0 = 0.3 m/s, ω = ẑ × v0/R) on the 40 × 40-cell plate and on the
/// plane (μ_r = 0.05). The torque μ_r F_n (R − δ) against ω gives
/// I dω/dt = −R f − M and m dv/dt = f with v = Rω, so the centre decelerates
/// at μ_r g (1 − δ/R)/1.4; velocity and spin must follow the plane run.
pub fn mesh_rolling_friction() -> Vec<Check> {
    let (e, mu, mu_r, r, g, v0) = (0.5, 0.5, 0.05, 0.01, 9.81, 0.3);
    let mut table = sphere_and_steel(e, mu);
    table.set_interaction(
        0,
        1,
        Interaction {
            restitution: e,
            friction: mu,
            rolling_friction: mu_r,
            surface_energy_j_per_m2: 0.0,
        },
    );
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let delta = equilibrium_overlap(pp.effective_modulus_pa, r, m * g);
    let h = 0.1 / 40.0;
    let dir = DVec3::new(2.0, 1.0, 0.0).normalize();
    let v = dir * v0;
    let s = SphereSpec {
        velocity_m_per_s: v,
        angular_velocity_rad_per_s: DVec3::Z.cross(v) / r,
        ..SphereSpec::at(DVec3::new(-16.0 * h, -18.0 * h, r - delta), r, 0)
    };
    let cfg = config(None, -DVec3::Z * g, 0.05 * r);
    let (mut plane, mut mesh) = plane_and_mesh(
        &cfg,
        &table,
        s,
        plate(0.05, 40),
        Pose::at(DVec3::ZERO),
        floor_wall(),
        vec![],
    );
    let steps = (0.1 / plane.dt_s).ceil() as u64;
    let mut cmp = Comparison::default();
    let (mut dv, mut dw) = (0.0f64, 0.0f64);
    let mut first: Option<(f64, f64)> = None;
    for k in 0..steps {
        plane.step_once().expect("stable plane rolling");
        mesh.step_once().expect("stable mesh rolling");
        cmp.sample(&plane, &mesh, DVec3::Z);
        let (a, b) = (&plane.particles, &mesh.particles);
        dv = dv.max((a.velocity_m_per_s[0] - b.velocity_m_per_s[0]).length() / v0);
        dw = dw.max(
            (a.angular_velocity_rad_per_s[0] - b.angular_velocity_rad_per_s[0]).length() * r / v0,
        );
        if k == steps / 5 {
            first = Some((mesh.time_s, b.velocity_m_per_s[0].dot(dir)));
        }
    }
    let (t1, v1) = first.expect("early sample");
    let decel = (v1 - mesh.particles.velocity_m_per_s[0].dot(dir)) / (mesh.time_s - t1);
    vec![
        Check::rel(
            "mesh_rolling_friction_deceleration",
            "rolling deceleration on the mesh (EDEM constant torque) = mu_r g (1 − δ/R)/1.4",
            "m/s2",
            mu_r * g * (1.0 - delta / r) / 1.4,
            decel,
            0.01,
        ),
        Check::abs(
            "mesh_rolling_friction_velocity_vs_plane",
            "max_k |v_mesh − v_plane| / v0 over 0.1 s",
            "1",
            0.0,
            dv,
            1e-6,
        ),
        Check::abs(
            "mesh_rolling_friction_spin_vs_plane",
            "max_k |ω_mesh − ω_plane| R / v0 over 0.1 s",
            "1",
            0.0,
            dw,
            1e-6,
        ),
        Check::abs(
            "mesh_rolling_friction_normal_force",
            "max_k |F_n,mesh − F_n,plane| / max_k F_n,plane",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ),
        Check::abs(
            "mesh_rolling_friction_max_contacts",
            "most sphere–tool contacts in one step",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ),
    ]
}
