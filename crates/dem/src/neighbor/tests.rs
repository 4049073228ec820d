//! Neighbour search against a brute-force search, and the history carry-over
//! and adjacency it leaves behind.

use glam::DVec3;

use super::grid::Grid;
use super::history::OldList;
use super::j_side::{J_BUFFERED, NO_SLOT};
use super::scan::{scan_chunk_with, ChunkOut, ScanInput};
use super::*;
use crate::contact::StoredHistory;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::{ParticleStore, SphereSpec};
use crate::wall::{box_walls, Wall};

#[cfg(target_arch = "x86_64")]
use super::scan::scan_chunk_avx2;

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
