//! The candidate scan of one chunk of slots: per particle the half stencil's
//! slot ranges (distance test, scalar or four slots at a time with AVX2), its
//! walls, and each new contact's history source in the old list.

use glam::DVec3;

use super::grid::{Grid, SortedView, PAD, STENCIL_ROWS};
use super::history::{OldList, NO_SOURCE};
use super::list::{PairEntry, WallEntry};
use crate::wall::Wall;

/// What one candidate chunk found, in slot order.
#[derive(Clone, Debug, Default)]
pub(super) struct ChunkOut {
    pub(super) pairs: Vec<PairEntry>,
    /// Per pair/wall contact: where its history comes from (see [`NO_SOURCE`]).
    pub(super) pair_src: Vec<u32>,
    pub(super) walls: Vec<WallEntry>,
    pub(super) wall_src: Vec<u32>,
    /// Per slot of the chunk: its number of pairs as body i, and of walls.
    pub(super) pair_len: Vec<u32>,
    pub(super) wall_len: Vec<u32>,
    /// One particle's stencil slots, compacted to those within reach.
    pub(super) hits: Vec<u32>,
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
pub(super) struct ScanInput<'a> {
    pub(super) grid: Grid<'a>,
    pub(super) q: SortedView<'a>,
    /// Slot → store index before the re-sort.
    pub(super) order: &'a [u32],
    /// The store was re-sorted: store index == slot.
    pub(super) sorted: bool,
    pub(super) walls: &'a [Wall],
    pub(super) extra_m: f64,
    pub(super) old: Option<OldList<'a>>,
}

/// Candidates of the slots `a..b`, cell by cell, each with its history source.
pub(super) fn scan_chunk(inp: &ScanInput, a: usize, b: usize, out: &mut ChunkOut) {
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
pub(super) unsafe fn scan_chunk_avx2(inp: &ScanInput, a: usize, b: usize, out: &mut ChunkOut) {
    scan_chunk_with::<true>(inp, a, b, out);
}

#[inline(always)]
pub(super) fn scan_chunk_with<const AVX2: bool>(
    inp: &ScanInput,
    a: usize,
    b: usize,
    out: &mut ChunkOut,
) {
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
