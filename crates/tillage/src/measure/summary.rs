//! The run's `summary.json`: the measured draft, looseness, furrow width and
//! disturbed region under the same names and units as `soilbin predict
//! --json` where they mean the same thing (`draft_n`, `looseness_pct`,
//! `furrow_width_cm`, `disturbance_area_cm2`, `disturbance_boundary`,
//! `tines[].name/kind/draft_n`), plus the steady window and the run's facts
//! (particles, dt, steps, wall time, throughput, seed, version), which the
//! caller fills.
//!
//! cm, as in the predict JSON, and the boundary in the model's frame: y from
//! the right broken-line tine, z above the broken-line tips (the original
//! surface at z = H).

use std::path::Path;

use implement::TineKind;
use serde::{Deserialize, Serialize};

use super::disturbance::DisturbedRegion;
use super::force::SteadyForces;
use super::looseness::Sections;
use super::{invalid, MeasureError};

const CM: f64 = 100.0;
const CM2: f64 = 1e4;

/// One tine's steady forces, N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TineSummary {
    pub name: String,
    pub kind: TineKind,
    pub draft_n: f64,
    pub draft_sd_n: f64,
    pub lateral_n: f64,
    pub vertical_n: f64,
}

/// The window the steady statistics were taken over.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyWindow {
    pub start_s: f64,
    pub end_s: f64,
    pub samples: usize,
    /// (second-half mean − first-half mean) / mean of the total draft.
    pub drift_fraction: f64,
}

/// The run's facts, filled by whoever ran it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    pub soilbin_version: String,
    pub seed: u64,
    pub scenario: String,
    pub pattern: Option<String>,
    pub x_cm: Option<f64>,
    pub y_cm: Option<f64>,
    pub z_cm: Option<f64>,
    pub particles: usize,
    pub dt_s: f64,
    pub steps: u64,
    pub wall_s: f64,
}

/// Where the model's origin (the forward tip of the right broken-line tine at
/// working depth) lies in the bed frame the measurements were taken in, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelFrame {
    pub origin_y_m: f64,
    pub origin_z_m: f64,
}

/// `summary.json`. `None` serialises as `null` (no number to report, e.g.
/// looseness where no surface was disturbed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub soilbin_version: String,
    pub seed: u64,
    pub scenario: String,
    pub pattern: Option<String>,
    pub x_cm: Option<f64>,
    pub y_cm: Option<f64>,
    pub z_cm: Option<f64>,
    /// Mean total draft in the steady window, N.
    pub draft_n: f64,
    pub draft_sd_n: f64,
    pub lateral_n: f64,
    pub vertical_n: f64,
    /// Mean over the cross-section stations, %.
    pub looseness_pct: Option<f64>,
    pub looseness_sd_pct: Option<f64>,
    /// The bulk-density cross-check, %.
    pub looseness_bulk_pct: Option<f64>,
    pub furrow_width_cm: f64,
    pub heave_area_cm2: f64,
    pub max_heave_height_cm: f64,
    pub section_stations_x_cm: Vec<f64>,
    pub disturbance_area_cm2: f64,
    /// Lower envelope of the disturbed region closed along the surface, [y_cm, z_cm].
    pub disturbance_boundary: Vec<[f64; 2]>,
    pub disturbed_surface_width_cm: f64,
    pub tines: Vec<TineSummary>,
    pub steady_window: SteadyWindow,
    pub particles: usize,
    pub disturbed_particles: usize,
    pub dt_s: f64,
    pub steps: u64,
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl Summary {
    /// Assemble from the measurements. `tine_kinds` gives the kind of each
    /// force part by name; every part must be named there.
    pub fn new(
        run: RunInfo,
        forces: &SteadyForces,
        tine_kinds: &[(String, TineKind)],
        sections: &Sections,
        looseness_bulk_pct: Option<f64>,
        region: &DisturbedRegion,
        frame: ModelFrame,
    ) -> Result<Summary, MeasureError> {
        let tines = forces
            .parts
            .iter()
            .map(|p| {
                let kind = tine_kinds
                    .iter()
                    .find(|(n, _)| *n == p.name)
                    .map(|(_, k)| *k)
                    .ok_or_else(|| invalid(format!("no tine kind for part `{}`", p.name)))?;
                Ok(TineSummary {
                    name: p.name.clone(),
                    kind,
                    draft_n: p.draft.mean,
                    draft_sd_n: p.draft.sd,
                    lateral_n: p.lateral.mean,
                    vertical_n: p.vertical.mean,
                })
            })
            .collect::<Result<Vec<_>, MeasureError>>()?;
        let throughput = if run.wall_s > 0.0 {
            run.particles as f64 * run.steps as f64 / run.wall_s
        } else {
            f64::NAN
        };
        let loose = &sections.looseness_pct;
        Ok(Summary {
            draft_n: forces.total.draft.mean,
            draft_sd_n: forces.total.draft.sd,
            lateral_n: forces.total.lateral.mean,
            vertical_n: forces.total.vertical.mean,
            looseness_pct: finite(loose.mean),
            looseness_sd_pct: finite(loose.sd),
            looseness_bulk_pct: looseness_bulk_pct.and_then(finite),
            furrow_width_cm: sections.furrow_width_m.mean * CM,
            heave_area_cm2: sections.heave_area_m2.mean * CM2,
            max_heave_height_cm: sections
                .stations
                .iter()
                .map(|s| s.max_heave_m)
                .fold(0.0, f64::max)
                * CM,
            section_stations_x_cm: sections.stations.iter().map(|s| s.x_m * CM).collect(),
            disturbance_area_cm2: region.area_m2 * CM2,
            disturbance_boundary: region
                .boundary_m
                .iter()
                .map(|p| {
                    [
                        (p[0] - frame.origin_y_m) * CM,
                        (p[1] - frame.origin_z_m) * CM,
                    ]
                })
                .collect(),
            disturbed_surface_width_cm: region.surface_width_m * CM,
            tines,
            steady_window: SteadyWindow {
                start_s: forces.start_s,
                end_s: forces.end_s,
                samples: forces.samples,
                drift_fraction: forces.drift_fraction,
            },
            disturbed_particles: region.disturbed_particles,
            particle_steps_per_s: throughput,
            soilbin_version: run.soilbin_version,
            seed: run.seed,
            scenario: run.scenario,
            pattern: run.pattern,
            x_cm: run.x_cm,
            y_cm: run.y_cm,
            z_cm: run.z_cm,
            particles: run.particles,
            dt_s: run.dt_s,
            steps: run.steps,
            wall_s: run.wall_s,
        })
    }

    /// Pretty JSON, as `predict --json` prints it.
    pub fn to_json(&self) -> Result<String, MeasureError> {
        serde_json::to_string_pretty(self).map_err(|e| invalid(format!("summary JSON: {e}")))
    }

    /// Write `summary.json` (or any path).
    pub fn write_json(&self, path: &Path) -> Result<(), MeasureError> {
        std::fs::write(path, self.to_json()? + "\n").map_err(|e| MeasureError::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::disturbance::{disturbed_region, DisturbanceGrid};
    use crate::measure::force::{ForceSample, ForceSeries, SteadyRule};
    use crate::measure::looseness::SectionMeasure;
    use glam::DVec3;

    fn summary() -> Summary {
        let mut fs = ForceSeries::new(vec!["B1".into(), "A1".into()]).unwrap();
        for k in 0..200 {
            let s = |d| ForceSample {
                draft_n: d,
                lateral_n: 0.0,
                vertical_n: -5.0,
            };
            fs.push(k as f64 * 0.01, &[s(1500.0), s(500.0)]).unwrap();
        }
        let forces = fs
            .steady(&SteadyRule {
                // Off the 10 ms sample grid, so the window's ends fall between samples.
                penetration_end_s: 0.205,
                lag_s: 0.1,
                end_margin_s: 0.105,
                min_duration_s: 0.5,
                min_samples: 10,
                max_drift_fraction: Some(0.1),
            })
            .unwrap();
        let sections = Sections::new(vec![SectionMeasure {
            x_m: 1.5,
            heave_area_m2: 0.012,
            sink_area_m2: 0.0,
            max_heave_m: 0.08,
            furrow_width_m: 0.4,
            looseness_pct: 5.0,
        }])
        .unwrap();
        let before = [DVec3::new(1.0, 0.35, 0.55), DVec3::new(1.0, 0.75, 0.75)];
        let region = disturbed_region(
            &before,
            &[true, false],
            &DisturbanceGrid {
                x_min_m: 0.5,
                x_max_m: 2.0,
                cell_m: 0.1,
                min_fraction: 0.5,
                surface_z_m: 0.8,
            },
        )
        .unwrap();
        Summary::new(
            RunInfo {
                soilbin_version: "0.1.0".into(),
                seed: 7,
                scenario: "synthetic".into(),
                pattern: Some("W".into()),
                x_cm: Some(43.0),
                y_cm: Some(40.0),
                z_cm: Some(28.0),
                particles: 1000,
                dt_s: 1e-5,
                steps: 20_000,
                wall_s: 4.0,
            },
            &forces,
            &[
                ("A1".into(), TineKind::WingedAuxiliary),
                ("B1".into(), TineKind::BrokenLine),
            ],
            &sections,
            Some(5.5),
            &region,
            ModelFrame {
                origin_y_m: 0.2,
                origin_z_m: 0.2,
            },
        )
        .unwrap()
    }

    #[test]
    fn json_has_the_predict_names_in_predict_units() {
        let v: serde_json::Value = serde_json::from_str(&summary().to_json().unwrap()).unwrap();
        for key in [
            "soilbin_version",
            "seed",
            "scenario",
            "pattern",
            "x_cm",
            "y_cm",
            "z_cm",
            "draft_n",
            "looseness_pct",
            "furrow_width_cm",
            "disturbance_area_cm2",
            "disturbance_boundary",
            "tines",
            "steady_window",
            "particles",
            "dt_s",
            "steps",
            "wall_s",
            "particle_steps_per_s",
        ] {
            assert!(v.get(key).is_some(), "summary.json lacks `{key}`: {v}");
        }
        assert_eq!(v["draft_n"], 2000.0);
        assert_eq!(v["furrow_width_cm"], 40.0);
        assert_eq!(v["looseness_pct"], 5.0);
        assert_eq!(v["particle_steps_per_s"], 5.0e6);
        let t = &v["tines"][1];
        assert_eq!(t["name"], "A1");
        assert_eq!(t["kind"], "winged_auxiliary");
        assert_eq!(t["draft_n"], 500.0);
        assert_eq!(v["tines"][0]["kind"], "broken_line");
        // One disturbed cell of 10 cm: 100 cm²; boundary in the model frame, cm.
        assert!((v["disturbance_area_cm2"].as_f64().unwrap() - 100.0).abs() < 1e-9);
        let b = v["disturbance_boundary"].as_array().unwrap();
        assert_eq!(b.len(), 3);
        let p = |i: usize| [b[i][0].as_f64().unwrap(), b[i][1].as_f64().unwrap()];
        assert!(
            (p(0)[0] - 15.0).abs() < 1e-9 && (p(0)[1] - 60.0).abs() < 1e-9,
            "{:?}",
            p(0)
        );
        assert!((p(1)[1] - 30.0).abs() < 1e-9, "{:?}", p(1));
        assert_eq!(v["steady_window"]["samples"], 158);
    }

    #[test]
    fn json_round_trips() {
        let s = summary();
        assert_eq!(s.tines.len(), 2);
        // What serialises reads back under the same names (compared as parsed JSON: the
        // parser may round the last digit differently from the struct's own f64s).
        let text = s.to_json().unwrap();
        let back: Summary = serde_json::from_str(&text).unwrap();
        let as_read: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(serde_json::to_value(&back).unwrap(), as_read);
        assert_eq!(back.tines, s.tines);
    }
}
