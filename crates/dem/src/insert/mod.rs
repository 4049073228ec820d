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
//! The parts: `spec` (what is asked for and what comes back), `validate`
//! (the spec's checks and the count per class),
//! `random` and `lattice` (the two methods), `insertion` (an insertion as
//! engine input: spheres, clumps or a scene) and `settling` (running the bed
//! to rest).

use rand::SeedableRng;
use rand_pcg::Pcg64;

use crate::error::Result;

mod insertion;
mod lattice;
mod random;
mod settling;
mod spec;
mod validate;

pub use settling::{body_count, settle_to_rest, SettleCriterion, SettleReport};
pub use spec::{Amount, FractionBasis, InsertSpec, Insertion, Method, Placement, SizeClass};

use lattice::lattice;
use random::random_sequential;
use validate::{class_counts, validate};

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
