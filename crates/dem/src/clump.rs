//! Clumps: rigid bodies made of overlapping spheres (multi-sphere particles).
//!
//! Mass properties come from [`geometry::ClumpTemplate`] (exact for one and
//! two spheres, adaptive quadrature otherwise; its error estimate is kept),
//! expressed in the principal frame, so the inertia tensor is diagonal in the
//! body frame. The member spheres live in the ordinary particle store (every
//! contact law, wall and tool sees them as spheres); they share a body id, so
//! the neighbour search never pairs two spheres of one clump.
//!
//! Integration (velocity Verlet on the body): the half-kicks act on the linear
//! momentum and the world-frame angular momentum L; the orientation drifts by
//! the exact flows of the free-rotor Hamiltonian's three principal parts,
//! composed symmetrically (x ½dt, y ½dt, z dt, y ½dt, x ½dt; the
//! "NO_SQUISH"/Dullweber–Leimkuhler–McLachlan splitting). It is symplectic,
//! conserves L exactly when there is no torque and keeps the kinetic energy
//! error bounded and O(dt²) (ω·dt ≪ 1 in DEM: far below 1e-6).
//!
//! The members' positions and velocities are set from the body after each
//! drift and kick: x_s = X + q·o_s, v_s = V + ω × (q·o_s), ω_s = ω. Each member
//! carries the clump's mass, so a contact's effective mass (and hence its
//! damping and restitution) is the body's, as in EDEM. Gravity acts once on the
//! body.

use glam::{DQuat, DVec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use geometry::ClumpTemplate;

use crate::error::{DemError, Result};
use crate::material::MaterialTable;
use crate::particles::{ParticleStore, SphereSpec};
use crate::rotor4;

pub use crate::particles::NO_CLUMP;

/// One clump as the user places it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClumpSpec {
    /// Index into the simulation's template list.
    pub template: usize,
    /// Centre of mass, m.
    pub position_m: DVec3,
    /// Body (principal) frame → world.
    pub orientation: DQuat,
    pub velocity_m_per_s: DVec3,
    pub angular_velocity_rad_per_s: DVec3,
    pub material: usize,
}

impl ClumpSpec {
    pub fn at(template: usize, position_m: DVec3, orientation: DQuat, material: usize) -> Self {
        ClumpSpec {
            template,
            position_m,
            orientation,
            velocity_m_per_s: DVec3::ZERO,
            angular_velocity_rad_per_s: DVec3::ZERO,
            material,
        }
    }
}

/// The clumps of a simulation, structure of arrays.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ClumpBodies {
    pub templates: Vec<ClumpTemplate>,
    pub template: Vec<u32>,
    pub mass_kg: Vec<f64>,
    /// Principal moments (body x, y, z), kg·m².
    pub principal_inertia_kg_m2: Vec<DVec3>,
    pub position_m: Vec<DVec3>,
    pub orientation: Vec<DQuat>,
    pub velocity_m_per_s: Vec<DVec3>,
    /// World frame, N·m·s.
    pub angular_momentum_nms: Vec<DVec3>,
    /// World frame (derived from L and the orientation), rad/s.
    pub angular_velocity_rad_per_s: Vec<DVec3>,
    /// Stable ids of the members: clump c owns ids first_id[c] .. first_id[c] + count.
    pub first_member_id: Vec<u32>,
    /// Force and torque (about the centre of mass) of the last step.
    pub force_n: Vec<DVec3>,
    pub torque_nm: Vec<DVec3>,
    /// Member sphere indices per clump (CSR, in id order), refreshed after every
    /// permutation of the particle store.
    #[serde(skip)]
    pub(crate) member_start: Vec<u32>,
    #[serde(skip)]
    pub(crate) members: Vec<u32>,
    /// Buffers of [`ClumpBodies::follow_store`], kept between calls.
    #[serde(skip)]
    reorder: ReorderScratch,
}

/// Scratch buffers of a clump renumbering.
#[derive(Clone, Debug, Default)]
struct ReorderScratch {
    new_of_old: Vec<u32>,
    order: Vec<u32>,
    u32s: Vec<u32>,
    f64s: Vec<f64>,
    vectors: Vec<DVec3>,
    quaternions: Vec<DQuat>,
}

impl ClumpBodies {
    pub fn len(&self) -> usize {
        self.template.len()
    }

    pub fn is_empty(&self) -> bool {
        self.template.is_empty()
    }

    /// Member indices of clump `c` (valid after [`ClumpBodies::refresh_members`]).
    #[inline]
    pub fn members_of(&self, c: usize) -> &[u32] {
        &self.members[self.member_start[c] as usize..self.member_start[c + 1] as usize]
    }

    /// Renumber the clumps in the order in which their first members appear in
    /// the particle store (`clump_of`, rewritten), then rebuild the member
    /// lists. After a cell sort of the store this puts the clump arrays in
    /// cell order too, so the clump stage reads members and bodies nearly in
    /// sequence. Each body's arithmetic does not depend on its number, so
    /// the bits of the motion are the same; sums over clumps go in set-up
    /// order ([`ClumpBodies::setup_order`]).
    pub(crate) fn follow_store(&mut self, clump_of: &mut [u32], ids: &[u32]) {
        let n = self.len();
        if n == 0 {
            return;
        }
        let mut r = std::mem::take(&mut self.reorder);
        r.new_of_old.clear();
        r.new_of_old.resize(n, u32::MAX);
        r.order.clear();
        for &c in clump_of.iter() {
            if c != NO_CLUMP && r.new_of_old[c as usize] == u32::MAX {
                r.new_of_old[c as usize] = r.order.len() as u32;
                r.order.push(c);
            }
        }
        assert_eq!(r.order.len(), n, "every clump has a member in the store");
        for c in clump_of.iter_mut().filter(|c| **c != NO_CLUMP) {
            *c = r.new_of_old[*c as usize];
        }
        use crate::particles::reorder as apply;
        let o = &r.order;
        apply(&mut self.template, o, &mut r.u32s);
        apply(&mut self.first_member_id, o, &mut r.u32s);
        apply(&mut self.mass_kg, o, &mut r.f64s);
        apply(&mut self.principal_inertia_kg_m2, o, &mut r.vectors);
        apply(&mut self.position_m, o, &mut r.vectors);
        apply(&mut self.velocity_m_per_s, o, &mut r.vectors);
        apply(&mut self.angular_momentum_nms, o, &mut r.vectors);
        apply(&mut self.angular_velocity_rad_per_s, o, &mut r.vectors);
        apply(&mut self.force_n, o, &mut r.vectors);
        apply(&mut self.torque_nm, o, &mut r.vectors);
        apply(&mut self.orientation, o, &mut r.quaternions);
        self.reorder = r;
        self.refresh_members(clump_of, ids);
    }

    /// Rebuild the member lists from the particles' clump ids and stable ids.
    pub(crate) fn refresh_members(&mut self, clump_of: &[u32], ids: &[u32]) {
        let n = self.len();
        self.member_start.clear();
        self.member_start.resize(n + 1, 0);
        for &c in clump_of {
            if c != NO_CLUMP {
                self.member_start[c as usize + 1] += 1;
            }
        }
        for c in 0..n {
            self.member_start[c + 1] += self.member_start[c];
        }
        self.members.clear();
        self.members.resize(self.member_start[n] as usize, u32::MAX);
        for (k, &c) in clump_of.iter().enumerate() {
            if c != NO_CLUMP {
                let slot =
                    self.member_start[c as usize] + (ids[k] - self.first_member_id[c as usize]);
                self.members[slot as usize] = k as u32;
            }
        }
    }

    /// Clump indices in set-up order. [`ClumpBodies::follow_store`] renumbers
    /// the clumps; their first member ids, given at set-up in clump order,
    /// keep that order.
    pub fn setup_order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_unstable_by_key(|&c| self.first_member_id[c]);
        order
    }

    /// Each clump's number in set-up order (its index until the first
    /// renumbering): a stable clump id for outputs.
    pub fn setup_numbers(&self) -> Vec<u32> {
        let mut number = vec![0; self.len()];
        for (rank, c) in self.setup_order().into_iter().enumerate() {
            number[c] = rank as u32;
        }
        number
    }

    /// Angular velocity (world) from L and the orientation.
    #[inline]
    pub fn omega_of(&self, c: usize) -> DVec3 {
        angular_velocity(
            self.orientation[c],
            self.angular_momentum_nms[c],
            self.principal_inertia_kg_m2[c],
        )
    }

    /// Translational + rotational kinetic energy of all clumps, J.
    pub fn kinetic_energy_j(&self) -> f64 {
        let mut e = 0.0;
        for c in self.setup_order() {
            e += 0.5 * self.mass_kg[c] * self.velocity_m_per_s[c].length_squared()
                + 0.5 * self.angular_velocity_rad_per_s[c].dot(self.angular_momentum_nms[c]);
        }
        e
    }
}

/// World angular velocity of a body with principal moments `inertia` (body
/// frame), orientation `q` (body → world) and world angular momentum `l`.
#[inline]
pub(crate) fn angular_velocity(q: DQuat, l_world: DVec3, inertia: DVec3) -> DVec3 {
    q * ((q.inverse() * l_world) / inertia)
}

/// World angular momentum from a world angular velocity.
#[inline]
pub(crate) fn angular_momentum(q: DQuat, omega_world: DVec3, inertia: DVec3) -> DVec3 {
    q * ((q.inverse() * omega_world) * inertia)
}

/// Orientation after a torque-free drift of `dt` with world angular momentum
/// `l_world` held fixed (symmetric splitting of the free rotor, see module doc).
#[inline]
pub(crate) fn free_rotation(q: DQuat, l_world: DVec3, inertia: DVec3, dt: f64) -> DQuat {
    let (mut w, mut x, mut y, mut z) = (q.w, q.x, q.y, q.z);
    let lb = q.inverse() * l_world;
    let mut l = [lb.x, lb.y, lb.z];
    // reciprocals up front: three independent divisions instead of five chained ones
    let inv = inertia.recip();
    let i = [inv.x, inv.y, inv.z];
    let half = 0.5 * dt;
    // each sub-step turns the body about one principal axis: q ← q·(s e_k, c)
    // and the body-frame L turns the other way (written out: both are sparse)
    for (k, h) in [(0, half), (1, half), (2, dt), (1, half), (0, half)] {
        let theta = l[k] * i[k] * h;
        if theta == 0.0 {
            continue;
        }
        let (s, c) = half_angle_sin_cos(theta);
        let (ct, st) = (c * c - s * s, 2.0 * s * c);
        match k {
            0 => {
                (w, x, y, z) = (w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s);
                (l[1], l[2]) = (l[1] * ct + l[2] * st, l[2] * ct - l[1] * st);
            }
            1 => {
                (w, x, y, z) = (w * c - y * s, x * c - z * s, y * c + w * s, z * c + x * s);
                (l[0], l[2]) = (l[0] * ct - l[2] * st, l[2] * ct + l[0] * st);
            }
            _ => {
                (w, x, y, z) = (w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s);
                (l[0], l[1]) = (l[0] * ct + l[1] * st, l[1] * ct - l[0] * st);
            }
        }
    }
    DQuat::from_xyzw(x, y, z, w).normalize()
}

/// Member data of one sphere: (clump, body id, body-frame offset, clump mass, smallest moment).
pub(crate) type MemberData = (u32, u32, DVec3, f64, f64);

/// Expand free spheres + clumps into the sphere list (free spheres first, then
/// each clump's members in template order), the clump bodies and the member
/// data of each member sphere (in the same order as the members in the list).
pub(crate) fn clump_members(
    free: &[SphereSpec],
    templates: &[ClumpTemplate],
    specs: &[ClumpSpec],
    materials: &MaterialTable,
) -> Result<(Vec<SphereSpec>, ClumpBodies, Vec<MemberData>)> {
    let mut spheres = free.to_vec();
    let mut bodies = ClumpBodies {
        templates: templates.to_vec(),
        ..ClumpBodies::default()
    };
    let mut members = Vec::new();
    for (t, tpl) in templates.iter().enumerate() {
        if tpl.spheres_body.is_empty() {
            return Err(DemError::invalid(
                format!("clump template {t}"),
                "has no spheres",
            ));
        }
        let m = tpl.principal_moments_per_density;
        if !(tpl.volume_m3 > 0.0 && m.min_element() > 0.0 && m.is_finite()) {
            return Err(DemError::invalid(
                format!("clump template {t}"),
                "has no positive volume and inertia",
            ));
        }
    }
    for (c, s) in specs.iter().enumerate() {
        let field = |f: &str| format!("clump {c} {f}");
        let Some(tpl) = templates.get(s.template) else {
            return Err(DemError::invalid(
                field("template"),
                format!("{} (no such template)", s.template),
            ));
        };
        crate::particles::check_body_state(
            &field,
            [
                s.position_m,
                s.velocity_m_per_s,
                s.angular_velocity_rad_per_s,
            ],
            s.material,
            materials,
        )?;
        if !s.orientation.is_finite() || (s.orientation.length() - 1.0).abs() > 1e-9 {
            return Err(DemError::invalid(
                field("orientation"),
                "is not a unit quaternion",
            ));
        }
        let rho = materials.materials[s.material].density_kg_per_m3;
        let mass = rho * tpl.volume_m3;
        let inertia = rho * tpl.principal_moments_per_density;
        let q = s.orientation;
        let first_id = spheres.len() as u32;
        let clump = c as u32;
        bodies.template.push(s.template as u32);
        bodies.mass_kg.push(mass);
        bodies.principal_inertia_kg_m2.push(inertia);
        bodies.position_m.push(s.position_m);
        bodies.orientation.push(q);
        bodies.velocity_m_per_s.push(s.velocity_m_per_s);
        bodies.angular_momentum_nms.push(angular_momentum(
            q,
            s.angular_velocity_rad_per_s,
            inertia,
        ));
        bodies
            .angular_velocity_rad_per_s
            .push(s.angular_velocity_rad_per_s);
        bodies.first_member_id.push(first_id);
        bodies.force_n.push(DVec3::ZERO);
        bodies.torque_nm.push(DVec3::ZERO);
        for &(offset, radius) in &tpl.spheres_body {
            let r = q * offset;
            spheres.push(SphereSpec {
                position_m: s.position_m + r,
                velocity_m_per_s: s.velocity_m_per_s + s.angular_velocity_rad_per_s.cross(r),
                angular_velocity_rad_per_s: s.angular_velocity_rad_per_s,
                radius_m: radius,
                material: s.material,
            });
            members.push((clump, first_id, offset, mass, inertia.min_element()));
        }
    }
    Ok((spheres, bodies, members))
}

/// What the clump stage needs to know of the step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ClumpStep {
    pub dt_s: f64,
    pub gravity_m_per_s2: DVec3,
    /// A body faster than this stops the run as unstable.
    pub max_speed_m_per_s: f64,
    /// The step being finished (for the instability message).
    pub step: u64,
}

/// First half kick and drift of every clump, then its members are placed.
/// Returns the largest squared member displacement from the rebuild
/// reference `reference_position_m`.
pub(crate) fn clump_first_half(
    c: &mut ClumpBodies,
    p: &mut ParticleStore,
    reference_position_m: &[DVec3],
    dt_s: f64,
) -> f64 {
    if c.is_empty() {
        return 0.0;
    }
    let dt = dt_s;
    let half = 0.5 * dt;
    // groups of four: the rotor runs four clumps side by side (`rotor4`,
    // the same bits as one at a time)
    const G: usize = rotor4::LANES;
    c.position_m
        .par_chunks_mut(G)
        .zip(c.orientation.par_chunks_mut(G))
        .zip(c.velocity_m_per_s.par_chunks_mut(G))
        .zip(c.angular_momentum_nms.par_chunks_mut(G))
        .zip(c.angular_velocity_rad_per_s.par_chunks_mut(G))
        .zip(c.force_n.par_chunks(G))
        .zip(c.torque_nm.par_chunks(G))
        .zip(c.mass_kg.par_chunks(G))
        .zip(c.principal_inertia_kg_m2.par_chunks(G))
        .with_min_len(128)
        .for_each(|((((((((x, q), v), l), w), f), t), m), i)| {
            for k in 0..x.len() {
                v[k] += f[k] * (half / m[k]);
                l[k] += t[k] * half;
                x[k] += v[k] * dt;
            }
            if let (Ok(q4), Ok(l4), Ok(i4)) = (
                <&[DQuat; G]>::try_from(&q[..]),
                <&[DVec3; G]>::try_from(&l[..]),
                <&[DVec3; G]>::try_from(i),
            ) {
                let (q_new, w_new) = rotor4::rotate_lanes(q4, l4, i4, dt);
                q.copy_from_slice(&q_new);
                w.copy_from_slice(&w_new);
            } else {
                for k in 0..x.len() {
                    q[k] = free_rotation(q[k], l[k], i[k], dt);
                    w[k] = angular_velocity(q[k], l[k], i[k]);
                }
            }
        });
    place_members::<true>(c, p, reference_position_m)
}

/// Set the members' velocities (and with `POSITIONS` their positions) from
/// their bodies; returns the largest squared displacement from the rebuild
/// reference.
fn place_members<const POSITIONS: bool>(
    c: &ClumpBodies,
    p: &mut ParticleStore,
    reference_position_m: &[DVec3],
) -> f64 {
    p.position_m
        .par_iter_mut()
        .zip(p.velocity_m_per_s.par_iter_mut())
        .zip(p.angular_velocity_rad_per_s.par_iter_mut())
        .zip(p.clump.par_iter())
        .zip(p.body_offset_m.par_iter())
        .zip(reference_position_m.par_iter())
        .with_min_len(2048)
        .map(|(((((x, v), w), &k), o), x0)| {
            if k == NO_CLUMP {
                return 0.0;
            }
            let k = k as usize;
            let r = c.orientation[k] * *o;
            if POSITIONS {
                *x = c.position_m[k] + r;
            }
            let omega = c.angular_velocity_rad_per_s[k];
            *v = c.velocity_m_per_s[k] + omega.cross(r);
            *w = omega;
            (*x - *x0).length_squared()
        })
        .reduce(|| 0.0, f64::max)
}

/// The members' velocities from their bodies, positions untouched (what
/// [`clump_forces_kick_and_place`] adds to the kick).
pub(crate) fn place_member_velocities(
    c: &ClumpBodies,
    p: &mut ParticleStore,
    reference_position_m: &[DVec3],
) {
    if !c.is_empty() {
        place_members::<false>(c, p, reference_position_m);
    }
}

/// Sum the members' forces into each clump (gravity once on the body), no
/// kick: the forces of step 0 at set-up.
pub(crate) fn sum_clump_forces(
    c: &mut ClumpBodies,
    p: &ParticleStore,
    s: &ClumpStep,
) -> Result<()> {
    clump_forces(c, p, s, 0.0)
}

/// Sum the members' forces into each clump and apply the second half-step.
/// The members' velocities are left as they were: the next step's first half
/// places every member from its body (the spheres' first half leaves members
/// alone), so `run` skips the placing for every step but its last, with the
/// same bits.
pub(crate) fn clump_forces_and_kick(
    c: &mut ClumpBodies,
    p: &ParticleStore,
    s: &ClumpStep,
) -> Result<()> {
    clump_forces(c, p, s, 0.5 * s.dt_s)
}

/// [`clump_forces_and_kick`], then the members' velocities from their bodies
/// (for a caller that looks at them after the step).
pub(crate) fn clump_forces_kick_and_place(
    c: &mut ClumpBodies,
    p: &mut ParticleStore,
    reference_position_m: &[DVec3],
    s: &ClumpStep,
) -> Result<()> {
    if c.is_empty() {
        return Ok(());
    }
    clump_forces_and_kick(c, p, s)?;
    place_members::<false>(c, p, reference_position_m);
    Ok(())
}

/// Sum the members' forces into each clump and kick by `half` (s).
fn clump_forces(c: &mut ClumpBodies, p: &ParticleStore, s: &ClumpStep, half: f64) -> Result<()> {
    if c.is_empty() {
        return Ok(());
    }
    // time until the next force evaluation sees the spin (as in the gather)
    let horizon = half + 0.5 * s.dt_s;
    let g = s.gravity_m_per_s2;
    let vmax = s.max_speed_m_per_s;
    let (start, members) = (&c.member_start, &c.members);
    c.force_n
        .par_iter_mut()
        .zip(c.torque_nm.par_iter_mut())
        .zip(c.velocity_m_per_s.par_iter_mut())
        .zip(c.angular_momentum_nms.par_iter_mut())
        .zip(c.angular_velocity_rad_per_s.par_iter_mut())
        .zip(c.position_m.par_iter())
        .zip(c.orientation.par_iter())
        .zip(c.mass_kg.par_iter())
        .zip(c.principal_inertia_kg_m2.par_iter())
        .enumerate()
        .with_min_len(512)
        .for_each(|(k, ((((((((f, t), v), l), w), x), q), m), i))| {
            let mut force = *m * g;
            let mut torque = DVec3::ZERO;
            let mut moment = 0.0;
            for &member in &members[start[k] as usize..start[k + 1] as usize] {
                let m = member as usize;
                let fs = p.force_n[m];
                force += fs;
                torque += (p.position_m[m] - *x).cross(fs) + p.torque_nm[m];
                moment += p.rolling_moment_nm[m];
            }
            if moment > 0.0 {
                // EDEM's rolling torque once per body, backward Euler in the
                // spin as for spheres (`rolling::constant_torque_implicit`):
                // stick if the torque that stops the body by the next force
                // evaluation is within the summed moment, else −M along the
                // trial spin. With a full inertia tensor this is the same rule
                // written with angular momentum.
                let l_trial = *l + torque * horizon;
                let stop = -l_trial / horizon;
                torque += if stop.length() <= moment {
                    stop
                } else {
                    angular_velocity(*q, l_trial, *i).normalize_or_zero() * -moment
                };
            }
            *f = force;
            *t = torque;
            *v += force * (half / *m);
            *l += torque * half;
            *w = angular_velocity(*q, *l, *i);
        });
    // the first unstable clump in set-up order (the numbering changes)
    if let Some(k) = (0..c.len())
        .filter(|&k| {
            let ok = c.velocity_m_per_s[k].length() <= vmax
                && c.angular_velocity_rad_per_s[k].is_finite();
            !ok
        })
        .min_by_key(|&k| c.first_member_id[k])
    {
        let first = c.first_member_id[k];
        return Err(DemError::Unstable {
            step: s.step,
            particle_id: first,
            message: format!(
                "(first sphere of clump {k}): clump velocity {} m/s, angular velocity {} rad/s (bound {vmax} m/s)",
                c.velocity_m_per_s[k], c.angular_velocity_rad_per_s[k]
            ),
        });
    }
    Ok(())
}

/// Below this |θ/2| the series of [`half_angle_series`] is exact to rounding.
pub(crate) const HALF_ANGLE_SERIES_LIMIT: f64 = 0.005;

/// sin and cos of θ/2. DEM steps turn by tiny angles (ω·dt ~ 1e-4), where
/// the series to (θ/2)⁵ is exact to rounding (next term < 1e-19 for |θ| < 0.01)
/// and several times cheaper than `sin_cos`, which is needed five times per
/// clump and step.
#[inline]
pub(crate) fn half_angle_sin_cos(theta: f64) -> (f64, f64) {
    let h = 0.5 * theta;
    if h.abs() < HALF_ANGLE_SERIES_LIMIT {
        half_angle_series(theta)
    } else {
        h.sin_cos()
    }
}

/// The series of [`half_angle_sin_cos`] (for |θ/2| < [`HALF_ANGLE_SERIES_LIMIT`]).
#[inline(always)]
pub(crate) fn half_angle_series(theta: f64) -> (f64, f64) {
    // the coefficients as products: a division by a constant stays a division
    // (1/6 is not exact), ten per clump and step in the rotor's dependent chain
    const C6: f64 = 1.0 / 6.0;
    const C12: f64 = 1.0 / 12.0;
    const C20: f64 = 1.0 / 20.0;
    const C30: f64 = 1.0 / 30.0;
    let h = 0.5 * theta;
    let h2 = h * h;
    (
        h * (1.0 - h2 * C6 * (1.0 - h2 * C20)),
        1.0 - h2 * 0.5 * (1.0 - h2 * C12 * (1.0 - h2 * C30)),
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn half_angle_series_matches_the_library_on_both_branches() {
        for &t in &[1e-9, 3e-5, 1e-3, 0.0099, 0.0101, 0.3, -2.0] {
            let (s, c) = super::half_angle_sin_cos(t);
            assert!(
                (s - (0.5 * t).sin()).abs() < 1e-17 && (c - (0.5 * t).cos()).abs() < 2e-16,
                "{t}"
            );
        }
    }

    /// The splitting written with library quaternion products (the reference
    /// for the sparse, written-out version).
    fn free_rotation_reference(
        q: glam::DQuat,
        l_world: glam::DVec3,
        inertia: glam::DVec3,
        dt: f64,
    ) -> glam::DQuat {
        use glam::{DQuat, DVec3};
        let mut q = q;
        let mut lb = q.inverse() * l_world;
        for (axis, h) in [
            (0, 0.5 * dt),
            (1, 0.5 * dt),
            (2, dt),
            (1, 0.5 * dt),
            (0, 0.5 * dt),
        ] {
            let (e, lk, ik) = match axis {
                0 => (DVec3::X, lb.x, inertia.x),
                1 => (DVec3::Y, lb.y, inertia.y),
                _ => (DVec3::Z, lb.z, inertia.z),
            };
            let r = DQuat::from_axis_angle(e, lk / ik * h);
            q *= r;
            lb = r.inverse() * lb;
        }
        q.normalize()
    }

    #[test]
    fn written_out_splitting_equals_the_quaternion_products() {
        let inertia = glam::DVec3::new(1.0, 2.5, 3.0) * 1e-6;
        let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.4, -1.1, 2.0);
        for &dt in &[1e-5, 1e-3, 0.05] {
            let l = glam::DVec3::new(3e-6, -1e-5, 2e-5);
            let a = super::free_rotation(q, l, inertia, dt);
            let b = free_rotation_reference(q, l, inertia, dt);
            assert!((a - b).length() < 1e-14, "{dt}: {a} vs {b}");
        }
    }

    use super::*;

    fn kinetic(q: DQuat, l: DVec3, inertia: DVec3) -> f64 {
        0.5 * angular_velocity(q, l, inertia).dot(l)
    }

    #[test]
    fn torque_free_asymmetric_top_keeps_energy_and_momentum() {
        let inertia = DVec3::new(1.0, 2.0, 3.0) * 1e-6;
        // spinning near the intermediate axis: the unstable, tumbling case
        let q0 = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.2, 0.7);
        let omega0 = q0 * DVec3::new(0.5, 20.0, 1.0);
        let l = angular_momentum(q0, omega0, inertia);
        let e0 = kinetic(q0, l, inertia);
        let dt = 1e-4;
        let mut q = q0;
        let mut worst: f64 = 0.0;
        let mut turned = false;
        for _ in 0..10_000 {
            q = free_rotation(q, l, inertia, dt);
            worst = worst.max((kinetic(q, l, inertia) / e0 - 1.0).abs());
            let w = angular_velocity(q, l, inertia);
            if (q.inverse() * w).y < 0.0 {
                turned = true;
            }
            // L(ω) must reproduce the stored L
            assert!((angular_momentum(q, w, inertia) - l).length() <= 1e-12 * l.length());
        }
        assert!(
            turned,
            "the intermediate-axis spin must flip within the run"
        );
        assert!(worst < 1e-6, "kinetic energy drift {worst}");
    }

    #[test]
    fn symmetric_top_precesses_at_the_euler_rate() {
        // I1 = I2 = 1, I3 = 2: by Euler's equations the body-frame ω turns about e3
        // at Ω = (I3 − I1)/I1 · ω3, counter-clockwise for I3 > I1
        let inertia = DVec3::new(1.0, 1.0, 2.0);
        let w_body = DVec3::new(0.1, 0.0, 2.0);
        let q0 = DQuat::IDENTITY;
        let l = angular_momentum(q0, w_body, inertia);
        let rate = (2.0 - 1.0) / 1.0 * 2.0;
        let dt = 1e-3;
        let mut q = q0;
        let steps = 1000;
        for _ in 0..steps {
            q = free_rotation(q, l, inertia, dt);
        }
        let wb = q.inverse() * angular_velocity(q, l, inertia);
        let angle = wb.y.atan2(wb.x);
        let expected = rate * dt * steps as f64;
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        assert!(wrap(angle - expected).abs() < 1e-5, "{angle} vs {expected}");
        assert!((wb.z - 2.0).abs() < 1e-12);
    }
}
