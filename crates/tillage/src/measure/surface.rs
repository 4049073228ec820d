//! The soil surface on a cross-section (the y–z plane at one x station), as a
//! profile meter reads it, and what the field takes from two profiles, before
//! and after the pass: heave area A_e, the trench (sink) area, the largest
//! heave, and the furrow width D_A.
//!
//! Rule: the particles whose centres lie within `half_thickness_m` of the
//! station are sorted into lateral bins of `bin_width_m`; the surface height
//! of a bin is the highest particle top (centre z + radius) in it. A bin must
//! be at least one particle diameter wide, so that it always holds a column of
//! particles and the bin itself smooths the surface over a grain.

use glam::DVec3;

use super::{invalid, MeasureError};

/// Where a profile is read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Station along the travel direction, m.
    pub x_m: f64,
    /// Particles with |x − x_m| ≤ this count, m.
    pub half_thickness_m: f64,
    /// Lateral start of the first bin, m.
    pub y_min_m: f64,
    /// Lateral end: bins are added until they cover it, m.
    pub y_max_m: f64,
    pub bin_width_m: f64,
}

/// Surface height per lateral bin; `None` where the bin holds no particle.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceProfile {
    pub y0_m: f64,
    pub bin_width_m: f64,
    pub height_m: Vec<Option<f64>>,
}

impl SurfaceProfile {
    /// Lateral centre of bin `j`, m.
    pub fn y_centre_m(&self, j: usize) -> f64 {
        self.y0_m + (j as f64 + 0.5) * self.bin_width_m
    }

    pub fn len(&self) -> usize {
        self.height_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.height_m.is_empty()
    }

    /// (y, z) of every bin with particles, m (for plots).
    pub fn points_m(&self) -> Vec<[f64; 2]> {
        self.height_m
            .iter()
            .enumerate()
            .filter_map(|(j, h)| h.map(|h| [self.y_centre_m(j), h]))
            .collect()
    }

    fn same_bins(&self, o: &SurfaceProfile) -> Result<(), MeasureError> {
        if self.y0_m != o.y0_m || self.bin_width_m != o.bin_width_m || self.len() != o.len() {
            return Err(invalid(
                "the before and after profiles must be read on the same section and bins",
            ));
        }
        Ok(())
    }

    /// after − before per bin where both have particles, m.
    pub fn change_m(
        before: &SurfaceProfile,
        after: &SurfaceProfile,
    ) -> Result<Vec<Option<f64>>, MeasureError> {
        before.same_bins(after)?;
        Ok(before
            .height_m
            .iter()
            .zip(&after.height_m)
            .map(|(b, a)| match (b, a) {
                (Some(b), Some(a)) => Some(a - b),
                _ => None,
            })
            .collect())
    }
}

/// Read the surface profile of a bed on `section`.
pub fn surface_profile(
    positions: &[DVec3],
    radii: &[f64],
    section: &Section,
) -> Result<SurfaceProfile, MeasureError> {
    if positions.len() != radii.len() {
        return Err(invalid(format!(
            "{} positions for {} radii",
            positions.len(),
            radii.len()
        )));
    }
    let s = section;
    if !(s.half_thickness_m > 0.0
        && s.bin_width_m > 0.0
        && s.y_max_m > s.y_min_m
        && s.x_m.is_finite()
        && s.y_min_m.is_finite()
        && s.y_max_m.is_finite())
    {
        return Err(invalid(format!(
            "section {s:?}: needs thickness, bin width > 0 and y_max > y_min"
        )));
    }
    let n = ((s.y_max_m - s.y_min_m) / s.bin_width_m - 1e-9)
        .ceil()
        .max(1.0) as usize;
    let mut height = vec![None::<f64>; n];
    let mut widest = 0.0f64;
    for (p, &r) in positions.iter().zip(radii) {
        if (p.x - s.x_m).abs() > s.half_thickness_m {
            continue;
        }
        let f = (p.y - s.y_min_m) / s.bin_width_m;
        if !(f >= 0.0 && f < n as f64) {
            continue;
        }
        widest = widest.max(2.0 * r);
        let top = p.z + r;
        let h = &mut height[f as usize];
        *h = Some(h.map_or(top, |v: f64| v.max(top)));
    }
    if widest > s.bin_width_m * (1.0 + 1e-12) {
        return Err(invalid(format!(
            "bin width {} m is narrower than the largest particle diameter {widest} m on the section",
            s.bin_width_m
        )));
    }
    Ok(SurfaceProfile {
        y0_m: s.y_min_m,
        bin_width_m: s.bin_width_m,
        height_m: height,
    })
}

/// The particles slower than `max_speed_m_per_s`, with their radii: the bed
/// to read the after profile from, since the paper counts heave once a soil
/// element's velocity has come to zero (a grain still in flight is not yet
/// part of the surface).
pub fn at_rest(
    positions: &[DVec3],
    velocities: &[DVec3],
    radii: &[f64],
    max_speed_m_per_s: f64,
) -> Result<(Vec<DVec3>, Vec<f64>), MeasureError> {
    if positions.len() != velocities.len() || positions.len() != radii.len() {
        return Err(invalid(format!(
            "{} positions, {} velocities and {} radii",
            positions.len(),
            velocities.len(),
            radii.len()
        )));
    }
    if max_speed_m_per_s.is_nan() || max_speed_m_per_s <= 0.0 {
        return Err(invalid("the at-rest speed must be > 0"));
    }
    Ok(positions
        .iter()
        .zip(velocities)
        .zip(radii)
        .filter(|((_, v), _)| v.length() < max_speed_m_per_s)
        .map(|((&p, _), &r)| (p, r))
        .unzip())
}

/// Heave area A_e: the area between the after and before surfaces where the
/// after surface is higher, m² (bins without particles in either are skipped).
pub fn heave_area_m2(before: &SurfaceProfile, after: &SurfaceProfile) -> Result<f64, MeasureError> {
    let d = SurfaceProfile::change_m(before, after)?;
    Ok(d.iter().flatten().map(|&dz| dz.max(0.0)).sum::<f64>() * before.bin_width_m)
}

/// The area between the surfaces where the after surface is lower (the open
/// trench), m².
pub fn sink_area_m2(before: &SurfaceProfile, after: &SurfaceProfile) -> Result<f64, MeasureError> {
    let d = SurfaceProfile::change_m(before, after)?;
    Ok(d.iter().flatten().map(|&dz| (-dz).max(0.0)).sum::<f64>() * before.bin_width_m)
}

/// The largest rise of the surface, m (0 when it rose nowhere).
pub fn max_heave_m(before: &SurfaceProfile, after: &SurfaceProfile) -> Result<f64, MeasureError> {
    let d = SurfaceProfile::change_m(before, after)?;
    Ok(d.iter().flatten().fold(0.0f64, |m, &dz| m.max(dz)))
}

/// Furrow width D_A: the lateral extent of the disturbed surface, from the
/// outer edge of the first bin whose height changed by more than
/// `tolerance_m` (up or down) to the outer edge of the last, m. Undisturbed
/// bins between two disturbed ones are inside the furrow, as the model's
/// D_A = 4Y + 2 L_A sin ε spans the whole implement. 0 when nothing changed.
pub fn furrow_width_m(
    before: &SurfaceProfile,
    after: &SurfaceProfile,
    tolerance_m: f64,
) -> Result<f64, MeasureError> {
    if tolerance_m.is_nan() || tolerance_m < 0.0 {
        return Err(invalid("the furrow tolerance must be ≥ 0"));
    }
    let d = SurfaceProfile::change_m(before, after)?;
    let changed = |dz: &Option<f64>| dz.is_some_and(|dz| dz.abs() > tolerance_m);
    match (d.iter().position(changed), d.iter().rposition(changed)) {
        (Some(a), Some(b)) => Ok((b + 1 - a) as f64 * before.bin_width_m),
        _ => Ok(0.0),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) const R: f64 = 0.005;

    /// Simple cubic lattice of spheres of radius R touching, `nx × ny × nz`,
    /// cell corner at the origin; the top of the bed is at z = 2R nz.
    pub(crate) fn lattice(nx: usize, ny: usize, nz: usize) -> Vec<DVec3> {
        let mut p = Vec::with_capacity(nx * ny * nz);
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    p.push(DVec3::new(
                        R + 2.0 * R * i as f64,
                        R + 2.0 * R * j as f64,
                        R + 2.0 * R * k as f64,
                    ));
                }
            }
        }
        p
    }

    pub(crate) fn section(ny: usize) -> Section {
        Section {
            x_m: 0.1,
            half_thickness_m: 0.02,
            y_min_m: 0.0,
            y_max_m: 2.0 * R * ny as f64,
            bin_width_m: 2.0 * R,
        }
    }

    #[test]
    fn flat_lattice_reads_flat_at_the_particle_tops() {
        let p = lattice(20, 30, 8);
        let r = vec![R; p.len()];
        let prof = surface_profile(&p, &r, &section(30)).unwrap();
        assert_eq!(prof.len(), 30);
        for h in &prof.height_m {
            assert!((h.unwrap() - 16.0 * R).abs() < 1e-12, "{h:?}");
        }
        assert_eq!(heave_area_m2(&prof, &prof).unwrap(), 0.0);
        assert_eq!(furrow_width_m(&prof, &prof, R).unwrap(), 0.0);
    }

    /// Two more layers over bins 5..15 (a ridge) and one layer removed over bins 20..23 (a trench).
    fn ridge_and_trench() -> (Vec<DVec3>, Vec<DVec3>) {
        let before = lattice(20, 30, 8);
        let mut after: Vec<DVec3> = before
            .iter()
            .copied()
            .filter(|p| {
                let j = (p.y / (2.0 * R)) as usize;
                !((20..23).contains(&j) && p.z > 14.0 * R)
            })
            .collect();
        for i in 0..20 {
            for j in 5..15 {
                for k in 8..10 {
                    after.push(DVec3::new(
                        R + 2.0 * R * i as f64,
                        R + 2.0 * R * j as f64,
                        R + 2.0 * R * k as f64,
                    ));
                }
            }
        }
        (before, after)
    }

    #[test]
    fn a_ridge_is_heave_and_a_trench_is_not() {
        let (before, after) = ridge_and_trench();
        let s = section(30);
        let b = surface_profile(&before, &vec![R; before.len()], &s).unwrap();
        let a = surface_profile(&after, &vec![R; after.len()], &s).unwrap();
        // Ridge: 10 bins of 2R, raised 4R.
        let ridge_m2 = 10.0 * 2.0 * R * 4.0 * R;
        assert!((heave_area_m2(&b, &a).unwrap() - ridge_m2).abs() < 1e-15);
        assert!((max_heave_m(&b, &a).unwrap() - 4.0 * R).abs() < 1e-12);
        // Trench: 3 bins of 2R, lowered 2R; reading the profiles the wrong way round swaps them.
        let trench_m2 = 3.0 * 2.0 * R * 2.0 * R;
        assert!((sink_area_m2(&b, &a).unwrap() - trench_m2).abs() < 1e-15);
        assert!((heave_area_m2(&a, &b).unwrap() - trench_m2).abs() < 1e-15);
        // Disturbed surface from bin 5 to bin 22: 18 bins.
        assert!((furrow_width_m(&b, &a, R).unwrap() - 18.0 * 2.0 * R).abs() < 1e-12);
        // A tolerance above the trench depth leaves only the ridge.
        assert!((furrow_width_m(&b, &a, 3.0 * R).unwrap() - 10.0 * 2.0 * R).abs() < 1e-12);
    }

    #[test]
    fn only_the_slab_around_the_station_counts() {
        let (before, mut after) = ridge_and_trench();
        // A heap far from the station (x = 0.3 m) must not show on the section at x = 0.1 m.
        for j in 0..30 {
            after.push(DVec3::new(0.3, R + 2.0 * R * j as f64, 0.5));
        }
        let s = section(30);
        let b = surface_profile(&before, &vec![R; before.len()], &s).unwrap();
        let a = surface_profile(&after, &vec![R; after.len()], &s).unwrap();
        assert!((heave_area_m2(&b, &a).unwrap() - 80.0 * R * R).abs() < 1e-15);
    }

    #[test]
    fn a_grain_in_flight_is_not_surface() {
        let (before, mut after) = ridge_and_trench();
        let mut v = vec![DVec3::ZERO; after.len()];
        // A grain thrown 0.2 m above the trench at 1 m/s.
        after.push(DVec3::new(0.1, 0.205, 0.28));
        v.push(DVec3::new(0.0, 0.0, 1.0));
        let s = section(30);
        let b = surface_profile(&before, &vec![R; before.len()], &s).unwrap();
        let (rest, radii) = at_rest(&after, &v, &vec![R; after.len()], 0.05).unwrap();
        assert_eq!(rest.len(), after.len() - 1);
        let a = surface_profile(&rest, &radii, &s).unwrap();
        assert!((heave_area_m2(&b, &a).unwrap() - 80.0 * R * R).abs() < 1e-15);
        let all = surface_profile(&after, &vec![R; after.len()], &s).unwrap();
        assert!(heave_area_m2(&b, &all).unwrap() > 80.0 * R * R);
    }

    #[test]
    fn bins_narrower_than_a_grain_are_rejected() {
        let p = lattice(4, 4, 2);
        let s = Section {
            x_m: 0.02,
            bin_width_m: R,
            ..section(4)
        };
        assert!(surface_profile(&p, &vec![R; p.len()], &s).is_err());
        let b = surface_profile(&p, &vec![R; p.len()], &section(4)).unwrap();
        let other = surface_profile(&p, &vec![R; p.len()], &section(6)).unwrap();
        assert!(heave_area_m2(&b, &other).is_err());
    }
}
