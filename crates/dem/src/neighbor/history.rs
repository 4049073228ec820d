//! History carry-over across a rebuild: where in the old list each new
//! contact's history comes from, and the parallel fill of the new lists with
//! the carried histories and the per-slot runs.

use std::mem::MaybeUninit;

use glam::DVec3;

use super::list::{PairEntry, WallEntry};
use super::scan::ChunkOut;
use crate::contact::StoredHistory;

/// History source: no old contact of the same two bodies.
pub(super) const NO_SOURCE: u32 = u32::MAX;
/// History source flag: the old pair had i and j the other way round.
pub(super) const SWAPPED: u32 = 0x8000_0000;

/// The list before this rebuild, in the store order before the re-sort.
#[derive(Clone, Copy)]
pub(super) struct OldList<'a> {
    pub(super) i_run: &'a [[u32; 2]],
    pub(super) wall_run: &'a [[u32; 2]],
    pub(super) pairs: &'a [PairEntry],
    pub(super) walls: &'a [WallEntry],
}

impl OldList<'_> {
    /// Index of the old pair of the old store indices (a, b), or [`NO_SOURCE`].
    /// The new run of a mostly repeats the old run of a in the same order, so
    /// `next` (the old entry after the previous match) is tried first.
    #[inline(always)]
    pub(super) fn pair_source(&self, a: usize, b: u32, next: &mut usize) -> u32 {
        let [st, len] = self.i_run[a];
        let (st, end) = (st as usize, (st + len) as usize);
        if *next < end && self.pairs[*next].j == b {
            *next += 1;
            return (*next - 1) as u32;
        }
        if let Some(k) = (st..end).find(|&k| self.pairs[k].j == b) {
            *next = k + 1;
            return k as u32;
        }
        // stored as (b, a): in the run of b
        let [st, len] = self.i_run[b as usize];
        (st..st + len)
            .find(|&k| self.pairs[k as usize].j as usize == a)
            .map_or(NO_SOURCE, |k| k | SWAPPED)
    }
}

/// The old arrays a new contact's history comes from.
#[derive(Clone, Copy)]
pub(super) struct OldHistory<'a> {
    pub(super) pair_history: &'a [StoredHistory],
    pub(super) pair_rolling: &'a [DVec3],
    pub(super) wall_history: &'a [StoredHistory],
    pub(super) wall_rolling: &'a [DVec3],
    pub(super) rolling: bool,
}

/// (tangential spring, touched flag, rolling spring) of a new contact from
/// source `src` of the old arrays `h`, `r`: only an active history is carried.
/// Fields, not a `StoredHistory`: copying the struct's padding through the
/// stack costs a store-forwarding stall per contact.
#[inline]
fn carried(src: u32, h: &[StoredHistory], r: &[DVec3], rolling: bool) -> (DVec3, bool, DVec3) {
    if src == NO_SOURCE {
        return (DVec3::ZERO, false, DVec3::ZERO);
    }
    let k = (src & !SWAPPED) as usize;
    let roll = if rolling { r[k] } else { DVec3::ZERO };
    let (t, touched) = (h[k].tangential_m, h[k].touched);
    if !(h[k].is_active() || roll != DVec3::ZERO) {
        return (DVec3::ZERO, false, DVec3::ZERO);
    }
    if src & SWAPPED != 0 {
        (-t, touched, -roll)
    } else {
        (t, touched, roll)
    }
}

/// How many contacts ahead `fill` asks for the old history it will read (the
/// sources jump where particles changed cells, which the hardware prefetcher
/// does not follow).
const PREFETCH_AHEAD: usize = 16;

/// Hint that `v[k]` will be read soon (no effect off x86-64 or out of bounds).
#[inline(always)]
fn prefetch<T>(v: &[T], k: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(x) = v.get(k) {
        // SAFETY: a prefetch has no architectural effect; the address is in bounds
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                (x as *const T).cast(),
            )
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (v, k);
}

/// The new lists (uninitialised capacity, written exactly once) and the runs of
/// the slots, for the chunks being filled.
pub(super) struct FillOut<'a> {
    pub(super) pairs: &'a mut [MaybeUninit<PairEntry>],
    pub(super) pair_history: &'a mut [MaybeUninit<StoredHistory>],
    /// Empty unless rolling springs are carried.
    pub(super) pair_rolling: &'a mut [MaybeUninit<DVec3>],
    pub(super) walls: &'a mut [MaybeUninit<WallEntry>],
    pub(super) wall_history: &'a mut [MaybeUninit<StoredHistory>],
    pub(super) wall_rolling: &'a mut [MaybeUninit<DVec3>],
    pub(super) pair_run: &'a mut [[u32; 2]],
    pub(super) wall_run: &'a mut [[u32; 2]],
    /// Index in the whole list of the first pair and wall contact here.
    pub(super) pair_base: u32,
    pub(super) wall_base: u32,
}

/// Write the chunks' contacts, carried histories and runs into their places of
/// the new lists, in parallel (halving the chunk range: no allocation).
pub(super) fn fill(chunks: &[ChunkOut], out: FillOut, old: OldHistory) {
    if chunks.len() > 1 {
        let mid = chunks.len() / 2;
        let (left, right) = chunks.split_at(mid);
        let np: usize = left.iter().map(|c| c.pairs.len()).sum();
        let nw: usize = left.iter().map(|c| c.walls.len()).sum();
        let ns: usize = left.iter().map(|c| c.pair_len.len()).sum();
        let split_roll = if old.rolling { np } else { 0 };
        let split_wall_roll = if old.rolling { nw } else { 0 };
        let (pairs_a, pairs_b) = out.pairs.split_at_mut(np);
        let (ph_a, ph_b) = out.pair_history.split_at_mut(np);
        let (pr_a, pr_b) = out.pair_rolling.split_at_mut(split_roll);
        let (walls_a, walls_b) = out.walls.split_at_mut(nw);
        let (wh_a, wh_b) = out.wall_history.split_at_mut(nw);
        let (wr_a, wr_b) = out.wall_rolling.split_at_mut(split_wall_roll);
        let (run_a, run_b) = out.pair_run.split_at_mut(ns);
        let (wrun_a, wrun_b) = out.wall_run.split_at_mut(ns);
        let a = FillOut {
            pairs: pairs_a,
            pair_history: ph_a,
            pair_rolling: pr_a,
            walls: walls_a,
            wall_history: wh_a,
            wall_rolling: wr_a,
            pair_run: run_a,
            wall_run: wrun_a,
            pair_base: out.pair_base,
            wall_base: out.wall_base,
        };
        let b = FillOut {
            pairs: pairs_b,
            pair_history: ph_b,
            pair_rolling: pr_b,
            walls: walls_b,
            wall_history: wh_b,
            wall_rolling: wr_b,
            pair_run: run_b,
            wall_run: wrun_b,
            pair_base: out.pair_base + np as u32,
            wall_base: out.wall_base + nw as u32,
        };
        rayon::join(|| fill(left, a, old), || fill(right, b, old));
        return;
    }
    let Some(c) = chunks.first() else { return };
    assert!(out.pairs.len() == c.pairs.len() && out.walls.len() == c.walls.len());
    let (h, r) = (old.pair_history, old.pair_rolling);
    for (k, (e, &src)) in c.pairs.iter().zip(&c.pair_src).enumerate() {
        if let Some(&ahead) = c.pair_src.get(k + PREFETCH_AHEAD) {
            prefetch(h, (ahead & !SWAPPED) as usize);
        }
        out.pairs[k].write(*e);
        let (tangential_m, touched, roll) = carried(src, h, r, old.rolling);
        out.pair_history[k].write(StoredHistory {
            tangential_m,
            touched,
        });
        if old.rolling {
            out.pair_rolling[k].write(roll);
        }
    }
    let (h, r) = (old.wall_history, old.wall_rolling);
    for (k, (e, &src)) in c.walls.iter().zip(&c.wall_src).enumerate() {
        out.walls[k].write(*e);
        let (tangential_m, touched, roll) = carried(src, h, r, old.rolling);
        out.wall_history[k].write(StoredHistory {
            tangential_m,
            touched,
        });
        if old.rolling {
            out.wall_rolling[k].write(roll);
        }
    }
    // the runs tile the chunk's part of each list (the contact stage relies on it)
    let mut at = out.pair_base;
    for (run, &len) in out.pair_run.iter_mut().zip(&c.pair_len) {
        *run = [at, len];
        at += len;
    }
    assert_eq!(at as usize, out.pair_base as usize + c.pairs.len());
    let mut at = out.wall_base;
    for (run, &len) in out.wall_run.iter_mut().zip(&c.wall_len) {
        *run = [at, len];
        at += len;
    }
    assert_eq!(at as usize, out.wall_base as usize + c.walls.len());
}
