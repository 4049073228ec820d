//! Single-sphere motion: sliding versus rolling on an incline and the decay of
//! rolling under EDEM's constant rolling torque, against rigid-body formulas.

use glam::DVec3;

use super::check::Check;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{SimConfig, Simulation};
use crate::wall::Wall;

const G: f64 = 9.81;
const R: f64 = 0.01;

fn material() -> Material {
    Material::new("stiff", 2500.0, 1e9, 0.3)
}

/// Least-squares slope of y(t).
fn slope(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = t.iter().zip(y).map(|(a, b)| (a - mt) * (b - my)).sum();
    let sxx: f64 = t.iter().map(|a| (a - mt) * (a - mt)).sum();
    sxy / sxx
}

/// Static Hertz overlap of a sphere pressed by `force_n` on a wall of the same material.
fn static_overlap(table: &MaterialTable, force_n: f64) -> f64 {
    let e = table.pair(0, 1).effective_modulus_pa;
    (force_n / (4.0 / 3.0 * e * R.sqrt())).powf(2.0 / 3.0)
}

fn sphere_mass() -> f64 {
    material().density_kg_per_m3 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3)
}

/// Along-slope acceleration and spin-up on a plane inclined by `theta`.
fn incline_run(theta: f64, mu: f64) -> (f64, f64) {
    let inter = Interaction {
        restitution: 0.5,
        friction: mu,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    };
    let table = MaterialTable::new(vec![material(), material()], inter);
    let n = DVec3::new(theta.sin(), 0.0, theta.cos());
    let down = DVec3::new(theta.cos(), 0.0, -theta.sin());
    let d = static_overlap(&table, sphere_mass() * G * theta.cos());
    let s = SphereSpec::at(n * (R - d), R, 0);
    let cfg = SimConfig {
        gravity_m_per_s2: DVec3::new(0.0, 0.0, -G),
        skin_m: 0.1 * R,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(
        cfg,
        table,
        &[s],
        vec![Wall::plane("slope", DVec3::ZERO, n, 1)],
    )
    .expect("valid");
    let (mut t, mut v, mut w) = (Vec::new(), Vec::new(), Vec::new());
    while sim.time_s < 0.12 {
        sim.step_once().expect("stable");
        if sim.time_s > 0.02 {
            t.push(sim.time_s);
            v.push(sim.particles.velocity_m_per_s[0].dot(down));
            w.push(sim.particles.angular_velocity_rad_per_s[0].y);
        }
    }
    (slope(&t, &v), slope(&t, &w))
}

pub fn incline() -> Vec<Check> {
    let mut rows = Vec::new();
    // sliding: tan θ = 0.577 > 3.5 μ = 0.35
    let (theta, mu) = (30f64.to_radians(), 0.1);
    let (a, alpha) = incline_run(theta, mu);
    rows.push(Check::rel(
        "incline_slide_acceleration",
        "a = g (sin theta - mu cos theta), theta = 30 deg, mu = 0.1",
        "m/s2",
        G * (theta.sin() - mu * theta.cos()),
        a,
        0.01,
    ));
    rows.push(Check::rel(
        "incline_slide_spin_up",
        "angular acceleration 2.5 mu g cos(theta)/R",
        "rad/s2",
        2.5 * mu * G * theta.cos() / R,
        alpha,
        0.01,
    ));
    // rolling: tan θ = 0.364 < 3.5 μ = 1.75
    let (theta, mu) = (20f64.to_radians(), 0.5);
    let (a, _) = incline_run(theta, mu);
    rows.push(Check::rel(
        "incline_roll_acceleration",
        "a = (5/7) g sin theta, theta = 20 deg, mu = 0.5",
        "m/s2",
        5.0 / 7.0 * G * theta.sin(),
        a,
        0.01,
    ));
    rows
}

pub fn rolling_resistance() -> Vec<Check> {
    let (mu_r, v0) = (0.1, 0.5);
    let inter = Interaction {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: mu_r,
        surface_energy_j_per_m2: 0.0,
    };
    let table = MaterialTable::new(vec![material(), material()], inter);
    let d = static_overlap(&table, sphere_mass() * G);
    let s = SphereSpec {
        position_m: DVec3::new(0.0, 0.0, R - d),
        velocity_m_per_s: DVec3::X * v0,
        angular_velocity_rad_per_s: DVec3::Y * (v0 / (R - d)),
        radius_m: R,
        material: 0,
    };
    let cfg = SimConfig {
        gravity_m_per_s2: DVec3::new(0.0, 0.0, -G),
        skin_m: 0.1 * R,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(
        cfg,
        table,
        &[s],
        vec![Wall::plane("floor", DVec3::ZERO, DVec3::Z, 1)],
    )
    .expect("valid");
    let expected_stop = 1.4 * v0 / (mu_r * G);
    let (mut t, mut v) = (Vec::new(), Vec::new());
    let mut stop = f64::NAN;
    let mut prev = (0.0, v0);
    while sim.time_s < 1.2 * expected_stop {
        sim.step_once().expect("stable");
        let vx = sim.particles.velocity_m_per_s[0].x;
        if sim.time_s > 0.05 && sim.time_s < 0.8 * expected_stop {
            t.push(sim.time_s);
            v.push(vx);
        }
        if stop.is_nan() && vx <= 0.0 {
            stop = prev.0 + (sim.time_s - prev.0) * prev.1 / (prev.1 - vx);
        }
        prev = (sim.time_s, vx);
    }
    vec![
        Check::rel(
            "rolling_resistance_deceleration",
            "dv/dt = -mu_r g / 1.4 (EDEM constant torque, mu_r = 0.1)",
            "m/s2",
            -mu_r * G / 1.4,
            slope(&t, &v),
            0.01,
        ),
        Check::rel(
            "rolling_resistance_stop_time",
            "stop time 1.4 v0/(mu_r g), v0 = 0.5 m/s",
            "s",
            expected_stop,
            stop,
            0.01,
        ),
    ]
}
