//! Rayleigh time step and the time-step checks (error above 1.0 T_R, warning
//! above 0.3 T_R).

use crate::error::{DemError, Result};
use crate::material::MaterialTable;
use crate::particles::ParticleStore;

/// T_R = πR√(ρ/G)/(0.1631ν + 0.8766) for one sphere.
pub fn rayleigh_time_sphere_s(
    radius_m: f64,
    density_kg_per_m3: f64,
    shear_modulus_pa: f64,
    poisson: f64,
) -> f64 {
    std::f64::consts::PI * radius_m * (density_kg_per_m3 / shear_modulus_pa).sqrt()
        / (0.1631 * poisson + 0.8766)
}

/// Smallest Rayleigh time over all particles (∞ if there are none).
pub fn rayleigh_time_s(particles: &ParticleStore, materials: &MaterialTable) -> f64 {
    let mut t = f64::INFINITY;
    for k in 0..particles.len() {
        let m = &materials.materials[particles.material[k] as usize];
        t = t.min(rayleigh_time_sphere_s(
            particles.radius_m[k],
            m.density_kg_per_m3,
            m.shear_modulus_pa(),
            m.poisson_ratio,
        ));
    }
    t
}

/// Error above 1.0 T_R, warning above 0.3 T_R.
pub fn check(dt_s: f64, rayleigh_s: f64, warnings: &mut Vec<String>) -> Result<()> {
    if !(dt_s > 0.0 && dt_s.is_finite()) {
        return Err(DemError::invalid(
            "dt_s",
            format!("{dt_s} (must be positive)"),
        ));
    }
    let ratio = dt_s / rayleigh_s;
    if ratio > 1.0 {
        return Err(DemError::invalid(
            "dt_s",
            format!("{dt_s:.4e} s is {ratio:.3} Rayleigh steps (T_R = {rayleigh_s:.4e} s); the limit is 1.0"),
        ));
    }
    if ratio > 0.3 {
        warnings.push(format!(
            "time step {dt_s:.4e} s is {ratio:.3} Rayleigh steps (T_R = {rayleigh_s:.4e} s), above the advised 0.3"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peers_rayleigh_step() {
        // peers README: 1.5369e-3 s for R = 10 mm, ρ = 2050, G = 1e6, ν = 0.3
        let t = rayleigh_time_sphere_s(0.01, 2050.0, 1e6, 0.3);
        assert!((t - 1.5369e-3).abs() < 1e-7, "{t}");
    }

    #[test]
    fn limits() {
        let mut w = Vec::new();
        assert!(check(1.01, 1.0, &mut w).is_err());
        check(0.5, 1.0, &mut w).unwrap();
        assert_eq!(w.len(), 1);
        check(0.2, 1.0, &mut w).unwrap();
        assert_eq!(w.len(), 1);
    }
}
