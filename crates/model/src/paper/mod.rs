//! The prediction model of Liu et al. (2025), as the project reads its equations:
//! soil wedges, regions S1–S5, element stresses, draft per tine (Eqs. 20–30), the
//! disturbance region (Eq. 31), furrow width (Eq. 34) and looseness (Eqs. 32–33 with the
//! mass-conservation closure). Every reading choice is documented in `docs/model.md`.
//!
//! The names and signatures of [`Parameters`], [`Options`], [`Prediction`],
//! [`TinePrediction`], [`ModelError`] and [`predict`] are relied on by `study` and the CLI.

mod disturbance;
mod geometric_mode;
mod layout;
mod paper_mode;
mod params;
mod regions;
mod stress;
mod wedge;

#[cfg(test)]
mod tests;

use implement::{Arrangement, TineKind};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use params::{
    parse_toml, CalibrationRecord, ClipScope, Mode, NoInteractionTest, Options, ParameterFile,
    Parameters, ReadingTable, RepeatedDisturbance, TillageDepth, WedgeTop, DEFAULT_PARAMS_TOML,
    FITTED,
};
pub use wedge::{TopReading, Wedge};

/// Result for one tine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TinePrediction {
    pub name: String,
    pub kind: TineKind,
    pub x_m: f64,
    pub y_m: f64,
    pub depth_m: f64,
    pub cutting_n: f64,
    pub friction_n: f64,
    pub inertia_n: f64,
    pub draft_n: f64,
}

/// Volumes of the regions S1–S5 (geometric labels, §2.3), m³.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RegionVolumes {
    pub s1_m3: f64,
    pub s2_m3: f64,
    pub s3_m3: f64,
    pub s4_m3: f64,
    pub s5_m3: f64,
}

/// Result for one arrangement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub draft_n: f64,
    pub looseness_pct: f64,
    pub furrow_width_m: f64,
    pub disturbance_area_m2: f64,
    /// Boundary of the disturbed region projected on the y–z plane, (y, z) in m,
    /// z = height above the broken-line tips (original surface at z = H): the lower
    /// envelope from −y to +y, closed along the surface.
    pub disturbance_boundary_m: Vec<[f64; 2]>,
    pub tines: Vec<TinePrediction>,
    /// Heave area A_e of Eq. (33) (closure of §3.7), m².
    pub heave_area_m2: f64,
    /// Theoretical section A_O = H_t · D_A, m².
    pub theoretical_area_m2: f64,
    /// Largest heave height max_y h_e(y), m.
    pub max_heave_height_m: f64,
    /// Heave profile (y, h_e(y)), m.
    pub heave_profile_m: Vec<[f64; 2]>,
    /// Region volumes S1–S5 from the geometric labels.
    pub regions: RegionVolumes,
    /// Projected y–z area whose lines cross the congestion zone S3, m².
    pub congestion_projected_area_m2: f64,
    /// Whether any broken-line/auxiliary pair interacts by Eq. (3).
    pub interacting: bool,
    /// Force mode used.
    pub mode: Mode,
    /// Grid spacing used, m.
    pub grid_m: f64,
}

#[derive(Debug, Error)]
pub enum ModelError {
    #[error("{0}")]
    Invalid(String),
}

fn check_inputs(
    arrangement: &Arrangement,
    params: &Parameters,
    options: &Options,
) -> Result<(), ModelError> {
    params.validate()?;
    options.validate(params)?;
    if arrangement.tines.is_empty() {
        return Err(ModelError::Invalid("arrangement has no tines".into()));
    }
    for t in &arrangement.tines {
        if !(t.x_m.is_finite() && t.y_m.is_finite() && t.depth_m.is_finite() && t.depth_m > 0.0) {
            return Err(ModelError::Invalid(format!(
                "tine `{}`: position must be finite and depth > 0",
                t.name
            )));
        }
    }
    Ok(())
}

fn tine_results(
    arrangement: &Arrangement,
    comps: &[paper_mode::Components],
) -> Vec<TinePrediction> {
    arrangement
        .tines
        .iter()
        .zip(comps)
        .map(|(t, c)| TinePrediction {
            name: t.name.clone(),
            kind: t.kind,
            x_m: t.x_m,
            y_m: t.y_m,
            depth_m: t.depth_m,
            cutting_n: c.cutting_n,
            friction_n: c.friction_n,
            inertia_n: c.inertia_n,
            draft_n: c.cutting_n + c.friction_n + c.inertia_n,
        })
        .collect()
}

fn forces(
    layout: &layout::Layout,
    params: &Parameters,
    options: &Options,
) -> Vec<paper_mode::Components> {
    let soil = stress::Soil::new(params, options);
    match options.mode {
        Mode::Paper => paper_mode::forces(layout, soil, options),
        Mode::Geometric => geometric_mode::forces(layout, soil, options.grid_m),
    }
}

/// Draft only (total and per tine), without the disturbance and looseness: what the
/// calibration's draft targets need, at a fraction of the cost of [`predict`].
pub fn predict_draft(
    arrangement: &Arrangement,
    params: &Parameters,
    options: &Options,
) -> Result<(f64, Vec<TinePrediction>), ModelError> {
    check_inputs(arrangement, params, options)?;
    let layout = layout::Layout::build(arrangement, params, options);
    let tines = tine_results(arrangement, &forces(&layout, params, options));
    Ok((tines.iter().map(|t| t.draft_n).sum(), tines))
}

/// Predict draft, disturbance and looseness for an arrangement.
pub fn predict(
    arrangement: &Arrangement,
    params: &Parameters,
    options: &Options,
) -> Result<Prediction, ModelError> {
    check_inputs(arrangement, params, options)?;
    let layout = layout::Layout::build(arrangement, params, options);
    let tines = tine_results(arrangement, &forces(&layout, params, options));
    let soil = stress::Soil::new(params, options);
    let dist = disturbance::compute(
        &layout,
        &soil,
        params.allowable_stress_pa,
        params.bulking(),
        options.congestion_bulking,
        options.grid_m,
    );
    // Eq. (34) generalised: span of the outermost tines plus their wedge half-widths.
    let (lo, hi) = layout
        .tines
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (
                lo.min(t.wedge.tip_y - t.wedge.half_width()),
                hi.max(t.wedge.tip_y + t.wedge.half_width()),
            )
        });
    let outer_lo = layout
        .tines
        .iter()
        .min_by(|a, b| a.wedge.tip_y.total_cmp(&b.wedge.tip_y))
        .unwrap();
    let outer_hi = layout
        .tines
        .iter()
        .max_by(|a, b| a.wedge.tip_y.total_cmp(&b.wedge.tip_y))
        .unwrap();
    let furrow_width_m = (outer_hi.wedge.tip_y + outer_hi.wedge.half_width())
        - (outer_lo.wedge.tip_y - outer_lo.wedge.half_width());
    debug_assert!(furrow_width_m <= hi - lo + 1e-12);
    let tillage_depth = match options.tillage_depth {
        TillageDepth::Deepest => layout.surface_z,
        TillageDepth::Auxiliary => layout
            .tines
            .iter()
            .filter(|t| t.kind == TineKind::WingedAuxiliary)
            .map(|t| t.depth_m)
            .fold(f64::NAN, f64::min),
    };
    let tillage_depth = if tillage_depth.is_finite() {
        tillage_depth
    } else {
        layout.surface_z
    };
    let theoretical_area_m2 = tillage_depth * furrow_width_m;
    let v = dist.region_volume_m3;
    Ok(Prediction {
        draft_n: tines.iter().map(|t| t.draft_n).sum(),
        looseness_pct: 100.0 * dist.heave_area_m2 / theoretical_area_m2,
        furrow_width_m,
        disturbance_area_m2: dist.area_m2,
        disturbance_boundary_m: dist.boundary,
        tines,
        heave_area_m2: dist.heave_area_m2,
        theoretical_area_m2,
        max_heave_height_m: dist.max_heave_m,
        heave_profile_m: dist.heave_profile,
        regions: RegionVolumes {
            s1_m3: v[0],
            s2_m3: v[1],
            s3_m3: v[2],
            s4_m3: v[3],
            s5_m3: v[4],
        },
        congestion_projected_area_m2: dist.congestion_projected_m2,
        interacting: layout.tines.iter().any(|t| {
            t.left.is_some_and(|n| n.interacting) || t.right.is_some_and(|n| n.interacting)
        }),
        mode: options.mode,
        grid_m: options.grid_m,
    })
}
