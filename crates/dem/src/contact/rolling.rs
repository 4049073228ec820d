//! Rolling resistance: EDEM's standard constant directional torque (its
//! per-contact magnitude, and the per-body implicit step that applies it), the
//! LIGGGHTS `cdt` relative-spin variant (torsion part removed, as LIGGGHTS
//! does), and the elastic–plastic spring–dashpot (EDEM type C, Ai et al. 2011).
//! Pure functions.

use glam::DVec3;

/// EDEM standard: τ_i = −μ_r F_n R_i ω̂_i with the particle's own ω and its
/// centre-to-contact distance R_i (so a rigidly co-rotating pair is braked too).
#[inline]
pub fn constant_torque(
    rolling_friction: f64,
    normal_force_n: f64,
    lever_m: f64,
    omega: DVec3,
) -> DVec3 {
    let w2 = omega.length_squared();
    if w2 == 0.0 || normal_force_n <= 0.0 || rolling_friction == 0.0 {
        return DVec3::ZERO;
    }
    omega * (-rolling_friction * normal_force_n * lever_m / w2.sqrt())
}

/// LIGGGHTS `cdt` on body i: −μ_r F_n R* ω̂_rel with the relative spin
/// ω_rel = ω_i − ω_j, less its component along the contact normal `normal`
/// (LIGGGHTS removes the torsion part of this torque unless `torsionTorque` is
/// on; body j gets the opposite). The torque is not rescaled after the removal,
/// as in LIGGGHTS: a spin about the normal alone gives none.
#[inline]
pub fn relative_constant_torque(
    rolling_friction: f64,
    normal_force_n: f64,
    effective_radius_m: f64,
    omega_rel: DVec3,
    normal: DVec3,
) -> DVec3 {
    let t = constant_torque(
        rolling_friction,
        normal_force_n,
        effective_radius_m,
        omega_rel,
    );
    t - normal * t.dot(normal)
}

/// Magnitude μ_r F_n R_i of EDEM's standard rolling torque on one body from one
/// contact (0 without a repulsive normal force). The contact law hands this on;
/// the integrator sums it over the body's contacts and applies
/// [`constant_torque_implicit`] once per body.
#[inline]
pub fn constant_torque_moment_nm(rolling_friction: f64, normal_force_n: f64, lever_m: f64) -> f64 {
    if normal_force_n <= 0.0 {
        return 0.0;
    }
    rolling_friction * normal_force_n * lever_m
}

/// EDEM's standard rolling torque on one body, integrated implicitly in ω.
///
/// All of a body's constant-torque contacts act along −ω̂ of that body, so their
/// sum is one Coulomb-type torque −M ω̂ with M = Σ μ_r F_n R_i: set-valued at
/// ω = 0 (any torque with |τ| ≤ M). An explicit step with ω̂ from the previous
/// half-step chatters at rest (the torque flips each step), and a per-contact cap
/// like I|ω|/(dt·n) acts as a viscous damper of rate 1/dt that, fed by the
/// lagged spin, destabilises the tangential-spring modes (measured: a 216-sphere
/// pile never rests). Here the law is solved backward-Euler in ω, as dry friction
/// is in Moreau–Jean time stepping: with ω* the spin the body would have at the
/// next force evaluation under `other_torque_nm` alone,
/// ω* = ω + h·I⁻¹·τ_other, the torque is −(I/h)ω* (stick: the spin stops) when
/// |ω*| ≤ h M/I, else −M ω̂* (roll, EDEM's torque along the new spin). Away from
/// rest this is EDEM's law; near rest it holds up to M statically and never
/// reverses a spin. `horizon_s` is the time from now to the next force evaluation
/// (dt after a full step of velocity Verlet, dt/2 at set-up).
#[inline]
pub fn constant_torque_implicit(
    omega_rad_per_s: DVec3,
    other_torque_nm: DVec3,
    inv_inertia_per_kg_m2: f64,
    moment_nm: f64,
    horizon_s: f64,
) -> DVec3 {
    if moment_nm <= 0.0 {
        return DVec3::ZERO;
    }
    let step = horizon_s * inv_inertia_per_kg_m2;
    let trial = omega_rad_per_s + other_torque_nm * step;
    let spin = trial.length();
    if spin <= moment_nm * step {
        -trial / step
    } else {
        trial * (-moment_nm / spin)
    }
}

/// Result of the elastic–plastic rolling law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingTorque {
    /// Torque on body i (body j gets the opposite), N·m.
    pub torque_nm: DVec3,
    /// New spring torque history, N·m.
    pub history_nm: DVec3,
}

/// Elastic–plastic spring–dashpot rolling resistance (Ai et al. 2011):
/// k_r = 2.25 S_n μ_r² R*², spring torque incremented by −k_r ω_r dt and capped at
/// μ_r R* F_n; viscous part −η_r·2√(I_r k_r)·ω_r only while below the cap.
/// `relative_rolling` is ω_i − ω_j without its component along the normal.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn elastic_plastic(
    rolling_friction: f64,
    effective_radius_m: f64,
    normal_stiffness_n_per_m: f64,
    normal_force_n: f64,
    history_nm: DVec3,
    relative_rolling_rad_per_s: DVec3,
    rolling_inertia_kg_m2: f64,
    damping_ratio: f64,
    dt_s: f64,
) -> RollingTorque {
    let kr = 2.25 * normal_stiffness_n_per_m * (rolling_friction * effective_radius_m).powi(2);
    let spring = history_nm - kr * dt_s * relative_rolling_rad_per_s;
    let limit = rolling_friction * effective_radius_m * normal_force_n.max(0.0);
    let s = spring.length();
    if s > limit {
        let capped = if s > 0.0 {
            spring * (limit / s)
        } else {
            DVec3::ZERO
        };
        RollingTorque {
            torque_nm: capped,
            history_nm: capped,
        }
    } else {
        let c = damping_ratio * 2.0 * (rolling_inertia_kg_m2 * kr).sqrt();
        RollingTorque {
            torque_nm: spring - c * relative_rolling_rad_per_s,
            history_nm: spring,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_torque_opposes_own_spin_with_magnitude_mu_f_r() {
        let t = constant_torque(0.2, 10.0, 0.01, DVec3::new(0.0, 3.0, 4.0));
        assert!((t.length() - 0.02).abs() < 1e-15);
        assert!(t.dot(DVec3::new(0.0, 3.0, 4.0)) < 0.0);
        assert_eq!(constant_torque(0.2, 10.0, 0.01, DVec3::ZERO), DVec3::ZERO);
        assert!((constant_torque_moment_nm(0.2, 10.0, 0.01) - 0.02).abs() < 1e-15);
        assert_eq!(constant_torque_moment_nm(0.2, -1.0, 0.01), 0.0);
    }

    #[test]
    fn relative_constant_torque_has_no_torsion_part() {
        let n = DVec3::new(0.0, 0.0, 1.0);
        // a spin in the contact plane: the full −μ_r F_n R* ω̂_rel
        let w = DVec3::new(0.0, 3.0, 0.0);
        let t = relative_constant_torque(0.2, 10.0, 0.005, w, n);
        assert!((t - DVec3::new(0.0, -0.01, 0.0)).length() < 1e-15);
        // a spin about the normal alone (torsion): nothing
        let t = relative_constant_torque(0.2, 10.0, 0.005, DVec3::new(0.0, 0.0, 5.0), n);
        assert_eq!(t, DVec3::ZERO);
        // a mixed spin: the in-plane part of the full-magnitude torque, not rescaled
        let w = DVec3::new(0.0, 3.0, 4.0);
        let t = relative_constant_torque(0.2, 10.0, 0.005, w, n);
        assert!(t.dot(n).abs() < 1e-18);
        assert!((t - DVec3::new(0.0, -0.01 * 0.6, 0.0)).length() < 1e-15);
    }

    #[test]
    fn implicit_constant_torque_rolls_far_from_rest_and_sticks_near_it() {
        let (inv_i, h, m) = (1e4, 1e-4, 0.02);
        // fast spin, no other torque: EDEM's −M ω̂ exactly
        let w = DVec3::new(0.0, 3.0, 4.0);
        let t = constant_torque_implicit(w, DVec3::ZERO, inv_i, m, h);
        assert!((t - constant_torque(0.2, 10.0, 0.01, w)).length() < 1e-15);
        // the direction is that of the spin after the other torques (backward Euler)
        let other = DVec3::new(0.0, 0.0, -2e3);
        let t = constant_torque_implicit(w, other, inv_i, m, h);
        let trial = w + other * (h * inv_i);
        assert!((t.length() - m).abs() < 1e-15);
        assert!((t.normalize() + trial.normalize()).length() < 1e-12);
        // slow spin: the torque only stops it, the new spin is exactly zero
        let slow = DVec3::new(0.0, 1e-3, 0.0);
        let t = constant_torque_implicit(slow, DVec3::ZERO, inv_i, m, h);
        assert!(t.length() < m);
        assert!((slow + t * (h * inv_i)).length() < 1e-18);
        // at rest it holds an applied torque up to M (static rolling resistance) ...
        let push = DVec3::new(0.5 * m, 0.0, 0.0);
        let t = constant_torque_implicit(DVec3::ZERO, push, inv_i, m, h);
        assert!((t + push).length() < 1e-18);
        // ... and lets a larger one through, reduced by M
        let t = constant_torque_implicit(DVec3::ZERO, 3.0 * push, inv_i, m, h);
        assert!((t + 2.0 * push).length() < 1e-15);
        assert_eq!(
            constant_torque_implicit(w, other, inv_i, 0.0, h),
            DVec3::ZERO
        );
    }

    #[test]
    fn elastic_plastic_is_a_spring_then_caps() {
        let w = DVec3::new(1.0, 0.0, 0.0);
        let kr = 2.25 * 1e4 * (0.1f64 * 0.01).powi(2);
        let t = elastic_plastic(0.1, 0.01, 1e4, 100.0, DVec3::ZERO, w, 1e-6, 0.0, 1e-4);
        assert!((t.torque_nm.x + kr * 1e-4).abs() < 1e-18);
        let t = elastic_plastic(
            0.1,
            0.01,
            1e4,
            1.0,
            DVec3::new(-1.0, 0.0, 0.0),
            w,
            1e-6,
            0.3,
            1e-4,
        );
        assert!((t.torque_nm.length() - 0.1 * 0.01 * 1.0).abs() < 1e-15);
        assert!(t.torque_nm.x < 0.0);
    }
}
