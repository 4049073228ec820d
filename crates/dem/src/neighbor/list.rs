//! The persistent contact list the neighbour search fills and the contact
//! stage reads (pair and wall entries with their carried histories), and the
//! buffer sizing every part of the rebuild shares. A leaf: the other parts of
//! `neighbor` import it, it imports none of them.

use std::mem::MaybeUninit;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::contact::StoredHistory;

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

/// Keep a quarter of spare capacity, so a list that creeps up by a few entries
/// per rebuild does not reallocate every time.
#[inline]
pub(super) fn headroom<T>(v: &mut Vec<T>, needed: usize) {
    let want = needed + needed / 4 + 16;
    if v.capacity() < needed + needed / 8 + 8 {
        v.reserve(want - v.len());
    }
}

/// `v` at length `len` for a caller that overwrites every element: only the
/// elements beyond the old length are initialised (no fill pass per rebuild).
pub(super) fn overwritten<T: Copy + Default>(v: &mut Vec<T>, len: usize) {
    headroom(v, len);
    v.resize(len, T::default());
}

/// `v` emptied with room for `len` elements; the room to write them in.
pub(super) fn room<T>(v: &mut Vec<T>, len: usize) -> &mut [MaybeUninit<T>] {
    v.clear();
    headroom(v, len);
    &mut v.spare_capacity_mut()[..len]
}
