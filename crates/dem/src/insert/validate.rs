//! The checks of an insertion spec, and the number of particles per class.

use super::spec::{Amount, FractionBasis, InsertSpec, Method};
use crate::error::{DemError, Result};

/// Densest packing of equal spheres (Kepler): no target above it is possible.
const DENSEST_PACKING_FRACTION: f64 = 0.740_480_489_693_061;

/// Fractions must sum to 1 within this.
const FRACTION_SUM_TOLERANCE: f64 = 1e-6;

/// Checks the spec; returns the region volume, m³.
pub(super) fn validate(spec: &InsertSpec) -> Result<f64> {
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
pub(super) fn class_counts(spec: &InsertSpec, region_volume_m3: f64) -> Result<Vec<usize>> {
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
