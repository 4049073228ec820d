//! What every sphere-pair task of the contact stage shares: the particle
//! arrays, the pair list and its adjacency, the per-pair state written through
//! [`Disjoint`] views, and the run over contact blocks that gives each block
//! to exactly one task.

use glam::DVec3;
use rayon::prelude::*;

use crate::clump::NO_CLUMP;
use crate::contact::geometry::{spheres_apart, SphereState};
use crate::contact::{ContactModels, StoredHistory};
use crate::material::MaterialTable;
use crate::neighbor::{self, PairEntry};

use super::disjoint::Disjoint;
use super::j_side::{JSide, JSum};

/// Pairs ahead for which the contact stage asks the cache for body j's
/// position (the gain is flat over a wide range of distances).
pub(super) const PREFETCH_AHEAD: usize = 6;

/// The sphere-pair part of the contact stage: read-only particle and list
/// data, and the buffers the tasks write, each element owned by one task.
///
/// The ownership rule (the "block contract" of the unsafe methods): the stage
/// runs one task per contact block of consecutive particles; a block's task
/// handles its particles as body i, and for each of them only the pairs of its
/// run (`i_run`), which partition the list (checked when the adjacency is
/// built). Pair k's history, rolling spring and j slot (`j_slot` is
/// one-to-one) therefore belong to one task, and so do body j's `inside` sum
/// (j in the same block) and `from_previous` sum (j in the next block):
/// `neighbor::j_share_route` sends every other pair to its j slot.
pub(super) struct PairStage<'a> {
    pub pos: &'a [DVec3],
    pub vel: &'a [DVec3],
    pub omg: &'a [DVec3],
    pub rad: &'a [f64],
    pub mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub mat: &'a [u16],
    pub clump: &'a [u32],
    pub pairs: &'a [PairEntry],
    pub i_run: &'a [[u32; 2]],
    j_slot: &'a [u32],
    pub materials: &'a MaterialTable,
    pub models: ContactModels,
    pub dt_s: f64,
    pub gravity_m_per_s2: DVec3,
    /// The list carries elastic–plastic rolling springs.
    pub rolling_springs: bool,
    pub block_shift: u32,
    /// [`crate::contact::geometry::cohesive_gap_bound_m`] of the material table, m.
    pub cohesive_gap_bound_m: f64,
    history: Disjoint<'a, StoredHistory>,
    rolling: Disjoint<'a, DVec3>,
    live: Disjoint<'a, u8>,
    j_side: Disjoint<'a, JSide>,
    sums: Disjoint<'a, JSum>,
}

/// The particle arrays a [`PairStage`] reads.
pub(super) struct SphereArrays<'a> {
    pub pos: &'a [DVec3],
    pub vel: &'a [DVec3],
    pub omg: &'a [DVec3],
    pub rad: &'a [f64],
    pub mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub mat: &'a [u16],
    pub clump: &'a [u32],
}

/// The per-pair buffers a [`PairStage`] writes.
pub(super) struct PairBuffers<'a> {
    pub history: &'a mut [StoredHistory],
    /// Empty without rolling springs.
    pub rolling: &'a mut [DVec3],
    pub j_slot: &'a [u32],
    pub j_live: &'a mut [u8],
    pub j_side: &'a mut [JSide],
    pub sums: &'a mut [JSum],
}

impl<'a> PairStage<'a> {
    /// The stage over `pairs` with their buffers (checked to fit the list).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        particles: SphereArrays<'a>,
        pairs: &'a [PairEntry],
        i_run: &'a [[u32; 2]],
        b: PairBuffers<'a>,
        materials: &'a MaterialTable,
        models: ContactModels,
        dt_s: f64,
        gravity_m_per_s2: DVec3,
        rolling_springs: bool,
        block_shift: u32,
        cohesive_gap_bound_m: f64,
    ) -> Self {
        let SphereArrays {
            pos,
            vel,
            omg,
            rad,
            mass,
            inv_inertia,
            mat,
            clump,
        } = particles;
        assert!(
            b.j_slot.len() == pairs.len()
                && b.j_side.len() == b.j_live.len()
                && b.history.len() == pairs.len()
                && (!rolling_springs || b.rolling.len() == pairs.len())
                && b.sums.len() == 2 * pos.len()
                && i_run.len() == pos.len()
        );
        PairStage {
            pos,
            vel,
            omg,
            rad,
            mass,
            inv_inertia,
            mat,
            clump,
            pairs,
            i_run,
            j_slot: b.j_slot,
            materials,
            models,
            dt_s,
            gravity_m_per_s2,
            rolling_springs,
            block_shift,
            cohesive_gap_bound_m,
            history: Disjoint::new(b.history),
            rolling: Disjoint::new(b.rolling),
            live: Disjoint::new(b.j_live),
            j_side: Disjoint::new(b.j_side),
            sums: Disjoint::new(b.sums),
        }
    }

    /// Whether a cohesive pair with radii `ri`, `rj` at squared distance
    /// `dist2` is beyond every JKR cut-off: its gap exceeds
    /// `cohesive_gap_bound_m` (half of it added to each radius), which bounds
    /// the reach for radii up to 1 m. `evaluate` would give it zero forces and
    /// a cleared history, so the stage treats it as apart: its zero shares are
    /// not added, which keeps every sum's bits (the sums start at +0, and IEEE
    /// addition gives −0 only from two −0 terms).
    #[inline]
    pub(super) fn beyond_cohesive_reach(&self, dist2: f64, ri: f64, rj: f64) -> bool {
        let half = 0.5 * self.cohesive_gap_bound_m;
        ri <= 1.0 && rj <= 1.0 && spheres_apart(dist2, ri + half, rj + half)
    }

    /// Gravity on particle `i`: it acts once on a clump's body, not on its members.
    #[inline]
    pub(super) fn weight(&self, i: usize) -> DVec3 {
        if self.clump[i] == NO_CLUMP {
            self.mass[i] * self.gravity_m_per_s2
        } else {
            DVec3::ZERO
        }
    }

    /// Particle `i`'s state for the contact geometry.
    #[inline(always)]
    pub(super) fn sphere(&self, i: usize) -> SphereState {
        SphereState {
            position_m: self.pos[i],
            velocity_m_per_s: self.vel[i],
            angular_velocity_rad_per_s: self.omg[i],
            radius_m: self.rad[i],
            mass_kg: self.mass[i],
        }
    }

    /// Pair `k`'s stored history.
    ///
    /// # Safety
    /// The block contract (see [`PairStage`]): the caller is the task of the
    /// block of pair k's body i, and holds no other reference to it.
    #[inline]
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn history(&self, k: usize) -> &mut StoredHistory {
        // SAFETY: pair k is the calling task's (the caller's contract)
        unsafe { self.history.get_mut(k) }
    }

    /// Pair `k`'s rolling spring (rolling springs only).
    ///
    /// # Safety
    /// The block contract, as for [`PairStage::history`].
    #[inline]
    pub(super) unsafe fn rolling_spring(&self, k: usize) -> DVec3 {
        // SAFETY: pair k is the calling task's (the caller's contract)
        unsafe { *self.rolling.get_mut(k) }
    }

    /// Set pair `k`'s rolling spring (rolling springs only).
    ///
    /// # Safety
    /// The block contract, as for [`PairStage::history`].
    #[inline]
    pub(super) unsafe fn set_rolling_spring(&self, k: usize, value: DVec3) {
        // SAFETY: pair k is the calling task's (the caller's contract)
        unsafe { self.rolling.write(k, value) }
    }

    /// Hand pair `k` = (i, j)'s share to body j, by its route.
    ///
    /// # Safety
    /// The block contract: the caller is the task of body i's block and k is
    /// in i's run, so k's j slot and (by the route) j's sum are its own.
    #[inline]
    pub(super) unsafe fn hand_to_j(&self, k: usize, i: usize, j: usize, side: JSide) {
        let route = neighbor::j_share_route(i, j, self.block_shift);
        if route == neighbor::J_BUFFERED {
            let slot = self.j_slot[k] as usize;
            // SAFETY: slot k's is the calling task's (the caller's contract)
            unsafe {
                self.live.write(slot, 1);
                self.j_side.write(slot, side);
            }
        } else {
            // SAFETY: route 0 (j in i's block) or 1 (j in the next block):
            // j's sum of that route has the task of i's block as its only
            // writer (the caller's contract)
            unsafe { self.sums.get_mut(2 * j + route).add(&side) };
        }
    }

    /// Mark pair `k` = (i, j) apart this step (a buffered pair's j side is
    /// then skipped by the gather).
    ///
    /// # Safety
    /// The block contract, as for [`PairStage::hand_to_j`].
    #[inline]
    pub(super) unsafe fn apart(&self, k: usize, i: usize, j: usize) {
        if neighbor::j_share_route(i, j, self.block_shift) == neighbor::J_BUFFERED {
            // SAFETY: slot k's is the calling task's (the caller's contract)
            unsafe { self.live.write(self.j_slot[k] as usize, 0) };
        }
    }

    /// Ask the cache for body j's sum of pair (i, j)'s route, ahead of the
    /// write (nothing for a buffered pair).
    #[inline]
    pub(super) fn prefetch_j_sum(&self, i: usize, j: usize) {
        let route = neighbor::j_share_route(i, j, self.block_shift);
        if route != neighbor::J_BUFFERED {
            self.sums.prefetch_write(2 * j + route);
        }
    }

    /// Ask the cache for what pair `k` (of any particle's run) will touch:
    /// body j's position, and body j's sum of the pair's route (no-op past
    /// the end).
    #[inline(always)]
    pub(super) fn prefetch_pair(&self, k: usize) {
        if let Some(e) = self.pairs.get(k) {
            self.prefetch_position(k);
            self.prefetch_j_sum(e.i as usize, e.j as usize);
        }
    }

    /// Hint the cache to load the position of pair `k`'s body j (no-op past
    /// the end).
    #[inline(always)]
    pub(super) fn prefetch_position(&self, k: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            if let Some(x) = self.pairs.get(k).and_then(|e| self.pos.get(e.j as usize)) {
                // SAFETY: a prefetch has no effect on memory; the pointer is valid anyway
                unsafe { _mm_prefetch((x as *const DVec3).cast::<i8>(), _MM_HINT_T0) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = k;
    }
}

/// One contact block's outputs: its particles' force, torque and EDEM
/// rolling-moment sums as body i (weight included).
pub(super) struct BlockOutputs<'o> {
    pub force_n: &'o mut [DVec3],
    pub torque_nm: &'o mut [DVec3],
    pub rolling_moment_nm: &'o mut [f64],
}

/// The work of one contact block.
pub(super) trait BlockTask: Sync {
    /// Evaluate block `block`'s pairs into its outputs.
    ///
    /// # Safety
    /// The block contract: no other call for `block` runs in this stage, so
    /// the task owns the elements [`PairStage`] describes.
    unsafe fn run(&self, block: usize, out: BlockOutputs<'_>);
}

/// Run `task` once per contact block of `block_len` consecutive particles, on
/// the pool's threads, with the block's outputs; `reverse` (a test hook)
/// starts from the last block.
pub(super) fn for_each_block(
    task: &impl BlockTask,
    force_n: &mut [DVec3],
    torque_nm: &mut [DVec3],
    rolling_moment_nm: &mut [f64],
    block_len: usize,
    reverse: bool,
) {
    let tasks = force_n
        .par_chunks_mut(block_len)
        .zip(torque_nm.par_chunks_mut(block_len))
        .zip(rolling_moment_nm.par_chunks_mut(block_len))
        .enumerate();
    let body = |(b, ((force_n, torque_nm), rolling_moment_nm))| {
        let out = BlockOutputs {
            force_n,
            torque_nm,
            rolling_moment_nm,
        };
        // SAFETY: the enumeration visits every block index once, so this is
        // the only call for block b in the stage
        unsafe { task.run(b, out) }
    };
    if reverse {
        tasks.rev().for_each(body);
    } else {
        tasks.for_each(body);
    }
}
