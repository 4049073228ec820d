//! Model parameters and reading options, and the TOML parameter file (SI units, units in names).
//!
//! The file has three tables: `[parameters]` (all ten, SI), `[reading]` (the six reading
//! options of paper-model.md §0.5 item 5 plus the documented extensions) and an optional
//! `[calibration]` table that records how a fitted set was produced. Every error names the
//! field and, for files, the file and line (from toml's spans).

use std::path::Path;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::ModelError;

/// The shipped, calibrated parameter file (embedded so `soilbin predict` works anywhere).
pub const DEFAULT_PARAMS_TOML: &str = include_str!("../../../../data/paper-params.toml");

/// Model parameters (soil and wedge), SI units. The calibrated set ships as
/// `data/paper-params.toml` and is what [`Parameters::calibrated_default`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameters {
    /// ε, the wedge angle (fitted, 30–50°), degrees.
    pub wedge_angle_deg: f64,
    /// S_B = L₁B + L₂B of the broken-line wedge (fitted, 0.5–1.0 m), m.
    pub broken_line_wedge_length_m: f64,
    /// S_A = L₁A + L₂A of the auxiliary wedge (fitted, 0.2–0.5 m), m.
    pub auxiliary_wedge_length_m: f64,
    /// Soil cohesion c (fitted, 15–60 kPa), Pa.
    pub cohesion_pa: f64,
    /// Allowable normal stress [σ] of Eq. (31) (fitted, (c, c + 60 kPa]), Pa.
    pub allowable_stress_pa: f64,
    /// Bulk density after subsoiling ρ_s (fitted, 1250–1450), kg/m³.
    pub loosened_density_kg_per_m3: f64,
    /// Soil–tine friction coefficient μ (fixed 0.5).
    pub friction_coefficient: f64,
    /// Initial bulk density ρ (fixed 1600), kg/m³.
    pub soil_density_kg_per_m3: f64,
    /// Gravitational acceleration g (fixed 9.81), m/s².
    pub gravity_m_per_s2: f64,
    /// Velocity u of the wedge block relative to the tine (fixed 0.83, the DEM speed), m/s.
    pub speed_m_per_s: f64,
}

/// One parameter: name, physical range (open/closed as the check says) and calibration box.
struct Spec {
    name: &'static str,
    get: fn(&Parameters) -> f64,
    set: fn(&mut Parameters, f64),
    /// Physical range: value must satisfy lo < v (or lo ≤ v if `lo_closed`) and v ≤ hi.
    lo: f64,
    lo_closed: bool,
    hi: f64,
    unit: &'static str,
}

const SPECS: [Spec; 10] = [
    Spec {
        name: "wedge_angle_deg",
        get: |p| p.wedge_angle_deg,
        set: |p, v| p.wedge_angle_deg = v,
        lo: 0.0,
        lo_closed: false,
        hi: 89.0,
        unit: "deg",
    },
    Spec {
        name: "broken_line_wedge_length_m",
        get: |p| p.broken_line_wedge_length_m,
        set: |p, v| p.broken_line_wedge_length_m = v,
        lo: 0.0,
        lo_closed: false,
        hi: 5.0,
        unit: "m",
    },
    Spec {
        name: "auxiliary_wedge_length_m",
        get: |p| p.auxiliary_wedge_length_m,
        set: |p, v| p.auxiliary_wedge_length_m = v,
        lo: 0.0,
        lo_closed: false,
        hi: 5.0,
        unit: "m",
    },
    Spec {
        name: "cohesion_pa",
        get: |p| p.cohesion_pa,
        set: |p, v| p.cohesion_pa = v,
        lo: 0.0,
        lo_closed: true,
        hi: 1.0e6,
        unit: "Pa",
    },
    Spec {
        name: "allowable_stress_pa",
        get: |p| p.allowable_stress_pa,
        set: |p, v| p.allowable_stress_pa = v,
        lo: 0.0,
        lo_closed: false,
        hi: 1.0e7,
        unit: "Pa",
    },
    Spec {
        name: "loosened_density_kg_per_m3",
        get: |p| p.loosened_density_kg_per_m3,
        set: |p, v| p.loosened_density_kg_per_m3 = v,
        lo: 0.0,
        lo_closed: false,
        hi: 5000.0,
        unit: "kg/m3",
    },
    Spec {
        name: "friction_coefficient",
        get: |p| p.friction_coefficient,
        set: |p, v| p.friction_coefficient = v,
        lo: 0.0,
        lo_closed: true,
        hi: 2.0,
        unit: "",
    },
    Spec {
        name: "soil_density_kg_per_m3",
        get: |p| p.soil_density_kg_per_m3,
        set: |p, v| p.soil_density_kg_per_m3 = v,
        lo: 0.0,
        lo_closed: false,
        hi: 5000.0,
        unit: "kg/m3",
    },
    Spec {
        name: "gravity_m_per_s2",
        get: |p| p.gravity_m_per_s2,
        set: |p, v| p.gravity_m_per_s2 = v,
        lo: 0.0,
        lo_closed: true,
        hi: 100.0,
        unit: "m/s2",
    },
    Spec {
        name: "speed_m_per_s",
        get: |p| p.speed_m_per_s,
        set: |p, v| p.speed_m_per_s = v,
        lo: 0.0,
        lo_closed: true,
        hi: 20.0,
        unit: "m/s",
    },
];

/// The parameters calibration fits (paper-model.md §0.5 item 4), in this order.
pub const FITTED: [&str; 6] = [
    "wedge_angle_deg",
    "broken_line_wedge_length_m",
    "auxiliary_wedge_length_m",
    "cohesion_pa",
    "allowable_stress_pa",
    "loosened_density_kg_per_m3",
];

fn spec(name: &str) -> Option<&'static Spec> {
    SPECS.iter().find(|s| s.name == name)
}

fn check_value(name: &str, v: f64) -> Result<(), String> {
    let s = spec(name).ok_or_else(|| format!("unknown parameter `{name}`"))?;
    if !v.is_finite() {
        return Err(format!("{name} must be a finite number, got {v}"));
    }
    let lo_ok = if s.lo_closed { v >= s.lo } else { v > s.lo };
    if !lo_ok || v > s.hi {
        let open = if s.lo_closed { "[" } else { "(" };
        return Err(format!(
            "{name} = {v} {} is outside its physical range {open}{}, {}]",
            s.unit, s.lo, s.hi
        ));
    }
    Ok(())
}

impl Parameters {
    /// The shipped calibrated parameter set.
    pub fn calibrated_default() -> Self {
        ParameterFile::parse(DEFAULT_PARAMS_TOML, "data/paper-params.toml (embedded)")
            .expect("the embedded default parameter file is valid")
            .parameters
    }

    /// Read a parameter file; errors name the field, file and line.
    pub fn from_toml_file(path: &Path) -> Result<Self, ModelError> {
        Ok(ParameterFile::read(path)?.parameters)
    }

    /// Names of the parameters a sweep may vary (e.g. "cohesion_pa").
    pub fn names() -> &'static [&'static str] {
        const NAMES: [&str; 10] = [
            "wedge_angle_deg",
            "broken_line_wedge_length_m",
            "auxiliary_wedge_length_m",
            "cohesion_pa",
            "allowable_stress_pa",
            "loosened_density_kg_per_m3",
            "friction_coefficient",
            "soil_density_kg_per_m3",
            "gravity_m_per_s2",
            "speed_m_per_s",
        ];
        &NAMES
    }

    /// Set a parameter by name (SI value); unknown name or out-of-range value is an error.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        check_value(name, value).map_err(ModelError::Invalid)?;
        (spec(name).expect("checked").set)(self, value);
        self.validate()
    }

    /// Get a parameter by name (SI value).
    pub fn get(&self, name: &str) -> Option<f64> {
        spec(name).map(|s| (s.get)(self))
    }

    /// Check every value and the cross-field rules ([σ] > c, ρ_s ≤ ρ).
    pub fn validate(&self) -> Result<(), ModelError> {
        for s in &SPECS {
            check_value(s.name, (s.get)(self)).map_err(ModelError::Invalid)?;
        }
        self.cross_check().map_err(|(_, m)| ModelError::Invalid(m))
    }

    fn cross_check(&self) -> Result<(), (&'static str, String)> {
        if self.allowable_stress_pa <= self.cohesion_pa {
            return Err((
                "allowable_stress_pa",
                format!(
                    "allowable_stress_pa = {} Pa must exceed cohesion_pa = {} Pa",
                    self.allowable_stress_pa, self.cohesion_pa
                ),
            ));
        }
        if self.loosened_density_kg_per_m3 > self.soil_density_kg_per_m3 {
            return Err((
                "loosened_density_kg_per_m3",
                format!(
                    "loosened_density_kg_per_m3 = {} must not exceed soil_density_kg_per_m3 = {}",
                    self.loosened_density_kg_per_m3, self.soil_density_kg_per_m3
                ),
            ));
        }
        Ok(())
    }

    /// Bulking factor β = ρ/ρ_s − 1 of the looseness closure (§3.7).
    pub fn bulking(&self) -> f64 {
        self.soil_density_kg_per_m3 / self.loosened_density_kg_per_m3 - 1.0
    }
}

// With the `clap` feature the option enums below are the command line's own value
// types (kebab-case names, e.g. `z-over-tan`). A variant's doc comment would become
// per-value help and turn `--help`'s one-line value list into a long one, so each
// documented variant resets it with `help = None`.

/// Force mode (§3.5): paper-literal ranges or geometric labels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    Paper,
    Geometric,
}

/// Eq. (3) reading (§2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum NoInteractionTest {
    /// (L_B + L_A) sin ε ≤ Y.
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    Sin,
    /// L_B cos ε ≤ Y − L_A sin ε (literal).
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    Cos,
}

/// Upper-surface reading of the wedge (§2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum WedgeTop {
    ZOverTan,
    ZTimesTan,
}

/// How the repeated-disturbance terms (S4, S5) of the paper-mode ranges combine (an [EXT] reading).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum RepeatedDisturbance {
    /// As printed: added on their sub-range on top of the intact term, whatever the order.
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    Literal,
    /// Replace the intact term on their sub-range, and only where the other tine passes first
    /// (a soil element is either intact or pre-loosened; cf. §0.5 item 3).
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    OrderAware,
    /// The printed S4/S5 cutting and friction sub-range terms are not added; instead the soil of
    /// a tine's wedge that a tine of the other kind has already failed (geometric S4/S5, order
    /// aware) has lost its cohesion, so the tine's intact cutting resistance is reduced by c over
    /// that pre-loosened part of its x–z projection (the cohesion the intact term counted
    /// there), the tine's cutting force bounded below by zero. Overlap shrinks as the tines move
    /// apart, so this is what makes the draft rise with Y (paper's Discussion, R24).
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    Softening,
}

/// Which element stresses `clip_negative` clips (an [EXT] reading).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum ClipScope {
    /// σ_x, σ_y and σ_z.
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    All,
    /// σ_z only (the inertia terms); pre-loosened soil may still lower cutting and friction.
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    Vertical,
}

/// Theoretical tillage depth H_t of A_O (§3.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum TillageDepth {
    /// H_t = H, the deepest tine (canonical).
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    Deepest,
    /// H_t = Z, the auxiliary depth.
    #[cfg_attr(feature = "clap", value(help = None::<&str>))]
    Auxiliary,
}

/// Reading options of paper-model.md §0.5 item 5 and the numerics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// Grid spacing, m (default 0.01).
    pub grid_m: f64,
    /// `mode`: paper (literal integration ranges) or geometric (labels of §2.3).
    pub mode: Mode,
    /// `no_interaction_test`: reading of Eq. (3).
    pub no_interaction_test: NoInteractionTest,
    /// `wedge_top`: R(ζ) = L − ζ/tan ε or L − ζ tan ε.
    pub wedge_top: WedgeTop,
    /// `mu_in_congestion_stress`: keep the μ printed inside Eqs. (11)–(12).
    pub mu_in_congestion_stress: bool,
    /// `side_cutting_factor_two`: keep the leading 2 of Eq. (27) (paper mode).
    pub side_cutting_factor_two: bool,
    /// `congestion_bulking` β_cong ∈ [0, β]: bulking of disturbed soil in the congestion zone S3.
    pub congestion_bulking: f64,
    /// [EXT] clip negative element stresses (from −c) at zero in the force integrals.
    pub clip_negative: bool,
    /// [EXT] theoretical tillage depth of A_O.
    pub tillage_depth: TillageDepth,
    /// [EXT] how repeated-disturbance terms combine with the intact ones (paper mode).
    pub repeated_disturbance: RepeatedDisturbance,
    /// [EXT] lengthen a wedge whose L₁ + L₂ is too short to reach the surface from its
    /// tine's depth (S_eff = max(S, depth · dR/dζ)), so a deeper tine keeps a surface-reaching wedge.
    pub wedge_reaches_surface: bool,
    /// [EXT] every wedge's length is set by its tine's depth, S_eff = depth · dR/dζ, so the wedge
    /// reaches the surface exactly (crescent failure above critical depth scales with depth);
    /// the fitted S_B, S_A are then unused. Overrides `wedge_reaches_surface`.
    pub wedge_length_from_depth: bool,
    /// [EXT] which stresses `clip_negative` applies to.
    pub clip_scope: ClipScope,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            grid_m: 0.01,
            mode: Mode::Paper,
            no_interaction_test: NoInteractionTest::Sin,
            wedge_top: WedgeTop::ZOverTan,
            mu_in_congestion_stress: true,
            side_cutting_factor_two: true,
            congestion_bulking: 0.0,
            clip_negative: false,
            tillage_depth: TillageDepth::Deepest,
            repeated_disturbance: RepeatedDisturbance::Literal,
            wedge_reaches_surface: false,
            wedge_length_from_depth: false,
            clip_scope: ClipScope::All,
        }
    }
}

impl Options {
    /// Check the numerics and option values against the parameters.
    pub fn validate(&self, params: &Parameters) -> Result<(), ModelError> {
        if !(self.grid_m.is_finite() && self.grid_m > 0.0 && self.grid_m <= 0.1) {
            return Err(ModelError::Invalid(format!(
                "grid must lie in (0, 10] cm, got {} cm",
                self.grid_m * 100.0
            )));
        }
        let beta = params.bulking();
        if !(self.congestion_bulking.is_finite()
            && self.congestion_bulking >= 0.0
            && self.congestion_bulking <= beta + 1e-12)
        {
            return Err(ModelError::Invalid(format!(
                "congestion_bulking = {} must lie in [0, β = {beta:.4}]",
                self.congestion_bulking
            )));
        }
        Ok(())
    }
}

/// `[reading]` table of a parameter file; every entry optional (defaults as [`Options`]).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReadingTable {
    pub mode: Option<Mode>,
    pub no_interaction_test: Option<NoInteractionTest>,
    pub wedge_top: Option<WedgeTop>,
    pub mu_in_congestion_stress: Option<bool>,
    pub side_cutting_factor_two: Option<bool>,
    pub congestion_bulking: Option<f64>,
    pub clip_negative: Option<bool>,
    pub tillage_depth: Option<TillageDepth>,
    pub repeated_disturbance: Option<RepeatedDisturbance>,
    pub wedge_reaches_surface: Option<bool>,
    pub wedge_length_from_depth: Option<bool>,
    pub clip_scope: Option<ClipScope>,
}

impl ReadingTable {
    /// Apply the entries present onto `opts`.
    pub fn apply(&self, opts: &mut Options) {
        if let Some(v) = self.mode {
            opts.mode = v;
        }
        if let Some(v) = self.no_interaction_test {
            opts.no_interaction_test = v;
        }
        if let Some(v) = self.wedge_top {
            opts.wedge_top = v;
        }
        if let Some(v) = self.mu_in_congestion_stress {
            opts.mu_in_congestion_stress = v;
        }
        if let Some(v) = self.side_cutting_factor_two {
            opts.side_cutting_factor_two = v;
        }
        if let Some(v) = self.congestion_bulking {
            opts.congestion_bulking = v;
        }
        if let Some(v) = self.clip_negative {
            opts.clip_negative = v;
        }
        if let Some(v) = self.tillage_depth {
            opts.tillage_depth = v;
        }
        if let Some(v) = self.repeated_disturbance {
            opts.repeated_disturbance = v;
        }
        if let Some(v) = self.wedge_reaches_surface {
            opts.wedge_reaches_surface = v;
        }
        if let Some(v) = self.wedge_length_from_depth {
            opts.wedge_length_from_depth = v;
        }
        if let Some(v) = self.clip_scope {
            opts.clip_scope = v;
        }
    }

    /// The table describing `opts` completely (for writing a file).
    pub fn from_options(opts: &Options) -> Self {
        ReadingTable {
            mode: Some(opts.mode),
            no_interaction_test: Some(opts.no_interaction_test),
            wedge_top: Some(opts.wedge_top),
            mu_in_congestion_stress: Some(opts.mu_in_congestion_stress),
            side_cutting_factor_two: Some(opts.side_cutting_factor_two),
            congestion_bulking: Some(opts.congestion_bulking),
            clip_negative: Some(opts.clip_negative),
            tillage_depth: Some(opts.tillage_depth),
            repeated_disturbance: Some(opts.repeated_disturbance),
            wedge_reaches_surface: Some(opts.wedge_reaches_surface),
            wedge_length_from_depth: Some(opts.wedge_length_from_depth),
            clip_scope: Some(opts.clip_scope),
        }
    }
}

/// `[calibration]` table: provenance of a fitted set (free-form record, checked for type only).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationRecord {
    pub soilbin_version: Option<String>,
    pub targets_file: Option<String>,
    pub grid_cm: Option<f64>,
    pub scan_points_per_axis: Option<u32>,
    pub looseness_scan_points: Option<u32>,
    pub keep_draft_points: Option<u32>,
    pub starts: Option<u32>,
    pub max_evaluations: Option<u32>,
    pub objective: Option<f64>,
    pub evaluations: Option<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameters {
    wedge_angle_deg: Spanned<f64>,
    broken_line_wedge_length_m: Spanned<f64>,
    auxiliary_wedge_length_m: Spanned<f64>,
    cohesion_pa: Spanned<f64>,
    allowable_stress_pa: Spanned<f64>,
    loosened_density_kg_per_m3: Spanned<f64>,
    friction_coefficient: Spanned<f64>,
    soil_density_kg_per_m3: Spanned<f64>,
    gravity_m_per_s2: Spanned<f64>,
    speed_m_per_s: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    parameters: RawParameters,
    #[serde(default)]
    reading: ReadingTable,
    #[serde(default)]
    calibration: Option<CalibrationRecord>,
}

/// A whole parameter file: the parameters, the reading options it sets and its provenance.
#[derive(Debug, Clone)]
pub struct ParameterFile {
    pub parameters: Parameters,
    pub reading: ReadingTable,
    pub calibration: Option<CalibrationRecord>,
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

/// Deserialize TOML text; errors are one line, `origin:line:column: message`.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
) -> Result<T, ModelError> {
    toml::from_str(text).map_err(|e| {
        let msg = e.message().trim().replace('\n', " ");
        match e.span() {
            Some(span) => {
                let (line, col) = line_col(text, span.start);
                ModelError::Invalid(format!("{origin}:{line}:{col}: {msg}"))
            }
            None => ModelError::Invalid(format!("{origin}: {msg}")),
        }
    })
}

impl ParameterFile {
    /// Read and validate a parameter file.
    pub fn read(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            ModelError::Invalid(format!(
                "cannot read parameter file {}: {e}",
                path.display()
            ))
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parse and validate parameter-file text; `origin` names the file in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ModelError> {
        let raw: RawFile = parse_toml(text, origin)?;
        let r = &raw.parameters;
        let fields: [(&str, &Spanned<f64>); 10] = [
            ("wedge_angle_deg", &r.wedge_angle_deg),
            ("broken_line_wedge_length_m", &r.broken_line_wedge_length_m),
            ("auxiliary_wedge_length_m", &r.auxiliary_wedge_length_m),
            ("cohesion_pa", &r.cohesion_pa),
            ("allowable_stress_pa", &r.allowable_stress_pa),
            ("loosened_density_kg_per_m3", &r.loosened_density_kg_per_m3),
            ("friction_coefficient", &r.friction_coefficient),
            ("soil_density_kg_per_m3", &r.soil_density_kg_per_m3),
            ("gravity_m_per_s2", &r.gravity_m_per_s2),
            ("speed_m_per_s", &r.speed_m_per_s),
        ];
        let at = |field: &str| {
            let span = fields.iter().find(|(n, _)| *n == field).unwrap().1.span();
            let (line, col) = line_col(text, span.start);
            format!("{origin}:{line}:{col}")
        };
        for (name, v) in &fields {
            check_value(name, *v.get_ref())
                .map_err(|m| ModelError::Invalid(format!("{}: {m}", at(name))))?;
        }
        let parameters = Parameters {
            wedge_angle_deg: *r.wedge_angle_deg.get_ref(),
            broken_line_wedge_length_m: *r.broken_line_wedge_length_m.get_ref(),
            auxiliary_wedge_length_m: *r.auxiliary_wedge_length_m.get_ref(),
            cohesion_pa: *r.cohesion_pa.get_ref(),
            allowable_stress_pa: *r.allowable_stress_pa.get_ref(),
            loosened_density_kg_per_m3: *r.loosened_density_kg_per_m3.get_ref(),
            friction_coefficient: *r.friction_coefficient.get_ref(),
            soil_density_kg_per_m3: *r.soil_density_kg_per_m3.get_ref(),
            gravity_m_per_s2: *r.gravity_m_per_s2.get_ref(),
            speed_m_per_s: *r.speed_m_per_s.get_ref(),
        };
        parameters
            .cross_check()
            .map_err(|(field, m)| ModelError::Invalid(format!("{}: {m}", at(field))))?;
        let mut opts = Options::default();
        raw.reading.apply(&mut opts);
        opts.validate(&parameters)
            .map_err(|e| ModelError::Invalid(format!("{origin}: [reading] {e}")))?;
        Ok(ParameterFile {
            parameters,
            reading: raw.reading,
            calibration: raw.calibration,
        })
    }

    /// The options this file sets, on top of the defaults.
    pub fn options(&self) -> Options {
        let mut o = Options::default();
        self.reading.apply(&mut o);
        o
    }

    /// Render as TOML (what `soilbin calibrate --out` writes).
    pub fn to_toml(&self, header: &str) -> String {
        #[derive(Serialize)]
        struct Out<'a> {
            parameters: &'a Parameters,
            reading: &'a ReadingTable,
            #[serde(skip_serializing_if = "Option::is_none")]
            calibration: &'a Option<CalibrationRecord>,
        }
        let body = toml::to_string(&Out {
            parameters: &self.parameters,
            reading: &self.reading,
            calibration: &self.calibration,
        })
        .expect("parameter file serialises");
        let mut s = String::new();
        for l in header.lines() {
            s.push_str("# ");
            s.push_str(l);
            s.push('\n');
        }
        s.push('\n');
        s.push_str(&body);
        s
    }
}
