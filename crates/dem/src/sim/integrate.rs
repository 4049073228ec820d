//! The spheres' half-steps of velocity Verlet and the gather between them:
//! each particle's force sums finished in a fixed order, EDEM's rolling torque
//! per body, the second half kick and (fused, when a step follows) the next
//! step's first half. Clump bodies are integrated in [`crate::clump`].

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use crate::clump::NO_CLUMP;
use crate::contact::{self, ContactForces};
use crate::error::{DemError, Result};
use crate::neighbor::Adjacency;
use crate::particles::ParticleStore;
use crate::tool::ToolBuffers;

use super::contact_stage::{ContactBuffers, JSide, JSum};

/// The first half of a velocity-Verlet step for one particle: kick v and ω by
/// half a step with force `f` and torque `t`, drift x by a whole step; returns
/// the squared displacement from the rebuild reference `x0`. The spheres'
/// first half and the fused gather both call it, so the two give the same bits.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn first_half(
    x: &mut DVec3,
    v: &mut DVec3,
    w: &mut DVec3,
    f: DVec3,
    t: DVec3,
    inv_mass: f64,
    inv_inertia: f64,
    x0: DVec3,
    dt: f64,
) -> f64 {
    let half = 0.5 * dt;
    *v += f * (half * inv_mass);
    *w += t * (half * inv_inertia);
    *x += *v * dt;
    (*x - x0).length_squared()
}

/// The first half-step of every free sphere (clump members are placed from
/// their bodies by the clump stage); returns the largest squared displacement
/// from the rebuild reference `reference_position_m`.
pub(super) fn sphere_first_half(
    p: &mut ParticleStore,
    reference_position_m: &[DVec3],
    dt_s: f64,
) -> f64 {
    p.position_m
        .par_iter_mut()
        .zip(p.velocity_m_per_s.par_iter_mut())
        .zip(p.angular_velocity_rad_per_s.par_iter_mut())
        .zip(p.force_n.par_iter())
        .zip(p.torque_nm.par_iter())
        .zip(p.inv_mass_per_kg.par_iter())
        .zip(p.inv_inertia_per_kg_m2.par_iter())
        .zip(reference_position_m.par_iter())
        .zip(p.clump.par_iter())
        .with_min_len(1024)
        .map(|((((((((x, v), w), f), t), im), ii), x0), &c)| {
            if c != NO_CLUMP {
                return 0.0;
            }
            first_half(x, v, w, *f, *t, *im, *ii, *x0, dt_s)
        })
        .reduce(|| 0.0, f64::max)
}

/// What the gather reads and writes.
pub(super) struct GatherParts<'a> {
    pub particles: &'a mut ParticleStore,
    pub reference_position_m: &'a [DVec3],
    pub adjacency: &'a Adjacency,
    pub contact: &'a mut ContactBuffers,
    /// The tools' forces on the particles; read only when there are tools.
    pub tools: Option<&'a ToolBuffers>,
    pub dt_s: f64,
    pub max_speed_m_per_s: f64,
    /// The step the gather finishes (for the instability message).
    pub step: u64,
}

/// The gather at set-up: the forces of step 0, no kick.
pub(super) fn gather_without_kick(g: &mut GatherParts) -> Result<()> {
    gather::<false>(g, 0.0).map(|_| ())
}

/// The gather and the second half kick of a step.
pub(super) fn gather_and_kick(g: &mut GatherParts) -> Result<()> {
    let half = 0.5 * g.dt_s;
    gather::<false>(g, half).map(|_| ())
}

/// [`gather_and_kick`] fused with the next step's first half of the free
/// spheres (no clumps: the clump stage moves members after the gather);
/// returns the largest squared displacement since the last rebuild, which the
/// next step's neighbour stage needs.
pub(super) fn gather_kick_and_drift(g: &mut GatherParts) -> Result<f64> {
    let half = 0.5 * g.dt_s;
    gather::<true>(g, half)
}

/// Finish each particle's sums in adjacency order (the contact stage left
/// weight + its body-i share in `force_n`/`torque_nm`/`rolling_moment_nm`):
/// pairs as body j, walls, tools; then EDEM's rolling torque per body,
/// implicit in ω (`rolling::constant_torque_implicit`; a clump member hands
/// its moment to its clump instead) and the kick by `half` (s; 0 at set-up);
/// stops with the first unstable particle. With `DRIFT` it also does the
/// next step's first half and returns the largest squared displacement from
/// the rebuild reference (else 0).
fn gather<const DRIFT: bool>(g: &mut GatherParts, half: f64) -> Result<f64> {
    let dt = g.dt_s;
    let reference = g.reference_position_m;
    let p = &mut *g.particles;
    let adj = g.adjacency;
    let ContactBuffers {
        pair_j_side,
        direct_j,
        wall_forces,
    } = &mut *g.contact;
    let pjs: &[JSide] = pair_j_side;
    let wf: &[ContactForces] = wall_forces;
    // time until the next force evaluation sees the spin (EDEM rolling torque)
    let horizon = half + 0.5 * dt;
    let vmax2 = g.max_speed_m_per_s * g.max_speed_m_per_s;
    let bad = AtomicBool::new(false);
    let tools = g
        .tools
        .map(|t| (&t.force_n[..], &t.torque_nm[..], &t.rolling_nm[..]));
    // (the reference positions are only read when drifting; a rebuild has
    // made them by then)
    assert!(!DRIFT || reference.len() == p.len());
    // particle k's `inside` and `from_previous` sums are the pair at 2k
    assert_eq!(direct_j.sums.len(), 2 * p.len());
    let max_disp2 = p
        .force_n
        .par_iter_mut()
        .zip(p.torque_nm.par_iter_mut())
        .zip(p.velocity_m_per_s.par_iter_mut())
        .zip(p.angular_velocity_rad_per_s.par_iter_mut())
        .zip(p.mass_kg.par_iter())
        .zip(p.inv_inertia_per_kg_m2.par_iter())
        .zip(p.clump.par_iter())
        .zip(p.rolling_moment_nm.par_iter_mut())
        .zip(p.position_m.par_iter_mut())
        .zip(p.inv_mass_per_kg.par_iter())
        .zip(direct_j.sums.par_chunks_exact_mut(2))
        .enumerate()
        .with_min_len(1024)
        .map(
            |(k, ((((((((((f, t), v), w), m), ii), c), moment), x), im), sums))| {
                // fixed order: weight + pairs as body i (summed by the contact
                // stage), pairs as body j, walls, tools
                // body j's shares, each part summed in the visiting order: pairs
                // inside its contact block, then pairs from the block before
                // (both by the contact stage), then on from those the buffered
                // pairs (`neighbor::j_share_route`); taking them zeroes them
                // for the next contact stage
                let inside = std::mem::take(&mut sums[0]);
                let mut across: JSum = std::mem::take(&mut sums[1]);
                // an apart pair's side was not written
                let (s0, s1) = (adj.j_start[k] as usize, adj.j_start[k + 1] as usize);
                for (c, &on) in pjs[s0..s1].iter().zip(&adj.j_live[s0..s1]) {
                    if on != 0 {
                        across.add(c);
                    }
                }
                let mut force = *f + (inside.force_n + across.force_n);
                let mut torque = *t + (inside.torque_nm + across.torque_nm);
                let mut rolling = *moment + (inside.rolling_nm + across.rolling_nm);
                let [a, n] = adj.wall_run[k];
                for c in &wf[a as usize..(a + n) as usize] {
                    force += c.force_i_n;
                    torque += c.torque_i_nm;
                    rolling += c.rolling_i_nm;
                }
                if let Some((tf, tt, tr)) = tools {
                    force += tf[k];
                    torque += tt[k];
                    rolling += tr[k];
                }
                if *c == NO_CLUMP {
                    torque += contact::rolling::constant_torque_implicit(
                        *w, torque, *ii, rolling, horizon,
                    );
                }
                // a clump member hands its rolling moment to its clump
                *moment = rolling;
                *f = force;
                *t = torque;
                // (checked from registers: reading v back straight after the
                // store stalled on store forwarding)
                let new_v = *v + force * (half / *m);
                let new_w = *w + torque * (half * *ii);
                let (v_out, w_out) = (v, w);
                (*v_out, *w_out) = (new_v, new_w);
                // written so that NaN counts as too fast
                let ok = new_v.length_squared() <= vmax2 && new_w.is_finite();
                if !ok {
                    bad.store(true, Ordering::Relaxed);
                }
                if DRIFT {
                    // the next step's first half, as `sphere_first_half` does it
                    first_half(x, v_out, w_out, force, torque, *im, *ii, reference[k], dt)
                } else {
                    0.0
                }
            },
        )
        .reduce(|| 0.0, f64::max);
    if bad.load(Ordering::Relaxed) {
        let k = (0..p.len())
            .find(|&k| {
                let ok = p.velocity_m_per_s[k].length_squared() <= vmax2;
                !ok || !p.angular_velocity_rad_per_s[k].is_finite()
            })
            .unwrap_or(0);
        return Err(DemError::Unstable {
            step: g.step,
            particle_id: p.id[k],
            message: format!(
                "has velocity {} m/s, angular velocity {} rad/s (bound {} m/s)",
                p.velocity_m_per_s[k], p.angular_velocity_rad_per_s[k], g.max_speed_m_per_s
            ),
        });
    }
    Ok(max_disp2)
}
