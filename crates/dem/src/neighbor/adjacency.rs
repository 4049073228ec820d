//! Where each particle's contacts sit in the list: its runs as body i and in
//! the wall list, built after every rebuild, and the j side, built on demand
//! by the contact stage.

use super::j_side::{build_j_side, J_SIDE_CHUNK};
use super::list::{ContactList, PairEntry, WallEntry};

/// Where each particle's contacts sit, for the fixed-order gather. The pair
/// list is grouped by body i (candidates are pushed particle by particle) and the
/// wall list by particle, so those are runs `[start, len]`; the buffered pairs
/// ([`j_share_route`](super::j_share_route)) where a particle is body j are a CSR list of pair
/// indices, in the contact stage's visiting order (particles in store order,
/// runs in list order).
#[derive(Clone, Debug, Default)]
pub(crate) struct Adjacency {
    pub(crate) i_run: Vec<[u32; 2]>,
    pub(crate) wall_run: Vec<[u32; 2]>,
    pub(crate) j_start: Vec<u32>,
    pub(crate) j_entries: Vec<u32>,
    /// For a buffered pair k, its slot in the j-ordered side buffer (inverse of
    /// `j_entries`); [`NO_SLOT`](super::j_side::NO_SLOT) for the other pairs.
    pub(crate) j_slot: Vec<u32>,
    /// Per j slot: 1 if the contact stage wrote a j side there this step, 0 if
    /// the pair was apart (its side is then not written, and the gather skips it).
    pub(crate) j_live: Vec<u8>,
    cursor: Vec<u32>,
    /// Per fixed chunk of the list, its buffered pairs as (i, pair index k, j)
    /// (the j side's first pass; reused buffers).
    buffered_of_chunk: Vec<Vec<(u32, u32, u32)>>,
    /// (i, pair index k, j) of the buffered pairs, in visiting order (scratch of the j side).
    buffered: Vec<(u32, u32, u32)>,
    /// The j side (`j_start` … `j_live`) describes the current list. A rebuild
    /// leaves it out; the next contact stage builds it
    /// ([`Adjacency::ensure_j_side`]).
    pub(crate) j_built: bool,
}

impl Adjacency {
    pub(crate) fn build(&mut self, n_particles: usize, list: &ContactList) {
        self.build_from(n_particles, &list.pairs, &list.walls);
    }

    /// [`Adjacency::build`] from the two candidate arrays.
    pub(crate) fn build_from(
        &mut self,
        n_particles: usize,
        pairs: &[PairEntry],
        walls: &[WallEntry],
    ) {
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
    pub(crate) fn ensure_j_side(&mut self, pairs: &[PairEntry]) {
        self.ensure_j_side_chunked(pairs, J_SIDE_CHUNK);
    }

    /// [`Adjacency::ensure_j_side`] with `chunk_len` pairs per task of the first
    /// pass (the result does not depend on it; tests pass small chunks).
    pub(super) fn ensure_j_side_chunked(&mut self, pairs: &[PairEntry], chunk_len: usize) {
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

    pub(crate) fn reserve(&mut self, particles: usize, pairs: usize) {
        self.j_entries.reserve(pairs);
        self.j_slot.reserve(pairs);
        self.j_live.reserve(pairs);
        self.i_run.reserve(particles);
        self.wall_run.reserve(particles);
        self.j_start.reserve(particles + 1);
    }
}
