//! Insertion: fills an axis-aligned box with spheres or clumps without initial
//! overlaps, for a particle-size distribution given as (template, fraction)
//! size classes, then settles the bed under gravity to a kinetic-energy
//! criterion.
//!
//! Fractions are by volume (what soil grading curves give) or by number
//! ([`FractionBasis`]). The number of particles per class is apportioned
//! deterministically (largest remainder) from the fractions and the target,
//! so the classes are honoured to within one particle, not only within
//! sampling error; only the positions and orientations are random.
//!
//! Two methods ([`Method`]):
//! - random sequential placement: each try draws a centre of mass uniformly
//!   in a live candidate cell (and, for clumps, an orientation uniform on
//!   SO(3)), largest class first; a try that overlaps a placed member sphere
//!   is pushed out along the line of centres to touching (at most 4 pushes),
//!   and kept only when no member sphere overlaps one already placed
//!   (cell-grid test on the member spheres, not the bounding spheres) and
//!   every member is inside. Candidate cells are dropped after 24 misses in
//!   a row. Monodisperse spheres reach 0.35 in a few tries per particle and
//!   stall near 0.375 (in a box 20 diameters wide); a target beyond what is
//!   reached is an error that says how far it got;
//! - a simple cubic lattice with jitter for denser starts, spacing
//!   2 R_b (1 + j) from the largest bounding radius R_b and jitter fraction
//!   j, every site moved by up to j R_b per axis: bounding spheres of two
//!   sites can touch but never overlap, whatever the jitter draws.
//!
//! Every member sphere lies fully inside the region. The seed is recorded in
//! the result; the same spec gives the same placements.

use glam::{DQuat, DVec3};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use geometry::ClumpTemplate;

use crate::clump::ClumpSpec;
use crate::error::{DemError, Result};
use crate::particles::SphereSpec;
use crate::sim::{Scene, Simulation};
use crate::wall::Wall;

/// Densest packing of equal spheres (Kepler): no target above it is possible.
pub const DENSEST_PACKING_FRACTION: f64 = 0.740_480_489_693_061;

/// Fractions must sum to 1 within this.
pub const FRACTION_SUM_TOLERANCE: f64 = 1e-6;

/// One size class of the particle-size distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizeClass {
    /// Shape and size; a single sphere is a one-sphere template.
    pub template: ClumpTemplate,
    /// Share of the class, by volume or by number ([`FractionBasis`]).
    pub fraction: f64,
    /// Material index of the particles of this class.
    pub material: usize,
}

impl SizeClass {
    /// A class of single spheres of radius `radius_m`.
    pub fn sphere(radius_m: f64, fraction: f64, material: usize) -> Result<Self> {
        Self::clump(&[(DVec3::ZERO, radius_m)], fraction, material)
    }

    /// A class of clumps made of `spheres` (centre, radius_m) in any frame.
    pub fn clump(spheres: &[(DVec3, f64)], fraction: f64, material: usize) -> Result<Self> {
        let template = ClumpTemplate::new(spheres)
            .map_err(|e| DemError::invalid("size class template", e.to_string()))?;
        Ok(SizeClass {
            template,
            fraction,
            material,
        })
    }
}

/// What the class fractions measure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum FractionBasis {
    /// Share of the solid volume (mass for one density), as in a grading curve.
    #[default]
    Volume,
    /// Share of the number of particles.
    Number,
}

/// How many particles to insert.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Amount {
    /// Exactly this many particles.
    Count(usize),
    /// Solid volume / region volume.
    PackingFraction(f64),
}

/// How positions are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Method {
    /// Random sequential placement; each particle gets up to
    /// `attempts_per_particle` random tries before the insertion fails.
    Random { attempts_per_particle: u64 },
    /// Simple cubic lattice, filled from the bottom (low z) up, spacing
    /// 2 R_b (1 + `jitter_fraction`), each site moved by up to
    /// `jitter_fraction` R_b per axis; R_b = the largest bounding radius.
    Lattice { jitter_fraction: f64 },
}

impl Method {
    /// Random placement with up to 100 000 tries per particle.
    pub const RANDOM: Method = Method::Random {
        attempts_per_particle: 100_000,
    };
}

/// Everything an insertion needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InsertSpec {
    /// Low corner of the region, m.
    pub region_lo_m: DVec3,
    /// High corner of the region, m.
    pub region_hi_m: DVec3,
    pub classes: Vec<SizeClass>,
    pub basis: FractionBasis,
    pub amount: Amount,
    pub method: Method,
    pub seed: u64,
}

/// One placed particle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// Index into the spec's classes (the template index of [`Insertion::clump_specs`]).
    pub class: usize,
    /// Centre of mass, m.
    pub position_m: DVec3,
    /// Body (principal) frame → world; identity for one-sphere templates.
    pub orientation: DQuat,
}

/// The result of [`insert`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Insertion {
    pub placements: Vec<Placement>,
    /// The classes of the spec (templates and materials for the conversions).
    pub classes: Vec<SizeClass>,
    pub seed: u64,
    /// Particles per class.
    pub counts: Vec<usize>,
    /// Σ template volumes, m³.
    pub solid_volume_m3: f64,
    /// Solid volume / region volume.
    pub packing_fraction: f64,
    /// Positions tried (random method) or sites drawn (lattice).
    pub attempts: u64,
}

/// Fill the region as `spec` says, or explain why it cannot be done.
pub fn insert(spec: &InsertSpec) -> Result<Insertion> {
    let region_volume_m3 = validate(spec)?;
    let counts = class_counts(spec, region_volume_m3)?;
    let mut rng = Pcg64::seed_from_u64(spec.seed);
    let (placements, attempts) = match spec.method {
        Method::Random {
            attempts_per_particle,
        } => random_sequential(
            spec,
            &counts,
            attempts_per_particle,
            region_volume_m3,
            &mut rng,
        )?,
        Method::Lattice { jitter_fraction } => lattice(spec, &counts, jitter_fraction, &mut rng)?,
    };
    let solid_volume_m3: f64 = counts
        .iter()
        .zip(&spec.classes)
        .map(|(&n, c)| n as f64 * c.template.volume_m3)
        .sum();
    Ok(Insertion {
        placements,
        classes: spec.classes.clone(),
        seed: spec.seed,
        counts,
        solid_volume_m3,
        packing_fraction: solid_volume_m3 / region_volume_m3,
        attempts,
    })
}

impl Insertion {
    /// One line for logs.
    pub fn summary(&self) -> String {
        format!(
            "inserted {} particles (per class {:?}), packing fraction {:.4}, {} attempts, seed {}",
            self.placements.len(),
            self.counts,
            self.packing_fraction,
            self.attempts,
            self.seed
        )
    }

    /// Solid-volume share of each class as placed.
    pub fn volume_fractions(&self) -> Vec<f64> {
        self.counts
            .iter()
            .zip(&self.classes)
            .map(|(&n, c)| n as f64 * c.template.volume_m3 / self.solid_volume_m3)
            .collect()
    }

    /// Number share of each class as placed.
    pub fn number_fractions(&self) -> Vec<f64> {
        let n = self.placements.len() as f64;
        self.counts.iter().map(|&c| c as f64 / n).collect()
    }

    /// World centres and radii of every member sphere, in placement order.
    pub fn member_spheres(&self) -> Vec<(DVec3, f64)> {
        let mut out = Vec::new();
        for p in &self.placements {
            for &(c, r) in &self.classes[p.class].template.spheres_body {
                out.push((p.position_m + p.orientation * c, r));
            }
        }
        out
    }

    /// Free spheres for [`Simulation::new`]; every class must be a one-sphere
    /// template (the sphere centre is the centre of mass).
    pub fn sphere_specs(&self) -> Result<Vec<SphereSpec>> {
        if let Some((k, c)) = self
            .classes
            .iter()
            .enumerate()
            .find(|(_, c)| c.template.spheres_body.len() != 1)
        {
            return Err(DemError::invalid(
                format!("classes[{k}].template"),
                format!(
                    "has {} spheres; use clump_specs or scene for clumps",
                    c.template.spheres_body.len()
                ),
            ));
        }
        Ok(self
            .placements
            .iter()
            .map(|p| {
                let c = &self.classes[p.class];
                SphereSpec::at(p.position_m, c.template.spheres_body[0].1, c.material)
            })
            .collect())
    }

    /// The class templates, in class order (template index = class index).
    pub fn templates(&self) -> Vec<ClumpTemplate> {
        self.classes.iter().map(|c| c.template.clone()).collect()
    }

    /// Every particle as a clump at rest (template index = class index, see
    /// [`Insertion::templates`]), one-sphere templates included.
    pub fn clump_specs(&self) -> Vec<ClumpSpec> {
        self.placements
            .iter()
            .map(|p| {
                ClumpSpec::at(
                    p.class,
                    p.position_m,
                    p.orientation,
                    self.classes[p.class].material,
                )
            })
            .collect()
    }

    /// A scene with one-sphere classes as free spheres and the others as
    /// clumps (templates renumbered to the multi-sphere classes only).
    pub fn scene(&self, walls: Vec<Wall>) -> Scene {
        let mut template_of_class = vec![usize::MAX; self.classes.len()];
        let mut clump_templates = Vec::new();
        for (k, c) in self.classes.iter().enumerate() {
            if c.template.spheres_body.len() > 1 {
                template_of_class[k] = clump_templates.len();
                clump_templates.push(c.template.clone());
            }
        }
        let mut spheres = Vec::new();
        let mut clumps = Vec::new();
        for p in &self.placements {
            let c = &self.classes[p.class];
            if template_of_class[p.class] == usize::MAX {
                spheres.push(SphereSpec::at(
                    p.position_m,
                    c.template.spheres_body[0].1,
                    c.material,
                ));
            } else {
                clumps.push(ClumpSpec::at(
                    template_of_class[p.class],
                    p.position_m,
                    p.orientation,
                    c.material,
                ));
            }
        }
        Scene {
            spheres,
            clump_templates,
            clumps,
            walls,
            ..Scene::default()
        }
    }
}

/// Checks the spec; returns the region volume, m³.
fn validate(spec: &InsertSpec) -> Result<f64> {
    let (lo, hi) = (spec.region_lo_m, spec.region_hi_m);
    if !lo.is_finite() {
        return Err(DemError::invalid(
            "region_lo_m",
            format!("{lo} (not finite)"),
        ));
    }
    if !hi.is_finite() {
        return Err(DemError::invalid(
            "region_hi_m",
            format!("{hi} (not finite)"),
        ));
    }
    let size = hi - lo;
    if size.min_element() <= 0.0 {
        return Err(DemError::invalid(
            "region_hi_m",
            format!("{hi} must exceed region_lo_m {lo} on every axis"),
        ));
    }
    if spec.classes.is_empty() {
        return Err(DemError::invalid(
            "classes",
            "empty (give at least one size class)",
        ));
    }
    for (k, c) in spec.classes.iter().enumerate() {
        if !(c.fraction >= 0.0 && c.fraction.is_finite()) {
            return Err(DemError::invalid(
                format!("classes[{k}].fraction"),
                format!("{} (must be finite and >= 0)", c.fraction),
            ));
        }
        let t = &c.template;
        if t.spheres_body.is_empty()
            || !(t.volume_m3 > 0.0 && t.volume_m3.is_finite())
            || !(t.bounding_radius_m > 0.0 && t.bounding_radius_m.is_finite())
        {
            return Err(DemError::invalid(
                format!("classes[{k}].template"),
                "no spheres or a non-positive volume",
            ));
        }
        // Random orientations need the whole bounding sphere to fit; the
        // lattice uses bounding spheres anyway.
        let diameter_m = 2.0 * t.bounding_radius_m;
        if c.fraction > 0.0 && diameter_m > size.min_element() {
            return Err(DemError::invalid(
                format!("classes[{k}].template"),
                format!(
                    "bounding diameter {diameter_m} m exceeds the region's smallest extent {} m",
                    size.min_element()
                ),
            ));
        }
    }
    let sum: f64 = spec.classes.iter().map(|c| c.fraction).sum();
    if (sum - 1.0).abs() > FRACTION_SUM_TOLERANCE {
        return Err(DemError::invalid(
            "classes[..].fraction",
            format!("sum to {sum} (must sum to 1 within {FRACTION_SUM_TOLERANCE})"),
        ));
    }
    match spec.amount {
        Amount::Count(0) => {
            return Err(DemError::invalid("amount.count", "0 (must be at least 1)"));
        }
        Amount::Count(_) => {}
        Amount::PackingFraction(phi) => {
            if !(phi > 0.0 && phi < DENSEST_PACKING_FRACTION) {
                return Err(DemError::invalid(
                    "amount.packing_fraction",
                    format!(
                        "{phi} (must be in (0, {DENSEST_PACKING_FRACTION:.4}), the densest sphere packing)"
                    ),
                ));
            }
        }
    }
    match spec.method {
        Method::Random {
            attempts_per_particle,
        } => {
            if attempts_per_particle == 0 {
                return Err(DemError::invalid(
                    "method.attempts_per_particle",
                    "0 (must be at least 1)",
                ));
            }
        }
        Method::Lattice { jitter_fraction } => {
            if !(0.0..=1.0).contains(&jitter_fraction) {
                return Err(DemError::invalid(
                    "method.jitter_fraction",
                    format!("{jitter_fraction} (must be in [0, 1])"),
                ));
            }
        }
    }
    Ok(size.x * size.y * size.z)
}

/// Particles per class: number shares (from volume shares if needed) times
/// the total, apportioned by largest remainder (ties to the lower index).
fn class_counts(spec: &InsertSpec, region_volume_m3: f64) -> Result<Vec<usize>> {
    let number_share: Vec<f64> = match spec.basis {
        FractionBasis::Number => spec.classes.iter().map(|c| c.fraction).collect(),
        FractionBasis::Volume => {
            let raw: Vec<f64> = spec
                .classes
                .iter()
                .map(|c| c.fraction / c.template.volume_m3)
                .collect();
            let s: f64 = raw.iter().sum();
            raw.iter().map(|x| x / s).collect()
        }
    };
    let s: f64 = number_share.iter().sum();
    let number_share: Vec<f64> = number_share.iter().map(|x| x / s).collect();
    let total = match spec.amount {
        Amount::Count(n) => n,
        Amount::PackingFraction(phi) => {
            let mean_volume_m3: f64 = number_share
                .iter()
                .zip(&spec.classes)
                .map(|(n, c)| n * c.template.volume_m3)
                .sum();
            let n = (phi * region_volume_m3 / mean_volume_m3).round();
            if n < 1.0 {
                return Err(DemError::invalid(
                    "amount.packing_fraction",
                    format!("{phi} is less than one particle in this region"),
                ));
            }
            if n > u32::MAX as f64 {
                return Err(DemError::invalid(
                    "amount.packing_fraction",
                    format!("{phi} needs {n:.3e} particles (more than 2^32)"),
                ));
            }
            n as usize
        }
    };
    let ideal: Vec<f64> = number_share.iter().map(|x| x * total as f64).collect();
    let mut counts: Vec<usize> = ideal.iter().map(|x| x.floor() as usize).collect();
    let mut left = total - counts.iter().sum::<usize>();
    let mut order: Vec<usize> = (0..counts.len()).collect();
    order.sort_by(|&a, &b| {
        let ra = ideal[a] - ideal[a].floor();
        let rb = ideal[b] - ideal[b].floor();
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    for &k in order.iter().cycle() {
        if left == 0 {
            break;
        }
        if spec.classes[k].fraction > 0.0 {
            counts[k] += 1;
            left -= 1;
        }
    }
    Ok(counts)
}

/// Uniform on SO(3) (Shoemake's subgroup algorithm).
fn random_orientation(rng: &mut Pcg64) -> DQuat {
    let u1: f64 = rng.random();
    let a: f64 = std::f64::consts::TAU * rng.random::<f64>();
    let b: f64 = std::f64::consts::TAU * rng.random::<f64>();
    let (s1, s2) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(s1 * a.sin(), s1 * a.cos(), s2 * b.sin(), s2 * b.cos()).normalize()
}

fn orientation_for(template: &ClumpTemplate, rng: &mut Pcg64) -> DQuat {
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
/// (plain rejection stalled at 0.31 with 10 000 tries per particle when
/// this was written).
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

fn random_sequential(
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

fn lattice(
    spec: &InsertSpec,
    counts: &[usize],
    jitter_fraction: f64,
    rng: &mut Pcg64,
) -> Result<(Vec<Placement>, u64)> {
    let (lo, hi) = (spec.region_lo_m, spec.region_hi_m);
    let bounding_m = spec
        .classes
        .iter()
        .zip(counts)
        .filter(|(_, &n)| n > 0)
        .map(|(c, _)| c.template.bounding_radius_m)
        .fold(0.0, f64::max);
    let jitter_m = jitter_fraction * bounding_m;
    let spacing_m = 2.0 * bounding_m * (1.0 + jitter_fraction);
    let margin_m = bounding_m + jitter_m;
    let size = hi - lo;
    let sites_along = |l: f64| {
        let free = l - 2.0 * margin_m;
        if free < 0.0 {
            0
        } else {
            // A hair of slack so an exact fit is not lost to rounding.
            (free / spacing_m * (1.0 + 1e-12)).floor() as usize + 1
        }
    };
    let n = [
        sites_along(size.x),
        sites_along(size.y),
        sites_along(size.z),
    ];
    let total: usize = counts.iter().sum();
    let sites = n[0] * n[1] * n[2];
    if total > sites {
        let field = match spec.amount {
            Amount::Count(_) => "amount.count",
            Amount::PackingFraction(_) => "amount.packing_fraction",
        };
        return Err(DemError::invalid(
            field,
            format!(
                "needs {total} particles but the lattice holds {sites} ({}x{}x{} at spacing {spacing_m} m)",
                n[0], n[1], n[2]
            ),
        ));
    }
    // Centred in x and y, from the floor up in z.
    let start = DVec3::new(
        lo.x + margin_m + 0.5 * (size.x - 2.0 * margin_m - (n[0] - 1) as f64 * spacing_m),
        lo.y + margin_m + 0.5 * (size.y - 2.0 * margin_m - (n[1] - 1) as f64 * spacing_m),
        lo.z + margin_m,
    );
    let per_layer = n[0] * n[1];
    let full_layers = total / per_layer;
    let mut chosen: Vec<usize> = (0..full_layers * per_layer).collect();
    let partial = total - chosen.len();
    if partial > 0 {
        let mut layer: Vec<usize> = (0..per_layer).collect();
        layer.shuffle(rng);
        let mut top: Vec<usize> = layer[..partial].to_vec();
        top.sort_unstable();
        chosen.extend(top.iter().map(|&s| full_layers * per_layer + s));
    }
    let mut class_of: Vec<usize> = counts
        .iter()
        .enumerate()
        .flat_map(|(k, &c)| std::iter::repeat_n(k, c))
        .collect();
    class_of.shuffle(rng);
    let mut placements = Vec::with_capacity(total);
    for (&site, &class) in chosen.iter().zip(&class_of) {
        let (i, j, k) = (site % n[0], (site / n[0]) % n[1], site / per_layer);
        let mut x = start + DVec3::new(i as f64, j as f64, k as f64) * spacing_m;
        if jitter_m > 0.0 {
            x += DVec3::new(
                rng.random_range(-jitter_m..=jitter_m),
                rng.random_range(-jitter_m..=jitter_m),
                rng.random_range(-jitter_m..=jitter_m),
            );
        }
        placements.push(Placement {
            class,
            position_m: x,
            orientation: orientation_for(&spec.classes[class].template, rng),
        });
    }
    Ok((placements, total as u64))
}

/// When [`settle_to_rest`] stops.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettleCriterion {
    /// Done when the kinetic energy per body (free sphere or clump) is below this, J.
    pub kinetic_energy_per_particle_j: f64,
    /// Check every this many steps.
    pub check_every_steps: u64,
    /// Do not check before this many steps: a bed inserted at rest has zero
    /// kinetic energy at step 0. Cover at least the free-fall time of the
    /// region, sqrt(2 h / g) / dt.
    pub min_steps: u64,
    /// Give up (error) after this many steps.
    pub max_steps: u64,
}

/// What [`settle_to_rest`] did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettleReport {
    /// Steps run by this call.
    pub steps: u64,
    /// Kinetic energy at the end, J.
    pub kinetic_energy_j: f64,
    pub kinetic_energy_per_particle_j: f64,
    /// Free spheres + clumps.
    pub bodies: usize,
    /// Simulated time of this call, s.
    pub settle_time_s: f64,
    /// Simulation time at the end, s.
    pub time_s: f64,
}

/// Free spheres + clumps of a simulation.
pub fn body_count(sim: &Simulation) -> usize {
    let free = sim
        .particles
        .clump
        .iter()
        .filter(|&&c| c == crate::clump::NO_CLUMP)
        .count();
    free + sim.clumps.len()
}

/// Run `sim` until its kinetic energy per body falls below the criterion
/// (checked every `check_every_steps` once `min_steps` have run). Errors
/// (naming `max_steps`, with the energy reached) when the step limit comes first;
/// the simulation is left in its last state either way.
pub fn settle_to_rest(sim: &mut Simulation, criterion: &SettleCriterion) -> Result<SettleReport> {
    let c = criterion;
    if !(c.kinetic_energy_per_particle_j > 0.0 && c.kinetic_energy_per_particle_j.is_finite()) {
        return Err(DemError::invalid(
            "kinetic_energy_per_particle_j",
            format!("{} (must be positive)", c.kinetic_energy_per_particle_j),
        ));
    }
    if c.check_every_steps == 0 {
        return Err(DemError::invalid(
            "check_every_steps",
            "0 (must be at least 1)",
        ));
    }
    if c.max_steps < c.min_steps {
        return Err(DemError::invalid(
            "max_steps",
            format!("{} is below min_steps {}", c.max_steps, c.min_steps),
        ));
    }
    let bodies = body_count(sim).max(1);
    let start_time_s = sim.time_s;
    let mut steps = 0u64;
    let report = |sim: &Simulation, steps: u64| {
        let ke = sim.kinetic_energy_j();
        SettleReport {
            steps,
            kinetic_energy_j: ke,
            kinetic_energy_per_particle_j: ke / bodies as f64,
            bodies,
            settle_time_s: sim.time_s - start_time_s,
            time_s: sim.time_s,
        }
    };
    if c.min_steps > 0 {
        sim.run(c.min_steps)?;
        steps = c.min_steps;
    }
    loop {
        let r = report(sim, steps);
        if r.kinetic_energy_per_particle_j < c.kinetic_energy_per_particle_j {
            return Ok(r);
        }
        if steps >= c.max_steps {
            return Err(DemError::invalid(
                "max_steps",
                format!(
                    "{} steps ({:.4} s) did not settle the bed: kinetic energy per particle {:.3e} J is above the criterion {:.3e} J ({} bodies)",
                    steps, r.settle_time_s, r.kinetic_energy_per_particle_j,
                    c.kinetic_energy_per_particle_j, bodies
                ),
            ));
        }
        let chunk = c.check_every_steps.min(c.max_steps - steps);
        sim.run(chunk)?;
        steps += chunk;
    }
}
