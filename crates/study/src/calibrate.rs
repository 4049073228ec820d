//! Calibration of the paper model's fitted parameters (paper-model.md §0.5 item 4, §7.5)
//! to a targets file: a deterministic global scan of the parameter box, then bounded
//! Nelder–Mead from the best scan points.
//!
//! The draft targets depend only on ε, S_B, S_A and c; the looseness target also on [σ]
//! and ρ_s. The scan uses that structure: a full grid over the four draft parameters
//! (draft-only evaluations, cheap), then a grid over ([σ] − c, ρ_s) at the best of them,
//! then Nelder–Mead over all six from the best points. [σ] is searched as c + δ with
//! δ ∈ [δ_min, 60 kPa], so the box stays rectangular and [σ] > c always holds.
//! Everything is serial or order-preserving, so a run is reproducible bit for bit.

use implement::{Arrangement, Pattern};
use model::paper::{self, ModelError, Options, Parameters};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::nelder_mead::{self, Settings};

/// Lower bound of [σ] − c in the search, Pa (the criterion needs [σ] strictly above c).
pub const MIN_STRESS_MARGIN_PA: f64 = 500.0;

/// Box of the fitted parameters (§0.5 item 4): (name, low, high); the fifth entry is [σ] − c.
pub const BOX: [(&str, f64, f64); 6] = [
    ("wedge_angle_deg", 30.0, 50.0),
    ("broken_line_wedge_length_m", 0.50, 1.00),
    ("auxiliary_wedge_length_m", 0.20, 0.50),
    ("cohesion_pa", 15_000.0, 60_000.0),
    ("allowable_stress_margin_pa", MIN_STRESS_MARGIN_PA, 60_000.0),
    ("loosened_density_kg_per_m3", 1250.0, 1450.0),
];

/// A point of a preset arrangement, cm.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    pub pattern: String,
    pub x_cm: f64,
    pub y_cm: f64,
    pub z_cm: f64,
}

/// One calibration target.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Target {
    /// A value of `quantity` (`draft_n` or `looseness_pct`) at one point.
    Value {
        name: String,
        quantity: String,
        pattern: String,
        x_cm: f64,
        y_cm: f64,
        z_cm: f64,
        value: f64,
        /// Residual that counts as one unit in the objective (same unit as `value`).
        scale: f64,
    },
    /// Draft strictly decreasing in the listed order of patterns at one (X, Y, Z).
    DraftOrder {
        name: String,
        patterns: Vec<String>,
        x_cm: f64,
        y_cm: f64,
        z_cm: f64,
        /// Required relative gap between neighbours in the order.
        min_relative_gap: f64,
        /// Relative violation that counts as one unit.
        scale: f64,
    },
    /// The lowest draft of an X sweep must lie inside `window_cm`.
    DraftArgminX {
        name: String,
        pattern: String,
        from_cm: f64,
        to_cm: f64,
        step_cm: f64,
        y_cm: f64,
        z_cm: f64,
        window_cm: [f64; 2],
        min_relative_gap: f64,
        scale: f64,
    },
}

/// The targets file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    pub target: Vec<Target>,
}

impl Targets {
    /// Read a targets file; errors name the file and line.
    pub fn read(path: &std::path::Path) -> Result<Self, CalibrationError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            CalibrationError::Invalid(format!("cannot read targets file {}: {e}", path.display()))
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parse and check targets-file text; `origin` names the file in errors. A file that
    /// parses but asks for something the calibration cannot do (a bad pattern, an
    /// empty window, a sweep of too many points) is refused here, naming the target.
    pub fn parse(text: &str, origin: &str) -> Result<Self, CalibrationError> {
        let targets: Targets = paper::parse_toml(text, origin)?;
        prepare(&targets).map_err(|e| CalibrationError::Invalid(format!("{origin}: {e}")))?;
        Ok(targets)
    }
}

/// Most points an X sweep of a `draft_argmin_x` target may have: each is one model
/// evaluation per objective evaluation, and the count comes from the file.
pub const MAX_SWEEP_POINTS: usize = 1000;

/// Settings of a calibration run (recorded in the output file).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct CalibrationSettings {
    /// Scan points per axis of the four draft parameters.
    pub scan_points: usize,
    /// Scan points per axis of ([σ] − c, ρ_s).
    pub looseness_scan_points: usize,
    /// How many of the best draft-scan points get the looseness scan.
    pub keep_draft_points: usize,
    /// How many of the best six-parameter points start Nelder–Mead.
    pub starts: usize,
    /// Evaluation budget of each Nelder–Mead run.
    pub max_evaluations: usize,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        CalibrationSettings {
            scan_points: 6,
            looseness_scan_points: 7,
            keep_draft_points: 6,
            starts: 4,
            max_evaluations: 800,
        }
    }
}

/// One target's outcome.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TargetOutcome {
    pub name: String,
    /// What was asked (a number or a description).
    pub target: serde_json::Value,
    /// What the fitted set gives.
    pub achieved: serde_json::Value,
    /// Signed residual (value targets: achieved − target; order/argmin targets: the relative
    /// violation without the safety gap, 0 when the relation holds strictly).
    pub residual: f64,
    pub met: bool,
}

/// Result of a calibration run.
#[derive(Debug, Clone)]
pub struct Calibration {
    pub parameters: Parameters,
    pub objective: f64,
    pub outcomes: Vec<TargetOutcome>,
    pub evaluations: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Model(#[from] ModelError),
}

fn arrangement(
    pattern: &str,
    x: f64,
    y: f64,
    z: f64,
    field: &str,
) -> Result<Arrangement, CalibrationError> {
    let p: Pattern = pattern
        .parse()
        .map_err(|e| CalibrationError::Invalid(format!("target `{field}`: {e}")))?;
    Arrangement::preset_cm(p, x, y, z)
        .map_err(|e| CalibrationError::Invalid(format!("target `{field}`: {e}")))
}

/// A target with its arrangements built once.
enum Prepared {
    Value {
        draft: bool,
        arr: Arrangement,
        value: f64,
        scale: f64,
    },
    Order {
        arrs: Vec<Arrangement>,
        gap: f64,
        scale: f64,
    },
    Argmin {
        xs: Vec<f64>,
        arrs: Vec<Arrangement>,
        window: [f64; 2],
        gap: f64,
        scale: f64,
    },
}

fn prepare(targets: &Targets) -> Result<Vec<Prepared>, CalibrationError> {
    if targets.target.is_empty() {
        return Err(CalibrationError::Invalid(
            "targets file has no [[target]]".into(),
        ));
    }
    let finite = |name: &str, field: &str, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err(CalibrationError::Invalid(format!(
                "target `{name}`: {field} must be a finite number, got {v}"
            )))
        }
    };
    let positive = |name: &str, field: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(CalibrationError::Invalid(format!(
                "target `{name}`: {field} must be > 0, got {v}"
            )))
        }
    };
    targets
        .target
        .iter()
        .map(|t| match t {
            Target::Value {
                name,
                quantity,
                pattern,
                x_cm,
                y_cm,
                z_cm,
                value,
                scale,
            } => {
                positive(name, "scale", *scale)?;
                if !value.is_finite() {
                    return Err(CalibrationError::Invalid(format!(
                        "target `{name}`: value must be finite"
                    )));
                }
                let draft = match quantity.as_str() {
                    "draft_n" => true,
                    "looseness_pct" => false,
                    q => {
                        return Err(CalibrationError::Invalid(format!(
                            "target `{name}`: quantity `{q}` is not draft_n or looseness_pct"
                        )))
                    }
                };
                Ok(Prepared::Value {
                    draft,
                    arr: arrangement(pattern, *x_cm, *y_cm, *z_cm, name)?,
                    value: *value,
                    scale: *scale,
                })
            }
            Target::DraftOrder {
                name,
                patterns,
                x_cm,
                y_cm,
                z_cm,
                min_relative_gap,
                scale,
            } => {
                positive(name, "scale", *scale)?;
                finite(name, "min_relative_gap", *min_relative_gap)?;
                if patterns.len() < 2 {
                    return Err(CalibrationError::Invalid(format!(
                        "target `{name}`: patterns needs at least two entries"
                    )));
                }
                let arrs = patterns
                    .iter()
                    .map(|p| arrangement(p, *x_cm, *y_cm, *z_cm, name))
                    .collect::<Result<_, _>>()?;
                Ok(Prepared::Order {
                    arrs,
                    gap: *min_relative_gap,
                    scale: *scale,
                })
            }
            Target::DraftArgminX {
                name,
                pattern,
                from_cm,
                to_cm,
                step_cm,
                y_cm,
                z_cm,
                window_cm,
                min_relative_gap,
                scale,
            } => {
                positive(name, "scale", *scale)?;
                positive(name, "step_cm", *step_cm)?;
                for (field, v) in [
                    ("from_cm", *from_cm),
                    ("to_cm", *to_cm),
                    ("window_cm[0]", window_cm[0]),
                    ("window_cm[1]", window_cm[1]),
                    ("min_relative_gap", *min_relative_gap),
                ] {
                    finite(name, field, v)?;
                }
                if to_cm <= from_cm || window_cm[1] < window_cm[0] {
                    return Err(CalibrationError::Invalid(format!(
                        "target `{name}`: empty sweep or window"
                    )));
                }
                // finite here (bounds finite, step > 0) or +inf on overflow, never NaN
                let steps = (to_cm - from_cm) / step_cm + 1e-9;
                if steps >= MAX_SWEEP_POINTS as f64 {
                    return Err(CalibrationError::Invalid(format!(
                        "target `{name}`: the sweep from {from_cm} to {to_cm} cm in steps of {step_cm} cm has more than {MAX_SWEEP_POINTS} points"
                    )));
                }
                let n = steps.floor() as usize + 1;
                let xs: Vec<f64> = (0..n).map(|i| from_cm + i as f64 * step_cm).collect();
                if !xs.iter().any(|x| *x >= window_cm[0] && *x <= window_cm[1]) {
                    return Err(CalibrationError::Invalid(format!(
                        "target `{name}`: no sweep point inside window_cm"
                    )));
                }
                let arrs = xs
                    .iter()
                    .map(|x| arrangement(pattern, *x, *y_cm, *z_cm, name))
                    .collect::<Result<_, _>>()?;
                Ok(Prepared::Argmin {
                    xs,
                    arrs,
                    window: *window_cm,
                    gap: *min_relative_gap,
                    scale: *scale,
                })
            }
        })
        .collect()
}

/// Parameters from a point of the search box (fitted names of [`BOX`], margin → [σ]).
fn params_at(base: &Parameters, v: &[f64]) -> Parameters {
    let mut p = base.clone();
    p.wedge_angle_deg = v[0];
    p.broken_line_wedge_length_m = v[1];
    p.auxiliary_wedge_length_m = v[2];
    p.cohesion_pa = v[3];
    p.allowable_stress_pa = v[3] + v[4];
    p.loosened_density_kg_per_m3 = v[5];
    p
}

struct Evaluator<'a> {
    prepared: &'a [Prepared],
    targets: &'a Targets,
    options: Options,
}

/// Per-target (residual in objective units, achieved, met).
type Scored = Vec<(f64, serde_json::Value, f64, bool)>;

impl Evaluator<'_> {
    fn draft(&self, a: &Arrangement, p: &Parameters) -> Result<f64, ModelError> {
        paper::predict_draft(a, p, &self.options).map(|(d, _)| d)
    }

    /// Score every target; `with_looseness` false skips looseness targets (score 0).
    fn score(&self, p: &Parameters, with_looseness: bool) -> Result<Scored, ModelError> {
        let mut out = Vec::with_capacity(self.prepared.len());
        for t in self.prepared {
            out.push(match t {
                Prepared::Value {
                    draft: true,
                    arr,
                    value,
                    scale,
                } => {
                    let d = self.draft(arr, p)?;
                    (
                        (d - value) / scale,
                        serde_json::json!(d),
                        d - value,
                        (d - value).abs() <= *scale,
                    )
                }
                Prepared::Value {
                    draft: false,
                    arr,
                    value,
                    scale,
                } => {
                    if with_looseness {
                        let l = paper::predict(arr, p, &self.options)?.looseness_pct;
                        (
                            (l - value) / scale,
                            serde_json::json!(l),
                            l - value,
                            (l - value).abs() <= *scale,
                        )
                    } else {
                        (0.0, serde_json::Value::Null, 0.0, false)
                    }
                }
                Prepared::Order { arrs, gap, scale } => {
                    let d: Vec<f64> = arrs
                        .iter()
                        .map(|a| self.draft(a, p))
                        .collect::<Result<_, _>>()?;
                    let reference = d.iter().map(|x| x.abs()).fold(0.0, f64::max).max(1.0);
                    let violation: f64 = d
                        .windows(2)
                        .map(|w| ((w[1] - w[0]) / reference + gap).max(0.0))
                        .sum();
                    let strict: f64 = d
                        .windows(2)
                        .map(|w| ((w[1] - w[0]) / reference).max(0.0))
                        .sum();
                    let met = d.windows(2).all(|w| w[0] > w[1]);
                    (violation / scale, serde_json::json!(d), strict, met)
                }
                Prepared::Argmin {
                    xs,
                    arrs,
                    window,
                    gap,
                    scale,
                } => {
                    let d: Vec<f64> = arrs
                        .iter()
                        .map(|a| self.draft(a, p))
                        .collect::<Result<_, _>>()?;
                    let inside = |x: f64| x >= window[0] && x <= window[1];
                    let min_in = xs
                        .iter()
                        .zip(&d)
                        .filter(|(x, _)| inside(**x))
                        .map(|(_, v)| *v)
                        .fold(f64::INFINITY, f64::min);
                    let min_out = xs
                        .iter()
                        .zip(&d)
                        .filter(|(x, _)| !inside(**x))
                        .map(|(_, v)| *v)
                        .fold(f64::INFINITY, f64::min);
                    let reference = d.iter().map(|x| x.abs()).fold(0.0, f64::max).max(1.0);
                    // Every sweep point outside the window that is not higher than the best inside
                    // by the gap counts, so a plateau reaching outside the window is penalised
                    // by how far it reaches (a tie is not a minimum inside the window).
                    let violation: f64 = xs
                        .iter()
                        .zip(&d)
                        .filter(|(x, _)| !inside(**x))
                        .map(|(_, v)| ((min_in - v) / reference + gap).max(0.0))
                        .sum();
                    let strict: f64 = xs
                        .iter()
                        .zip(&d)
                        .filter(|(x, _)| !inside(**x))
                        .map(|(_, v)| ((min_in - v) / reference).max(0.0))
                        .sum();
                    let met = min_in < min_out;
                    let argmin = xs
                        .iter()
                        .zip(&d)
                        .min_by(|a, b| a.1.total_cmp(b.1).then(a.0.total_cmp(b.0)))
                        .map(|(x, _)| *x)
                        .unwrap_or(f64::NAN);
                    (
                        violation / scale,
                        serde_json::json!({"argmin_x_cm": argmin, "draft_n": d}),
                        strict,
                        met,
                    )
                }
            });
        }
        Ok(out)
    }

    fn objective(&self, p: &Parameters, with_looseness: bool) -> f64 {
        match self.score(p, with_looseness) {
            Ok(s) => s.iter().map(|(r, ..)| r * r).sum(),
            Err(_) => f64::INFINITY,
        }
    }

    fn outcomes(&self, p: &Parameters) -> Result<Vec<TargetOutcome>, ModelError> {
        let scored = self.score(p, true)?;
        Ok(self
            .targets
            .target
            .iter()
            .zip(scored)
            .map(|(t, (_, achieved, residual, met))| {
                let (name, target) = match t {
                    Target::Value {
                        name,
                        value,
                        quantity,
                        ..
                    } => (
                        name,
                        serde_json::json!({ "quantity": quantity, "value": value }),
                    ),
                    Target::DraftOrder { name, patterns, .. } => (
                        name,
                        serde_json::json!(format!("draft {}", patterns.join(" > "))),
                    ),
                    Target::DraftArgminX {
                        name, window_cm, ..
                    } => (
                        name,
                        serde_json::json!(format!(
                            "argmin_x draft in [{}, {}] cm",
                            window_cm[0], window_cm[1]
                        )),
                    ),
                };
                TargetOutcome {
                    name: name.clone(),
                    target,
                    achieved,
                    residual,
                    met,
                }
            })
            .collect())
    }
}

fn axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![0.5 * (lo + hi)];
    }
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Run the calibration. `base` supplies the fixed parameters; `options` the reading.
pub fn calibrate(
    targets: &Targets,
    base: &Parameters,
    options: &Options,
    settings: &CalibrationSettings,
) -> Result<Calibration, CalibrationError> {
    base.validate()?;
    let prepared = prepare(targets)?;
    let ev = Evaluator {
        prepared: &prepared,
        targets,
        options: options.clone(),
    };
    let lo: Vec<f64> = BOX.iter().map(|b| b.1).collect();
    let hi: Vec<f64> = BOX.iter().map(|b| b.2).collect();
    let centre: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (a + b)).collect();

    // Stage 1: grid over the four draft parameters, draft targets only.
    let axes: Vec<Vec<f64>> = (0..4)
        .map(|i| axis(lo[i], hi[i], settings.scan_points))
        .collect();
    let mut grid = Vec::new();
    for &a in &axes[0] {
        for &b in &axes[1] {
            for &c in &axes[2] {
                for &d in &axes[3] {
                    grid.push(vec![a, b, c, d, centre[4], centre[5]]);
                }
            }
        }
    }
    let mut scored: Vec<(f64, usize)> = grid
        .par_iter()
        .enumerate()
        .map(|(i, v)| (ev.objective(&params_at(base, v), false), i))
        .collect();
    let mut evaluations = grid.len() as u64;
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));

    // Stage 2: ([σ] − c, ρ_s) grid at the best draft points, all targets.
    let la = axis(lo[4], hi[4], settings.looseness_scan_points);
    let lb = axis(lo[5], hi[5], settings.looseness_scan_points);
    let mut second = Vec::new();
    for &(_, i) in scored.iter().take(settings.keep_draft_points.max(1)) {
        for &m in &la {
            for &r in &lb {
                let mut v = grid[i].clone();
                v[4] = m;
                v[5] = r;
                second.push(v);
            }
        }
    }
    let mut scored2: Vec<(f64, usize)> = second
        .par_iter()
        .enumerate()
        .map(|(i, v)| (ev.objective(&params_at(base, v), true), i))
        .collect();
    evaluations += second.len() as u64;
    scored2.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));

    // Stage 3: Nelder–Mead in the box, in coordinates scaled to [0, 1] per axis.
    let to_unit = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .enumerate()
            .map(|(i, x)| (x - lo[i]) / (hi[i] - lo[i]))
            .collect()
    };
    let from_unit = |u: &[f64]| -> Vec<f64> {
        u.iter()
            .enumerate()
            .map(|(i, x)| lo[i] + x * (hi[i] - lo[i]))
            .collect()
    };
    let nm = Settings {
        initial_step: 0.08,
        x_tolerance: 1e-4,
        f_tolerance: 1e-10,
        max_evaluations: settings.max_evaluations,
    };
    let starts: Vec<Vec<f64>> = scored2
        .iter()
        .take(settings.starts.max(1))
        .map(|&(_, i)| second[i].clone())
        .collect();
    let runs: Vec<nelder_mead::Minimum> = starts
        .par_iter()
        .map(|s| {
            nelder_mead::minimize(
                |u| ev.objective(&params_at(base, &from_unit(u)), true),
                &to_unit(s),
                &[0.0; 6],
                &[1.0; 6],
                nm,
            )
        })
        .collect();
    evaluations += runs.iter().map(|m| m.evaluations as u64).sum::<u64>();
    let best = runs
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.f.total_cmp(&b.1.f).then(a.0.cmp(&b.0)))
        .map(|(_, m)| m.clone())
        .expect("at least one start");
    // Keep the scan's best if refinement did not improve on it.
    let (objective, x) = if best.f <= scored2[0].0 {
        (best.f, from_unit(&best.x))
    } else {
        (scored2[0].0, second[scored2[0].1].clone())
    };
    let parameters = params_at(base, &x);
    parameters.validate()?;
    let outcomes = ev.outcomes(&parameters)?;
    Ok(Calibration {
        parameters,
        objective,
        outcomes,
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::paper::{ParameterFile, DEFAULT_PARAMS_TOML};

    fn root() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    /// Re-run the calibration with the settings recorded in the shipped parameter file and
    /// check that it reproduces the shipped parameters (the file itself, not a copy).
    #[test]
    fn calibration_reproduces_the_shipped_parameter_file() {
        let text = std::fs::read_to_string(root().join("data/paper-params.toml")).unwrap();
        assert_eq!(
            text, DEFAULT_PARAMS_TOML,
            "embedded default differs from data/paper-params.toml"
        );
        let shipped = ParameterFile::parse(&text, "data/paper-params.toml").unwrap();
        let rec = shipped
            .calibration
            .clone()
            .expect("shipped file records its calibration");
        let targets = Targets::read(&root().join(rec.targets_file.as_deref().unwrap())).unwrap();
        let mut options = shipped.options();
        options.grid_m = rec.grid_cm.unwrap() / 100.0;
        let settings = CalibrationSettings {
            scan_points: rec.scan_points_per_axis.unwrap() as usize,
            looseness_scan_points: rec.looseness_scan_points.unwrap() as usize,
            keep_draft_points: rec.keep_draft_points.unwrap() as usize,
            starts: rec.starts.unwrap() as usize,
            max_evaluations: rec.max_evaluations.unwrap() as usize,
        };
        let cal = calibrate(&targets, &shipped.parameters, &options, &settings).unwrap();
        for name in model::paper::FITTED {
            let (a, b) = (
                cal.parameters.get(name).unwrap(),
                shipped.parameters.get(name).unwrap(),
            );
            assert!(
                ((a - b) / b).abs() < 1e-9,
                "{name}: re-run {a} vs shipped {b}"
            );
        }
        assert_eq!(cal.evaluations, rec.evaluations.unwrap());
        // The shipped fit meets its four targets.
        for t in &cal.outcomes {
            assert!(t.met, "{} not met: {:?}", t.name, t.achieved);
        }
    }

    #[test]
    fn bad_targets_are_rejected() {
        let bad = Targets {
            target: vec![Target::Value {
                name: "t".into(),
                quantity: "speed".into(),
                pattern: "W".into(),
                x_cm: 40.0,
                y_cm: 40.0,
                z_cm: 30.0,
                value: 1.0,
                scale: 1.0,
            }],
        };
        let e = calibrate(
            &bad,
            &Parameters::calibrated_default(),
            &Options::default(),
            &CalibrationSettings::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("quantity `speed`"), "{e}");
        assert!(Targets { target: vec![] }.target.is_empty());
    }
}
