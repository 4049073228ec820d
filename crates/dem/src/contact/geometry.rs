//! Contact geometry: from the state of two bodies to the [`ContactKinematics`]
//! the laws take (the role of Yade's Ig2 functors). One function per kind of
//! contact, so that pairs, walls and tools measure a contact the same way:
//! sphere–sphere ([`sphere_sphere`], fed by the one pair-input builder
//! [`pair_input`]) and a sphere on a rigidly moving surface
//! ([`sphere_on_surface`], for walls and mesh tools). The reach of a cohesive
//! pair and the Hertz elastic energy are here too, written once.

use glam::DVec3;

use super::batch::BatchInput;
use super::{interaction_threshold_m, ContactKinematics};
use crate::material::{MaterialTable, PairParameters};
use crate::particles::ParticleStore;

/// One sphere's state as the contact geometry reads it.
#[derive(Clone, Copy, Debug)]
pub struct SphereState {
    pub position_m: DVec3,
    pub velocity_m_per_s: DVec3,
    pub angular_velocity_rad_per_s: DVec3,
    pub radius_m: f64,
    pub mass_kg: f64,
}

impl SphereState {
    /// Particle `i` of the store.
    #[inline(always)]
    pub fn of(p: &ParticleStore, i: usize) -> Self {
        SphereState {
            position_m: p.position_m[i],
            velocity_m_per_s: p.velocity_m_per_s[i],
            angular_velocity_rad_per_s: p.angular_velocity_rad_per_s[i],
            radius_m: p.radius_m[i],
            mass_kg: p.mass_kg[i],
        }
    }
}

/// Whether two spheres at squared centre distance `distance2_m2` are apart
/// (not touching: distance ≥ R_i + R_j).
#[inline(always)]
pub fn spheres_apart(distance2_m2: f64, radius_i_m: f64, radius_j_m: f64) -> bool {
    let sum = radius_i_m + radius_j_m;
    distance2_m2 >= sum * sum
}

/// Overlap δ = R_i + R_j − |x_i − x_j| of two spheres (negative = gap), m.
#[inline]
pub fn sphere_overlap_m(
    position_i_m: DVec3,
    radius_i_m: f64,
    position_j_m: DVec3,
    radius_j_m: f64,
) -> f64 {
    radius_i_m + radius_j_m - (position_i_m - position_j_m).length()
}

/// The pair input of spheres i and j, with their separation x_i − x_j and its
/// squared length (already computed for the apart test) and the stored
/// tangential spring; the one builder of the batched and the scalar paths.
#[inline(always)]
pub fn pair_input(
    i: &SphereState,
    j: &SphereState,
    separation_m: DVec3,
    distance2_m2: f64,
    tangential_m: DVec3,
) -> BatchInput {
    BatchInput {
        separation_m,
        distance2_m2,
        radius_i_m: i.radius_m,
        radius_j_m: j.radius_m,
        mass_i_kg: i.mass_kg,
        mass_j_kg: j.mass_kg,
        velocity_i_m_per_s: i.velocity_m_per_s,
        velocity_j_m_per_s: j.velocity_m_per_s,
        omega_i_rad_per_s: i.angular_velocity_rad_per_s,
        omega_j_rad_per_s: j.angular_velocity_rad_per_s,
        tangential_m,
    }
}

/// R* of a pair input, with the operations of [`sphere_sphere`] (the same bits).
#[inline]
pub fn effective_radius_m(c: &BatchInput) -> f64 {
    let (ri, rj) = (c.radius_i_m, c.radius_j_m);
    let (mi, mj) = (c.mass_i_kg, c.mass_j_kg);
    let inv = 1.0 / ((ri + rj) * (mi + mj));
    ri * rj * (mi + mj) * inv
}

/// Sphere–sphere kinematics of a pair input (the batch repeats these
/// operations lane by lane, so the two paths give the same bits). Rolling
/// inertia is left at 0 ([`pair_rolling_inertia_kg_m2`] gives it).
#[inline]
pub fn sphere_sphere(c: &BatchInput) -> ContactKinematics {
    let (ri, rj) = (c.radius_i_m, c.radius_j_m);
    let (mi, mj) = (c.mass_i_kg, c.mass_j_kg);
    let sum = ri + rj;
    let dist = c.distance2_m2.sqrt();
    let n = c.separation_m * (1.0 / dist);
    let overlap = sum - dist;
    let vi = c.velocity_i_m_per_s + c.omega_i_rad_per_s.cross(-ri * n);
    let vj = c.velocity_j_m_per_s + c.omega_j_rad_per_s.cross(rj * n);
    // one division for both R* and m*
    let inv = 1.0 / (sum * (mi + mj));
    ContactKinematics {
        normal: n,
        overlap_m: overlap,
        effective_radius_m: ri * rj * (mi + mj) * inv,
        effective_mass_kg: mi * mj * sum * inv,
        lever_i_m: ri,
        lever_j_m: rj,
        rolling_lever_i_m: ri - 0.5 * overlap,
        rolling_lever_j_m: rj - 0.5 * overlap,
        relative_velocity_m_per_s: vi - vj,
        omega_i_rad_per_s: c.omega_i_rad_per_s,
        omega_j_rad_per_s: c.omega_j_rad_per_s,
        rolling_inertia_kg_m2: 0.0,
    }
}

/// Rolling inertia of a pair for the elastic–plastic rolling dashpot: the two
/// bodies' moments about the contact point in series, kg·m².
#[inline]
pub fn pair_rolling_inertia_kg_m2(
    kinematics: &ContactKinematics,
    inv_inertia_i_per_kg_m2: f64,
    inv_inertia_j_per_kg_m2: f64,
    mass_i_kg: f64,
    mass_j_kg: f64,
) -> f64 {
    let (rli, rlj) = (kinematics.rolling_lever_i_m, kinematics.rolling_lever_j_m);
    let x = 1.0 / inv_inertia_i_per_kg_m2 + mass_i_kg * rli * rli;
    let y = 1.0 / inv_inertia_j_per_kg_m2 + mass_j_kg * rlj * rlj;
    x * y / (x + y)
}

/// Velocity of the material point at `point_m` of a rigid body whose point
/// `reference_m` moves at `velocity_m_per_s` and which turns at
/// `angular_velocity_rad_per_s` about it, m/s.
#[inline]
pub fn rigid_point_velocity_m_per_s(
    velocity_m_per_s: DVec3,
    angular_velocity_rad_per_s: DVec3,
    reference_m: DVec3,
    point_m: DVec3,
) -> DVec3 {
    velocity_m_per_s + angular_velocity_rad_per_s.cross(point_m - reference_m)
}

/// Kinematics of sphere `s` on a surface (a wall, a tool's triangle) whose
/// contact point moves at `surface_velocity_m_per_s`; `normal` points from the
/// surface into the sphere, `overlap_m` = R − distance. With `rolling_springs`
/// (elastic–plastic rolling) the sphere's moment about the contact point is
/// the rolling inertia; `inv_inertia_per_kg_m2` is only read then.
#[inline(always)]
pub fn sphere_on_surface(
    s: &SphereState,
    inv_inertia_per_kg_m2: f64,
    normal: DVec3,
    overlap_m: f64,
    surface_velocity_m_per_s: DVec3,
    rolling_springs: bool,
) -> ContactKinematics {
    let ri = s.radius_m;
    let rl = ri - overlap_m;
    ContactKinematics {
        normal,
        overlap_m,
        effective_radius_m: ri,
        effective_mass_kg: s.mass_kg,
        lever_i_m: ri,
        lever_j_m: 0.0,
        rolling_lever_i_m: rl,
        rolling_lever_j_m: 0.0,
        relative_velocity_m_per_s: s.velocity_m_per_s
            + s.angular_velocity_rad_per_s.cross(-ri * normal)
            - surface_velocity_m_per_s,
        omega_i_rad_per_s: s.angular_velocity_rad_per_s,
        omega_j_rad_per_s: DVec3::ZERO,
        rolling_inertia_kg_m2: if rolling_springs {
            1.0 / inv_inertia_per_kg_m2 + s.mass_kg * rl * rl
        } else {
            0.0
        },
    }
}

/// How far apart the surfaces of a pair of effective radius
/// `effective_radius_m` still interact: 0 without cohesion, −δ_c for JKR, m.
#[inline]
pub fn cohesive_reach_m(p: &PairParameters, effective_radius_m: f64) -> f64 {
    -interaction_threshold_m(p, effective_radius_m)
}

/// A gap beyond which no cohesive pair with both radii ≤ 1 m interacts, m.
///
/// JKR's cut-off overlap scales as R*^{1/3} at fixed E* and γ (a_c ∝ R*^{2/3},
/// both terms of δ(a_c) ∝ R*^{1/3}), so for R* ≤ 1 m the reach is below its
/// value at R* = 1 m. The 1 % margin keeps rounding of the pair's own reach
/// and overlap far inside the bound. Computing it needs no particle radii, so
/// it holds for spheres inserted later.
pub fn cohesive_gap_bound_m(materials: &MaterialTable) -> f64 {
    1.01 * widest_cohesive_reach_m(materials, 1.0)
}

/// The widest cohesive reach of any material pair for spheres up to
/// `largest_radius_m` (the neighbour search must look that much further), m.
pub fn widest_cohesive_reach_m(materials: &MaterialTable, largest_radius_m: f64) -> f64 {
    let mut reach = 0.0f64;
    for p in &materials.pairs {
        reach = reach.max(cohesive_reach_m(p, largest_radius_m));
    }
    reach
}

/// Hertz elastic energy stored in a contact of overlap `overlap_m` > 0,
/// 8/15 E* √R* δ^{5/2}, J.
#[inline]
pub fn hertz_elastic_energy_j(
    effective_modulus_pa: f64,
    effective_radius_m: f64,
    overlap_m: f64,
) -> f64 {
    8.0 / 15.0 * effective_modulus_pa * effective_radius_m.sqrt() * overlap_m.powf(2.5)
}
