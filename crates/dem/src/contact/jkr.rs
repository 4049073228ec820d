//! JKR cohesion in EDEM's printed form (dem-reference.md §3.3):
//! F(a) = 4E*a³/(3R*) − 4√(πγE*)·a^{3/2}, δ(a) = a²/R* − √(4πγa/E*),
//! with γ the per-surface energy (work of adhesion W = 2γ).
//!
//! In the scaled variables a = A·u², A³ = πγR*²/E*, the curve is
//! δ = (A²/R*)(u⁴ − 2u), F = πγR*(4u⁶/3 − 4u³). The engine uses the stable
//! branch (u³ ≥ 1/2, where dδ/da > 0), so F(δ) is one single-valued curve for
//! approach and separation; its minimum is −3πγR* at u⁶ = 9/4 (in a gap).
//! EDEM's cut-off contact radius a_c = [9πγR*²/(2E*)(3/4 − 1/√2)]^{1/3} lies
//! just past the turning point on the other branch, where F(a_c) = −1.5πγR*;
//! its overlap δ_c is where the engine cuts the force to zero. On the stable
//! branch the force just before δ_c is −1.833πγR*, not −1.5πγR*: no single-valued
//! F(δ) through −3πγR* can reach F(a_c) at δ_c (see docs/dem.md).

/// A = (πγR*²/E*)^{1/3}, the contact-radius scale.
#[inline]
pub fn radius_scale_m(
    effective_modulus_pa: f64,
    effective_radius_m: f64,
    surface_energy_j_per_m2: f64,
) -> f64 {
    (std::f64::consts::PI * surface_energy_j_per_m2 * effective_radius_m * effective_radius_m
        / effective_modulus_pa)
        .cbrt()
}

/// EDEM's cut-off contact radius a_c (on the unstable branch).
pub fn cutoff_contact_radius_m(e_star: f64, r_star: f64, gamma: f64) -> f64 {
    (9.0 * std::f64::consts::PI * gamma * r_star * r_star / (2.0 * e_star)
        * (0.75 - 1.0 / 2f64.sqrt()))
    .cbrt()
}

/// δ(a) of the printed curve.
#[inline]
pub fn overlap_of_contact_radius(e_star: f64, r_star: f64, gamma: f64, a: f64) -> f64 {
    a * a / r_star - (4.0 * std::f64::consts::PI * gamma * a / e_star).sqrt()
}

/// F(a) of the printed curve (positive = repulsive).
#[inline]
pub fn force_of_contact_radius(e_star: f64, r_star: f64, gamma: f64, a: f64) -> f64 {
    4.0 * e_star * a * a * a / (3.0 * r_star)
        - 4.0 * (std::f64::consts::PI * gamma * e_star).sqrt() * a.powf(1.5)
}

/// EDEM's cut-off overlap δ_c = δ(a_c) < 0: beyond it (more negative) the force is zero.
pub fn cutoff_overlap_m(e_star: f64, r_star: f64, gamma: f64) -> f64 {
    overlap_of_contact_radius(
        e_star,
        r_star,
        gamma,
        cutoff_contact_radius_m(e_star, r_star, gamma),
    )
}

/// 2^{1/3}, the root of u⁴ − 2u = 0, as `2f64.cbrt()` gives it (a test
/// checks the bits): the compiler does not fold that call.
pub(crate) const CBRT_2: f64 = 1.259_921_049_894_873_2;

/// Most Newton steps of [`scaled_root`].
pub(crate) const ROOT_ITERATIONS: usize = 60;

/// Stable-branch root u of u⁴ − 2u = d (u³ ≥ 1/2). Newton from the right converges
/// monotonically because the quartic is convex there.
#[inline]
pub fn scaled_root(d: f64) -> f64 {
    let mut u = CBRT_2 + d.max(0.0).sqrt().sqrt();
    for _ in 0..ROOT_ITERATIONS {
        let f = u * u * u * u - 2.0 * u - d;
        let df = 4.0 * u * u * u - 2.0;
        let step = f / df;
        u -= step;
        if step.abs() <= 1e-15 * u {
            break;
        }
    }
    u
}

/// Contact radius on the stable branch for overlap δ (any δ ≥ δ_c).
#[inline]
pub fn contact_radius_m(e_star: f64, r_star: f64, gamma: f64, overlap_m: f64) -> f64 {
    let a_scale = radius_scale_m(e_star, r_star, gamma);
    let d_scale = a_scale * a_scale / r_star;
    let u = scaled_root(overlap_m / d_scale);
    a_scale * u * u
}

/// The two cube roots of a JKR pair: its cut-off overlap and its
/// contact-radius scale. They depend on the pair alone (E*, R*, γ), not on the
/// overlap, so a caller that meets the same pair again may keep them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JkrScales {
    /// [`cutoff_overlap_m`], m (< 0).
    pub cutoff_overlap_m: f64,
    /// [`radius_scale_m`], m.
    pub radius_scale_m: f64,
}

impl JkrScales {
    #[inline]
    pub fn of(e_star: f64, r_star: f64, gamma: f64) -> Self {
        JkrScales {
            cutoff_overlap_m: cutoff_overlap_m(e_star, r_star, gamma),
            radius_scale_m: radius_scale_m(e_star, r_star, gamma),
        }
    }
}

/// JKR elastic–adhesive normal force at overlap δ (stable branch), N, and the
/// contact radius. Zero beyond the cut-off is the caller's job (see `cutoff_overlap_m`).
#[inline]
pub fn jkr_force(e_star: f64, r_star: f64, gamma: f64, overlap_m: f64) -> (f64, f64) {
    jkr_force_scaled(
        radius_scale_m(e_star, r_star, gamma),
        r_star,
        gamma,
        overlap_m,
    )
}

/// [`jkr_force`] with the pair's contact-radius scale `a_scale` =
/// [`radius_scale_m`] given (the same bits).
#[inline]
pub fn jkr_force_scaled(a_scale: f64, r_star: f64, gamma: f64, overlap_m: f64) -> (f64, f64) {
    let d_scale = a_scale * a_scale / r_star;
    let u = scaled_root(overlap_m / d_scale);
    let u3 = u * u * u;
    let f = std::f64::consts::PI * gamma * r_star * (4.0 / 3.0 * u3 * u3 - 4.0 * u3);
    (f, a_scale * u * u)
}

/// The Hertzian (repulsive) part 4E*a³/(3R*) of the JKR force.
#[inline]
pub fn repulsive_part_n(e_star: f64, r_star: f64, a: f64) -> f64 {
    4.0 * e_star * a * a * a / (3.0 * r_star)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const E: f64 = 1e7;
    const R: f64 = 5e-3;
    const G: f64 = 3.7;

    #[test]
    fn the_cube_root_of_two_is_the_library_s() {
        assert_eq!(CBRT_2.to_bits(), 2f64.cbrt().to_bits());
    }

    #[test]
    fn root_reproduces_the_printed_curve() {
        for &d in &[-2.0e-5, -1.0e-5, 0.0, 1e-5, 1e-4, 1e-3] {
            if d < cutoff_overlap_m(E, R, G) {
                continue;
            }
            let a = contact_radius_m(E, R, G, d);
            let back = overlap_of_contact_radius(E, R, G, a);
            assert!((back - d).abs() < 1e-12 * d.abs().max(1e-6), "{d} {back}");
            let (f, _) = jkr_force(E, R, G, d);
            let f2 = force_of_contact_radius(E, R, G, a);
            assert!((f - f2).abs() < 1e-9 * f2.abs().max(1e-3));
        }
    }

    #[test]
    fn extremes_match_edem_convention() {
        // minimum along the curve: −3πγR*
        let mut fmin = f64::MAX;
        let dc = cutoff_overlap_m(E, R, G);
        for k in 0..=200_000 {
            let d = dc + (5e-5 - dc) * k as f64 / 200_000.0;
            fmin = fmin.min(jkr_force(E, R, G, d).0);
        }
        assert!((fmin / (-3.0 * PI * G * R) - 1.0).abs() < 1e-6, "{fmin}");
        // at EDEM's cut-off radius the printed force is −1.5πγR*
        let fc = force_of_contact_radius(E, R, G, cutoff_contact_radius_m(E, R, G));
        assert!((fc / (-1.5 * PI * G * R) - 1.0).abs() < 1e-12);
        // reference-doc example: δ_c = −22.4 µm, a_c = 0.178 mm, max attraction 0.174 N
        assert!((dc + 22.4e-6).abs() < 0.1e-6, "{dc}");
        assert!((cutoff_contact_radius_m(E, R, G) - 0.178e-3).abs() < 0.001e-3);
        assert!((3.0 * PI * G * R - 0.174).abs() < 0.001);
    }

    #[test]
    fn large_overlap_tends_to_hertz() {
        let d = 1e-3;
        let (f, a) = jkr_force(E, R, G, d);
        let hertz = 4.0 / 3.0 * E * R.sqrt() * d.powf(1.5);
        assert!(f < hertz && f > 0.9 * hertz);
        assert!(repulsive_part_n(E, R, a) > f);
    }
}
