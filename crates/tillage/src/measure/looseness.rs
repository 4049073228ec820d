//! Looseness P_O (Eq. 32 as the model reads it): the heave area over the
//! theoretical tilled section, P_O = 100 · A_e / (H_t · D_A), per cross-section
//! and over several stations; and the bulk-density cross-check
//! P_bulk = 100 · (φ_before / φ_after − 1) on a fixed control box.
//!
//! Why the two agree: if the soil of the tilled section A_O loosens from solid
//! fraction φ₀ to φ₁ and the excess rises above the original surface at the
//! loosened density, mass conservation gives A_e = A_O (φ₀/φ₁ − 1), so
//! P_O = P_bulk. They part where soil escapes sideways, is compacted below the
//! trench bottom, or heaves looser than it sits in the section.

use super::surface::{self, SurfaceProfile};
use super::{invalid, MeasureError};

/// P_O = 100 · A_e / (H_t · D_A), %. `tillage_depth_m` is H_t, the depth of
/// the theoretical trench bottom below the original surface (the deepest
/// tine's working depth, as in the model's default).
pub fn looseness_pct(
    heave_area_m2: f64,
    tillage_depth_m: f64,
    furrow_width_m: f64,
) -> Result<f64, MeasureError> {
    if !(tillage_depth_m > 0.0 && furrow_width_m > 0.0 && heave_area_m2 >= 0.0) {
        return Err(invalid(format!(
            "looseness needs H_t > 0 and D_A > 0 and A_e ≥ 0 (H_t {tillage_depth_m} m, D_A {furrow_width_m} m, A_e {heave_area_m2} m²)"
        )));
    }
    Ok(100.0 * heave_area_m2 / (tillage_depth_m * furrow_width_m))
}

/// Looseness from the solid fractions of one control box before and after, %.
pub fn looseness_from_bulk_pct(
    solid_fraction_before: f64,
    solid_fraction_after: f64,
) -> Result<f64, MeasureError> {
    if !(solid_fraction_before > 0.0 && solid_fraction_after > 0.0) {
        return Err(invalid("solid fractions must be > 0"));
    }
    Ok(100.0 * (solid_fraction_before / solid_fraction_after - 1.0))
}

/// What one cross-section gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionMeasure {
    pub x_m: f64,
    pub heave_area_m2: f64,
    pub sink_area_m2: f64,
    pub max_heave_m: f64,
    pub furrow_width_m: f64,
    /// NaN when nothing was disturbed (D_A = 0).
    pub looseness_pct: f64,
}

impl SectionMeasure {
    /// Measure one station from its before and after profiles; `tolerance_m`
    /// is the furrow-width threshold, `tillage_depth_m` is H_t.
    pub fn from_profiles(
        x_m: f64,
        before: &SurfaceProfile,
        after: &SurfaceProfile,
        tolerance_m: f64,
        tillage_depth_m: f64,
    ) -> Result<Self, MeasureError> {
        let heave = surface::heave_area_m2(before, after)?;
        let width = surface::furrow_width_m(before, after, tolerance_m)?;
        let looseness = if width > 0.0 {
            looseness_pct(heave, tillage_depth_m, width)?
        } else {
            f64::NAN
        };
        Ok(SectionMeasure {
            x_m,
            heave_area_m2: heave,
            sink_area_m2: surface::sink_area_m2(before, after)?,
            max_heave_m: surface::max_heave_m(before, after)?,
            furrow_width_m: width,
            looseness_pct: looseness,
        })
    }
}

/// Several stations, and their mean and spread (sample standard deviation):
/// the DEM's looseness is the mean over stations, its scatter the spread.
#[derive(Debug, Clone, PartialEq)]
pub struct Sections {
    pub stations: Vec<SectionMeasure>,
    pub heave_area_m2: super::Stats,
    pub furrow_width_m: super::Stats,
    pub looseness_pct: super::Stats,
}

impl Sections {
    /// Summarise stations; a station with no disturbed surface is left out of
    /// the looseness statistics (its P_O is undefined) but not of the others.
    pub fn new(stations: Vec<SectionMeasure>) -> Result<Self, MeasureError> {
        if stations.is_empty() {
            return Err(invalid("no cross-section stations"));
        }
        Ok(Sections {
            heave_area_m2: super::Stats::of(stations.iter().map(|s| s.heave_area_m2)),
            furrow_width_m: super::Stats::of(stations.iter().map(|s| s.furrow_width_m)),
            looseness_pct: super::Stats::of(
                stations
                    .iter()
                    .map(|s| s.looseness_pct)
                    .filter(|v| v.is_finite()),
            ),
            stations,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::bulk::{solid_fraction, ControlBox};
    use crate::measure::surface::surface_profile;
    use crate::measure::surface::tests::{lattice, section, R};
    use glam::DVec3;

    #[test]
    fn looseness_is_heave_over_the_theoretical_section() {
        // A_e 0.15 m² over H_t 0.6 m × D_A 2.17 m: 11.52 %.
        let p = looseness_pct(0.15, 0.6, 2.17).unwrap();
        assert!((p - 100.0 * 0.15 / (0.6 * 2.17)).abs() < 1e-12);
        assert!(looseness_pct(0.1, 0.0, 1.0).is_err());
        assert!(looseness_pct(0.1, 0.5, 0.0).is_err());
        assert!((looseness_from_bulk_pct(0.6, 0.5).unwrap() - 20.0).abs() < 1e-12);
    }

    /// A bed of 20 layers whose columns 10..20 (of 30) are stretched upward by
    /// `s` about the bed bottom: the tilled soil keeps its particles but takes
    /// s times the height.
    fn loosened(s: f64) -> (Vec<DVec3>, Vec<DVec3>) {
        let before = lattice(16, 30, 20);
        let after = before
            .iter()
            .map(|&p| {
                let j = (p.y / (2.0 * R)) as usize;
                if (10..20).contains(&j) {
                    DVec3::new(p.x, p.y, s * p.z)
                } else {
                    p
                }
            })
            .collect();
        (before, after)
    }

    #[test]
    fn a_loosened_region_reads_the_same_from_profile_and_bulk_density() {
        let s = 1.25;
        let (before, after) = loosened(s);
        let radii = vec![R; before.len()];
        let sec = section(30);
        let b = surface_profile(&before, &radii, &sec).unwrap();
        let a = surface_profile(&after, &radii, &sec).unwrap();
        let depth = 40.0 * R;
        let m = SectionMeasure::from_profiles(sec.x_m, &b, &a, R, depth).unwrap();
        // The top centre rises from 39R to 1.25 · 39R; the radius does not stretch.
        let rise = (s - 1.0) * 39.0 * R;
        assert!(
            (m.heave_area_m2 - 10.0 * 2.0 * R * rise).abs() < 1e-15,
            "{m:?}"
        );
        assert!((m.furrow_width_m - 20.0 * R).abs() < 1e-12);
        assert_eq!(m.sink_area_m2, 0.0);
        let expected = 100.0 * (s - 1.0) * 39.0 / 40.0;
        assert!((m.looseness_pct - expected).abs() < 1e-9, "{m:?}");
        // The tilled section as a control box: 16 of the 20 stretched layers stay inside it.
        let bx = ControlBox {
            min_m: DVec3::new(0.0, 20.0 * R, 0.0),
            max_m: DVec3::new(32.0 * R, 40.0 * R, depth),
        };
        let phi0 = solid_fraction(&before, &radii, &bx).unwrap();
        let phi1 = solid_fraction(&after, &radii, &bx).unwrap();
        assert!((phi0 - std::f64::consts::PI / 6.0).abs() < 1e-12);
        let bulk = looseness_from_bulk_pct(phi0, phi1).unwrap();
        assert!((bulk - 25.0).abs() < 1e-9, "{bulk}");
        // The cross-check agrees to the grain-size term (1/40 of 25 %).
        assert!((bulk - m.looseness_pct).abs() < 1.0);
    }

    #[test]
    fn stations_average_and_an_undisturbed_one_has_no_looseness() {
        let (before, after) = loosened(1.2);
        let radii = vec![R; before.len()];
        let mut st = Vec::new();
        for x in [0.04, 0.08, 0.12] {
            let sec = crate::measure::surface::Section {
                x_m: x,
                half_thickness_m: 0.01,
                ..section(30)
            };
            let b = surface_profile(&before, &radii, &sec).unwrap();
            let a = surface_profile(&after, &radii, &sec).unwrap();
            st.push(SectionMeasure::from_profiles(x, &b, &a, R, 40.0 * R).unwrap());
        }
        let sec = section(30);
        let b = surface_profile(&before, &radii, &sec).unwrap();
        st.push(SectionMeasure::from_profiles(0.2, &b, &b, R, 40.0 * R).unwrap());
        assert!(st[3].looseness_pct.is_nan());
        let all = Sections::new(st).unwrap();
        assert!((all.looseness_pct.mean - 100.0 * 0.2 * 39.0 / 40.0).abs() < 1e-9);
        assert!(all.looseness_pct.sd < 1e-9);
        assert!(
            all.furrow_width_m.sd > 0.0,
            "the undisturbed station counts in the width"
        );
    }
}
