//! Classical narrow-tine draft models used as cross-checks of the paper's model
//! (equations, variants, defaults and their sources in `docs/classical-models.md`):
//!
//! - [`ClassicModel::McKyes`]: McKyes & Ali (1977) centre wedge + side crescents, in the
//!   N-factor form of McKyes (1985) ([`mckyes`]);
//! - [`ClassicModel::Godwin`]: the Godwin & O'Dogherty (2007) integrated model, crescent
//!   region with the Wheeler & Godwin speed term ([`godwin`]);
//! - [`ClassicModel::Asabe`]: the ASABE D497 implement-draft equation with its ± range
//!   ([`asabe`]).
//!
//! The CLI's `predict --model mckyes|godwin|asabe` calls [`predict_arrangement`], which evaluates
//! the chosen model for every tine as an isolated tool (no interaction) and sums.
//! SI inside: Pa, N/m³, m, m/s, N; angles in degrees at this API (`_deg`), radians inside.

pub mod asabe;
pub mod godwin;
pub mod mckyes;
pub mod wedge;

#[cfg(test)]
mod tests;

use std::fmt;
use std::str::FromStr;

use implement::{Arrangement, TineGeometry, TineKind};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use asabe::{asabe_d497, AsabeDraft, AsabeTool, SoilTexture};
pub use godwin::godwin_odogherty;
pub use mckyes::mckyes_ali;
pub use wedge::{BetaMinimum, NFactors};

/// Standard gravity used to turn unit weight into bulk density (ρ = γ/g), m/s². Same value as
/// the paper's model (paper-model.md §0.5 item 4).
pub const GRAVITY_M_PER_S2: f64 = 9.81;

/// Which classical model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum ClassicModel {
    /// Serialised as `mckyes`, the command-line spelling (snake_case would give `mc_kyes`,
    /// kebab-case `mc-kyes`).
    #[serde(rename = "mckyes")]
    #[cfg_attr(feature = "clap", value(name = "mckyes", help = None::<&str>))]
    McKyes,
    Godwin,
    Asabe,
}

impl ClassicModel {
    pub const ALL: [ClassicModel; 3] = [
        ClassicModel::McKyes,
        ClassicModel::Godwin,
        ClassicModel::Asabe,
    ];

    /// The name used on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            ClassicModel::McKyes => "mckyes",
            ClassicModel::Godwin => "godwin",
            ClassicModel::Asabe => "asabe",
        }
    }
}

impl fmt::Display for ClassicModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for ClassicModel {
    type Err = ClassicError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "mckyes" => Ok(ClassicModel::McKyes),
            "godwin" => Ok(ClassicModel::Godwin),
            "asabe" => Ok(ClassicModel::Asabe),
            other => Err(ClassicError::Invalid(format!(
                "unknown classical model `{other}`: expected mckyes, godwin or asabe"
            ))),
        }
    }
}

/// Soil strength and weight (tillage-models.md §1 symbols), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Soil {
    /// Cohesion c, Pa.
    pub cohesion_pa: f64,
    /// Internal friction angle φ, degrees.
    pub internal_friction_deg: f64,
    /// Soil–metal friction angle δ (tan δ = soil–steel friction coefficient), degrees.
    pub soil_metal_friction_deg: f64,
    /// Bulk unit weight γ = ρg, N/m³.
    pub unit_weight_n_per_m3: f64,
    /// Soil–metal adhesion c_a, Pa.
    pub adhesion_pa: f64,
    /// Surcharge q on the surface, Pa.
    pub surcharge_pa: f64,
}

impl Default for Soil {
    /// The paper's sodic soil as far as it is known (docs/classical-models.md, "Default inputs").
    fn default() -> Self {
        Soil {
            cohesion_pa: 30.0e3,
            internal_friction_deg: 30.0,
            // tan δ = μ = 0.5, the paper model's soil–steel friction (paper-model.md §0.5).
            soil_metal_friction_deg: 0.5f64.atan().to_degrees(),
            unit_weight_n_per_m3: 1600.0 * GRAVITY_M_PER_S2,
            adhesion_pa: 3.0e3,
            surcharge_pa: 0.0,
        }
    }
}

impl Soil {
    /// Bulk density ρ = γ/g, kg/m³ (for the inertia terms).
    pub fn bulk_density_kg_per_m3(&self) -> f64 {
        self.unit_weight_n_per_m3 / GRAVITY_M_PER_S2
    }
}

/// One narrow tine as the planar models see it: a flat face of rake angle α and width w
/// reaching depth d.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NarrowTine {
    /// Rake angle α between the face and the horizontal, in front of the tine (90° = vertical), degrees.
    pub rake_angle_deg: f64,
    /// Width w of the face, m.
    pub width_m: f64,
    /// Working depth d of the tip below the original surface, m.
    pub depth_m: f64,
}

/// How β is chosen in the McKyes–Ali model (tillage-models.md §2.2, Caution 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum McKyesBeta {
    /// Variant A (default): β from the 2-D planar minimisation, 3-D factors evaluated there.
    #[default]
    TwoD,
    /// Minimise the 3-D force itself over β ∈ (0°, 90°]; often ends on the 90° boundary.
    ThreeD,
}

/// How soil–metal adhesion reaches the draft (tillage-models.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum AdhesionResolution {
    /// Default: P (normal + friction, at δ to the face normal) carries adhesion only through
    /// N_ca, and the adhesion force c_a·d·w/sin α along the face is resolved separately:
    /// H = P sin(α+δ) + c_a·d·w·cot α, V = P cos(α+δ) − c_a·d·w.
    #[default]
    Resolved,
    /// The common shortcut: H = P sin(α+δ), V = P cos(α+δ) (the face adhesion force omitted).
    BracketOnly,
}

/// Lateral (below-critical-depth) failure of Godwin & Spoor (1977) for the Godwin model:
/// horizontal force per unit depth w·(c·N'_c + σ_v·N'_q), σ_v = γz + q, with the factors read
/// by the user from Meyerhof's (1951) deep-foundation charts (tillage-models.md §2.3). No
/// default values: the charts are not reproduced in this project.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LateralFailure {
    /// N'_c, dimensionless.
    pub n_c: f64,
    /// N'_q, dimensionless.
    pub n_q: f64,
}

impl LateralFailure {
    pub fn validate(&self) -> Result<(), ClassicError> {
        check("godwin_lateral.n_c", self.n_c, |v| v >= 0.0, "must be ≥ 0")?;
        check("godwin_lateral.n_q", self.n_q, |v| v >= 0.0, "must be ≥ 0")
    }
}

/// Options that choose between documented variants of the classical models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ClassicOptions {
    pub mckyes_beta: McKyesBeta,
    pub adhesion: AdhesionResolution,
    /// `None` (default): crescent failure over the whole depth. `Some`: the Godwin model
    /// switches to lateral failure below the critical depth.
    pub godwin_lateral: Option<LateralFailure>,
}

/// Forces on one tine from a planar model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TineForces {
    /// Horizontal force H (draft), N.
    pub draft_n: f64,
    /// Vertical force V, N; positive pulls the tine down (suction), tillage-models.md §1.
    pub vertical_n: f64,
    /// The failure angle β used, degrees.
    pub failure_angle_deg: f64,
    /// True when the β search ended on the boundary of the admissible interval.
    pub failure_angle_at_boundary: bool,
    /// Forward rupture distance r = d(cot α + cot β) at the surface, m.
    pub rupture_distance_m: f64,
    /// Width of the failed region at the surface, m: w + 2r' for McKyes, the effective crescent
    /// width w + d[m − (m−1)/3] for Godwin, w for the 2-D wedge.
    pub disturbed_width_m: f64,
    /// Godwin with lateral failure only: the critical depth d_c, m, when it lies above the tip.
    pub critical_depth_m: Option<f64>,
}

/// How one tine kind is presented to the classical models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TineSetup {
    /// Rake angle α given to the planar models, degrees.
    pub rake_angle_deg: f64,
    /// Face width w given to the planar models, m.
    pub width_m: f64,
    /// The ASABE D497 row the tine is counted as.
    pub asabe_tool: AsabeTool,
}

/// Soil and operating inputs of the classical models, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClassicInputs {
    pub soil: Soil,
    /// Travel speed v, m/s.
    pub speed_m_per_s: f64,
    /// ASABE D497 soil texture class.
    pub texture: SoilTexture,
    pub broken_line: TineSetup,
    pub winged_auxiliary: TineSetup,
    pub options: ClassicOptions,
}

impl Default for ClassicInputs {
    /// Inputs matching the paper's soil (documented in docs/classical-models.md).
    fn default() -> Self {
        let g = TineGeometry::TABLE_1;
        ClassicInputs {
            soil: Soil::default(),
            // The paper's field test speed, 4 km/h.
            speed_m_per_s: 4.0 / 3.6,
            texture: SoilTexture::Medium,
            broken_line: TineSetup {
                rake_angle_deg: g.broken_line.penetration_angle_deg,
                width_m: g.broken_line.thickness_m,
                asabe_tool: AsabeTool::SubsoilerNarrowPoint,
            },
            winged_auxiliary: TineSetup {
                rake_angle_deg: g.auxiliary.penetration_angle_deg,
                width_m: g.auxiliary.wing_width_m,
                asabe_tool: AsabeTool::SubsoilerNarrowPoint,
            },
            options: ClassicOptions::default(),
        }
    }
}

impl ClassicInputs {
    /// The setup used for a tine kind.
    pub fn setup(&self, kind: TineKind) -> &TineSetup {
        match kind {
            TineKind::BrokenLine => &self.broken_line,
            TineKind::WingedAuxiliary => &self.winged_auxiliary,
        }
    }
}

/// Result for one tine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassicTineResult {
    pub name: String,
    pub kind: TineKind,
    pub draft_n: f64,
    /// ASABE's ± band for this tool (ASABE only).
    pub draft_low_n: Option<f64>,
    pub draft_high_n: Option<f64>,
    /// Vertical force, N, + = downward (planar models only).
    pub vertical_n: Option<f64>,
    /// Failure angle β, degrees (planar models only).
    pub failure_angle_deg: Option<f64>,
    /// Whether the β search ended on a boundary (planar models only).
    pub failure_angle_at_boundary: Option<bool>,
    /// Surface failure width of the mechanism, m (planar models only; see [`TineForces`]).
    pub disturbed_width_m: Option<f64>,
    /// Critical depth, m (Godwin with lateral failure, when above the tip).
    pub critical_depth_m: Option<f64>,
    /// Depth and width actually used for this tine, m, and rake angle, degrees.
    pub depth_m: f64,
    pub width_m: f64,
    pub rake_angle_deg: f64,
}

/// Result for an arrangement (sum over tines; no interaction between tines).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassicPrediction {
    pub model: ClassicModel,
    pub draft_n: f64,
    /// ASABE D497's ± band, when the model has one.
    pub draft_low_n: Option<f64>,
    pub draft_high_n: Option<f64>,
    /// Sum of the tines' vertical forces, N, + = downward (planar models only).
    pub vertical_n: Option<f64>,
    pub tines: Vec<ClassicTineResult>,
}

#[derive(Debug, Error, PartialEq)]
pub enum ClassicError {
    #[error("{0}")]
    Invalid(String),
    #[error("{field} = {value} is out of range: {expected}")]
    OutOfRange {
        field: String,
        value: f64,
        expected: &'static str,
    },
}

fn check(
    field: &str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<(), ClassicError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(ClassicError::OutOfRange {
            field: field.to_string(),
            value,
            expected,
        })
    }
}

impl Soil {
    /// Reject inputs outside the models' domain, naming the field.
    pub fn validate(&self) -> Result<(), ClassicError> {
        check(
            "cohesion_pa",
            self.cohesion_pa,
            |v| v >= 0.0,
            "must be ≥ 0 Pa",
        )?;
        check(
            "internal_friction_deg",
            self.internal_friction_deg,
            |v| (0.0..=60.0).contains(&v),
            "must lie in [0, 60] degrees",
        )?;
        check(
            "soil_metal_friction_deg",
            self.soil_metal_friction_deg,
            |v| (0.0..=60.0).contains(&v),
            "must lie in [0, 60] degrees",
        )?;
        check(
            "unit_weight_n_per_m3",
            self.unit_weight_n_per_m3,
            |v| v > 0.0,
            "must be > 0 N/m³",
        )?;
        check(
            "adhesion_pa",
            self.adhesion_pa,
            |v| v >= 0.0,
            "must be ≥ 0 Pa",
        )?;
        check(
            "surcharge_pa",
            self.surcharge_pa,
            |v| v >= 0.0,
            "must be ≥ 0 Pa",
        )
    }
}

impl NarrowTine {
    /// Reject geometry outside the planar models' domain, naming the field.
    pub fn validate(&self) -> Result<(), ClassicError> {
        check(
            "rake_angle_deg",
            self.rake_angle_deg,
            |v| v > 0.0 && v <= 90.0,
            "must lie in (0, 90] degrees",
        )?;
        check("width_m", self.width_m, |v| v > 0.0, "must be > 0 m")?;
        check("depth_m", self.depth_m, |v| v > 0.0, "must be > 0 m")
    }
}

pub(crate) fn check_speed(speed_m_per_s: f64) -> Result<(), ClassicError> {
    check(
        "speed_m_per_s",
        speed_m_per_s,
        |v| v >= 0.0,
        "must be ≥ 0 m/s",
    )
}

/// The 2-D Reece/FEE wedge of width w (no side effects), with the McKyes acceleration term
/// (γv²/g)·d·N_a·w: the limit the narrow-tine models must reach as w/d → ∞.
pub fn reece_2d(
    tine: &NarrowTine,
    soil: &Soil,
    speed_m_per_s: f64,
    options: &ClassicOptions,
) -> Result<TineForces, ClassicError> {
    tine.validate()?;
    soil.validate()?;
    check_speed(speed_m_per_s)?;
    let angles = wedge::Angles::new(tine.rake_angle_deg, soil);
    let d = tine.depth_m;
    let w = tine.width_m;
    let min = wedge::critical_beta_2d(&angles, soil, d)?;
    let beta = min.beta_rad;
    let inertia =
        soil.bulk_density_kg_per_m3() * speed_m_per_s * speed_m_per_s * d * angles.n_accel(beta);
    let p = (min.value + inertia) * w;
    let r = d * (1.0 / angles.alpha.tan() + 1.0 / beta.tan());
    Ok(resolve(p, &angles, soil, tine, options, min, r, w))
}

/// Resolve the face resultant P into draft and vertical force (tillage-models.md §1).
#[allow(clippy::too_many_arguments)]
pub(crate) fn resolve(
    p_n: f64,
    angles: &wedge::Angles,
    soil: &Soil,
    tine: &NarrowTine,
    options: &ClassicOptions,
    min: BetaMinimum,
    rupture_distance_m: f64,
    disturbed_width_m: f64,
) -> TineForces {
    let ad = angles.alpha + angles.delta;
    let (mut h, mut v) = (p_n * ad.sin(), p_n * ad.cos());
    if options.adhesion == AdhesionResolution::Resolved {
        let face_adhesion_n = soil.adhesion_pa * tine.depth_m * tine.width_m / angles.alpha.sin();
        h += face_adhesion_n * angles.alpha.cos();
        v -= face_adhesion_n * angles.alpha.sin();
    }
    TineForces {
        draft_n: h,
        vertical_n: v,
        failure_angle_deg: min.beta_rad.to_degrees(),
        failure_angle_at_boundary: min.at_boundary,
        rupture_distance_m,
        disturbed_width_m,
        critical_depth_m: None,
    }
}

/// Evaluate a classical model for every tine of an arrangement and sum.
///
/// Every tine is an isolated tool at its own depth (`Tine::depth_m`), with the rake angle,
/// width and ASABE row of its kind from `inputs`; no interaction between tines.
pub fn predict_arrangement(
    arrangement: &Arrangement,
    model: ClassicModel,
    inputs: &ClassicInputs,
) -> Result<ClassicPrediction, ClassicError> {
    inputs.soil.validate()?;
    check_speed(inputs.speed_m_per_s)?;
    let mut tines = Vec::with_capacity(arrangement.tines.len());
    for t in &arrangement.tines {
        let setup = inputs.setup(t.kind);
        let geom = NarrowTine {
            rake_angle_deg: setup.rake_angle_deg,
            width_m: setup.width_m,
            depth_m: t.depth_m,
        };
        let prefix = |e: ClassicError| {
            ClassicError::Invalid(format!("tine `{}` ({}): {e}", t.name, t.kind.as_str()))
        };
        let mut r = ClassicTineResult {
            name: t.name.clone(),
            kind: t.kind,
            draft_n: 0.0,
            draft_low_n: None,
            draft_high_n: None,
            vertical_n: None,
            failure_angle_deg: None,
            failure_angle_at_boundary: None,
            disturbed_width_m: None,
            critical_depth_m: None,
            depth_m: t.depth_m,
            width_m: setup.width_m,
            rake_angle_deg: setup.rake_angle_deg,
        };
        match model {
            ClassicModel::Asabe => {
                let a = asabe_d497(
                    setup.asabe_tool,
                    inputs.texture,
                    inputs.speed_m_per_s,
                    t.depth_m,
                    1.0,
                    setup.width_m,
                )
                .map_err(prefix)?;
                r.draft_n = a.draft_n;
                r.draft_low_n = Some(a.draft_low_n);
                r.draft_high_n = Some(a.draft_high_n);
            }
            ClassicModel::McKyes | ClassicModel::Godwin => {
                let f = if model == ClassicModel::McKyes {
                    mckyes_ali(&geom, &inputs.soil, inputs.speed_m_per_s, &inputs.options)
                } else {
                    godwin_odogherty(&geom, &inputs.soil, inputs.speed_m_per_s, &inputs.options)
                }
                .map_err(prefix)?;
                r.draft_n = f.draft_n;
                r.vertical_n = Some(f.vertical_n);
                r.failure_angle_deg = Some(f.failure_angle_deg);
                r.failure_angle_at_boundary = Some(f.failure_angle_at_boundary);
                r.disturbed_width_m = Some(f.disturbed_width_m);
                r.critical_depth_m = f.critical_depth_m;
            }
        }
        tines.push(r);
    }
    let draft_n = tines.iter().map(|t| t.draft_n).sum();
    let sum_opt = |get: fn(&ClassicTineResult) -> Option<f64>| -> Option<f64> {
        tines.iter().map(get).sum::<Option<f64>>()
    };
    Ok(ClassicPrediction {
        model,
        draft_n,
        draft_low_n: sum_opt(|t| t.draft_low_n),
        draft_high_n: sum_opt(|t| t.draft_high_n),
        vertical_n: sum_opt(|t| t.vertical_n),
        tines,
    })
}
