//! Scenario files: one TOML file says what a tillage run is — the implement's
//! arrangement, the bin, the soil layers (overrides of Table 2), the scale
//! factors, the schedule's speeds and clearances, the outputs, the seed and
//! the threads. Units are in the key names (`_mm`, `_cm`, `_m_per_s`, `_s`).
//!
//! Unknown keys and bad values are one-line errors `file:line:column: message`
//! (serde's `deny_unknown_fields` and toml's spans for what serde rejects; the
//! same spans, looked up by key, for the range checks done here). Nothing is
//! written before a scenario has parsed.

use std::fmt;
use std::path::Path;

use implement::{Arrangement, ArrangementSpec, TineSpec};
use serde::{Deserialize, Serialize};

use crate::bed::{BedSpec, BinSize};
use crate::material::{ClumpShape, ParticleClass, Scaling, SoilBinMaterials, Table2Reading};

/// The built-in default scenario: the paper's optimum (W at 43, 40, 28 cm) in
/// a reduced, coarse-grained bin (docs/tillage.md, "The default scenario").
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("../../../scenarios/default.toml");

/// The name the built-in scenario has in messages.
pub const DEFAULT_SCENARIO_ORIGIN: &str = "<built-in default scenario>";

/// A scenario file that could not be read or is wrong: one line, naming the
/// place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    pub origin: String,
    /// 1-based line and column of the offending key or value, when known.
    pub line_column: Option<(usize, usize)>,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line_column {
            Some((l, c)) => write!(f, "{}:{l}:{c}: {}", self.origin, self.message),
            None => write!(f, "{}: {}", self.origin, self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Where the implement's tines are: a preset (pattern and spacings) or a list
/// of tines (`[[arrangement.tine]]`), not both.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ArrangementSection {
    /// "W", "V" or "A" (∧).
    pub pattern: Option<String>,
    pub x_cm: Option<f64>,
    pub y_cm: Option<f64>,
    pub z_cm: Option<f64>,
    /// H, the broken-line tines' depth; 60 cm when absent.
    pub broken_line_depth_cm: Option<f64>,
    pub tine: Option<Vec<TineSpec>>,
}

/// The bin's inside dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BinSection {
    /// Along the travel direction.
    pub length_mm: f64,
    pub width_mm: f64,
    /// Soil depth (the bed is built to this height above the floor).
    pub depth_mm: f64,
}

/// Overrides of one layer's Table 2 values (absent = Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LayerOverride {
    /// Depth of the layer's bottom below the surface; the next layer starts there.
    pub bottom_depth_mm: Option<f64>,
    /// Member radii of the layer's classes at scale 1.
    pub radii_mm: Option<Vec<f64>>,
    /// Volume share of each class (same length as `radii_mm`, sum 1).
    pub volume_fractions: Option<Vec<f64>>,
    pub shape: Option<ClumpShape>,
    pub density_kg_per_m3: Option<f64>,
    pub poisson_ratio: Option<f64>,
    /// At stiffness scale 1, Pa.
    pub shear_modulus_pa: Option<f64>,
    pub restitution: Option<f64>,
    pub static_friction: Option<f64>,
    pub rolling_friction: Option<f64>,
    pub surface_energy_j_per_m2: Option<f64>,
    pub steel_restitution: Option<f64>,
    pub steel_static_friction: Option<f64>,
    pub steel_rolling_friction: Option<f64>,
    pub steel_surface_energy_j_per_m2: Option<f64>,
}

/// The soil: Table 2's reading and per-layer overrides.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LayersSection {
    /// Multiplier of Table 2's printed shear moduli (1e6: MPa).
    pub shear_modulus_unit_pa: Option<f64>,
    /// Multiplier of Table 2's printed densities (1e3).
    pub density_unit_kg_per_m3: Option<f64>,
    #[serde(rename = "Az")]
    pub az: Option<LayerOverride>,
    #[serde(rename = "E")]
    pub e: Option<LayerOverride>,
    #[serde(rename = "Cy")]
    pub cy: Option<LayerOverride>,
}

/// Coarse-graining and softening ([`Scaling`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleSection {
    #[serde(default = "one")]
    pub particle_scale: f64,
    #[serde(default = "one")]
    pub stiffness_scale: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for ScaleSection {
    fn default() -> Self {
        ScaleSection {
            particle_scale: 1.0,
            stiffness_scale: 1.0,
        }
    }
}

/// The numbers the implement's motion is built from (the paper's speeds by
/// default).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSection {
    #[serde(default = "descent")]
    pub descent_speed_m_per_s: f64,
    #[serde(default = "forward")]
    pub forward_speed_m_per_s: f64,
    /// Gap between the lowest tip and the bed surface at the start.
    #[serde(default = "start_clearance")]
    pub start_clearance_mm: f64,
    /// Gap between the implement's rearmost point and the near end wall at the start.
    #[serde(default = "start_clearance")]
    pub rear_clearance_mm: f64,
    /// The run ends when the implement's foremost point is this far from the far end wall.
    #[serde(default)]
    pub end_clearance_mm: f64,
    /// `"in_bed"` (default): the shallowest tips start `start_clearance_mm`
    /// above the surface with the deeper tines already in the bed, so the
    /// implement descends the auxiliary depth; `"above_surface"`: the lowest
    /// point starts above the surface and the implement descends the whole
    /// broken-line depth (docs/tillage.md, "Running a simulation").
    #[serde(default)]
    pub start: crate::kinematics::StartReading,
}

fn descent() -> f64 {
    0.15
}
fn forward() -> f64 {
    0.83
}
fn start_clearance() -> f64 {
    20.0
}

impl Default for ScheduleSection {
    fn default() -> Self {
        ScheduleSection {
            descent_speed_m_per_s: descent(),
            forward_speed_m_per_s: forward(),
            start_clearance_mm: start_clearance(),
            rear_clearance_mm: start_clearance(),
            end_clearance_mm: 0.0,
            start: crate::kinematics::StartReading::InBed,
        }
    }
}

/// What a run writes and how often.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsSection {
    /// Simulated time between output frames.
    #[serde(default = "interval")]
    pub interval_s: f64,
    /// Simulated time between checkpoints (0 = none).
    #[serde(default = "checkpoint_interval")]
    pub checkpoint_interval_s: f64,
    /// Folder of the run's outputs (relative to the working directory).
    #[serde(default)]
    pub dir: Option<String>,
    /// Folder of the settled beds, reused by later runs with the same inputs.
    #[serde(default = "bed_cache_dir")]
    pub bed_cache_dir: String,
    /// Interval of the ParaView frames (particles and tines), s; 0 = none.
    #[serde(default = "frame_interval")]
    pub frame_interval_s: f64,
}

fn interval() -> f64 {
    0.01
}
fn checkpoint_interval() -> f64 {
    0.5
}
fn frame_interval() -> f64 {
    0.25
}
fn bed_cache_dir() -> String {
    "out/beds".into()
}

impl Default for OutputsSection {
    fn default() -> Self {
        OutputsSection {
            interval_s: interval(),
            checkpoint_interval_s: checkpoint_interval(),
            dir: None,
            bed_cache_dir: bed_cache_dir(),
            frame_interval_s: frame_interval(),
        }
    }
}

/// A whole scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Free text for reports.
    #[serde(default)]
    pub name: Option<String>,
    /// Seed of the bed's insertion (the engine draws no other random numbers).
    pub seed: u64,
    /// Worker threads (absent = all cores).
    #[serde(default)]
    pub threads: Option<usize>,
    pub arrangement: ArrangementSection,
    pub bin: BinSection,
    #[serde(default)]
    pub layers: LayersSection,
    #[serde(default)]
    pub scale: ScaleSection,
    #[serde(default)]
    pub schedule: ScheduleSection,
    #[serde(default)]
    pub outputs: OutputsSection,
}

/// One step of a key path into the TOML document.
#[derive(Clone, Copy, Debug)]
enum Key<'a> {
    Name(&'a str),
    Index(usize),
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before[before.rfind('\n').map_or(0, |i| i + 1)..]
        .chars()
        .count()
        + 1;
    (line, column)
}

/// Byte offset of the value at `path` (or of the deepest part of it present).
fn offset_of(text: &str, path: &[Key]) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut found = None;
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut value: Option<&toml::Spanned<DeValue>> = None;
    for key in path {
        let next = match (*key, table, value) {
            (Key::Name(n), Some(t), _) => t
                .iter()
                .find(|(k, _)| k.get_ref().as_ref() == n)
                .map(|(_, v)| v),
            (Key::Name(n), None, Some(v)) => v.get_ref().get(n),
            (Key::Index(i), _, Some(v)) => v.get_ref().get(i),
            _ => None,
        };
        let Some(v) = next else { break };
        found = Some(v.span().start);
        value = Some(v);
        table = None;
    }
    found
}

impl Scenario {
    /// The built-in default scenario.
    pub fn builtin_default() -> Scenario {
        Self::parse(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_ORIGIN)
            .expect("the built-in default scenario parses")
    }

    /// Read and check a scenario file.
    pub fn read(path: &Path) -> Result<Scenario, ScenarioError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            origin: origin.clone(),
            line_column: None,
            message: format!("cannot read the scenario: {e}"),
        })?;
        Self::parse(&text, &origin)
    }

    /// Parse and check scenario text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        let scenario: Scenario = toml::from_str(text).map_err(|e| ScenarioError {
            origin: origin.to_string(),
            line_column: e.span().map(|s| line_column(text, s.start)),
            message: one_line(e.message()),
        })?;
        scenario.check().map_err(|(path, message)| ScenarioError {
            origin: origin.to_string(),
            line_column: offset_of(text, &path).map(|o| line_column(text, o)),
            message: one_line(&message),
        })?;
        Ok(scenario)
    }

    /// Range checks; an error names the key path and says what is wrong.
    fn check(&self) -> Result<(), (Vec<Key<'static>>, String)> {
        let at = |p: &[&'static str]| p.iter().map(|n| Key::Name(n)).collect::<Vec<_>>();
        let positive = |p: &[&'static str], v: f64, unit: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((
                    at(p),
                    format!("{} = {v} {unit} must be positive", p.join(".")),
                ))
            }
        };
        positive(&["bin", "length_mm"], self.bin.length_mm, "mm")?;
        positive(&["bin", "width_mm"], self.bin.width_mm, "mm")?;
        positive(&["bin", "depth_mm"], self.bin.depth_mm, "mm")?;
        if self.threads == Some(0) {
            return Err((at(&["threads"]), "threads = 0 must be at least 1".into()));
        }
        let arrangement = self.arrangement().map_err(|(k, m)| {
            let mut p = at(&["arrangement"]);
            p.extend(k);
            (p, m)
        })?;
        let deepest = arrangement
            .tines
            .iter()
            .map(|t| t.depth_m)
            .fold(0.0, f64::max);
        if self.bin.depth_mm / 1000.0 <= deepest {
            return Err((
                at(&["bin", "depth_mm"]),
                format!(
                    "bin.depth_mm = {} mm is not deeper than the deepest tine ({:.0} mm)",
                    self.bin.depth_mm,
                    deepest * 1000.0
                ),
            ));
        }
        let s = self.scaling();
        s.validate().map_err(|m| {
            let key = if m.starts_with("particle") {
                "particle_scale"
            } else {
                "stiffness_scale"
            };
            (at(&["scale", key]), format!("scale.{m}"))
        })?;
        for (k, v) in [
            ("shear_modulus_unit_pa", self.layers.shear_modulus_unit_pa),
            ("density_unit_kg_per_m3", self.layers.density_unit_kg_per_m3),
        ] {
            if let Some(v) = v {
                positive(&["layers", k], v, "")?;
            }
        }
        self.check_layers()?;
        let sc = &self.schedule;
        positive(
            &["schedule", "descent_speed_m_per_s"],
            sc.descent_speed_m_per_s,
            "m/s",
        )?;
        positive(
            &["schedule", "forward_speed_m_per_s"],
            sc.forward_speed_m_per_s,
            "m/s",
        )?;
        for (k, v) in [
            ("start_clearance_mm", sc.start_clearance_mm),
            ("rear_clearance_mm", sc.rear_clearance_mm),
            ("end_clearance_mm", sc.end_clearance_mm),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((
                    at(&["schedule", k]),
                    format!("schedule.{k} = {v} mm must be >= 0"),
                ));
            }
        }
        positive(&["outputs", "interval_s"], self.outputs.interval_s, "s")?;
        let f = self.outputs.frame_interval_s;
        if !(f.is_finite() && f >= 0.0) {
            return Err((
                at(&["outputs", "frame_interval_s"]),
                format!("outputs.frame_interval_s = {f} s must be >= 0 (0 = none)"),
            ));
        }
        let c = self.outputs.checkpoint_interval_s;
        if !(c.is_finite() && c >= 0.0) {
            return Err((
                at(&["outputs", "checkpoint_interval_s"]),
                format!("outputs.checkpoint_interval_s = {c} s must be >= 0 (0 = none)"),
            ));
        }
        Ok(())
    }

    fn layer_overrides(&self) -> [(&'static str, Option<&LayerOverride>); 3] {
        [
            ("Az", self.layers.az.as_ref()),
            ("E", self.layers.e.as_ref()),
            ("Cy", self.layers.cy.as_ref()),
        ]
    }

    fn check_layers(&self) -> Result<(), (Vec<Key<'static>>, String)> {
        for (name, o) in self.layer_overrides() {
            let Some(o) = o else { continue };
            let at = |k: &'static str| vec![Key::Name("layers"), Key::Name(name), Key::Name(k)];
            if let Some(r) = &o.radii_mm {
                if r.is_empty() || r.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                    return Err((
                        at("radii_mm"),
                        format!("layers.{name}.radii_mm = {r:?}: radii must be positive"),
                    ));
                }
                let n_fractions = o.volume_fractions.as_ref().map_or(1, |f| f.len());
                if r.len() != n_fractions {
                    return Err((
                        at("radii_mm"),
                        format!(
                            "layers.{name}.radii_mm has {} radii but volume_fractions has {n_fractions} values",
                            r.len()
                        ),
                    ));
                }
            } else if o.volume_fractions.is_some() {
                return Err((
                    at("volume_fractions"),
                    format!("layers.{name}.volume_fractions needs radii_mm beside it"),
                ));
            }
            if let Some(d) = o.bottom_depth_mm {
                if !(d.is_finite() && d > 0.0) {
                    return Err((
                        at("bottom_depth_mm"),
                        format!("layers.{name}.bottom_depth_mm = {d} mm must be positive"),
                    ));
                }
            }
        }
        let m = self.materials();
        m.validate().map_err(|msg| {
            // point at the table of the layer whose values are wrong
            let mut path = vec![Key::Name("layers")];
            if let Some(name) = ["Az", "E", "Cy"].into_iter().find(|n| {
                msg.starts_with(&format!("layer {n} ")) || msg.contains(&format!("'{n}'"))
            }) {
                path.push(Key::Name(name));
                let steel = msg.contains("soil-steel");
                let key = [
                    ("poisson_ratio", "poisson_ratio"),
                    ("young_modulus_pa", "shear_modulus_pa"),
                    ("density_kg_per_m3", "density_kg_per_m3"),
                    ("radius_m", "radii_mm"),
                    ("volume_fraction", "volume_fractions"),
                    ("bottom_depth_m", "bottom_depth_mm"),
                    ("restitution", "restitution"),
                    ("rolling_friction", "rolling_friction"),
                    ("friction", "static_friction"),
                    ("surface_energy", "surface_energy_j_per_m2"),
                ]
                .into_iter()
                .find(|(in_msg, _)| msg.contains(in_msg));
                if let Some((_, k)) = key {
                    path.push(Key::Name(match (steel, k) {
                        (true, "restitution") => "steel_restitution",
                        (true, "rolling_friction") => "steel_rolling_friction",
                        (true, "static_friction") => "steel_static_friction",
                        (true, "surface_energy_j_per_m2") => "steel_surface_energy_j_per_m2",
                        _ => k,
                    }));
                }
            }
            (path, msg)
        })
    }

    /// The implement's layout, or the key (under `arrangement`) and the message.
    fn arrangement(&self) -> Result<Arrangement, (Vec<Key<'static>>, String)> {
        let a = &self.arrangement;
        let spec =
            match (&a.pattern, &a.tine) {
                (Some(p), None) => {
                    let get = |k: &'static str, v: Option<f64>| {
                        v.ok_or((
                            vec![Key::Name("pattern")],
                            format!("arrangement.{k} is missing"),
                        ))
                    };
                    ArrangementSpec::Preset {
                        pattern: p.clone(),
                        x_cm: get("x_cm", a.x_cm)?,
                        y_cm: get("y_cm", a.y_cm)?,
                        z_cm: get("z_cm", a.z_cm)?,
                        broken_line_depth_cm: a.broken_line_depth_cm,
                    }
                }
                (None, Some(t)) => {
                    if a.x_cm.is_some() || a.y_cm.is_some() || a.z_cm.is_some() {
                        return Err((
                            vec![Key::Name("tine")],
                            "arrangement: a list of tines takes no x_cm, y_cm or z_cm".into(),
                        ));
                    }
                    ArrangementSpec::Tines { tine: t.clone() }
                }
                (Some(_), Some(_)) => {
                    return Err((
                        vec![Key::Name("tine")],
                        "arrangement: give a pattern or a list of tines, not both".into(),
                    ))
                }
                (None, None) => return Err((
                    vec![],
                    "arrangement: give a pattern (with x_cm, y_cm, z_cm) or [[arrangement.tine]]"
                        .into(),
                )),
            };
        spec.build().map_err(|e| {
            let msg = e.to_string();
            let key = ["x", "y", "z", "broken_line_depth", "pattern"]
                .into_iter()
                .find(|k| msg.starts_with(k) || msg.contains(&format!("`{k}")))
                .map(|k| match k {
                    "x" => "x_cm",
                    "y" => "y_cm",
                    "z" => "z_cm",
                    "broken_line_depth" => "broken_line_depth_cm",
                    _ => "pattern",
                });
            let path = match (key, msg.starts_with("tine[")) {
                (_, true) => {
                    let i = msg[5..]
                        .split(']')
                        .next()
                        .and_then(|s| s.parse().ok())
                        .unwrap_or(0);
                    vec![Key::Name("tine"), Key::Index(i)]
                }
                (Some(k), false) => vec![Key::Name(k)],
                (None, false) => vec![Key::Name("pattern")],
            };
            (path, format!("arrangement: {msg}"))
        })
    }

    /// The implement's layout (the scenario has been checked).
    pub fn implement(&self) -> Arrangement {
        self.arrangement()
            .expect("a parsed scenario has a valid arrangement")
    }

    /// The coarse-graining and softening of the run.
    pub fn scaling(&self) -> Scaling {
        Scaling {
            particle_scale: self.scale.particle_scale,
            stiffness_scale: self.scale.stiffness_scale,
        }
    }

    /// Table 2 with this scenario's reading and overrides, depth bands as
    /// given (the bin floor may cut the last ones; see [`Scenario::bed_spec`]).
    pub fn materials(&self) -> SoilBinMaterials {
        let defaults = Table2Reading::default();
        let reading = Table2Reading {
            shear_modulus_unit_pa: self
                .layers
                .shear_modulus_unit_pa
                .unwrap_or(defaults.shear_modulus_unit_pa),
            density_unit_kg_per_m3: self
                .layers
                .density_unit_kg_per_m3
                .unwrap_or(defaults.density_unit_kg_per_m3),
        };
        let mut m = SoilBinMaterials::table_2(&reading);
        let mut top = 0.0;
        for (k, (_, o)) in self.layer_overrides().into_iter().enumerate() {
            let l = &mut m.layers[k];
            l.top_depth_m = top;
            if let Some(o) = o {
                if let Some(d) = o.bottom_depth_mm {
                    l.bottom_depth_m = d / 1000.0;
                }
                if let Some(r) = &o.radii_mm {
                    let shape = o.shape.unwrap_or(l.classes[0].shape);
                    let fractions = o
                        .volume_fractions
                        .clone()
                        .unwrap_or_else(|| vec![1.0 / r.len() as f64; r.len()]);
                    l.classes = r
                        .iter()
                        .zip(fractions)
                        .map(|(&r_mm, f)| ParticleClass {
                            radius_m: r_mm / 1000.0,
                            volume_fraction: f,
                            shape,
                        })
                        .collect();
                } else if let Some(shape) = o.shape {
                    for c in &mut l.classes {
                        c.shape = shape;
                    }
                }
                let set = |x: &mut f64, v: Option<f64>| {
                    if let Some(v) = v {
                        *x = v;
                    }
                };
                set(&mut l.density_kg_per_m3, o.density_kg_per_m3);
                set(&mut l.poisson_ratio, o.poisson_ratio);
                set(&mut l.shear_modulus_pa, o.shear_modulus_pa);
                set(&mut l.soil_soil.restitution, o.restitution);
                set(&mut l.soil_soil.static_friction, o.static_friction);
                set(&mut l.soil_soil.rolling_friction, o.rolling_friction);
                set(
                    &mut l.soil_soil.surface_energy_j_per_m2,
                    o.surface_energy_j_per_m2,
                );
                set(&mut l.soil_steel.restitution, o.steel_restitution);
                set(&mut l.soil_steel.static_friction, o.steel_static_friction);
                set(&mut l.soil_steel.rolling_friction, o.steel_rolling_friction);
                set(
                    &mut l.soil_steel.surface_energy_j_per_m2,
                    o.steel_surface_energy_j_per_m2,
                );
            }
            top = l.bottom_depth_m;
        }
        m
    }

    /// The implement's motion as the kinematics planner reads it.
    pub fn kinematics(&self) -> crate::kinematics::Kinematics {
        let sc = &self.schedule;
        crate::kinematics::Kinematics {
            penetration_speed_m_per_s: sc.descent_speed_m_per_s,
            forward_speed_m_per_s: sc.forward_speed_m_per_s,
            forward_speed_while_penetrating_m_per_s: sc.forward_speed_m_per_s,
            start_clearance_m: sc.start_clearance_mm / 1000.0,
            start_margin_m: sc.rear_clearance_mm / 1000.0,
            end_margin_m: sc.end_clearance_mm / 1000.0,
            start: sc.start,
        }
    }

    /// 16 hex digits identifying what a run's result depends on: everything
    /// but the name, the thread count (the engine's bits do not depend on it)
    /// and where and how often files are written. A checkpoint is resumed only
    /// by a scenario with the same key.
    pub fn run_key(&self) -> String {
        let mut s = self.clone();
        s.name = None;
        s.threads = None;
        s.outputs.dir = None;
        s.outputs.bed_cache_dir = String::new();
        s.outputs.checkpoint_interval_s = 0.0;
        s.outputs.frame_interval_s = 0.0;
        let text = serde_json::to_string(&s).expect("a scenario serializes to JSON");
        format!("{:016x}", crate::bed::fnv1a_64(text.as_bytes()))
    }

    /// The bin in the implement's world frame (floor at z = 0).
    pub fn bin_frame(&self) -> crate::implement_tool::BinFrame {
        crate::implement_tool::BinFrame {
            length_m: self.bin.length_mm / 1000.0,
            width_m: self.bin.width_mm / 1000.0,
            depth_m: self.bin.depth_mm / 1000.0,
        }
    }

    /// What the bed builder needs: materials, bin, scale, seed.
    pub fn bed_spec(&self) -> BedSpec {
        BedSpec {
            materials: self.materials(),
            scaling: self.scaling(),
            bin: BinSize {
                length_m: self.bin.length_mm / 1000.0,
                width_m: self.bin.width_mm / 1000.0,
                depth_m: self.bin.depth_mm / 1000.0,
            },
            seed: self.seed,
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_run_key_ignores_where_and_how_often_files_are_written_only() {
        let base = Scenario::parse(DEFAULT_SCENARIO_TOML, "default").unwrap();
        let key = base.run_key();
        assert_eq!(key.len(), 16);
        let edit = |from: &str, to: &str| {
            assert!(DEFAULT_SCENARIO_TOML.contains(from), "{from}");
            Scenario::parse(&DEFAULT_SCENARIO_TOML.replace(from, to), "edited")
                .unwrap()
                .run_key()
        };
        // what only changes the files written, or the threads: same key
        assert_eq!(
            edit("checkpoint_interval_s = 0.5", "checkpoint_interval_s = 0.1"),
            key
        );
        assert_eq!(
            edit("frame_interval_s = 0.5", "frame_interval_s = 0.0"),
            key
        );
        assert_eq!(
            edit("bed_cache_dir = \"out/beds\"", "bed_cache_dir = \"x\""),
            key
        );
        assert_eq!(edit("name = \"default", "name = \"renamed"), key);
        // what changes the result: another key
        assert_ne!(edit("seed = 1885", "seed = 1886"), key);
        assert_ne!(edit("x_cm = 43.0", "x_cm = 42.0"), key);
        assert_ne!(edit("interval_s = 0.02", "interval_s = 0.01"), key);
        assert_ne!(edit("length_mm = 3660.0", "length_mm = 3700.0"), key);
    }

    fn shipped() -> Vec<(String, String)> {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .map(|p| {
                (
                    p.display().to_string(),
                    std::fs::read_to_string(&p).unwrap(),
                )
            })
            .collect();
        out.sort();
        out
    }

    #[test]
    fn every_shipped_scenario_parses() {
        let files = shipped();
        let names: Vec<String> = files
            .iter()
            .map(|(p, _)| Path::new(p).file_name().unwrap().to_string_lossy().into())
            .collect();
        for want in [
            "default.toml",
            "fig10-W.toml",
            "fig10-V.toml",
            "fig10-A.toml",
            "paper-optimum.toml",
        ] {
            assert!(names.iter().any(|n| n == want), "{want} missing: {names:?}");
        }
        for (p, text) in &files {
            let s = Scenario::parse(text, p).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(s.implement().tines.len(), 5, "{p}");
            s.materials().validate().unwrap();
        }
        // the built-in is the shipped default
        let d = Scenario::builtin_default();
        let f = files
            .iter()
            .find(|(p, _)| p.ends_with("default.toml"))
            .unwrap();
        assert_eq!(d, Scenario::parse(&f.1, &f.0).unwrap());
        // the paper-scale bin and Table 2's radii
        let paper = files
            .iter()
            .find(|(p, _)| p.ends_with("paper-optimum.toml"))
            .unwrap();
        let s = Scenario::parse(&paper.1, &paper.0).unwrap();
        assert_eq!(
            (s.bin.length_mm, s.bin.width_mm, s.bin.depth_mm),
            (2880.0, 2700.0, 800.0)
        );
        assert_eq!(s.scale.particle_scale, 1.0);
        let fig = files
            .iter()
            .find(|(p, _)| p.ends_with("fig10-A.toml"))
            .unwrap();
        let s = Scenario::parse(&fig.1, &fig.0).unwrap();
        assert_eq!(s.implement().pattern, Some(implement::Pattern::A));
        assert_eq!(s.implement().spacing_m, Some([0.35, 0.35, 0.30]));
    }

    fn err(text: &str) -> String {
        Scenario::parse(text, "s.toml").unwrap_err().to_string()
    }

    #[test]
    fn bad_files_give_one_line_with_line_and_column() {
        let good = DEFAULT_SCENARIO_TOML;
        // unknown key
        let t = good.replace("[bin]\n", "[bin]\nlenght_mm = 3\n");
        let e = err(&t);
        let line = t.lines().position(|l| l.starts_with("lenght_mm")).unwrap() + 1;
        assert!(e.starts_with(&format!("s.toml:{line}:1: ")), "{e}");
        assert!(e.contains("lenght_mm"), "{e}");
        // wrong type
        let t = good.replace("seed = ", "seed = \"x\" #");
        let e = err(&t);
        let line = t.lines().position(|l| l.starts_with("seed")).unwrap() + 1;
        assert!(e.starts_with(&format!("s.toml:{line}:8: ")), "{e}");
        // negative length
        let t = regex_free_replace(good, "length_mm = ", "length_mm = -");
        let e = err(&t);
        let line = t.lines().position(|l| l.starts_with("length_mm")).unwrap() + 1;
        assert!(e.starts_with(&format!("s.toml:{line}:13: ")), "{e}");
        assert!(e.contains("bin.length_mm") && e.contains("positive"), "{e}");
        // unknown layer, bad scale, shallow bin
        let e = err(&format!("{good}\n[layers.Bt]\nfriction = 0.3\n"));
        assert!(e.contains("unknown field `Bt`"), "{e}");
        let t = regex_free_replace(good, "stiffness_scale = ", "stiffness_scale = 2.0 #");
        let e = err(&t);
        assert!(e.contains("stiffness_scale"), "{e}");
        let line = t
            .lines()
            .position(|l| l.starts_with("stiffness_scale"))
            .unwrap()
            + 1;
        assert!(e.starts_with(&format!("s.toml:{line}:")), "{e}");
        let t = regex_free_replace(good, "depth_mm = ", "depth_mm = 500 #");
        let e = err(&t);
        assert!(e.contains("deepest tine"), "{e}");
        for e in [err("seed = 1"), err(""), err("[bin")] {
            assert_eq!(e.lines().count(), 1, "{e}");
            assert!(e.starts_with("s.toml:"), "{e}");
        }
    }

    #[test]
    fn overrides_reach_the_materials() {
        let t = format!(
            "{DEFAULT_SCENARIO_TOML}\n[layers.E]\nradii_mm = [8.0, 11.0, 14.0]\nvolume_fractions = [0.2, 0.3, 0.5]\nsurface_energy_j_per_m2 = 4.4\nbottom_depth_mm = 250\n"
        );
        let s = Scenario::parse(&t, "s.toml").unwrap();
        let m = s.materials();
        assert_eq!(m.layers[1].classes.len(), 3);
        assert_eq!(m.layers[1].soil_soil.surface_energy_j_per_m2, 4.4);
        assert_eq!(m.layers[2].top_depth_m, 0.25);
        let t = format!("{DEFAULT_SCENARIO_TOML}\n[layers.Cy]\npoisson_ratio = 0.7\n");
        let e = err(&t);
        let line = t
            .lines()
            .position(|l| l.starts_with("[layers.Cy]"))
            .unwrap()
            + 2;
        assert!(e.contains("poisson"), "{e}");
        assert!(e.starts_with(&format!("s.toml:{line}:")), "{e}");
    }

    fn regex_free_replace(text: &str, from: &str, to: &str) -> String {
        assert!(text.contains(from), "{from}");
        text.replacen(from, to, 1)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Mutated scenario text never panics the parser, and any error is one
        /// line that names the file.
        #[test]
        fn mutated_toml_never_panics(
            cuts in proptest::collection::vec((0usize..4000, 0usize..6, any::<char>()), 1..6)
        ) {
            let mut t: Vec<char> = DEFAULT_SCENARIO_TOML.chars().collect();
            for (pos, op, c) in cuts {
                let p = pos % (t.len() + 1);
                match op {
                    0 => t.insert(p, c),
                    1 if p < t.len() => { t.remove(p); }
                    2 if p < t.len() => t[p] = c,
                    3 => t.insert(p, '-'),
                    4 => t.insert(p, '='),
                    _ => t.insert(p, '\n'),
                }
            }
            let text: String = t.into_iter().collect();
            if let Err(e) = Scenario::parse(&text, "m.toml") {
                let e = e.to_string();
                prop_assert_eq!(e.lines().count(), 1, "{}", e);
                prop_assert!(e.starts_with("m.toml"));
            }
        }
    }
}
