//! Random sequential placement: tries drawn in the live cells of a grid,
//! pushed out of overlaps, checked against the member spheres placed so far.

use glam::{DQuat, DVec3};
use rand::RngExt;
use rand_pcg::Pcg64;

use geometry::ClumpTemplate;

use super::spec::{Amount, InsertSpec, Placement};
use crate::error::{DemError, Result};

/// Uniform on SO(3) (Shoemake's subgroup algorithm).
fn random_orientation(rng: &mut Pcg64) -> DQuat {
    let u1: f64 = rng.random();
    let a: f64 = std::f64::consts::TAU * rng.random::<f64>();
    let b: f64 = std::f64::consts::TAU * rng.random::<f64>();
    let (s1, s2) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(s1 * a.sin(), s1 * a.cos(), s2 * b.sin(), s2 * b.cos()).normalize()
}

pub(super) fn orientation_for(template: &ClumpTemplate, rng: &mut Pcg64) -> DQuat {
    if template.spheres_body.len() == 1 {
        DQuat::IDENTITY
    } else {
        random_orientation(rng)
    }
}

/// Placed member spheres in a uniform cell grid with cell side ≥ the largest
/// member diameter, so overlapping spheres lie in adjacent cells. Cells hold
/// linked lists (one `head` per cell, one `next` per sphere).
struct SphereGrid {
    lo_m: DVec3,
    inv_cell_m: f64,
    dims: [usize; 3],
    head: Vec<u32>,
    next: Vec<u32>,
    centre_m: Vec<DVec3>,
    radius_m: Vec<f64>,
}

const EMPTY: u32 = u32::MAX;

impl SphereGrid {
    fn new(lo_m: DVec3, hi_m: DVec3, max_radius_m: f64, expected_spheres: usize) -> Self {
        let size = hi_m - lo_m;
        // Coarser cells when the region is huge compared with the particles,
        // so memory follows the particle count, not the region volume.
        let max_cells = (8 * expected_spheres).max(1 << 16) as f64;
        let cell_m = (2.0 * max_radius_m).max((size.x * size.y * size.z / max_cells).cbrt());
        let dims = [
            ((size.x / cell_m).ceil() as usize).max(1),
            ((size.y / cell_m).ceil() as usize).max(1),
            ((size.z / cell_m).ceil() as usize).max(1),
        ];
        SphereGrid {
            lo_m,
            inv_cell_m: 1.0 / cell_m,
            dims,
            head: vec![EMPTY; dims[0] * dims[1] * dims[2]],
            next: Vec::with_capacity(expected_spheres),
            centre_m: Vec::with_capacity(expected_spheres),
            radius_m: Vec::with_capacity(expected_spheres),
        }
    }

    fn cell_of(&self, x: DVec3) -> [usize; 3] {
        let c = (x - self.lo_m) * self.inv_cell_m;
        let f = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
        [
            f(c.x, self.dims[0]),
            f(c.y, self.dims[1]),
            f(c.z, self.dims[2]),
        ]
    }

    fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The first placed sphere overlapping a sphere at `x` of radius `r`.
    fn first_overlap(&self, x: DVec3, r: f64) -> Option<usize> {
        let c = self.cell_of(x);
        let range = |k: usize| c[k].saturating_sub(1)..=(c[k] + 1).min(self.dims[k] - 1);
        for k in range(2) {
            for j in range(1) {
                for i in range(0) {
                    let mut s = self.head[self.flat([i, j, k])];
                    while s != EMPTY {
                        let su = s as usize;
                        let reach = r + self.radius_m[su];
                        if (self.centre_m[su] - x).length_squared() < reach * reach {
                            return Some(su);
                        }
                        s = self.next[su];
                    }
                }
            }
        }
        None
    }

    fn add(&mut self, x: DVec3, r: f64) {
        let cell = self.flat(self.cell_of(x));
        let id = self.centre_m.len() as u32;
        self.centre_m.push(x);
        self.radius_m.push(r);
        self.next.push(self.head[cell]);
        self.head[cell] = id;
    }
}

/// Class of every particle in insertion order: largest bounding radius first
/// (big particles are the hard ones to fit; small ones fill the gaps).
fn largest_first(spec: &InsertSpec, counts: &[usize]) -> Vec<usize> {
    let mut classes: Vec<usize> = (0..counts.len()).collect();
    classes.sort_by(|&a, &b| {
        spec.classes[b]
            .template
            .bounding_radius_m
            .total_cmp(&spec.classes[a].template.bounding_radius_m)
            .then(a.cmp(&b))
    });
    classes
        .iter()
        .flat_map(|&k| std::iter::repeat_n(k, counts[k]))
        .collect()
}

/// Consecutive misses after which a candidate cell is dropped.
const CELL_MISS_LIMIT: u8 = 24;

/// Candidate cells for the centres of mass of one class: positions are drawn
/// uniformly in a uniformly chosen live cell (uniform over the live cells,
/// which have equal volume); a cell is dropped after [`CELL_MISS_LIMIT`]
/// consecutive misses, or at once when a one-sphere particle lands in it
/// (cells are no wider than 2r/√3, so a second centre there would overlap).
/// Late in a fill most of the region is covered; drawing only from live
/// cells keeps the tries where free space is left.
struct LiveCells {
    lo_m: DVec3,
    cell_m: DVec3,
    dims: [usize; 3],
    live: Vec<u32>,
    slot: Vec<u32>,
    misses: Vec<u8>,
}

impl LiveCells {
    fn new(lo_m: DVec3, hi_m: DVec3, target_cell_m: f64, max_cells: usize) -> Self {
        let size = (hi_m - lo_m).max(DVec3::ZERO);
        let volume =
            size.x.max(target_cell_m) * size.y.max(target_cell_m) * size.z.max(target_cell_m);
        let cell_m = target_cell_m.max((volume / max_cells as f64).cbrt());
        let n = |l: f64| ((l / cell_m).ceil() as usize).max(1);
        let dims = [n(size.x), n(size.y), n(size.z)];
        let cells = dims[0] * dims[1] * dims[2];
        LiveCells {
            lo_m,
            cell_m: size / DVec3::new(dims[0] as f64, dims[1] as f64, dims[2] as f64),
            dims,
            live: (0..cells as u32).collect(),
            slot: (0..cells as u32).collect(),
            misses: vec![0; cells],
        }
    }

    fn draw(&self, rng: &mut Pcg64) -> (u32, DVec3) {
        let cell = self.live[rng.random_range(0..self.live.len())];
        let c = cell as usize;
        let ijk = DVec3::new(
            (c % self.dims[0]) as f64,
            ((c / self.dims[0]) % self.dims[1]) as f64,
            (c / (self.dims[0] * self.dims[1])) as f64,
        );
        let u = DVec3::new(rng.random(), rng.random(), rng.random());
        (cell, self.lo_m + (ijk + u) * self.cell_m)
    }

    /// The cell holding `x`, if `x` lies in the cells' box.
    fn cell_at(&self, x: DVec3) -> Option<u32> {
        let c = (x - self.lo_m) / self.cell_m;
        let mut flat = 0usize;
        for k in (0..3).rev() {
            let v = if self.cell_m[k] > 0.0 {
                c[k].floor()
            } else {
                0.0
            };
            if !(v >= 0.0 && v < self.dims[k] as f64) {
                return None;
            }
            flat = flat * self.dims[k] + v as usize;
        }
        Some(flat as u32)
    }

    fn kill(&mut self, cell: u32) {
        let at = self.slot[cell as usize];
        if at == EMPTY {
            return;
        }
        let last = *self.live.last().expect("live cell");
        self.live.swap_remove(at as usize);
        if last != cell {
            self.slot[last as usize] = at;
        }
        self.slot[cell as usize] = EMPTY;
    }

    fn miss(&mut self, cell: u32) {
        let m = &mut self.misses[cell as usize];
        *m += 1;
        if *m >= CELL_MISS_LIMIT {
            self.kill(cell);
        }
    }
}

/// Pushes of one try before it counts as a miss.
const MAX_PUSHES: usize = 4;

/// A free centre of mass near `drawn` for members at offsets `world`: a try
/// that overlaps a placed sphere is moved out along their line of centres to
/// touching (plus 1e-9 relative), then clamped back into `[com_lo, com_hi]`,
/// up to [`MAX_PUSHES`] times. Late in a fill most tries hit something;
/// pushing lands them in contact with a neighbour instead of throwing them
/// away, which is what makes 0.35 reachable in a few tries per particle
/// (plain rejection stalls well below that).
fn push_free(
    drawn: DVec3,
    com_lo: DVec3,
    com_hi: DVec3,
    world: &[(DVec3, f64)],
    grid: &SphereGrid,
) -> Option<DVec3> {
    let mut com = drawn.clamp(com_lo, com_hi);
    for push in 0..=MAX_PUSHES {
        let hit = world
            .iter()
            .find_map(|&(o, r)| grid.first_overlap(com + o, r).map(|j| (o, r, j)));
        let Some((o, r, j)) = hit else {
            return Some(com);
        };
        if push == MAX_PUSHES {
            break;
        }
        let x = com + o;
        let away = x - grid.centre_m[j];
        let len = away.length();
        if len == 0.0 {
            break;
        }
        let reach = (r + grid.radius_m[j]) * (1.0 + 1e-9);
        com = (com + away * (reach / len - 1.0)).clamp(com_lo, com_hi);
    }
    None
}

pub(super) fn random_sequential(
    spec: &InsertSpec,
    counts: &[usize],
    attempts_per_particle: u64,
    region_volume_m3: f64,
    rng: &mut Pcg64,
) -> Result<(Vec<Placement>, u64)> {
    let (lo, hi) = (spec.region_lo_m, spec.region_hi_m);
    let order = largest_first(spec, counts);
    let members: usize = counts
        .iter()
        .zip(&spec.classes)
        .map(|(&n, c)| n * c.template.spheres_body.len())
        .sum();
    let max_radius_m = spec
        .classes
        .iter()
        .flat_map(|c| c.template.spheres_body.iter().map(|s| s.1))
        .fold(0.0, f64::max);
    let mut grid = SphereGrid::new(lo, hi, max_radius_m, members);
    let max_cells = (32 * members).max(1 << 16);
    let mut placements = Vec::with_capacity(order.len());
    let mut world: Vec<(DVec3, f64)> = Vec::new();
    let mut attempts = 0u64;
    let mut solid_m3 = 0.0;
    let mut cells: Option<(usize, LiveCells)> = None;
    let inset_m = 1e-12 * lo.abs().max(hi.abs()).max_element().max(max_radius_m);
    for (n, &class) in order.iter().enumerate() {
        let template = &spec.classes[class].template;
        let single = template.spheres_body.len() == 1;
        if cells.as_ref().is_none_or(|(k, _)| *k != class) {
            let r_min = template
                .spheres_body
                .iter()
                .map(|s| s.1)
                .fold(f64::INFINITY, f64::min);
            // One-sphere centres keep a radius off the walls.
            let inset = if single { r_min } else { 0.0 };
            let live = LiveCells::new(lo + inset, hi - inset, 2.0 * r_min / 3f64.sqrt(), max_cells);
            cells = Some((class, live));
        }
        let live = &mut cells.as_mut().expect("cells").1;
        let mut placed = false;
        let mut tries = 0;
        while tries < attempts_per_particle && !live.live.is_empty() {
            tries += 1;
            attempts += 1;
            let q = orientation_for(template, rng);
            world.clear();
            let (mut ext_lo, mut ext_hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            for &(c, r) in &template.spheres_body {
                let o = q * c;
                ext_lo = ext_lo.min(o - r);
                ext_hi = ext_hi.max(o + r);
                world.push((o, r));
            }
            let (cell, drawn) = live.draw(rng);
            // Every member inside the region: clamp the centre of mass into
            // the box that keeps them in (a push off the walls).
            // The inset keeps rounding in `com + o − r` from poking a member
            // out by an ulp.
            let (com_lo, com_hi) = (lo - ext_lo + inset_m, hi - ext_hi - inset_m);
            if (com_hi - com_lo).min_element() < 0.0 {
                live.miss(cell);
                continue;
            }
            let Some(com) = push_free(drawn, com_lo, com_hi, &world, &grid) else {
                live.miss(cell);
                continue;
            };
            if world.iter().any(|&(o, r)| {
                (com + o - r - lo).min_element() < 0.0 || (hi - (com + o + r)).min_element() < 0.0
            }) {
                live.miss(cell);
                continue;
            }
            for &(o, r) in &world {
                grid.add(com + o, r);
            }
            placements.push(Placement {
                class,
                position_m: com,
                orientation: q,
            });
            solid_m3 += template.volume_m3;
            live.misses[cell as usize] = 0;
            if single {
                if let Some(c) = live.cell_at(com) {
                    live.kill(c);
                }
            }
            placed = true;
            break;
        }
        if !placed {
            let field = match spec.amount {
                Amount::Count(_) => "amount.count",
                Amount::PackingFraction(_) => "amount.packing_fraction",
            };
            let target = match spec.amount {
                Amount::Count(c) => format!("{c} particles"),
                Amount::PackingFraction(p) => format!("packing fraction {p}"),
            };
            let why = if live.live.is_empty() {
                format!("found no free spot left (every candidate cell missed {CELL_MISS_LIMIT} times in a row)")
            } else {
                format!("found no free spot in {attempts_per_particle} attempts")
            };
            return Err(DemError::invalid(
                field,
                format!(
                    "{target} not reached by random placement: particle {} (class {class}) {why} after {n} of {} placed, packing fraction reached {:.4} (seed {}); lower the target or use the lattice method",
                    n + 1,
                    order.len(),
                    solid_m3 / region_volume_m3,
                    spec.seed
                ),
            ));
        }
    }
    Ok((placements, attempts))
}
