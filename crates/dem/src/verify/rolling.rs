//! A sphere on an incline under EDEM's constant rolling torque: below the
//! rolling-resistance angle (tan θ < μ_r) it must stay at rest — the static
//! regime of the Coulomb-type law at ω = 0 — and above it roll down with
//! a = g (sin θ − μ_r cos θ (R − δ)/R) / (1 + I/(m R²)), the rigid-body result
//! with the rolling lever R − δ (centre to contact) and the tangential lever R.

use glam::DVec3;

use super::check::Check;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{SimConfig, Simulation};
use crate::wall::Wall;

const G: f64 = 9.81;
const R: f64 = 0.01;
const MU_R: f64 = 0.2;

fn material() -> Material {
    Material::new("stiff", 2500.0, 1e9, 0.3)
}

struct Run {
    /// Hertz overlap at rest on the slope, m.
    overlap_m: f64,
    /// Times and along-slope displacement and velocity after the start.
    t_s: Vec<f64>,
    x_m: Vec<f64>,
    v_m_per_s: Vec<f64>,
}

/// A sphere set at rest on a plane inclined by `theta`, run for `duration_s`.
fn incline_run(theta: f64, duration_s: f64) -> Run {
    let inter = Interaction {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: MU_R,
        surface_energy_j_per_m2: 0.0,
    };
    let table = MaterialTable::new(vec![material(), material()], inter);
    let mass = material().density_kg_per_m3 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let e = table.pair(0, 1).effective_modulus_pa;
    let d = (mass * G * theta.cos() / (4.0 / 3.0 * e * R.sqrt())).powf(2.0 / 3.0);
    let n = DVec3::new(theta.sin(), 0.0, theta.cos());
    let down = DVec3::new(theta.cos(), 0.0, -theta.sin());
    let x0 = n * (R - d);
    let cfg = SimConfig {
        gravity_m_per_s2: DVec3::new(0.0, 0.0, -G),
        skin_m: 0.1 * R,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(
        cfg,
        table,
        &[SphereSpec::at(x0, R, 0)],
        vec![Wall::plane("slope", DVec3::ZERO, n, 1)],
    )
    .expect("valid");
    let mut run = Run {
        overlap_m: d,
        t_s: Vec::new(),
        x_m: Vec::new(),
        v_m_per_s: Vec::new(),
    };
    while sim.time_s < duration_s {
        sim.step_once().expect("stable");
        run.t_s.push(sim.time_s);
        run.x_m.push((sim.particles.position_m[0] - x0).dot(down));
        run.v_m_per_s
            .push(sim.particles.velocity_m_per_s[0].dot(down));
    }
    run
}

pub fn rolling_friction_incline() -> Vec<Check> {
    let mut rows = Vec::new();
    // static: tan θ = μ_r / 2; the tangential spring alone lets the centre
    // shift by F_t/S_t ≈ 1e-7 m here, rolling away would be metres
    let theta = (0.5 * MU_R).atan();
    let run = incline_run(theta, 1.0);
    let drift = run.x_m.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    rows.push(Check::abs(
        "rolling_friction_incline_static_drift",
        "largest along-slope displacement over 1 s / R, tan theta = mu_r/2 = 0.1 (stays put)",
        "1",
        0.0,
        drift / R,
        1e-3,
    ));
    rows.push(Check::abs(
        "rolling_friction_incline_static_speed",
        "along-slope speed at t = 1 s",
        "m/s",
        0.0,
        run.v_m_per_s.last().copied().unwrap_or(f64::NAN).abs(),
        1e-6,
    ));
    // rolling: tan θ = 2 μ_r; friction needed (2/7 tan θ + 5/7 μ_r = 0.26) < μ = 0.5
    let theta = (2.0 * MU_R).atan();
    let run = incline_run(theta, 0.15);
    let (t, v): (Vec<f64>, Vec<f64>) = run
        .t_s
        .iter()
        .zip(&run.v_m_per_s)
        .filter(|(t, _)| **t > 0.03)
        .map(|(t, v)| (*t, *v))
        .unzip();
    let lever = (R - run.overlap_m) / R;
    rows.push(Check::rel(
        "rolling_friction_incline_roll_acceleration",
        "a = g (sin theta - mu_r cos theta (R - delta)/R) / 1.4, tan theta = 2 mu_r = 0.4",
        "m/s2",
        G * (theta.sin() - MU_R * theta.cos() * lever) / 1.4,
        slope(&t, &v),
        0.01,
    ));
    rows
}

/// Least-squares slope of y(t).
fn slope(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = t.iter().zip(y).map(|(a, b)| (a - mt) * (b - my)).sum();
    let sxx: f64 = t.iter().map(|a| (a - mt) * (a - mt)).sum();
    sxy / sxx
}
