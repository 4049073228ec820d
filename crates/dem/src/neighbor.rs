//! Neighbour search and the persistent contact list.
//!
//! A uniform cell grid (counting sort of particles by cell) produces candidate
//! pairs within R_i + R_j + skin + cohesive gap, so every contact that can act
//! before the next rebuild is in the list (rebuild when a particle has moved
//! more than half the skin). Tangential history is carried across rebuilds by
//! stable particle id. Buffers are kept between rebuilds, so a steady-state run
//! does not allocate. Candidate generation is split into a fixed number of
//! chunks (independent of the thread count) concatenated in order, so the list
//! and therefore every force sum is the same for any number of threads.

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::contact::StoredHistory;
use crate::particles::{ParticleStore, PermuteScratch};
use crate::wall::Wall;

/// A sphere–sphere candidate pair (indices into the particle store).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PairEntry {
    pub i: u32,
    pub j: u32,
}

/// A sphere–wall candidate (particle index, wall index).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WallEntry {
    pub i: u32,
    pub wall: u32,
}

/// The persistent contact list: candidates and their history, pairs first then walls.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ContactList {
    pub pairs: Vec<PairEntry>,
    pub pair_history: Vec<StoredHistory>,
    /// Rolling spring per pair (elastic–plastic rolling only; empty otherwise).
    pub pair_rolling: Vec<DVec3>,
    pub walls: Vec<WallEntry>,
    pub wall_history: Vec<StoredHistory>,
    pub wall_rolling: Vec<DVec3>,
}

/// Where each particle's contacts sit, for the fixed-order gather. The pair
/// list is grouped by body i (candidates are pushed particle by particle) and the
/// wall list by particle, so those are runs `[start, len]`; the pairs where a
/// particle is body j are a CSR list of pair indices.
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    pub i_run: Vec<[u32; 2]>,
    pub wall_run: Vec<[u32; 2]>,
    pub j_start: Vec<u32>,
    pub j_entries: Vec<u32>,
    /// For pair k, its slot in the j-ordered side buffer (inverse of `j_entries`).
    pub j_slot: Vec<u32>,
    /// Per j slot: 1 if the contact stage wrote a j side there this step, 0 if
    /// the pair was apart (its side is then not written, and the gather skips it).
    pub j_live: Vec<u8>,
    cursor: Vec<u32>,
}

impl Adjacency {
    pub fn build(&mut self, n_particles: usize, list: &ContactList) {
        self.build_from(n_particles, &list.pairs, &list.walls);
    }

    /// [`Adjacency::build`] from the two candidate arrays.
    pub fn build_from(&mut self, n_particles: usize, pairs: &[PairEntry], walls: &[WallEntry]) {
        fn runs(out: &mut Vec<[u32; 2]>, n: usize, owners: impl Iterator<Item = u32>) {
            out.clear();
            out.resize(n, [0, 0]);
            for (k, i) in owners.enumerate() {
                let r = &mut out[i as usize];
                if r[1] == 0 {
                    r[0] = k as u32;
                }
                // the contact stage relies on this: the runs partition the list
                assert_eq!(
                    r[0] + r[1],
                    k as u32,
                    "contacts of one particle must be contiguous"
                );
                r[1] += 1;
            }
        }
        runs(&mut self.i_run, n_particles, pairs.iter().map(|p| p.i));
        runs(&mut self.wall_run, n_particles, walls.iter().map(|w| w.i));
        self.j_start.clear();
        self.j_start.resize(n_particles + 1, 0);
        for p in pairs {
            self.j_start[p.j as usize + 1] += 1;
        }
        for k in 0..n_particles {
            self.j_start[k + 1] += self.j_start[k];
        }
        self.j_entries.clear();
        headroom(&mut self.j_entries, pairs.len());
        self.j_entries.resize(pairs.len(), 0);
        self.j_slot.clear();
        headroom(&mut self.j_slot, pairs.len());
        self.j_slot.resize(pairs.len(), 0);
        self.j_live.clear();
        headroom(&mut self.j_live, pairs.len());
        self.j_live.resize(pairs.len(), 0);
        let cursor = &mut self.cursor;
        cursor.clear();
        cursor.extend_from_slice(&self.j_start[..n_particles]);
        for (k, p) in pairs.iter().enumerate() {
            let c = &mut cursor[p.j as usize];
            self.j_entries[*c as usize] = k as u32;
            self.j_slot[k] = *c;
            *c += 1;
        }
    }

    pub fn reserve(&mut self, particles: usize, pairs: usize) {
        self.j_entries.reserve(pairs);
        self.j_slot.reserve(pairs);
        self.j_live.reserve(pairs);
        self.i_run.reserve(particles);
        self.wall_run.reserve(particles);
        self.j_start.reserve(particles + 1);
    }

    /// Number of contact candidates of particle k (pairs as i and j, walls).
    #[inline]
    pub fn count(&self, k: usize) -> u32 {
        self.i_run[k][1] + self.wall_run[k][1] + self.j_start[k + 1] - self.j_start[k]
    }
}

/// Number of candidate-generation chunks: fixed, so results never depend on threads.
const CHUNKS: usize = 64;

/// Reusable buffers of the neighbour search.
#[derive(Clone, Debug, Default)]
pub struct NeighborScratch {
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    /// Slot (cell order) → store index before this rebuild's re-sort.
    order: Vec<u32>,
    cursor: Vec<u32>,
    /// Position and radius in slot order, so the stencil scans contiguous memory.
    sorted_xr: Vec<[f64; 4]>,
    sorted_body: Vec<u32>,
    chunks: Vec<ChunkOut>,
    /// Per new pair/wall contact: where its history comes from (see [`NO_SOURCE`]).
    pair_src: Vec<u32>,
    wall_src: Vec<u32>,
    // the previous list, kept for the history carry-over (swapped, never copied)
    prev_pairs: Vec<PairEntry>,
    prev_pair_history: Vec<StoredHistory>,
    prev_pair_rolling: Vec<DVec3>,
    prev_walls: Vec<WallEntry>,
    prev_wall_history: Vec<StoredHistory>,
    prev_wall_rolling: Vec<DVec3>,
    permute: PermuteScratch,
}

/// What one candidate chunk found, in slot order.
#[derive(Clone, Debug, Default)]
struct ChunkOut {
    pairs: Vec<PairEntry>,
    pair_src: Vec<u32>,
    walls: Vec<WallEntry>,
    wall_src: Vec<u32>,
}

/// History source: no old contact of the same two bodies.
const NO_SOURCE: u32 = u32::MAX;
/// History source flag: the old pair had i and j the other way round.
const SWAPPED: u32 = 0x8000_0000;

/// Keep a quarter of spare capacity, so a list that creeps up by a few entries
/// per rebuild does not reallocate every time.
#[inline]
pub(crate) fn headroom<T>(v: &mut Vec<T>, needed: usize) {
    let want = needed + needed / 4 + 16;
    if v.capacity() < needed + needed / 8 + 8 {
        v.reserve(want - v.len());
    }
}

/// The rows of the forward half stencil as (dy, dz), each scanning x − 1 ..= x + 1
/// (one contiguous slot range, since cells are numbered x fastest). Together with
/// the rest of the own cell and the cell at x + 1 this is the 13-cell half stencil
/// in (z, y, x) order.
const STENCIL_ROWS: [(i64, i64); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];

/// The same contact seen with i and j swapped.
#[inline]
fn negate(h: &StoredHistory) -> StoredHistory {
    StoredHistory {
        tangential_m: -h.tangential_m,
        touched: h.touched,
    }
}

/// Reserve room for `pairs` candidates up front: untouched capacity costs no
/// resident memory, and it spares the transient old+new copies of growing lists.
pub fn reserve(list: &mut ContactList, s: &mut NeighborScratch, pairs: usize, walls: usize) {
    list.pairs.reserve(pairs.saturating_sub(list.pairs.len()));
    list.pair_history
        .reserve(pairs.saturating_sub(list.pair_history.len()));
    list.walls.reserve(walls.saturating_sub(list.walls.len()));
    list.wall_history
        .reserve(walls.saturating_sub(list.wall_history.len()));
    if s.chunks.len() != CHUNKS {
        s.chunks = vec![ChunkOut::default(); CHUNKS];
    }
    for c in s.chunks.iter_mut() {
        c.pairs.reserve(pairs / CHUNKS + 16);
        c.pair_src.reserve(pairs / CHUNKS + 16);
    }
    s.prev_pairs.reserve(pairs);
    s.prev_pair_history.reserve(pairs);
}

/// Result of one rebuild.
#[derive(Clone, Copy, Debug, Default)]
pub struct RebuildStats {
    pub pairs: usize,
    pub walls: usize,
    pub sorted: bool,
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
pub fn rebuild(
    particles: &mut ParticleStore,
    walls: &[Wall],
    list: &mut ContactList,
    s: &mut NeighborScratch,
    adjacency: &mut Adjacency,
    extra_m: f64,
    sort: bool,
    rolling: bool,
) -> RebuildStats {
    let n = particles.len();
    let old = &*adjacency;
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
            old.i_run.len() == n && old.wall_run.len() == n,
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
        return RebuildStats::default();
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
    let inv = 1.0 / cell;
    s.cell_of.clear();
    s.cell_of.resize(n, 0);
    s.cell_of
        .par_iter_mut()
        .zip(particles.position_m.par_iter())
        .with_min_len(4096)
        .for_each(|(out, x)| {
            let c = ((*x - lo) * inv).floor();
            let cx = (c.x as usize).min(nx - 1);
            let cy = (c.y as usize).min(ny - 1);
            let cz = (c.z as usize).min(nz - 1);
            *out = ((cz * ny + cy) * nx + cx) as u32;
        });
    s.cell_start.clear();
    s.cell_start.resize(n_cells + 1, 0);
    for &c in &s.cell_of {
        s.cell_start[c as usize + 1] += 1;
    }
    for k in 0..n_cells {
        s.cell_start[k + 1] += s.cell_start[k];
    }
    s.order.clear();
    s.order.resize(n, 0);
    s.cursor.clear();
    s.cursor.extend_from_slice(&s.cell_start[..n_cells]);
    for (k, &c) in s.cell_of.iter().enumerate() {
        s.order[s.cursor[c as usize] as usize] = k as u32;
        s.cursor[c as usize] += 1;
    }
    if sort {
        // afterwards store index == slot; `order` still maps slot → old index
        particles.permute(&s.order, &mut s.permute);
    }
    let order = &s.order;
    // store index of the particle in slot k
    let index_of = |k: usize| if sort { k } else { order[k] as usize };
    // store index before this rebuild of the particle now at store index k
    let old_index = |k: usize| if sort { order[k] as usize } else { k };
    {
        let pos = &particles.position_m;
        let rad = &particles.radius_m;
        let body = &particles.body;
        s.sorted_xr.clear();
        s.sorted_xr.resize(n, [0.0; 4]);
        s.sorted_body.clear();
        s.sorted_body.resize(n, 0);
        s.sorted_xr
            .par_iter_mut()
            .zip(s.sorted_body.par_iter_mut())
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, (xr, b))| {
                let i = index_of(k);
                let x = pos[i];
                *xr = [x.x, x.y, x.z, rad[i]];
                *b = body[i];
            });
    }
    // --- candidates, in fixed chunks of the slot order, each with its history source
    if s.chunks.len() != CHUNKS {
        s.chunks = vec![ChunkOut::default(); CHUNKS];
    }
    let chunk_len = n.div_ceil(CHUNKS);
    let cell_start = &s.cell_start;
    let xr = &s.sorted_xr;
    let sbody = &s.sorted_body;
    let (pp, pw) = (&s.prev_pairs, &s.prev_walls);
    // old pair of the old indices (a, b) in the run of b, stored as (b, a)
    let find_swapped = |a: usize, b: usize| {
        let [st, len] = old.i_run[b];
        (st..st + len)
            .find(|&k| pp[k as usize].j as usize == a)
            .map_or(NO_SOURCE, |k| k | SWAPPED)
    };
    s.chunks
        .par_iter_mut()
        .enumerate()
        .for_each(|(chunk, out)| {
            out.pairs.clear();
            out.pair_src.clear();
            out.walls.clear();
            out.wall_src.clear();
            let a = (chunk * chunk_len).min(n);
            let b = ((chunk + 1) * chunk_len).min(n);
            if a >= b {
                return;
            }
            // the cell holding slot a
            let mut c = cell_start.partition_point(|&st| st as usize <= a) - 1;
            for slot in a..b {
                while cell_start[c + 1] as usize <= slot {
                    c += 1;
                }
                let i = index_of(slot);
                let [xi, yi, zi, ri] = xr[slot];
                let bi = sbody[slot];
                let cx = (c % nx) as i64;
                let cy = ((c / nx) % ny) as i64;
                let cz = (c / (nx * ny)) as i64;
                let first = out.pairs.len();
                let pairs = &mut out.pairs;
                let mut scan = |from: usize, to: usize| {
                    for (k, q) in xr[from..to].iter().enumerate() {
                        let (dx, dy, dz) = (xi - q[0], yi - q[1], zi - q[2]);
                        let reach = ri + q[3] + extra_m;
                        // same expression as DVec3::length_squared, so the same pairs
                        if dx * dx + dy * dy + dz * dz < reach * reach && sbody[from + k] != bi {
                            pairs.push(PairEntry {
                                i: i as u32,
                                j: index_of(from + k) as u32,
                            });
                        }
                    }
                };
                // rest of the own cell, then the cell at x + 1 (adjacent slots)
                let own_end = if (cx + 1) < nx as i64 { c + 2 } else { c + 1 };
                scan(slot + 1, cell_start[own_end] as usize);
                let x0 = (cx - 1).max(0) as usize;
                let x1 = (cx + 1).min(nx as i64 - 1) as usize;
                for &(dy, dz) in STENCIL_ROWS.iter() {
                    let (y, z) = (cy + dy, cz + dz);
                    if y < 0 || z < 0 || y >= ny as i64 || z >= nz as i64 {
                        continue;
                    }
                    let row = ((z as usize) * ny + y as usize) * nx;
                    scan(
                        cell_start[row + x0] as usize,
                        cell_start[row + x1 + 1] as usize,
                    );
                }
                let p = DVec3::new(xi, yi, zi);
                let first_wall = out.walls.len();
                for (w, wall) in walls.iter().enumerate() {
                    if wall.distance_m(p) < ri + extra_m {
                        out.walls.push(WallEntry {
                            i: i as u32,
                            wall: w as u32,
                        });
                    }
                }
                if !has_old {
                    out.pair_src.resize(out.pairs.len(), NO_SOURCE);
                    out.wall_src.resize(out.walls.len(), NO_SOURCE);
                    continue;
                }
                // history sources: the new run of i mostly repeats the old run of
                // i in the same order, so try the next old entry first
                let oi = old_index(i);
                let [st, len] = old.i_run[oi];
                let (st, end) = (st as usize, (st + len) as usize);
                let mut next = st;
                for e in &out.pairs[first..] {
                    let oj = old_index(e.j as usize) as u32;
                    let src = if next < end && pp[next].j == oj {
                        next += 1;
                        (next - 1) as u32
                    } else if let Some(k) = (st..end).find(|&k| pp[k].j == oj) {
                        next = k + 1;
                        k as u32
                    } else {
                        find_swapped(oi, oj as usize)
                    };
                    out.pair_src.push(src);
                }
                let [st, len] = old.wall_run[oi];
                for e in &out.walls[first_wall..] {
                    let src = (st..st + len)
                        .find(|&k| pw[k as usize].wall == e.wall)
                        .unwrap_or(NO_SOURCE);
                    out.wall_src.push(src);
                }
            }
        });
    for c in s.chunks.iter_mut() {
        let (np, nw) = (c.pairs.len(), c.walls.len());
        headroom(&mut c.pairs, np);
        headroom(&mut c.pair_src, np);
        headroom(&mut c.walls, nw);
        headroom(&mut c.wall_src, nw);
    }
    let n_pairs: usize = s.chunks.iter().map(|c| c.pairs.len()).sum();
    let n_walls: usize = s.chunks.iter().map(|c| c.walls.len()).sum();
    headroom(&mut list.pairs, n_pairs);
    headroom(&mut list.walls, n_walls);
    headroom(&mut list.pair_history, n_pairs);
    headroom(&mut list.wall_history, n_walls);
    s.pair_src.clear();
    s.wall_src.clear();
    headroom(&mut s.pair_src, n_pairs);
    headroom(&mut s.wall_src, n_walls);
    {
        // concatenate in chunk order: the pair list and its sources side by side
        let chunks = &s.chunks;
        let (pairs, walls_out) = (&mut list.pairs, &mut list.walls);
        let (pair_src, wall_src) = (&mut s.pair_src, &mut s.wall_src);
        rayon::join(
            || {
                for c in chunks {
                    pairs.extend_from_slice(&c.pairs);
                    walls_out.extend_from_slice(&c.walls);
                }
            },
            || {
                for c in chunks {
                    pair_src.extend_from_slice(&c.pair_src);
                    wall_src.extend_from_slice(&c.wall_src);
                }
            },
        );
    }
    // --- carry the active history over from the old list
    let (ph, pr) = (&s.prev_pair_history, &s.prev_pair_rolling);
    let (wh, wr) = (&s.prev_wall_history, &s.prev_wall_rolling);
    // (history, rolling spring) of new contact from source `src` of the old arrays
    let carried = |src: u32, h: &[StoredHistory], r: &[DVec3]| {
        if src == NO_SOURCE {
            return (StoredHistory::default(), DVec3::ZERO);
        }
        let k = (src & !SWAPPED) as usize;
        let roll = if rolling { r[k] } else { DVec3::ZERO };
        if !(h[k].is_active() || roll != DVec3::ZERO) {
            return (StoredHistory::default(), DVec3::ZERO);
        }
        if src & SWAPPED != 0 {
            (negate(&h[k]), -roll)
        } else {
            (h[k], roll)
        }
    };
    // the adjacency of the new list (sequential scatter) overlaps the history fill
    let (pairs, walls_new) = (&list.pairs, &list.walls);
    let (pair_history, pair_rolling) = (&mut list.pair_history, &mut list.pair_rolling);
    let (pair_src, wall_src) = (&s.pair_src, &s.wall_src);
    rayon::join(
        || adjacency.build_from(n, pairs, walls_new),
        || {
            pair_history.clear();
            pair_rolling.clear();
            if rolling {
                headroom(pair_rolling, n_pairs);
                pair_history.par_extend(
                    pair_src
                        .par_iter()
                        .with_min_len(4096)
                        .map(|&src| carried(src, ph, pr).0),
                );
                pair_rolling.par_extend(
                    pair_src
                        .par_iter()
                        .with_min_len(4096)
                        .map(|&src| carried(src, ph, pr).1),
                );
            } else {
                pair_history.par_extend(
                    pair_src
                        .par_iter()
                        .with_min_len(4096)
                        .map(|&src| carried(src, ph, pr).0),
                );
            }
        },
    );
    list.wall_history.clear();
    list.wall_history
        .extend(wall_src.iter().map(|&src| carried(src, wh, wr).0));
    if rolling {
        headroom(&mut list.wall_rolling, n_walls);
        list.wall_rolling
            .extend(wall_src.iter().map(|&src| carried(src, wh, wr).1));
    }
    RebuildStats {
        pairs: list.pairs.len(),
        walls: list.walls.len(),
        sorted: sort,
    }
}
