//! Sphere pairs on the scalar law, one contact at a time: cohesion, the
//! elastic–plastic rolling spring, several particle materials without the
//! batch, and the crowded particles of the batched path.

use glam::DVec3;

use crate::contact::geometry::{pair_input, pair_rolling_inertia_kg_m2, spheres_apart};
use crate::contact::jkr::JkrScales;
use crate::contact::{self, StoredHistory};
use crate::material::PairParameters;

use super::j_side::JSide;
use super::pairs::{BlockOutputs, BlockTask, PairStage, PREFETCH_AHEAD};

/// The [`JkrScales`] of the JKR pairs met last, by material pair and R*
/// (a handful of radius pairs per bed): two cube roots per contact spared,
/// the same bits as computing them.
pub(super) struct JkrMemo {
    keys: [(u64, usize); JKR_MEMO_SLOTS],
    scales: [JkrScales; JKR_MEMO_SLOTS],
}

const JKR_MEMO_SLOTS: usize = 8;

impl JkrMemo {
    pub(super) fn new() -> Self {
        JkrMemo {
            // no pair parameters live at address 0
            keys: [(0, 0); JKR_MEMO_SLOTS],
            scales: [JkrScales {
                cutoff_overlap_m: 0.0,
                radius_scale_m: 0.0,
            }; JKR_MEMO_SLOTS],
        }
    }

    /// `JkrScales::of` the pair `p` at effective radius `r_star_m`.
    #[inline]
    pub(super) fn scales(&mut self, p: &PairParameters, r_star_m: f64) -> JkrScales {
        let key = (r_star_m.to_bits(), p as *const PairParameters as usize);
        let slot = ((key.0 ^ (key.0 >> 29) ^ (key.1 as u64 >> 4)) as usize) % JKR_MEMO_SLOTS;
        if self.keys[slot] != key {
            self.keys[slot] = key;
            self.scales[slot] =
                JkrScales::of(p.effective_modulus_pa, r_star_m, p.surface_energy_j_per_m2);
        }
        self.scales[slot]
    }
}

/// Particle `i`'s pairs as body i on the scalar law: its weight plus its
/// shares of force, torque and EDEM rolling moment; body j's shares are handed
/// on, the pairs' histories updated.
///
/// # Safety
/// The block contract of [`PairStage`]: the caller is the task of i's block.
#[inline]
pub(super) unsafe fn scalar_particle(
    s: &PairStage,
    i: usize,
    memo: &mut JkrMemo,
) -> (DVec3, DVec3, f64) {
    let mut force = s.weight(i);
    let mut torque = DVec3::ZERO;
    let mut rolling = 0.0;
    let [a, len] = s.i_run[i];
    let body_i = s.sphere(i);
    let mat_i = s.mat[i] as usize;
    let run = a as usize..(a + len) as usize;
    for (k, e) in run.clone().zip(&s.pairs[run]) {
        let j = e.j as usize;
        // body j's sum is far in memory (a neighbour in the next cell row or
        // layer): ask for it ahead, across the particles' runs
        s.prefetch_pair(k + PREFETCH_AHEAD);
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
            && s.beyond_cohesive_reach(dist2, body_i.radius_m, s.rad[j])
        {
            // SAFETY: as above
            unsafe { s.apart(k, i, j) };
            *h = StoredHistory::default();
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
        let scales = (params.surface_energy_j_per_m2 > 0.0)
            .then(|| memo.scales(params, kin.effective_radius_m));
        let (f, nh) = contact::evaluate_scaled(params, &s.models, &kin, &old, s.dt_s, scales);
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
        let mut memo = JkrMemo::new();
        for (q, ((f_out, t_out), r_out)) in out
            .force_n
            .iter_mut()
            .zip(out.torque_nm.iter_mut())
            .zip(out.rolling_moment_nm.iter_mut())
            .enumerate()
        {
            // SAFETY: particle first + q is in this block, which is the
            // caller's alone (this fn's contract)
            (*f_out, *t_out, *r_out) = unsafe { scalar_particle(self.stage, first + q, &mut memo) };
        }
    }
}
