//! Sphere pairs on the batched laws (Hertz, or EDEM's JKR where a pair is
//! cohesive; EDEM's or LIGGGHTS' constant rolling torque): a block's pairs in
//! range go into batches of [`LANES`] contacts, evaluated together, then
//! summed per particle in run order. A particle with more than [`LANES`] candidates takes the scalar law
//! (the same bits), so that one particle's sum is never split between batches.

use glam::DVec3;

use crate::contact::batch::{BatchRolling, PairBatch, LANES};
use crate::contact::geometry::{effective_radius_m, pair_input, spheres_apart, SphereState};
use crate::contact::StoredHistory;
use crate::material::PairParameters;

use super::j_side::JSide;
use super::pairs::{BlockOutputs, BlockTask, PairStage, PREFETCH_AHEAD};
use super::scalar::{scalar_particle, JkrMemo};

/// The blocks of a stage on the batched laws.
pub(super) struct BatchedBlocks<'s, 'a> {
    pub stage: &'s PairStage<'a>,
    pub rolling_law: BatchRolling,
    /// Some pair is cohesive: the batches take the cohesive kernel.
    pub cohesive: bool,
    /// With one particle material (the common case) every contact has the
    /// same pair parameters, set once per batch instead of once per contact.
    pub uniform: Option<&'a PairParameters>,
    pub block_len: usize,
}

impl BatchedBlocks<'_, '_> {
    /// Evaluate the batch, then sum each pending particle's share (particles
    /// `pending..upto`, whose pairs are all in the batch) in run order into
    /// the block's outputs (the block starts at particle `first`).
    ///
    /// # Safety
    /// The block contract of [`PairStage`]: the caller is the task of the block
    /// that holds the pending particles.
    #[inline]
    unsafe fn flush(
        &self,
        b: &mut PairBatch,
        upto: usize,
        pending: &mut usize,
        first: usize,
        out: &mut BlockOutputs<'_>,
    ) {
        let s = self.stage;
        // body j's sums are scattered: ask for them before the kernel runs,
        // so they are in cache when the shares are added
        for l in 0..b.len {
            let j = s.pairs[b.pair[l] as usize].j as usize;
            s.prefetch_j_sum(b.owner[l] as usize, j);
        }
        if self.cohesive {
            b.evaluate_cohesive(s.dt_s, self.rolling_law);
        } else {
            b.evaluate(s.dt_s, self.rolling_law);
        }
        let mut l = 0;
        for q in *pending..upto {
            let mut force = s.weight(q);
            let mut torque = DVec3::ZERO;
            let mut rolling = 0.0;
            while l < b.len && b.owner[l] as usize == q {
                let f = b.force_i(l);
                force += f;
                torque += b.torque_i(l);
                rolling += b.rolling_i(l);
                let k = b.pair[l] as usize;
                let side = JSide {
                    force_i_n: f,
                    torque_j_nm: b.torque_j(l),
                    rolling_j_nm: b.rolling_j(l),
                };
                // SAFETY: pair k is in the run of q, a particle of the calling
                // task's block (this fn's contract)
                unsafe {
                    s.hand_to_j(k, q, s.pairs[k].j as usize, side);
                    let h = s.history(k);
                    *h = StoredHistory {
                        tangential_m: b.tangential(l),
                        touched: if self.cohesive {
                            b.touched[l]
                        } else {
                            h.touched && b.overlap_m[l] > 0.0
                        },
                    };
                }
                l += 1;
            }
            out.force_n[q - first] = force;
            out.torque_nm[q - first] = torque;
            out.rolling_moment_nm[q - first] = rolling;
        }
        b.len = 0;
        *pending = upto;
    }
}

impl BatchedBlocks<'_, '_> {
    /// Pair `k` = (i, j) at separation `d` into the cohesive batch, or marked
    /// apart: a Hertz pair not touching, or a JKR pair farther than the gap
    /// bound (as the scalar path decides).
    ///
    /// # Safety
    /// The block contract of [`PairStage`]: k is in the run of i, a particle
    /// of the calling task's block.
    #[inline]
    unsafe fn push_cohesive(
        &self,
        b: &mut PairBatch,
        memo: &mut JkrMemo,
        k: usize,
        i: usize,
        (body_i, mat_i): (&SphereState, usize),
        (d, dist2): (glam::DVec3, f64),
    ) {
        let s = self.stage;
        let j = s.pairs[k].j as usize;
        // SAFETY: the caller's contract
        let h = unsafe { s.history(k) };
        let (ri, rj) = (body_i.radius_m, s.rad[j]);
        let params = s.materials.pair(mat_i, s.mat[j] as usize);
        let jkr = params.surface_energy_j_per_m2 != 0.0;
        let apart = if jkr {
            s.beyond_cohesive_reach(dist2, ri, rj)
        } else {
            spheres_apart(dist2, ri, rj)
        };
        if apart {
            // SAFETY: the caller's contract
            unsafe { s.apart(k, i, j) };
            if jkr || h.is_active() {
                *h = StoredHistory::default();
            }
            return;
        }
        let input = pair_input(body_i, &s.sphere(j), d, dist2, h.tangential_m);
        let scales = jkr.then(|| memo.scales(params, effective_radius_m(&input)));
        b.push_cohesive(&input, params, scales, h.touched, k as u32, i as u32);
    }
}

impl BlockTask for BatchedBlocks<'_, '_> {
    unsafe fn run(&self, block: usize, mut out: BlockOutputs<'_>) {
        let s = self.stage;
        let first = block * self.block_len;
        let mut b = PairBatch::default();
        // (no cohesion on the batched laws: the memo stays empty)
        let mut memo = JkrMemo::new();
        if let Some(p) = self.uniform {
            b.fill_parameters(p);
        }
        // particles [pending, i) have their contacts in the batch
        let mut pending = first;
        let count = out.force_n.len();
        for i in first..first + count {
            let [a, len] = s.i_run[i];
            if b.len + len as usize > LANES {
                // SAFETY: the pending particles are this block's (this fn's contract)
                unsafe { self.flush(&mut b, i, &mut pending, first, &mut out) };
            }
            if len as usize > LANES {
                // a crowded particle: one batch per LANES contacts would split its
                // sum, so evaluate it with the scalar law (same bits)
                // SAFETY: particle i is this block's (this fn's contract)
                let (f, t, r) = unsafe { scalar_particle(s, i, &mut memo) };
                out.force_n[i - first] = f;
                out.torque_nm[i - first] = t;
                out.rolling_moment_nm[i - first] = r;
                pending = i + 1;
                continue;
            }
            let body_i = s.sphere(i);
            let mat_i = s.mat[i] as usize;
            for k in a as usize..(a + len) as usize {
                let j = s.pairs[k].j as usize;
                s.prefetch_position(k + PREFETCH_AHEAD);
                // SAFETY: k is in the run of i, a particle of this block (this
                // fn's contract)
                let h = unsafe { s.history(k) };
                let d = body_i.position_m - s.pos[j];
                let dist2 = d.length_squared();
                if self.cohesive {
                    // SAFETY: as above
                    unsafe {
                        self.push_cohesive(&mut b, &mut memo, k, i, (&body_i, mat_i), (d, dist2))
                    };
                    continue;
                }
                if spheres_apart(dist2, body_i.radius_m, s.rad[j]) {
                    // SAFETY: as above
                    unsafe { s.apart(k, i, j) };
                    if h.is_active() {
                        *h = StoredHistory::default();
                    }
                    continue;
                }
                let input = pair_input(&body_i, &s.sphere(j), d, dist2, h.tangential_m);
                let (k, i) = (k as u32, i as u32);
                if self.uniform.is_some() {
                    b.push_kinematics(&input, k, i);
                } else {
                    // no cohesion anywhere, so the pair parameters matter
                    // only when touching
                    b.push(&input, s.materials.pair(mat_i, s.mat[j] as usize), k, i);
                }
            }
        }
        // SAFETY: as for the flushes above
        unsafe { self.flush(&mut b, first + count, &mut pending, first, &mut out) };
    }
}
