//! What an insertion is asked for and what it gives back: the size classes,
//! the spec and the resulting placements. A leaf: the methods and checks in
//! the sibling files import it, it imports none of them.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use geometry::ClumpTemplate;

use crate::error::{DemError, Result};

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
