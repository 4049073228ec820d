//! Binary impacts: Chung & Ooi (2011) tests 1–8 and the restitution sweeps,
//! each a two-body run through the full engine (neighbour list, contact
//! kernel, gather, integrator) compared with Hertz theory or rigid-body
//! impulse formulas.

use glam::DVec3;

use super::check::Check;
use super::scenes::hertz_impact;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{SimConfig, Simulation};
use crate::wall::Wall;

pub(crate) fn interaction(e: f64, mu: f64) -> Interaction {
    Interaction {
        restitution: e,
        friction: mu,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    }
}

/// A gravity-free simulation with the given time step.
pub(crate) fn zero_g(
    materials: MaterialTable,
    spheres: &[SphereSpec],
    walls: Vec<Wall>,
    dt: f64,
    skin: f64,
) -> Simulation {
    let cfg = SimConfig {
        dt_s: Some(dt),
        gravity_m_per_s2: DVec3::ZERO,
        skin_m: skin,
        max_speed_m_per_s: 1e3,
        ..SimConfig::default()
    };
    Simulation::new(cfg, materials, spheres, walls).expect("verification set-up is valid")
}

fn sphere_mass(rho: f64, r: f64) -> f64 {
    rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// What a run through one impact recorded.
struct Impact {
    max_overlap_m: f64,
    max_force_n: f64,
    duration_s: f64,
}

/// Step until the contact has begun and ended; overlap and force are sampled each step,
/// start and end times interpolated where the overlap crosses zero.
/// The three Hertz rows of Chung & Ooi tests 1–2 (peak force, maximum overlap, duration;
/// 1 % each) for one impact against its closed form `(overlap, force, duration)`.
fn push_hertz_rows(rows: &mut Vec<Check>, n: &str, hertz: (f64, f64, f64), rec: &Impact) {
    let (d, f, t) = hertz;
    rows.push(Check::rel(
        &format!("{n}_max_force"),
        "peak normal force",
        "N",
        f,
        rec.max_force_n,
        0.01,
    ));
    rows.push(Check::rel(
        &format!("{n}_max_overlap"),
        "maximum overlap",
        "m",
        d,
        rec.max_overlap_m,
        0.01,
    ));
    rows.push(Check::rel(
        &format!("{n}_duration"),
        "contact duration",
        "s",
        t,
        rec.duration_s,
        0.01,
    ));
}

fn run_impact(
    sim: &mut Simulation,
    overlap: impl Fn(&Simulation) -> f64,
    force: impl Fn(&Simulation) -> f64,
) -> Impact {
    let mut prev = overlap(sim);
    let mut t_start = None;
    let mut out = Impact {
        max_overlap_m: 0.0,
        max_force_n: 0.0,
        duration_s: f64::NAN,
    };
    for _ in 0..10_000_000 {
        let t_prev = sim.time_s;
        sim.step_once().expect("stable impact");
        let d = overlap(sim);
        if prev <= 0.0 && d > 0.0 && t_start.is_none() {
            t_start = Some(t_prev + (sim.time_s - t_prev) * (-prev) / (d - prev));
        }
        if t_start.is_some() {
            out.max_overlap_m = out.max_overlap_m.max(d);
            out.max_force_n = out.max_force_n.max(force(sim));
            if d <= 0.0 {
                let t_end = t_prev + (sim.time_s - t_prev) * prev / (prev - d);
                out.duration_s = t_end - t_start.unwrap_or(f64::NAN);
                // a few more steps: nothing acts any more
                for _ in 0..5 {
                    sim.step_once().expect("stable");
                }
                return out;
            }
        }
        prev = d;
    }
    out
}

fn pair_overlap(sim: &Simulation) -> f64 {
    let p = &sim.particles;
    let (a, b) = (sim.index_of(0), sim.index_of(1));
    p.radius_m[a] + p.radius_m[b] - (p.position_m[a] - p.position_m[b]).length()
}

fn wall_overlap(sim: &Simulation) -> f64 {
    let i = sim.index_of(0);
    sim.particles.radius_m[i] - sim.walls[0].distance_m(sim.particles.position_m[i])
}

fn floor() -> Wall {
    Wall::plane("floor", DVec3::ZERO, DVec3::Z, 1)
}

/// Sphere (id 0) of material 0 hitting a rigid floor (material 1).
fn sphere_on_rigid_floor(
    mat: Material,
    inter: Interaction,
    r: f64,
    velocity: DVec3,
    omega: DVec3,
    steps_per_contact: f64,
) -> (Simulation, f64) {
    let e_star = mat.young_modulus_pa / (1.0 - mat.poisson_ratio * mat.poisson_ratio);
    let m = sphere_mass(mat.density_kg_per_m3, r);
    let (_, _, tc) = hertz_impact(e_star, r, m, -velocity.z);
    let dt = tc / steps_per_contact;
    let mut table = MaterialTable::new(
        vec![mat.clone(), Material::rigid("rigid", mat.poisson_ratio)],
        inter,
    );
    table.set_interaction(0, 1, inter);
    let gap = 3.0 * (-velocity.z) * dt;
    let s = SphereSpec {
        position_m: DVec3::new(0.0, 0.0, r + gap),
        velocity_m_per_s: velocity,
        angular_velocity_rad_per_s: omega,
        radius_m: r,
        material: 0,
    };
    (zero_g(table, &[s], vec![floor()], dt, 0.1 * r), tc)
}

/// Two spheres approaching along x, sphere 0 at −x moving +x.
#[allow(clippy::too_many_arguments)]
fn two_spheres(
    mats: Vec<Material>,
    inter: Interaction,
    r: [f64; 2],
    mat_of: [usize; 2],
    v: [DVec3; 2],
    w: [DVec3; 2],
    axis: DVec3,
    steps_per_contact: f64,
) -> (Simulation, f64) {
    let inv_e = |m: &Material| (1.0 - m.poisson_ratio * m.poisson_ratio) / m.young_modulus_pa;
    let e_star = 1.0 / (inv_e(&mats[mat_of[0]]) + inv_e(&mats[mat_of[1]]));
    let m0 = sphere_mass(mats[mat_of[0]].density_kg_per_m3, r[0]);
    let m1 = sphere_mass(mats[mat_of[1]].density_kg_per_m3, r[1]);
    let vn = (v[0] - v[1]).dot(axis);
    let (_, _, tc) = hertz_impact(e_star, r[0] * r[1] / (r[0] + r[1]), m0 * m1 / (m0 + m1), vn);
    let dt = tc / steps_per_contact;
    let gap = 3.0 * vn * dt;
    let table = MaterialTable::new(mats, inter);
    let spheres = [
        SphereSpec {
            position_m: -axis * (r[0] + 0.5 * gap),
            velocity_m_per_s: v[0],
            angular_velocity_rad_per_s: w[0],
            radius_m: r[0],
            material: mat_of[0],
        },
        SphereSpec {
            position_m: axis * (r[1] + 0.5 * gap),
            velocity_m_per_s: v[1],
            angular_velocity_rad_per_s: w[1],
            radius_m: r[1],
            material: mat_of[1],
        },
    ];
    (
        zero_g(table, &spheres, vec![], dt, 0.1 * r[0].min(r[1])),
        tc,
    )
}

pub fn chung_ooi_1() -> Vec<Check> {
    let mut rows = Vec::new();
    for (name, e, nu, rho) in [
        ("glass", 48e9, 0.20, 2800.0),
        ("limestone", 20e9, 0.25, 2500.0),
    ] {
        let r = 0.010;
        let mat = Material::new(name, rho, e, nu);
        let (mut sim, _) = two_spheres(
            vec![mat.clone()],
            interaction(1.0, 0.0),
            [r, r],
            [0, 0],
            [DVec3::X * 10.0, -DVec3::X * 10.0],
            [DVec3::ZERO; 2],
            DVec3::X,
            2000.0,
        );
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let m = sphere_mass(rho, r);
        let (d, f, t) = hertz_impact(e_star, r / 2.0, m / 2.0, 20.0);
        let rec = run_impact(&mut sim, pair_overlap, |s| {
            s.particles.force_n[s.index_of(0)].length()
        });
        let n = format!("chung_ooi_1_{name}");
        push_hertz_rows(&mut rows, &n, (d, f, t), &rec);
        let i = sim.index_of(0);
        rows.push(Check::rel(
            &format!("{n}_rebound_speed"),
            "rebound speed of each sphere (e = 1)",
            "m/s",
            10.0,
            -sim.particles.velocity_m_per_s[i].x,
            1e-3,
        ));
    }
    rows
}

pub fn chung_ooi_2() -> Vec<Check> {
    let mut rows = Vec::new();
    for (name, e, nu, rho) in [
        ("al_alloy", 70e9, 0.33, 2700.0),
        ("mg_alloy", 40e9, 0.35, 1800.0),
    ] {
        let r = 0.10;
        let mat = Material::new(name, rho, e, nu);
        let (mut sim, _) = sphere_on_rigid_floor(
            mat,
            interaction(1.0, 0.0),
            r,
            -DVec3::Z * 0.2,
            DVec3::ZERO,
            2000.0,
        );
        let (d, f, t) = hertz_impact(e / (1.0 - nu * nu), r, sphere_mass(rho, r), 0.2);
        let rec = run_impact(&mut sim, wall_overlap, |s| s.wall_force_n[0].length());
        let n = format!("chung_ooi_2_{name}");
        push_hertz_rows(&mut rows, &n, (d, f, t), &rec);
    }
    rows
}

/// Rebound restitution of a sphere on a floor (wall material given).
fn wall_restitution(mat: Material, wall: Material, e: f64, r: f64, v: f64) -> f64 {
    let mut table = MaterialTable::new(vec![mat, wall], interaction(e, 0.0));
    table.set_interaction(0, 1, interaction(e, 0.0));
    let pp = table.pair(0, 1);
    let m = sphere_mass(table.materials[0].density_kg_per_m3, r);
    let (_, _, tc) = hertz_impact(pp.effective_modulus_pa, r, m, v);
    let dt = tc / 1000.0;
    let s = SphereSpec {
        position_m: DVec3::new(0.0, 0.0, r + 3.0 * v * dt),
        velocity_m_per_s: -DVec3::Z * v,
        angular_velocity_rad_per_s: DVec3::ZERO,
        radius_m: r,
        material: 0,
    };
    let mut sim = zero_g(table, &[s], vec![floor()], dt, 0.1 * r);
    run_impact(&mut sim, wall_overlap, |_| 0.0);
    sim.particles.velocity_m_per_s[0].z / v
}

pub fn chung_ooi_3() -> Vec<Check> {
    let mut rows = Vec::new();
    for (name, e_mod, nu, rho) in [
        ("al_oxide", 380e9, 0.23, 4000.0),
        ("cast_iron", 100e9, 0.25, 7000.0),
    ] {
        for e in [0.2, 0.4, 0.6, 0.8, 1.0] {
            let m = Material::new(name, rho, e_mod, nu);
            let out = wall_restitution(m, Material::rigid("rigid", nu), e, 2.5e-3, 3.9);
            rows.push(Check::abs(
                &format!("chung_ooi_3_{name}_e{e:.1}"),
                "rebound restitution on a rigid plane (contact ends at zero overlap)",
                "1",
                e,
                out,
                1e-3,
            ));
        }
    }
    rows
}

pub fn chung_ooi_4() -> Vec<Check> {
    let mut rows = Vec::new();
    let (mu, e, v, r) = (0.092, 0.98, 3.9, 2.5e-3);
    for (name, e_mod, nu, rho) in [
        ("al_oxide", 380e9, 0.23, 4000.0),
        ("al_alloy", 70e9, 0.33, 2700.0),
    ] {
        for theta_deg in [45.0f64, 60.0, 80.0] {
            let th = theta_deg.to_radians();
            let vel = DVec3::new(v * th.sin(), 0.0, -v * th.cos());
            let (mut sim, _) = sphere_on_rigid_floor(
                Material::new(name, rho, e_mod, nu),
                interaction(e, mu),
                r,
                vel,
                DVec3::ZERO,
                1000.0,
            );
            run_impact(&mut sim, wall_overlap, |_| 0.0);
            let vt = sim.particles.velocity_m_per_s[0].x;
            let w = sim.particles.angular_velocity_rad_per_s[0].y;
            let n = format!("chung_ooi_4_{name}_{theta_deg:.0}deg");
            rows.push(Check::rel(
                &format!("{n}_tangential_restitution"),
                "e_t = v_t'/v_t (sliding)",
                "1",
                1.0 - mu * (1.0 + e) / th.tan(),
                vt / vel.x,
                0.01,
            ));
            rows.push(Check::rel(
                &format!("{n}_spin"),
                "rebound spin 2.5 mu (1+e) v cos(theta)/R",
                "rad/s",
                2.5 * mu * (1.0 + e) * v * th.cos() / r,
                w,
                0.01,
            ));
        }
    }
    rows
}

/// Tangential slip velocity of sphere 0 at its contact with the floor (x component).
fn floor_slip(sim: &Simulation) -> f64 {
    let p = &sim.particles;
    (p.velocity_m_per_s[0] + p.angular_velocity_rad_per_s[0].cross(-p.radius_m[0] * DVec3::Z)).x
}

pub fn chung_ooi_5() -> Vec<Check> {
    let mut rows = Vec::new();
    let (mu, vcn, r) = (0.3, 5.0, 10e-6);
    for (name, e_mod, nu, rho) in [
        ("steel", 208e9, 0.30, 7850.0),
        ("polyethylene", 1e9, 0.40, 1400.0),
    ] {
        for psi1 in [10.0, 20.0] {
            let vel = DVec3::new(psi1 * mu * vcn, 0.0, -vcn);
            let (mut sim, _) = sphere_on_rigid_floor(
                Material::new(name, rho, e_mod, nu),
                interaction(1.0, mu),
                r,
                vel,
                DVec3::ZERO,
                1000.0,
            );
            run_impact(&mut sim, wall_overlap, |_| 0.0);
            let vn_out = sim.particles.velocity_m_per_s[0].z;
            let n = format!("chung_ooi_5_{name}_psi{psi1:.0}");
            rows.push(Check::rel(
                &format!("{n}_recoil"),
                "psi2 = V_st'/(mu V_cn') = psi1 - 7",
                "1",
                psi1 - 7.0,
                floor_slip(&sim) / (mu * vn_out),
                0.01,
            ));
            rows.push(Check::rel(
                &format!("{n}_spin"),
                "r omega'/(mu V_cn) = 2.5 (1+e)",
                "1",
                5.0,
                r * sim.particles.angular_velocity_rad_per_s[0].y / (mu * vcn),
                0.01,
            ));
        }
    }
    rows
}

pub fn chung_ooi_6() -> Vec<Check> {
    let mut rows = Vec::new();
    let (mu, e, vcn, r) = (0.4, 0.5, 0.2, 0.1);
    for (name, e_mod, nu, rho) in [
        ("al_alloy", 70e9, 0.33, 2700.0),
        ("nylon", 2.5e9, 0.40, 1000.0),
    ] {
        for ratio in [4.0, 8.0] {
            // spin about −y gives a contact-point velocity +x of R ω
            let vst = ratio * vcn;
            let omega = DVec3::new(0.0, -vst / r, 0.0);
            let (mut sim, _) = sphere_on_rigid_floor(
                Material::new(name, rho, e_mod, nu),
                interaction(e, mu),
                r,
                -DVec3::Z * vcn,
                omega,
                1000.0,
            );
            let s0 = floor_slip(&sim);
            run_impact(&mut sim, wall_overlap, |_| 0.0);
            let chi = 3.5 * mu * (1.0 + e) * vcn / s0;
            rows.push(Check::rel(
                &format!("chung_ooi_6_{name}_vst{ratio:.0}vcn"),
                "beta = -V_st'/V_st = chi - 1 (sliding)",
                "1",
                chi - 1.0,
                -floor_slip(&sim) / s0,
                0.01,
            ));
        }
    }
    rows
}

/// Relative slip (sphere 0 relative to 1) at their contact, contact normal `n` from 1 to 0.
fn pair_slip(sim: &Simulation, n: DVec3) -> DVec3 {
    let p = &sim.particles;
    let (a, b) = (sim.index_of(0), sim.index_of(1));
    let v = p.velocity_m_per_s[a] + p.angular_velocity_rad_per_s[a].cross(-p.radius_m[a] * n)
        - p.velocity_m_per_s[b]
        - p.angular_velocity_rad_per_s[b].cross(p.radius_m[b] * n);
    v - v.dot(n) * n
}

pub fn chung_ooi_7() -> Vec<Check> {
    let mut rows = Vec::new();
    let (mu, e, vn, r) = (0.4, 0.5, 0.2, 0.1);
    for (name, e_mod, nu, rho) in [
        ("al_alloy", 70e9, 0.33, 2700.0),
        ("copper", 120e9, 0.35, 8900.0),
    ] {
        let mat = Material::new(name, rho, e_mod, nu);
        for theta_deg in [30.0f64, 60.0] {
            let w = vn / r * theta_deg.to_radians().tan();
            // counter-rotating: equal surface velocities at the contact, no slip
            let (mut sim, _) = two_spheres(
                vec![mat.clone()],
                interaction(e, mu),
                [r, r],
                [0, 0],
                [DVec3::X * vn, -DVec3::X * vn],
                [DVec3::Z * w, -DVec3::Z * w],
                DVec3::X,
                1000.0,
            );
            run_impact(&mut sim, pair_overlap, |_| 0.0);
            let a = sim.index_of(0);
            let n = format!("chung_ooi_7_{name}_{theta_deg:.0}deg");
            rows.push(Check::abs(
                &format!("{n}_tangential_velocity"),
                "tangential centre velocity after impact (no slip)",
                "m/s",
                0.0,
                sim.particles.velocity_m_per_s[a].y,
                1e-6,
            ));
            rows.push(Check::rel(
                &format!("{n}_spin"),
                "spin after impact = spin before",
                "rad/s",
                w,
                sim.particles.angular_velocity_rad_per_s[a].z,
                0.01,
            ));
        }
        // companion: co-rotating spins slide (slip 2Rω)
        let w = 10.0;
        let (mut sim, _) = two_spheres(
            vec![mat.clone()],
            interaction(e, mu),
            [r, r],
            [0, 0],
            [DVec3::X * vn, -DVec3::X * vn],
            [DVec3::Z * w, DVec3::Z * w],
            DVec3::X,
            1000.0,
        );
        run_impact(&mut sim, pair_overlap, |_| 0.0);
        let a = sim.index_of(0);
        let n = format!("chung_ooi_7_{name}_corotating");
        rows.push(Check::rel(
            &format!("{n}_tangential_velocity"),
            "|V_t'| = mu (1+e) V_n (sliding)",
            "m/s",
            mu * (1.0 + e) * vn,
            sim.particles.velocity_m_per_s[a].y.abs(),
            0.01,
        ));
        rows.push(Check::rel(
            &format!("{n}_spin"),
            "omega' = omega - 2.5 mu (1+e) V_n/R",
            "rad/s",
            w - 2.5 * mu * (1.0 + e) * vn / r,
            sim.particles.angular_velocity_rad_per_s[a].z,
            0.01,
        ));
    }
    rows
}

pub fn chung_ooi_8() -> Vec<Check> {
    let mut rows = Vec::new();
    let (mu, e, vn, r1, r2) = (0.4, 0.5, 0.2, 0.1, 0.5);
    for (name, e_mod, nu, rho) in [
        ("al_alloy", 70e9, 0.33, 2700.0),
        ("nylon", 2.5e9, 0.40, 1000.0),
    ] {
        let small = Material::new(name, rho, e_mod, nu);
        let big = Material::new(&format!("{name}_dense"), 1000.0 * rho, e_mod, nu);
        for ratio in [4.0, 8.0] {
            // sphere 0 (small) at −z moving +z; spin about y gives slip along x
            let w = ratio * vn / r1;
            let (mut sim, _) = two_spheres(
                vec![small.clone(), big.clone()],
                interaction(e, mu),
                [r1, r2],
                [0, 1],
                [DVec3::Z * vn, DVec3::ZERO],
                [DVec3::Y * w, DVec3::ZERO],
                DVec3::Z,
                1000.0,
            );
            let n = -DVec3::Z;
            let s0 = pair_slip(&sim, n).x;
            run_impact(&mut sim, pair_overlap, |_| 0.0);
            let m1 = sphere_mass(rho, r1);
            let m2 = sphere_mass(1000.0 * rho, r2);
            let mstar = m1 * m2 / (m1 + m2);
            let compliance = 1.0 / m1
                + 1.0 / m2
                + r1 * r1 / (0.4 * m1 * r1 * r1)
                + r2 * r2 / (0.4 * m2 * r2 * r2);
            let ds = mu * mstar * (1.0 + e) * vn * compliance;
            rows.push(Check::rel(
                &format!("chung_ooi_8_{name}_vst{ratio:.0}vcn"),
                "beta = -V_st'/V_st, rigid-body two-sphere sliding",
                "1",
                ds / s0.abs() - 1.0,
                -pair_slip(&sim, n).x / s0,
                0.01,
            ));
        }
    }
    rows
}

pub fn restitution_sphere_sphere() -> Vec<Check> {
    let mat = Material::new("soil_like", 2500.0, 1e8, 0.3);
    let other = Material::new("stiffer", 2700.0, 3e8, 0.25);
    (1..=9)
        .map(|k| {
            let e = k as f64 * 0.1;
            let (mut sim, _) = two_spheres(
                vec![mat.clone(), other.clone()],
                interaction(e, 0.3),
                [0.010, 0.015],
                [0, 1],
                [DVec3::X * 0.6, -DVec3::X * 0.4],
                [DVec3::ZERO; 2],
                DVec3::X,
                1000.0,
            );
            run_impact(&mut sim, pair_overlap, |_| 0.0);
            let (a, b) = (sim.index_of(0), sim.index_of(1));
            let vrel = (sim.particles.velocity_m_per_s[b] - sim.particles.velocity_m_per_s[a]).x;
            Check::abs(
                &format!("restitution_sphere_sphere_e{e:.1}"),
                "rebound restitution, mixed materials and radii",
                "1",
                e,
                vrel / 1.0,
                1e-3,
            )
        })
        .collect()
}

pub fn restitution_sphere_wall() -> Vec<Check> {
    (1..=9)
        .map(|k| {
            let e = k as f64 * 0.1;
            let out = wall_restitution(
                Material::new("soil_like", 2500.0, 1e8, 0.3),
                Material::new("steel", 7850.0, 2e11, 0.3),
                e,
                0.01,
                1.0,
            );
            Check::abs(
                &format!("restitution_sphere_wall_e{e:.1}"),
                "rebound restitution on a steel wall",
                "1",
                e,
                out,
                1e-3,
            )
        })
        .collect()
}
