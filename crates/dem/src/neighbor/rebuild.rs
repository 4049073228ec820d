//! One rebuild of the candidate list: the grid and counting sort, the optional
//! re-sort of the particle store, the chunked scan and the fill of the new
//! lists with their carried histories; plus the reusable buffers it keeps.

use glam::DVec3;
use rayon::prelude::*;

use super::adjacency::Adjacency;
use super::grid::{Grid, Sorted, PAD};
use super::history::{fill, FillOut, OldHistory, OldList, SWAPPED};
use super::list::{headroom, overwritten, room, ContactList, PairEntry, WallEntry};
use super::scan::{scan_chunk, ChunkOut, ScanInput};
use crate::contact::StoredHistory;
use crate::particles::{ParticleStore, PermuteScratch};
use crate::wall::Wall;

/// Number of candidate-generation chunks: fixed, so results never depend on threads.
const CHUNKS: usize = 64;

/// Initial length of a chunk's per-particle candidate buffer (it grows, rarely,
/// when a particle's stencil holds more spheres than that).
const HITS_START: usize = 256;

/// Reusable buffers of the neighbour search.
#[derive(Clone, Debug, Default)]
pub(crate) struct NeighborScratch {
    cell_of: Vec<u32>,
    pub(super) cell_start: Vec<u32>,
    /// Cells in x, y, z of the last rebuild's grid.
    pub(super) dims: [usize; 3],
    /// Slot (cell order) → store index before this rebuild's re-sort.
    pub(super) order: Vec<u32>,
    /// Store index → slot (inverse of `order`; only filled when the store is not re-sorted).
    slot_of: Vec<u32>,
    cursor: Vec<u32>,
    /// Position, radius and body in slot order, so the stencil scans contiguous
    /// memory; [`PAD`] entries past the end let the vector scan load whole groups.
    pub(super) sorted: Sorted,
    chunks: Vec<ChunkOut>,
    /// Runs of the new lists per slot (only used when the store is not re-sorted;
    /// then they are moved to store order).
    slot_pair_run: Vec<[u32; 2]>,
    slot_wall_run: Vec<[u32; 2]>,
    // the previous list, kept for the history carry-over (swapped, never copied)
    prev_pairs: Vec<PairEntry>,
    prev_pair_history: Vec<StoredHistory>,
    prev_pair_rolling: Vec<DVec3>,
    prev_walls: Vec<WallEntry>,
    prev_wall_history: Vec<StoredHistory>,
    prev_wall_rolling: Vec<DVec3>,
    permute: PermuteScratch,
}

/// Reserve room for `pairs` candidates up front: untouched capacity costs no
/// resident memory, and it spares the transient old+new copies of growing lists.
pub(crate) fn reserve(list: &mut ContactList, s: &mut NeighborScratch, pairs: usize, walls: usize) {
    list.pairs.reserve(pairs.saturating_sub(list.pairs.len()));
    list.pair_history
        .reserve(pairs.saturating_sub(list.pair_history.len()));
    list.walls.reserve(walls.saturating_sub(list.walls.len()));
    list.wall_history
        .reserve(walls.saturating_sub(list.wall_history.len()));
    ensure_chunks(s);
    for c in s.chunks.iter_mut() {
        c.pairs.reserve(pairs / CHUNKS + 16);
        c.pair_src.reserve(pairs / CHUNKS + 16);
    }
    s.prev_pairs.reserve(pairs);
    s.prev_pair_history.reserve(pairs);
}

fn ensure_chunks(s: &mut NeighborScratch) {
    if s.chunks.len() != CHUNKS {
        s.chunks = vec![ChunkOut::default(); CHUNKS];
        for c in s.chunks.iter_mut() {
            c.hits.resize(HITS_START, 0);
        }
    }
}

/// Rebuild the candidate list from current positions.
/// `extra_m` = skin + largest cohesive gap; `sort` reorders the particle store by
/// cell; `rolling` = the list carries elastic–plastic rolling springs; `adjacency`
/// describes the current (old) list on entry, used to find each new pair's
/// history, and the new list on return.
///
/// History carry-over: a new pair (a, b) keeps the history of the old pair of the
/// same two particles. The old list is grouped by body i, so the old pair is found
/// by a short scan of the old run of a (or of b, with the sign flipped). This is
/// a pure per-pair lookup, so it runs in parallel and its result does not depend
/// on the thread count.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rebuild(
    particles: &mut ParticleStore,
    walls: &[Wall],
    list: &mut ContactList,
    s: &mut NeighborScratch,
    adjacency: &mut Adjacency,
    extra_m: f64,
    sort: bool,
    rolling: bool,
) {
    let n = particles.len();
    // keep the old list for the carry-over; the new one is built in the old buffers
    std::mem::swap(&mut list.pairs, &mut s.prev_pairs);
    std::mem::swap(&mut list.pair_history, &mut s.prev_pair_history);
    std::mem::swap(&mut list.pair_rolling, &mut s.prev_pair_rolling);
    std::mem::swap(&mut list.walls, &mut s.prev_walls);
    std::mem::swap(&mut list.wall_history, &mut s.prev_wall_history);
    std::mem::swap(&mut list.wall_rolling, &mut s.prev_wall_rolling);
    let has_old = !s.prev_pairs.is_empty() || !s.prev_walls.is_empty();
    if has_old {
        assert!(
            adjacency.i_run.len() == n && adjacency.wall_run.len() == n,
            "the adjacency must describe the current contact list"
        );
    }
    list.pairs.clear();
    list.pair_history.clear();
    list.pair_rolling.clear();
    list.walls.clear();
    list.wall_history.clear();
    list.wall_rolling.clear();
    if n == 0 {
        adjacency.build(0, list);
        return;
    }
    // --- grid
    let (r_max, lo, hi) = particles
        .radius_m
        .par_iter()
        .zip(particles.position_m.par_iter())
        .with_min_len(4096)
        .fold(
            || {
                (
                    0.0f64,
                    DVec3::splat(f64::INFINITY),
                    DVec3::splat(f64::NEG_INFINITY),
                )
            },
            |(r, lo, hi), (&ri, x)| (r.max(ri), lo.min(*x), hi.max(*x)),
        )
        .reduce(
            || {
                (
                    0.0f64,
                    DVec3::splat(f64::INFINITY),
                    DVec3::splat(f64::NEG_INFINITY),
                )
            },
            |a, b| (a.0.max(b.0), a.1.min(b.1), a.2.max(b.2)),
        );
    let mut cell = 2.0 * r_max + extra_m;
    let span = (hi - lo).max(DVec3::splat(1e-12));
    // keep the grid at most ~2 cells per particle
    loop {
        let dims = (span / cell).floor() + DVec3::ONE;
        if dims.x * dims.y * dims.z <= (2 * n + 64) as f64 {
            break;
        }
        cell *= 1.26;
    }
    let dims = ((span / cell).floor() + DVec3::ONE).as_uvec3();
    let (nx, ny, nz) = (dims.x as usize, dims.y as usize, dims.z as usize);
    let n_cells = nx * ny * nz;
    s.dims = [nx, ny, nz];
    let inv = 1.0 / cell;
    s.cell_of.clear();
    s.cell_of
        .par_extend(particles.position_m.par_iter().with_min_len(4096).map(|x| {
            // x ≥ lo, so truncation is the floor (without a libm call)
            let c = (*x - lo) * inv;
            let cx = (c.x as usize).min(nx - 1);
            let cy = (c.y as usize).min(ny - 1);
            let cz = (c.z as usize).min(nz - 1);
            ((cz * ny + cy) * nx + cx) as u32
        }));
    // counting sort by cell (stable: a cell's particles in store order)
    s.cell_start.clear();
    s.cell_start.resize(n_cells + 1, 0);
    for &c in &s.cell_of {
        s.cell_start[c as usize + 1] += 1;
    }
    for k in 0..n_cells {
        s.cell_start[k + 1] += s.cell_start[k];
    }
    overwritten(&mut s.order, n);
    s.cursor.clear();
    s.cursor.extend_from_slice(&s.cell_start[..n_cells]);
    if sort {
        for (k, &c) in s.cell_of.iter().enumerate() {
            let at = &mut s.cursor[c as usize];
            s.order[*at as usize] = k as u32;
            *at += 1;
        }
    } else {
        overwritten(&mut s.slot_of, n);
        for ((k, &c), slot) in s.cell_of.iter().enumerate().zip(&mut s.slot_of) {
            let at = &mut s.cursor[c as usize];
            s.order[*at as usize] = k as u32;
            *slot = *at;
            *at += 1;
        }
    }
    if sort {
        // afterwards store index == slot; `order` still maps slot → old index
        particles.permute(&s.order, &mut s.permute);
    }
    {
        let order = &s.order;
        let (pos, rad, body) = (&particles.position_m, &particles.radius_m, &particles.body);
        let store = |k: usize| if sort { k } else { order[k] as usize };
        let q = &mut s.sorted;
        // every slot is overwritten: resize only when n changed (the padding stays)
        if q.x.len() != n + PAD {
            for v in [&mut q.x, &mut q.y, &mut q.z, &mut q.r] {
                v.clear();
                v.resize(n + PAD, 0.0);
            }
            q.body.clear();
            q.body.resize(n + PAD, u32::MAX);
        }
        q.x[..n]
            .par_iter_mut()
            .zip(q.y[..n].par_iter_mut())
            .zip(q.z[..n].par_iter_mut())
            .zip(q.r[..n].par_iter_mut())
            .zip(q.body[..n].par_iter_mut())
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, ((((x, y), z), r), b))| {
                let i = store(k);
                let c = pos[i];
                (*x, *y, *z, *r, *b) = (c.x, c.y, c.z, rad[i], body[i]);
            });
    }
    // --- candidates, in fixed chunks of the slot order, each with its history source
    ensure_chunks(s);
    let chunk_len = n.div_ceil(CHUNKS);
    {
        let inp = ScanInput {
            grid: Grid::new(&s.cell_start, [nx, ny, nz]),
            q: s.sorted.view(),
            order: &s.order,
            sorted: sort,
            walls,
            extra_m,
            old: has_old.then_some(OldList {
                i_run: &adjacency.i_run,
                wall_run: &adjacency.wall_run,
                pairs: &s.prev_pairs,
                walls: &s.prev_walls,
            }),
        };
        s.chunks
            .par_iter_mut()
            .enumerate()
            .for_each(|(chunk, out)| {
                let a = (chunk * chunk_len).min(n);
                let b = ((chunk + 1) * chunk_len).min(n);
                scan_chunk(&inp, a, b, out);
            });
    }
    for c in s.chunks.iter_mut() {
        let (np, nw) = (c.pairs.len(), c.walls.len());
        headroom(&mut c.pairs, np);
        headroom(&mut c.pair_src, np);
        headroom(&mut c.walls, nw);
        headroom(&mut c.wall_src, nw);
    }
    let n_pairs: usize = s.chunks.iter().map(|c| c.pairs.len()).sum();
    let n_walls: usize = s.chunks.iter().map(|c| c.walls.len()).sum();
    assert!(
        n_pairs < SWAPPED as usize,
        "too many contact candidates ({n_pairs})"
    );
    // --- the new lists with their carried history, and the adjacency
    let old = OldHistory {
        pair_history: &s.prev_pair_history,
        pair_rolling: &s.prev_pair_rolling,
        wall_history: &s.prev_wall_history,
        wall_rolling: &s.prev_wall_rolling,
        rolling,
    };
    let Adjacency {
        i_run,
        wall_run,
        j_built,
        ..
    } = adjacency;
    // the contact stage builds the j side if it needs one
    *j_built = false;
    // the runs go straight to store order when the store is in slot order
    let (pair_run, wall_run_slots) = if sort {
        (&mut *i_run, &mut *wall_run)
    } else {
        (&mut s.slot_pair_run, &mut s.slot_wall_run)
    };
    for v in [&mut *pair_run, &mut *wall_run_slots] {
        overwritten(v, n);
    }
    let out = FillOut {
        pairs: room(&mut list.pairs, n_pairs),
        pair_history: room(&mut list.pair_history, n_pairs),
        pair_rolling: room(&mut list.pair_rolling, if rolling { n_pairs } else { 0 }),
        walls: room(&mut list.walls, n_walls),
        wall_history: room(&mut list.wall_history, n_walls),
        wall_rolling: room(&mut list.wall_rolling, if rolling { n_walls } else { 0 }),
        pair_run,
        wall_run: wall_run_slots,
        pair_base: 0,
        wall_base: 0,
    };
    let chunks = &s.chunks;
    fill(chunks, out, old);
    // SAFETY: `fill` wrote every element of each room: the chunks partition the
    // lists (the sizes were summed from the same chunks), and each leaf writes
    // all of its chunk's contacts (asserted there).
    unsafe {
        list.pairs.set_len(n_pairs);
        list.pair_history.set_len(n_pairs);
        list.walls.set_len(n_walls);
        list.wall_history.set_len(n_walls);
        if rolling {
            list.pair_rolling.set_len(n_pairs);
            list.wall_rolling.set_len(n_walls);
        }
    }
    if !sort {
        // runs in store order: store index k sits at slot slot_of[k]
        let (slot_of, sp, sw) = (&s.slot_of, &s.slot_pair_run, &s.slot_wall_run);
        overwritten(i_run, n);
        overwritten(wall_run, n);
        i_run
            .par_iter_mut()
            .zip(wall_run.par_iter_mut())
            .zip(slot_of.par_iter())
            .with_min_len(4096)
            .for_each(|((p, w), &slot)| {
                (*p, *w) = (sp[slot as usize], sw[slot as usize]);
            });
    }
}
