//! Body j's share of a pair: which contact block's task hands it over
//! ([`j_share_route`]), and the j-ordered side of the adjacency for the pairs
//! whose share is buffered.

use rayon::prelude::*;

use super::list::{headroom, overwritten, PairEntry};

/// log2 of the length of a contact block: the contact stage runs one task per
/// block of consecutive particles (store order). The length depends only on
/// the particle count (about an eighth of it, a power of two, at least 256), so
/// the sums are the same for any thread count.
pub(crate) fn contact_block_shift(n: usize) -> u32 {
    n.div_ceil(8).max(256).next_power_of_two().trailing_zeros()
}

/// Where pair (i, j) hands body j its share, by the contact blocks of the two
/// bodies: [`J_INSIDE`] (the same block), [`J_FROM_PREVIOUS`] (j in the block
/// right after i's) or [`J_BUFFERED`] (any other block). Each of body j's two
/// sums has one writer, the task of j's block or of the block before it, so
/// every thread count adds the same shares in the same order. With the store
/// sorted by cell and the half stencil reaching forward in cell order, nearly
/// every pair across blocks is of the second kind, and buffered pairs are rare.
#[inline(always)]
pub(crate) fn j_share_route(i: usize, j: usize, shift: u32) -> usize {
    (j >> shift).wrapping_sub(i >> shift).min(J_BUFFERED)
}

/// [`j_share_route`]: body j's `inside` sum.
pub(crate) const J_INSIDE: usize = 0;
/// [`j_share_route`]: body j's sum of the shares from the block before its own.
pub(crate) const J_FROM_PREVIOUS: usize = 1;
/// [`j_share_route`]: the j-ordered buffer (`j_slot`).
pub(crate) const J_BUFFERED: usize = 2;

// the contact stage keeps body j's two unbuffered sums side by side and picks
// one by `2 * j + route`, so those two routes must be 0 and 1
const _: () = assert!(J_INSIDE == 0 && J_FROM_PREVIOUS == 1 && J_BUFFERED == 2);

/// Pairs per task of the j side's first pass.
pub(super) const J_SIDE_CHUNK: usize = 1 << 14;

/// `j_slot` of a pair that is not buffered (it has no j-side slot).
pub(super) const NO_SLOT: u32 = u32::MAX;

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
pub(super) fn build_j_side(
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
