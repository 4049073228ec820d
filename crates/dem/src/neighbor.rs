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
//!
//! A rebuild: bounding box and cell of each particle (parallel) → counting sort
//! into slot (cell) order → optional re-sort of the particle store → position,
//! radius and body copied into slot-ordered arrays (structure of arrays) → per
//! chunk, cell by cell, the 13-cell half stencil as 5 contiguous slot ranges,
//! the distance test four slots at a time with AVX2 where the CPU has it (same
//! operations per lane, so the same pairs as the scalar test), walls, and each
//! new contact's history source in the old list → the chunks written in place
//! into the new lists with their carried histories and runs (parallel). The j
//! side of the adjacency is left to the contact stage, which builds it only
//! when it runs on more than one thread ([`Adjacency::ensure_j_side`]).

use std::mem::MaybeUninit;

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
/// wall list by particle, so those are runs `[start, len]`; the buffered pairs
/// ([`j_share_route`]) where a particle is body j are a CSR list of pair
/// indices, in the contact stage's visiting order (particles in store order,
/// runs in list order).
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    pub i_run: Vec<[u32; 2]>,
    pub wall_run: Vec<[u32; 2]>,
    pub j_start: Vec<u32>,
    pub j_entries: Vec<u32>,
    /// For a buffered pair k, its slot in the j-ordered side buffer (inverse of
    /// `j_entries`); [`NO_SLOT`] for the other pairs.
    pub j_slot: Vec<u32>,
    /// Per j slot: 1 if the contact stage wrote a j side there this step, 0 if
    /// the pair was apart (its side is then not written, and the gather skips it).
    pub j_live: Vec<u8>,
    cursor: Vec<u32>,
    /// Per fixed chunk of the list, its buffered pairs as (i, pair index k, j)
    /// (the j side's first pass; reused buffers).
    buffered_of_chunk: Vec<Vec<(u32, u32, u32)>>,
    /// (i, pair index k, j) of the buffered pairs, in visiting order (scratch of the j side).
    buffered: Vec<(u32, u32, u32)>,
    /// The j side (`j_start` … `j_live`) describes the current list. A rebuild
    /// leaves it out; the next contact stage builds it
    /// ([`Adjacency::ensure_j_side`]).
    pub j_built: bool,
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
        self.j_built = false;
    }

    /// Build the j side for `pairs` (the current list) if a rebuild left it out.
    pub fn ensure_j_side(&mut self, pairs: &[PairEntry]) {
        self.ensure_j_side_chunked(pairs, J_SIDE_CHUNK);
    }

    /// [`Adjacency::ensure_j_side`] with `chunk_len` pairs per task of the first
    /// pass (the result does not depend on it; tests pass small chunks).
    fn ensure_j_side_chunked(&mut self, pairs: &[PairEntry], chunk_len: usize) {
        if self.j_built {
            return;
        }
        build_j_side(
            chunk_len,
            &self.i_run,
            pairs,
            &mut self.buffered_of_chunk,
            &mut self.buffered,
            &mut self.j_start,
            &mut self.j_entries,
            &mut self.j_slot,
            &mut self.j_live,
            &mut self.cursor,
        );
        self.j_built = true;
    }

    pub fn reserve(&mut self, particles: usize, pairs: usize) {
        self.j_entries.reserve(pairs);
        self.j_slot.reserve(pairs);
        self.j_live.reserve(pairs);
        self.i_run.reserve(particles);
        self.wall_run.reserve(particles);
        self.j_start.reserve(particles + 1);
    }
}

/// Number of candidate-generation chunks: fixed, so results never depend on threads.
const CHUNKS: usize = 64;

/// Initial length of a chunk's per-particle candidate buffer (it grows, rarely,
/// when a particle's stencil holds more spheres than that).
const HITS_START: usize = 256;

/// Reusable buffers of the neighbour search.
#[derive(Clone, Debug, Default)]
pub struct NeighborScratch {
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    /// Cells in x, y, z of the last rebuild's grid.
    dims: [usize; 3],
    /// Slot (cell order) → store index before this rebuild's re-sort.
    order: Vec<u32>,
    /// Store index → slot (inverse of `order`; only filled when the store is not re-sorted).
    slot_of: Vec<u32>,
    cursor: Vec<u32>,
    /// Position, radius and body in slot order, so the stencil scans contiguous
    /// memory; [`PAD`] entries past the end let the vector scan load whole groups.
    sorted: Sorted,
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

/// What one candidate chunk found, in slot order.
#[derive(Clone, Debug, Default)]
struct ChunkOut {
    pairs: Vec<PairEntry>,
    /// Per pair/wall contact: where its history comes from (see [`NO_SOURCE`]).
    pair_src: Vec<u32>,
    walls: Vec<WallEntry>,
    wall_src: Vec<u32>,
    /// Per slot of the chunk: its number of pairs as body i, and of walls.
    pair_len: Vec<u32>,
    wall_len: Vec<u32>,
    /// One particle's stencil slots, compacted to those within reach.
    hits: Vec<u32>,
}

impl ChunkOut {
    fn clear(&mut self) {
        self.pairs.clear();
        self.pair_src.clear();
        self.walls.clear();
        self.wall_src.clear();
        self.pair_len.clear();
        self.wall_len.clear();
    }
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

/// Reserve room for `pairs` candidates up front: untouched capacity costs no
/// resident memory, and it spares the transient old+new copies of growing lists.
pub fn reserve(list: &mut ContactList, s: &mut NeighborScratch, pairs: usize, walls: usize) {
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

/// Result of one rebuild.
#[derive(Clone, Copy, Debug, Default)]
pub struct RebuildStats {
    pub pairs: usize,
    pub walls: usize,
    pub sorted: bool,
}

/// The cell grid: `cell_start[c] .. cell_start[c + 1]` are the slots of cell c,
/// cells numbered x fastest.
struct Grid<'a> {
    cell_start: &'a [u32],
    nx: usize,
    ny: usize,
    nz: usize,
}

impl<'a> Grid<'a> {
    fn new(cell_start: &'a [u32], [nx, ny, nz]: [usize; 3]) -> Self {
        Grid {
            cell_start,
            nx,
            ny,
            nz,
        }
    }
}

/// The list before this rebuild, in the store order before the re-sort.
#[derive(Clone, Copy)]
struct OldList<'a> {
    i_run: &'a [[u32; 2]],
    wall_run: &'a [[u32; 2]],
    pairs: &'a [PairEntry],
    walls: &'a [WallEntry],
}

impl OldList<'_> {
    /// Index of the old pair of the old store indices (a, b), or [`NO_SOURCE`].
    /// The new run of a mostly repeats the old run of a in the same order, so
    /// `next` (the old entry after the previous match) is tried first.
    #[inline(always)]
    fn pair_source(&self, a: usize, b: u32, next: &mut usize) -> u32 {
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

/// Entries past the last slot in the sorted arrays (one vector group).
const PAD: usize = 4;

/// Position, radius and body of every slot (structure of arrays, [`PAD`] extra).
#[derive(Clone, Debug, Default)]
struct Sorted {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
    body: Vec<u32>,
}

impl Sorted {
    fn view(&self) -> SortedView<'_> {
        SortedView {
            x: &self.x,
            y: &self.y,
            z: &self.z,
            r: &self.r,
            body: &self.body,
        }
    }
}

/// Read-only view of [`Sorted`].
#[derive(Clone, Copy)]
struct SortedView<'a> {
    x: &'a [f64],
    y: &'a [f64],
    z: &'a [f64],
    r: &'a [f64],
    body: &'a [u32],
}

/// Distance test of the sphere `p` (x, y, z, R) of body `bi` against the slots
/// `from..to`: the slots within reach of another body are appended to `hits`
/// at `count`. Returns the new count.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn scan_range(
    q: SortedView,
    from: usize,
    to: usize,
    p: [f64; 4],
    bi: u32,
    extra_m: f64,
    hits: &mut [u32],
    mut count: usize,
) -> usize {
    let [xi, yi, zi, ri] = p;
    for k in from..to {
        let (dx, dy, dz) = (xi - q.x[k], yi - q.y[k], zi - q.z[k]);
        let reach = ri + q.r[k] + extra_m;
        // same expression as DVec3::length_squared, so the same pairs
        if dx * dx + dy * dy + dz * dz < reach * reach && q.body[k] != bi {
            hits[count] = k as u32;
            count += 1;
        }
    }
    count
}

/// Lane indices of the set bits of a 4-bit mask, packed to the front.
#[cfg(target_arch = "x86_64")]
const COMPACT: [[u32; 4]; 16] = {
    let mut t = [[0u32; 4]; 16];
    let mut m = 0;
    while m < 16 {
        let (mut lane, mut at) = (0, 0);
        while lane < 4 {
            if m & (1 << lane) != 0 {
                t[m][at] = lane as u32;
                at += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    t
};

/// [`scan_range`] four slots at a time: the same operations in the same order
/// on each lane (no fused multiply–add), so exactly the same pairs.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
#[allow(clippy::too_many_arguments)]
unsafe fn scan_range_avx2(
    q: SortedView,
    from: usize,
    to: usize,
    p: [f64; 4],
    bi: u32,
    extra_m: f64,
    hits: &mut [u32],
    mut count: usize,
) -> usize {
    use std::arch::x86_64::*;
    if from >= to {
        return count;
    }
    // every group loads 4 entries from k < to, and writes 4 hits at count ≤ count + (k - from)
    let len = q.x.len();
    assert!(
        to + PAD <= len + 1
            && q.y.len() == len
            && q.z.len() == len
            && q.r.len() == len
            && q.body.len() == len
            && count + (to - from) + 4 <= hits.len()
            && to < i32::MAX as usize
    );
    let (xi, yi, zi, ri) = (
        _mm256_set1_pd(p[0]),
        _mm256_set1_pd(p[1]),
        _mm256_set1_pd(p[2]),
        _mm256_set1_pd(p[3]),
    );
    let extra = _mm256_set1_pd(extra_m);
    let body_i = _mm_set1_epi32(bi as i32);
    let mut k = from;
    while k < to {
        // SAFETY: k + 4 ≤ to + 3 ≤ len (asserted above), so the loads are in bounds
        let (qx, qy, qz, qr, qb) = unsafe {
            (
                _mm256_loadu_pd(q.x.as_ptr().add(k)),
                _mm256_loadu_pd(q.y.as_ptr().add(k)),
                _mm256_loadu_pd(q.z.as_ptr().add(k)),
                _mm256_loadu_pd(q.r.as_ptr().add(k)),
                _mm_loadu_si128(q.body.as_ptr().add(k).cast()),
            )
        };
        let (dx, dy, dz) = (
            _mm256_sub_pd(xi, qx),
            _mm256_sub_pd(yi, qy),
            _mm256_sub_pd(zi, qz),
        );
        let d2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
            _mm256_mul_pd(dz, dz),
        );
        let reach = _mm256_add_pd(_mm256_add_pd(ri, qr), extra);
        let near = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, _mm256_mul_pd(reach, reach)))
            as usize;
        let same = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(qb, body_i))) as usize;
        let valid = if to - k >= 4 {
            0xF
        } else {
            (1 << (to - k)) - 1
        };
        let m = near & !same & valid;
        // SAFETY: count + 4 ≤ hits.len() (asserted above; count grows by at most
        // the lanes tested so far); COMPACT has 16 rows and m < 16
        unsafe {
            let lanes = _mm_loadu_si128(COMPACT[m].as_ptr().cast());
            let slots = _mm_add_epi32(_mm_set1_epi32(k as i32), lanes);
            _mm_storeu_si128(hits.as_mut_ptr().add(count).cast(), slots);
        }
        count += m.count_ones() as usize;
        k += 4;
    }
    count
}

/// Shared inputs of the candidate scan.
struct ScanInput<'a> {
    grid: Grid<'a>,
    q: SortedView<'a>,
    /// Slot → store index before the re-sort.
    order: &'a [u32],
    /// The store was re-sorted: store index == slot.
    sorted: bool,
    walls: &'a [Wall],
    extra_m: f64,
    old: Option<OldList<'a>>,
}

/// Candidates of the slots `a..b`, cell by cell, each with its history source.
fn scan_chunk(inp: &ScanInput, a: usize, b: usize, out: &mut ChunkOut) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above)
        unsafe { scan_chunk_avx2(inp, a, b, out) };
        return;
    }
    scan_chunk_with::<false>(inp, a, b, out);
}

/// [`scan_chunk`] compiled for AVX2.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn scan_chunk_avx2(inp: &ScanInput, a: usize, b: usize, out: &mut ChunkOut) {
    scan_chunk_with::<true>(inp, a, b, out);
}

#[inline(always)]
fn scan_chunk_with<const AVX2: bool>(inp: &ScanInput, a: usize, b: usize, out: &mut ChunkOut) {
    out.clear();
    if a >= b {
        return;
    }
    let Grid {
        cell_start: cs,
        nx,
        ny,
        nz,
    } = inp.grid;
    let (q, order) = (inp.q, inp.order);
    let store = |slot: usize| {
        if inp.sorted {
            slot
        } else {
            order[slot] as usize
        }
    };
    // the cell holding slot a; its coordinates are then stepped, not divided
    let mut c = cs.partition_point(|&st| st as usize <= a) - 1;
    let (mut cx, mut cy, mut cz) = (c % nx, (c / nx) % ny, c / (nx * ny));
    // first cell index of each stencil row that exists on the current x line
    let line_rows = |cy: usize, cz: usize| {
        let mut bases = [0usize; 4];
        let mut n = 0;
        for &(dy, dz) in STENCIL_ROWS.iter() {
            let (y, z) = (cy as i64 + dy, cz as i64 + dz);
            if y >= 0 && z >= 0 && y < ny as i64 && z < nz as i64 {
                bases[n] = ((z as usize) * ny + y as usize) * nx;
                n += 1;
            }
        }
        (bases, n)
    };
    let (mut bases, mut n_rows) = line_rows(cy, cz);
    let mut slot = a;
    while slot < b {
        while cs[c + 1] as usize <= slot {
            c += 1;
            cx += 1;
            if cx == nx {
                cx = 0;
                cy += 1;
                if cy == ny {
                    cy = 0;
                    cz += 1;
                }
                (bases, n_rows) = line_rows(cy, cz);
            }
        }
        let cell_end = (cs[c + 1] as usize).min(b);
        // rest of the own cell, then the cell at x + 1 (adjacent slots) ...
        let own_end = cs[if cx + 1 < nx { c + 2 } else { c + 1 }] as usize;
        // ... then the four rows, in this order (the list order depends on it)
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
        let mut rows = [(0usize, 0usize); 4];
        let mut in_rows = 0;
        for (r, &row) in rows.iter_mut().zip(&bases[..n_rows]) {
            *r = (cs[row + x0] as usize, cs[row + x1 + 1] as usize);
            in_rows += r.1 - r.0;
        }
        // room for every stencil slot, plus one vector group of the AVX2 scan
        let most = own_end - slot + in_rows + PAD;
        if out.hits.len() < most {
            out.hits.resize(most + most / 2, 0);
        }
        for s in slot..cell_end {
            let p = [q.x[s], q.y[s], q.z[s], q.r[s]];
            let bi = q.body[s];
            let hits = &mut out.hits[..];
            let scan = |from: usize, to: usize, hits: &mut [u32], count: usize| {
                #[cfg(target_arch = "x86_64")]
                if AVX2 {
                    // SAFETY: AVX2 is only chosen on a CPU that has it (scan_chunk)
                    return unsafe {
                        scan_range_avx2(q, from, to, p, bi, inp.extra_m, hits, count)
                    };
                }
                scan_range(q, from, to, p, bi, inp.extra_m, hits, count)
            };
            let mut count = scan(s + 1, own_end, hits, 0);
            for &(from, to) in &rows[..n_rows] {
                count = scan(from, to, hits, count);
            }
            let i = store(s) as u32;
            let first_wall = out.walls.len();
            let x = DVec3::new(p[0], p[1], p[2]);
            for (w, wall) in inp.walls.iter().enumerate() {
                if wall.distance_m(x) < p[3] + inp.extra_m {
                    out.walls.push(WallEntry { i, wall: w as u32 });
                }
            }
            out.pair_len.push(count as u32);
            out.wall_len.push((out.walls.len() - first_wall) as u32);
            let hits = &out.hits[..count];
            out.pairs.extend(hits.iter().map(|&h| PairEntry {
                i,
                j: store(h as usize) as u32,
            }));
            match inp.old {
                None => {
                    out.pair_src.extend(hits.iter().map(|_| NO_SOURCE));
                    out.wall_src
                        .extend(out.walls[first_wall..].iter().map(|_| NO_SOURCE));
                }
                Some(old) => {
                    // old store indices are order[slot] whether or not the store was re-sorted
                    let oi = order[s] as usize;
                    let mut next = old.i_run[oi][0] as usize;
                    out.pair_src.extend(
                        hits.iter()
                            .map(|&h| old.pair_source(oi, order[h as usize], &mut next)),
                    );
                    let [st, len] = old.wall_run[oi];
                    out.wall_src.extend(out.walls[first_wall..].iter().map(|e| {
                        (st..st + len)
                            .find(|&k| old.walls[k as usize].wall == e.wall)
                            .unwrap_or(NO_SOURCE)
                    }));
                }
            }
        }
        slot = cell_end;
    }
}

/// The old arrays a new contact's history comes from.
#[derive(Clone, Copy)]
struct OldHistory<'a> {
    pair_history: &'a [StoredHistory],
    pair_rolling: &'a [DVec3],
    wall_history: &'a [StoredHistory],
    wall_rolling: &'a [DVec3],
    rolling: bool,
}

/// (tangential spring, touched flag, rolling spring) of a new contact from
/// source `src` of the old arrays `h`, `r`: only an active history is carried.
/// Fields, not a `StoredHistory`: copying the struct's padding through the
/// stack cost a store-forwarding stall per contact.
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
struct FillOut<'a> {
    pairs: &'a mut [MaybeUninit<PairEntry>],
    pair_history: &'a mut [MaybeUninit<StoredHistory>],
    /// Empty unless rolling springs are carried.
    pair_rolling: &'a mut [MaybeUninit<DVec3>],
    walls: &'a mut [MaybeUninit<WallEntry>],
    wall_history: &'a mut [MaybeUninit<StoredHistory>],
    wall_rolling: &'a mut [MaybeUninit<DVec3>],
    pair_run: &'a mut [[u32; 2]],
    wall_run: &'a mut [[u32; 2]],
    /// Index in the whole list of the first pair and wall contact here.
    pair_base: u32,
    wall_base: u32,
}

/// Write the chunks' contacts, carried histories and runs into their places of
/// the new lists, in parallel (halving the chunk range: no allocation).
fn fill(chunks: &[ChunkOut], out: FillOut, old: OldHistory) {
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

/// log2 of the length of a contact block: the contact stage runs one task per
/// block of consecutive particles (store order). The length depends only on
/// the particle count (about an eighth of it, a power of two, at least 256), so
/// the sums are the same for any thread count.
pub fn contact_block_shift(n: usize) -> u32 {
    n.div_ceil(8).max(256).next_power_of_two().trailing_zeros()
}

/// Where pair (i, j) hands body j its share, by the contact blocks of the two
/// bodies: [`J_INSIDE`] (the same block), [`J_FROM_PREVIOUS`] (j in the block
/// right after i's) or [`J_BUFFERED`] (any other block). Each of body j's two
/// sums has one writer, the task of j's block or of the block before it, so
/// every thread count adds the same shares in the same order. With the store
/// sorted by cell and the half stencil reaching forward in cell order, nearly
/// every pair across blocks is of the second kind (15 % of the candidates of
/// the settled 100k bed, against 0.05 % buffered).
#[inline(always)]
pub fn j_share_route(i: usize, j: usize, shift: u32) -> usize {
    (j >> shift).wrapping_sub(i >> shift).min(J_BUFFERED)
}

/// [`j_share_route`]: body j's `inside` sum.
pub const J_INSIDE: usize = 0;
/// [`j_share_route`]: body j's sum of the shares from the block before its own.
pub const J_FROM_PREVIOUS: usize = 1;
/// [`j_share_route`]: the j-ordered buffer (`j_slot`).
pub const J_BUFFERED: usize = 2;

/// Pairs per task of the j side's first pass.
const J_SIDE_CHUNK: usize = 1 << 14;

/// `j_slot` of a pair that is not buffered (it has no j-side slot).
pub const NO_SLOT: u32 = u32::MAX;

/// The j side of the adjacency: per body j, the buffered pairs
/// ([`j_share_route`]) where it is body j (CSR), in the order the contact stage
/// visits them (particles in store order, each one's run as body i in list
/// order). The gather sums body j's buffered shares in this order. Other pairs
/// get [`NO_SLOT`]. The buffered pairs are a few in ten thousand, so a flat
/// pass over the list finds them (a branch that is nearly never taken; fixed
/// chunks in parallel), and sorting that handful by (i, k) puts them in
/// visiting order whether or not the list's runs are in store order; a
/// counting sort by j follows.
#[allow(clippy::too_many_arguments)]
fn build_j_side(
    chunk_len: usize,
    i_run: &[[u32; 2]],
    pairs: &[PairEntry],
    buffered_of_chunk: &mut Vec<Vec<(u32, u32, u32)>>,
    buffered: &mut Vec<(u32, u32, u32)>,
    j_start: &mut Vec<u32>,
    j_entries: &mut Vec<u32>,
    j_slot: &mut Vec<u32>,
    j_live: &mut Vec<u8>,
    cursor: &mut Vec<u32>,
) {
    let n = i_run.len();
    let shift = contact_block_shift(n);
    // fixed chunks of the list in parallel (each also clears its pairs' j
    // slots); the chunks' finds are then put in visiting order, so the result
    // does not depend on the thread count
    overwritten(j_slot, pairs.len());
    buffered_of_chunk.resize_with(pairs.len().div_ceil(chunk_len), Vec::new);
    pairs
        .par_chunks(chunk_len)
        .zip(j_slot.par_chunks_mut(chunk_len))
        .zip(buffered_of_chunk.par_iter_mut())
        .enumerate()
        .for_each(|(c, ((chunk, slots), out))| {
            out.clear();
            let base = c * chunk_len;
            for (k, (e, slot)) in (base..).zip(chunk.iter().zip(slots)) {
                *slot = NO_SLOT;
                if j_share_route(e.i as usize, e.j as usize, shift) == J_BUFFERED {
                    out.push((e.i, k as u32, e.j));
                }
            }
        });
    buffered.clear();
    for b in buffered_of_chunk.iter() {
        buffered.extend_from_slice(b);
    }
    // (i, k) is the visiting order: body i's run is visited in list order
    buffered.sort_unstable();
    let n_across = buffered.len();
    // then the counting sort by j of the buffered pairs only
    j_start.clear();
    j_start.resize(n + 1, 0);
    for &(_, _, j) in buffered.iter() {
        j_start[j as usize + 1] += 1;
    }
    for k in 0..n {
        j_start[k + 1] += j_start[k];
    }
    overwritten(j_entries, n_across);
    j_live.clear();
    headroom(j_live, n_across);
    j_live.resize(n_across, 0);
    cursor.clear();
    cursor.extend_from_slice(&j_start[..n]);
    for &(_, k, j) in buffered.iter() {
        let at = &mut cursor[j as usize];
        j_entries[*at as usize] = k;
        j_slot[k as usize] = *at;
        *at += 1;
    }
}

/// `v` at length `len` for a caller that overwrites every element: only the
/// elements beyond the old length are initialised (no fill pass per rebuild).
fn overwritten<T: Copy + Default>(v: &mut Vec<T>, len: usize) {
    headroom(v, len);
    v.resize(len, T::default());
}

/// `v` emptied with room for `len` elements; the room to write them in.
fn room<T>(v: &mut Vec<T>, len: usize) -> &mut [MaybeUninit<T>] {
    v.clear();
    headroom(v, len);
    &mut v.spare_capacity_mut()[..len]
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
    RebuildStats {
        pairs: list.pairs.len(),
        walls: list.walls.len(),
        sorted: sort,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Interaction, Material, MaterialTable};
    use crate::particles::SphereSpec;
    use crate::wall::box_walls;

    /// Deterministic numbers in [0, 1) (no RNG crate needed for a fixture).
    fn unit(k: u64) -> f64 {
        let mut x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x2545_F491_4F6C_DD1D;
        x ^= x >> 31;
        x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x ^= x >> 29;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Polydisperse spheres in a 0.1 m box, a few pairs of them sharing a body.
    fn store(n: usize) -> ParticleStore {
        let m = Material::new("grain", 2500.0, 1e7, 0.3);
        let inter = Interaction {
            restitution: 0.5,
            friction: 0.3,
            rolling_friction: 0.0,
            surface_energy_j_per_m2: 0.0,
        };
        let table = MaterialTable::new(vec![m], inter);
        let mut p = ParticleStore::default();
        for k in 0..n as u64 {
            let x = DVec3::new(unit(3 * k), unit(3 * k + 1), unit(3 * k + 2)) * 0.1;
            let r = 0.002 + 0.002 * unit(k + 100_000);
            p.push(&SphereSpec::at(x, r, 0), &table).unwrap();
        }
        for k in (0..n).step_by(7).filter(|k| k + 1 < n) {
            p.body[k + 1] = p.body[k];
        }
        p
    }

    /// The tangential spring a test gives the contact (id a, id b): odd in a ↔ b.
    fn spring(a: u32, b: u32) -> DVec3 {
        DVec3::new(a as f64 - b as f64, 1e-3 * (a as f64 - b as f64), 0.0)
    }

    /// Checks the list against a brute-force search and the adjacency against the
    /// list; returns the number of pairs of each [`j_share_route`].
    fn check(
        p: &ParticleStore,
        walls: &[Wall],
        list: &ContactList,
        adj: &Adjacency,
        extra: f64,
    ) -> [usize; 3] {
        // a rebuild leaves the j side to the contact stage
        let mut adj = adj.clone();
        let mut small_chunks = adj.clone();
        adj.ensure_j_side(&list.pairs);
        // the first pass in many small chunks gives the same j side
        small_chunks.ensure_j_side_chunked(&list.pairs, 1 << 8);
        assert_eq!(
            (&small_chunks.j_start, &small_chunks.j_entries),
            (&adj.j_start, &adj.j_entries)
        );
        assert_eq!(small_chunks.j_slot, adj.j_slot);
        let n = p.len();
        let mut want = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let reach = p.radius_m[a] + p.radius_m[b] + extra;
                if (p.position_m[a] - p.position_m[b]).length_squared() < reach * reach
                    && p.body[a] != p.body[b]
                {
                    want.push((p.id[a].min(p.id[b]), p.id[a].max(p.id[b])));
                }
            }
        }
        let mut got: Vec<_> = list
            .pairs
            .iter()
            .map(|e| {
                let (a, b) = (p.id[e.i as usize], p.id[e.j as usize]);
                (a.min(b), a.max(b))
            })
            .collect();
        want.sort_unstable();
        got.sort_unstable();
        assert!(!want.is_empty());
        assert_eq!(
            got, want,
            "the candidates are the pairs within reach, once each"
        );
        let mut want_walls = 0;
        for k in 0..n {
            for w in walls {
                want_walls += (w.distance_m(p.position_m[k]) < p.radius_m[k] + extra) as usize;
            }
        }
        assert!(want_walls > 0);
        assert_eq!(list.walls.len(), want_walls);
        // runs tile the lists; the j side lists each particle's pairs in order
        let (mut at, mut wat) = (0, 0);
        let mut routes = [0; 3];
        for k in 0..n {
            let [a, len] = adj.i_run[k];
            assert!(list.pairs[a as usize..(a + len) as usize]
                .iter()
                .all(|e| e.i as usize == k));
            let [a, len] = adj.wall_run[k];
            assert!(list.walls[a as usize..(a + len) as usize]
                .iter()
                .all(|e| e.i as usize == k));
            at += adj.i_run[k][1] as usize;
            wat += adj.wall_run[k][1] as usize;
            // in visiting order: particles in store order, each run in list order
            let js: Vec<u32> = (0..n)
                .flat_map(|i| {
                    let [a, len] = adj.i_run[i];
                    a..a + len
                })
                .filter(|&q| list.pairs[q as usize].j as usize == k)
                .collect();
            // only buffered pairs have a j-side slot
            let shift = contact_block_shift(n);
            let route = |q: u32| j_share_route(list.pairs[q as usize].i as usize, k, shift);
            for &q in &js {
                routes[route(q)] += 1;
            }
            let (across, inside): (Vec<u32>, Vec<u32>) =
                js.iter().partition(|&&q| route(q) == J_BUFFERED);
            let (s0, s1) = (adj.j_start[k] as usize, adj.j_start[k + 1] as usize);
            assert_eq!(adj.j_entries[s0..s1], across[..]);
            for (s, &q) in (s0..s1).zip(&across) {
                assert_eq!(adj.j_slot[q as usize] as usize, s);
            }
            assert!(inside.iter().all(|&q| adj.j_slot[q as usize] == NO_SLOT));
        }
        assert_eq!((at, wat), (list.pairs.len(), list.walls.len()));
        assert_eq!(list.pair_history.len(), list.pairs.len());
        assert_eq!(list.wall_history.len(), list.walls.len());
        routes
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn vector_scan_finds_the_same_candidates_as_the_scalar_scan() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut p = store(3000);
        let walls = box_walls(DVec3::ZERO, DVec3::splat(0.1), 0, false);
        let (mut list, mut s, mut adj) = (
            ContactList::default(),
            NeighborScratch::default(),
            Adjacency::default(),
        );
        rebuild(
            &mut p, &walls, &mut list, &mut s, &mut adj, 0.001, false, false,
        );
        // jostle, so the next scan also looks up history sources
        for k in 0..p.len() {
            p.position_m[k].x += 0.002 * (unit(5 * k as u64) - 0.5);
        }
        rebuild(
            &mut p, &walls, &mut list, &mut s, &mut adj, 0.001, false, false,
        );
        let [nx, ny, nz] = s.dims;
        let inp = ScanInput {
            grid: Grid::new(&s.cell_start, [nx, ny, nz]),
            q: s.sorted.view(),
            order: &s.order,
            sorted: false,
            walls: &walls,
            extra_m: 0.001,
            old: Some(OldList {
                i_run: &adj.i_run,
                wall_run: &adj.wall_run,
                pairs: &list.pairs,
                walls: &list.walls,
            }),
        };
        let n = p.len();
        let (mut a, mut b) = (ChunkOut::default(), ChunkOut::default());
        let mut found = 0;
        for (from, to) in [(0, n), (17, 1234), (n - 5, n)] {
            a.hits.resize(8, 0);
            b.hits.resize(8, 0);
            scan_chunk_with::<false>(&inp, from, to, &mut a);
            // SAFETY: AVX2 was detected above
            unsafe { scan_chunk_avx2(&inp, from, to, &mut b) };
            assert_eq!(a.pairs, b.pairs);
            assert_eq!(a.pair_src, b.pair_src);
            assert_eq!(a.walls, b.walls);
            assert_eq!(a.pair_len, b.pair_len);
            found += a.pairs.len();
        }
        assert!(found > n);
    }

    #[test]
    fn candidates_match_brute_force_and_history_follows_the_particles() {
        let mut p = store(1500);
        let walls = box_walls(DVec3::ZERO, DVec3::splat(0.1), 0, false);
        let (mut list, mut s, mut adj) = (
            ContactList::default(),
            NeighborScratch::default(),
            Adjacency::default(),
        );
        let extra = 0.001;
        // first the random store without a re-sort: the list (cell order) is far
        // from store order, and most pairs are buffered, several per body j
        rebuild(
            &mut p, &walls, &mut list, &mut s, &mut adj, extra, false, true,
        );
        let unsorted = check(&p, &walls, &list, &adj, extra);
        assert!(unsorted[J_BUFFERED] > list.pairs.len() / 2);
        rebuild(
            &mut p, &walls, &mut list, &mut s, &mut adj, extra, true, true,
        );
        let mut routes = check(&p, &walls, &list, &adj, extra);
        assert!(list.pair_history.iter().all(|h| !h.is_active()));
        for round in 0..4u64 {
            // give every contact a history that names its two particles and its
            // orientation, move the particles, rebuild with and without re-sort
            for (e, h) in list.pairs.iter().zip(&mut list.pair_history) {
                h.tangential_m = spring(p.id[e.i as usize], p.id[e.j as usize]);
            }
            for (e, r) in list.pairs.iter().zip(&mut list.pair_rolling) {
                *r = 2.0 * spring(p.id[e.i as usize], p.id[e.j as usize]);
            }
            for (e, h) in list.walls.iter().zip(&mut list.wall_history) {
                h.tangential_m = DVec3::new(p.id[e.i as usize] as f64, e.wall as f64, 1.0);
                h.touched = true;
            }
            let before: std::collections::HashSet<(u32, u32)> = list
                .pairs
                .iter()
                .map(|e| (p.id[e.i as usize], p.id[e.j as usize]))
                .collect();
            for k in 0..p.len() {
                let u = DVec3::new(unit(7 * k as u64 + round), unit(11 * k as u64 + round), 0.5);
                p.position_m[k] += (u - DVec3::splat(0.5)) * 0.004;
            }
            let sort = round % 2 == 1;
            rebuild(
                &mut p, &walls, &mut list, &mut s, &mut adj, extra, sort, true,
            );
            let r = check(&p, &walls, &list, &adj, extra);
            for (sum, r) in routes.iter_mut().zip(r) {
                *sum += r;
            }
            let (mut carried, mut turned) = (0, 0);
            for (k, e) in list.pairs.iter().enumerate() {
                let (a, b) = (p.id[e.i as usize], p.id[e.j as usize]);
                let (h, r) = (list.pair_history[k], list.pair_rolling[k]);
                if before.contains(&(a, b)) || before.contains(&(b, a)) {
                    carried += 1;
                    turned += before.contains(&(b, a)) as usize;
                    assert_eq!(h.tangential_m, spring(a, b), "history turned with the pair");
                    assert_eq!(r, 2.0 * spring(a, b));
                } else {
                    assert_eq!((h, r), (StoredHistory::default(), DVec3::ZERO));
                }
            }
            assert!(carried > list.pairs.len() / 2 && turned > 0);
            for (e, h) in list.walls.iter().zip(&list.wall_history) {
                if h.is_active() {
                    assert_eq!(h.tangential_m.x, p.id[e.i as usize] as f64);
                    assert_eq!(h.tangential_m.y, e.wall as f64);
                }
            }
        }
        assert!(
            routes.iter().all(|&r| r > 0),
            "every route of body j's share is tested: {routes:?}"
        );
    }
}
