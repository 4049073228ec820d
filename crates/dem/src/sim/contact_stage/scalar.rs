//! Sphere pairs on the scalar law, one contact at a time: cohesion, the
//! elastic–plastic rolling spring, several particle materials without the
//! batch, and the crowded particles of the batched path.

use glam::DVec3;

use crate::contact::geometry::{pair_input, pair_rolling_inertia_kg_m2, spheres_apart};
use crate::contact::{self, StoredHistory};

use super::j_side::JSide;
use super::pairs::{BlockOutputs, BlockTask, PairStage};

/// Particle `i`'s pairs as body i on the scalar law: its weight plus its
/// shares of force, torque and EDEM rolling moment; body j's shares are handed
/// on, the pairs' histories updated.
///
/// # Safety
/// The block contract of [`PairStage`]: the caller is the task of i's block.
#[inline]
pub(super) unsafe fn scalar_particle(s: &PairStage, i: usize) -> (DVec3, DVec3, f64) {
    let mut force = s.weight(i);
    let mut torque = DVec3::ZERO;
    let mut rolling = 0.0;
    let [a, len] = s.i_run[i];
    let body_i = s.sphere(i);
    let mat_i = s.mat[i] as usize;
    let run = a as usize..(a + len) as usize;
    for (k, e) in run.clone().zip(&s.pairs[run]) {
        let j = e.j as usize;
        // SAFETY: k is in i's run, and i is the calling task's (this fn's contract)
        let h = unsafe { s.history(k) };
        let params = s.materials.pair(mat_i, s.mat[j] as usize);
        let d = body_i.position_m - s.pos[j];
        let dist2 = d.length_squared();
        if params.surface_energy_j_per_m2 == 0.0 && spheres_apart(dist2, body_i.radius_m, s.rad[j])
        {
            // SAFETY: as above
            unsafe { s.apart(k, i, j) };
            // most candidates are apart: write the history only if it holds something
            if h.is_active() {
                *h = StoredHistory::default();
            }
            if s.rolling_springs {
                // SAFETY: as above
                unsafe { s.set_rolling_spring(k, DVec3::ZERO) };
            }
            continue;
        }
        if params.surface_energy_j_per_m2 != 0.0
            && body_i.radius_m <= 1.0
            && s.rad[j] <= 1.0
            && spheres_apart(
                dist2,
                body_i.radius_m + 0.5 * s.cohesive_gap_bound_m,
                s.rad[j] + 0.5 * s.cohesive_gap_bound_m,
            )
        {
            // The gap exceeds the bound (half of it added to each radius), so
            // the pair is beyond any JKR cut-off: `evaluate` would return zero forces and
            // a cleared history. Do exactly what that result does below (the
            // zero sums included: adding +0.0 turns a −0.0 into +0.0), without
            // building the pair's kinematics and two cube roots for it.
            // SAFETY: as above
            unsafe { s.hand_to_j(k, i, j, JSide::default()) };
            force += DVec3::ZERO;
            torque += DVec3::ZERO;
            rolling += 0.0;
            *h = StoredHistory::from(&contact::ContactHistory::default());
            if s.rolling_springs {
                // SAFETY: as above
                unsafe { s.set_rolling_spring(k, DVec3::ZERO) };
            }
            continue;
        }
        let body_j = s.sphere(j);
        let mut kin = pair_input(&body_i, &body_j, d, dist2, h.tangential_m).kinematics();
        let old_roll = if s.rolling_springs {
            kin.rolling_inertia_kg_m2 = pair_rolling_inertia_kg_m2(
                &kin,
                s.inv_inertia[i],
                s.inv_inertia[j],
                body_i.mass_kg,
                body_j.mass_kg,
            );
            // SAFETY: as above
            unsafe { s.rolling_spring(k) }
        } else {
            DVec3::ZERO
        };
        let old = h.with_rolling(old_roll);
        let (f, nh) = contact::evaluate(params, &s.models, &kin, &old, s.dt_s);
        let side = JSide {
            force_i_n: f.force_i_n,
            torque_j_nm: f.torque_j_nm,
            rolling_j_nm: f.rolling_j_nm,
        };
        // SAFETY: as above
        unsafe { s.hand_to_j(k, i, j, side) };
        force += f.force_i_n;
        torque += f.torque_i_nm;
        rolling += f.rolling_i_nm;
        *h = StoredHistory::from(&nh);
        if s.rolling_springs {
            // SAFETY: as above
            unsafe { s.set_rolling_spring(k, nh.rolling_nm) };
        }
    }
    (force, torque, rolling)
}

/// Every particle of a block on the scalar law.
pub(super) struct ScalarBlocks<'s, 'a> {
    pub stage: &'s PairStage<'a>,
    pub block_len: usize,
}

impl BlockTask for ScalarBlocks<'_, '_> {
    unsafe fn run(&self, block: usize, out: BlockOutputs<'_>) {
        let first = block * self.block_len;
        for (q, ((f_out, t_out), r_out)) in out
            .force_n
            .iter_mut()
            .zip(out.torque_nm.iter_mut())
            .zip(out.rolling_moment_nm.iter_mut())
            .enumerate()
        {
            // SAFETY: particle first + q is in this block, which is the
            // caller's alone (this fn's contract)
            (*f_out, *t_out, *r_out) = unsafe { scalar_particle(self.stage, first + q) };
        }
    }
}
