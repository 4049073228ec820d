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
//! when it runs on more than one thread (`Adjacency::ensure_j_side`).
//!
//! The parts, one file each: `grid` (the cell grid and the slot-ordered
//! copies the scan reads), `scan` (the candidate scan of one chunk, pairs and
//! walls), `history` (each new contact's history source and the fill of the
//! new lists), `rebuild` (the rebuild that runs them in order), `adjacency`
//! (each particle's runs in the lists), `j_side` (where body j's share of a
//! pair goes, and the j-ordered side of the adjacency) and `list` (the contact
//! list itself and the buffer sizing the others share).

mod adjacency;
mod grid;
mod history;
mod j_side;
mod list;
mod rebuild;
mod scan;
#[cfg(test)]
mod tests;

pub(crate) use adjacency::Adjacency;
pub(crate) use j_side::{contact_block_shift, j_share_route, J_BUFFERED};
pub use list::{ContactList, PairEntry, WallEntry};
pub(crate) use rebuild::{rebuild, reserve, NeighborScratch};
