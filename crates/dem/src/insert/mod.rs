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
//!
//! The parts: `validate` (the spec's checks and the count per class),
//! `random` and `lattice` (the two methods), `insertion` (an insertion as
//! engine input: spheres, clumps or a scene) and `settling` (running the bed
//! to rest).

use glam::{DQuat, DVec3};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use geometry::ClumpTemplate;

use crate::error::{DemError, Result};

mod insertion;
mod lattice;
mod random;
mod settling;
mod validate;

pub use settling::{body_count, settle_to_rest, SettleCriterion, SettleReport};

use lattice::lattice;
use random::random_sequential;
use validate::{class_counts, validate};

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
