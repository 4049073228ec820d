//! The simple cubic lattice with jitter: dense starts, bounding spheres that
//! never overlap.

use glam::DVec3;
use rand::seq::SliceRandom;
use rand::RngExt;
use rand_pcg::Pcg64;

use super::random::orientation_for;
use super::spec::{Amount, InsertSpec, Placement};
use crate::error::{DemError, Result};

pub(super) fn lattice(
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
