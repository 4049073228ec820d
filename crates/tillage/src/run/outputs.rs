//! What a finished run leaves in its folder, and the measurements behind it:
//! `forces.csv` and `forces.{png,svg}` (Fig. 11), the cross-section at the
//! first station with the disturbed region (`section.{png,svg}`, Fig. 13),
//! velocity slices mid-advance (`velocity_{side,cross}.{vti,png,svg}`,
//! Fig. 15), `summary.json` (`measure::summary`, the names of
//! `soilbin predict --json`), `run.json` (the run's own facts) and the
//! ParaView series `particles.pvd` (particles with material = layer index,
//! clump id and velocity; the implement's mesh per frame). The seed and the
//! version are in every file that has room for a note.

use std::io::Write;
use std::path::{Path, PathBuf};

use dem::Simulation;
use glam::DVec3;
use implement::TineKind;
use serde::Serialize;

use super::{err, in_bin, Prepared, RunError, RunOptions};
use crate::kinematics::Schedule;
use crate::measure::*;
use crate::scenario::Scenario;

/// The soilbin version recorded in the outputs.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// A particle slower than this counts as at rest for the after surface, m/s.
const AT_REST_SPEED_M_PER_S: f64 = 0.1;

/// Particle state by id (sorted), for before/after comparisons.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub id: Vec<u32>,
    pub position_m: Vec<DVec3>,
    pub velocity_m_per_s: Vec<DVec3>,
    pub radius_m: Vec<f64>,
}

impl Snapshot {
    pub fn of(sim: &Simulation) -> Snapshot {
        let p = &sim.particles;
        let mut order: Vec<usize> = (0..p.len()).collect();
        order.sort_by_key(|&k| p.id[k]);
        Snapshot {
            id: order.iter().map(|&k| p.id[k]).collect(),
            position_m: order.iter().map(|&k| p.position_m[k]).collect(),
            velocity_m_per_s: order.iter().map(|&k| p.velocity_m_per_s[k]).collect(),
            radius_m: order.iter().map(|&k| p.radius_m[k]).collect(),
        }
    }
}

/// Wall time and steps of this call (a resumed run counts its own).
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    pub run_wall_s: f64,
    pub steps_this_call: u64,
}

/// The run's facts beyond the summary (`run.json`).
#[derive(Debug, Clone, Serialize)]
pub struct RunFacts {
    pub soilbin_version: String,
    pub seed: u64,
    pub scenario: String,
    pub start_reading: crate::kinematics::StartReading,
    pub penetration_s: f64,
    pub advance_s: f64,
    pub bed_file: String,
    pub bed_reused: bool,
    pub bed_wall_s: f64,
    /// Bodies (and their spheres) of the bed overlapping the start pose, removed.
    pub removed_bodies: usize,
    pub removed_spheres: usize,
    pub spheres_at_start: usize,
    pub spheres_at_end: usize,
    /// Spheres outside the bin's box at the end (counted, not removed).
    pub spheres_left_bin: usize,
    pub stations_x_m: Vec<f64>,
    pub steps_this_call: u64,
    pub run_wall_s: f64,
    pub warnings: Vec<String>,
}

/// A finished run.
#[derive(Debug)]
pub struct RunReport {
    pub summary: Summary,
    pub facts: RunFacts,
    pub series: ForceSeries,
    pub steady: SteadyForces,
    pub sim: Simulation,
    /// Whether the set of particle ids at the end is the set at the start.
    pub same_particles: bool,
    pub files: Vec<PathBuf>,
}

/// The ParaView frames: dem's .vtu files, and a `particles.pvd` listing every
/// frame in the folder (so a resumed run's series holds the earlier frames).
pub struct Frames {
    dir: PathBuf,
    series: dem::output::VtkSeries,
    seed: u64,
}

impl Frames {
    pub fn new(dir: &Path, seed: u64) -> Result<Frames, RunError> {
        Ok(Frames {
            dir: dir.to_path_buf(),
            series: dem::output::VtkSeries::new(dir, "particles").map_err(err)?,
            seed,
        })
    }

    pub fn write(&mut self, sim: &Simulation) -> Result<(), RunError> {
        self.series.write_frame(sim).map_err(err)?;
        let mut names: Vec<(u64, usize, String)> = std::fs::read_dir(&self.dir)
            .map_err(err)?
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                let stem = name.strip_prefix("particles_")?.strip_suffix(".vtu")?;
                match stem.strip_prefix("tool0_") {
                    Some(step) => Some((step.parse().ok()?, 1, name.clone())),
                    None => Some((stem.parse().ok()?, 0, name.clone())),
                }
            })
            .collect();
        names.sort();
        let mut pvd = format!(
            "<?xml version=\"1.0\"?>\n<!-- soilbin {VERSION}, seed {}: particles (material = layer index: Az 0, E 1, Cy 2) are part 0, the implement part 1 -->\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
            self.seed
        );
        for (step, part, f) in names {
            pvd.push_str(&format!(
                "<DataSet timestep=\"{:e}\" group=\"\" part=\"{part}\" file=\"{f}\"/>\n",
                step as f64 * sim.dt_s
            ));
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        let path = self.dir.join("particles.pvd");
        std::fs::write(&path, pvd).map_err(|e| err(format!("{}: {e}", path.display())))
    }
}

/// The step of the velocity slices: half-way through the advance.
pub fn velocity_snapshot_step(schedule: &Schedule, dt_s: f64) -> u64 {
    ((schedule.penetration_s + 0.5 * schedule.advance_s) / dt_s).round() as u64
}

fn cell_m(scenario: &Scenario) -> f64 {
    let spec = scenario.bed_spec();
    2.0 * spec.materials.largest_radius_m(&spec.scaling)
}

fn note(scenario: &Scenario) -> String {
    format!("soilbin {VERSION}, seed {}", scenario.seed)
}

/// Insert an XML comment with the version and seed after the declaration.
fn write_vti(slice: &VelocitySlice, path: &Path, scenario: &Scenario) -> Result<(), RunError> {
    let mut buf = Vec::new();
    slice.write_vti(&mut buf).map_err(err)?;
    let text = String::from_utf8(buf).map_err(err)?;
    let comment = format!("<!-- {} -->\n", note(scenario));
    let text = match text.find("?>\n") {
        Some(i) => format!("{}{}{}", &text[..i + 3], comment, &text[i + 3..]),
        None => comment + &text,
    };
    std::fs::write(path, text).map_err(|e| err(format!("{}: {e}", path.display())))
}

/// The velocity field mid-advance: the x–z plane through the right
/// broken-line tine and the y–z plane through the broken-line tips.
pub fn write_velocity_slices(
    sim: &Simulation,
    prepared: &Prepared,
    scenario: &Scenario,
    out: &Path,
) -> Result<(), RunError> {
    let snap = Snapshot::of(sim);
    let bin = &prepared.bin;
    let cell = cell_m(scenario);
    let tool = &sim.tools[0];
    let tip = tool.reference_point_m();
    let top = bin.depth_m + 0.2;
    for (stem, plane, u_range) in [
        (
            "velocity_side",
            SlicePlane::Side { y_m: tip.y },
            (0.0, bin.length_m),
        ),
        (
            "velocity_cross",
            SlicePlane::Cross { x_m: tip.x },
            (0.0, bin.width_m),
        ),
    ] {
        let slice = velocity_slice(
            &snap.position_m,
            &snap.velocity_m_per_s,
            &SliceSpec {
                plane,
                half_thickness_m: cell,
                u_range_m: u_range,
                v_range_m: (0.0, top),
                cell_m: cell,
            },
        )
        .map_err(err)?;
        write_vti(&slice, &out.join(format!("{stem}.vti")), scenario)?;
        let what = match plane {
            SlicePlane::Side { y_m } => format!("side view at y = {:.0} cm", y_m * 100.0),
            SlicePlane::Cross { x_m } => format!("cross-section at x = {:.0} cm", x_m * 100.0),
        };
        plot_velocity(
            &slice,
            &format!(
                "Velocity at t = {:.2} s, {what} ({})",
                sim.time_s,
                note(scenario)
            ),
            out,
            stem,
        )
        .map_err(err)?;
    }
    Ok(())
}

/// How far ahead of the implement the end wall's influence reaches, in units
/// of the tines' wedge reach: on the default scenario the auxiliaries' draft
/// starts to climb when their tips are 0.42 m, 1.5 Z, from the wall.
pub const END_WALL_REACH_FACTOR: f64 = 1.5;

/// The steady window's rule for a schedule: open 0.3 s (or 30 % of the
/// advance, if shorter) after full depth, so the soil wedges ahead of the
/// tines have built up; close when the soil pushed ahead of the implement
/// starts to bank against the end wall, that is when
/// [`END_WALL_REACH_FACTOR`] × `wedge_reach_m` (the failure wedges' reach
/// ahead of the foremost tip, [`ImplementMesh::wedge_reach_ahead_m`]) meets
/// the end wall; never later than 0.1 s (10 % of the advance) before the end.
/// `end_gap_m` is the distance from the foremost tip to the end wall at the
/// end of the run.
///
/// [`ImplementMesh::wedge_reach_ahead_m`]: crate::implement_tool::ImplementMesh::wedge_reach_ahead_m
pub fn steady_rule(
    schedule: &Schedule,
    interval_s: f64,
    wedge_reach_m: f64,
    end_gap_m: f64,
    forward_speed_m_per_s: f64,
) -> SteadyRule {
    let lag = (0.3f64).min(0.3 * schedule.advance_s);
    let wall_s =
        (END_WALL_REACH_FACTOR * wedge_reach_m - end_gap_m).max(0.0) / forward_speed_m_per_s;
    let margin = wall_s.max((0.1f64).min(0.1 * schedule.advance_s));
    let duration = (schedule.advance_s - lag - margin).max(0.0);
    SteadyRule {
        penetration_end_s: schedule.penetration_s,
        lag_s: lag,
        end_margin_s: margin,
        min_duration_s: (0.5 * duration).max(interval_s),
        min_samples: 5,
        max_drift_fraction: None,
    }
}

/// Measure the finished run and write the folder.
pub fn finish(
    scenario: &Scenario,
    opts: &RunOptions,
    prepared: &Prepared,
    before: &Snapshot,
    sim: Simulation,
    series: ForceSeries,
    timing: Timing,
) -> Result<RunReport, RunError> {
    let out = &opts.out_dir;
    let mut files = Vec::new();
    let mut warnings = Vec::new();
    let after = Snapshot::of(&sim);
    let same_particles = after.id == before.id;
    let bin = &prepared.bin;
    let surface_z = bin.depth_m;
    let cell = cell_m(scenario);
    let deepest = prepared.implement.deepest_depth_m();

    // forces
    let steady = series
        .steady(&steady_rule(
            &prepared.schedule,
            scenario.outputs.interval_s,
            prepared.implement.wedge_reach_ahead_m(),
            scenario.schedule.end_clearance_mm / 1000.0,
            scenario.schedule.forward_speed_m_per_s,
        ))
        .map_err(err)?;
    let csv = out.join("forces.csv");
    {
        let mut f = std::io::BufWriter::new(
            std::fs::File::create(&csv).map_err(|e| err(format!("{}: {e}", csv.display())))?,
        );
        writeln!(f, "# {}", note(scenario)).map_err(err)?;
        series.write_csv_to(&mut f).map_err(err)?;
        f.flush().map_err(err)?;
    }
    files.push(csv);
    files.extend(
        plot_forces(
            &series,
            Some(&steady),
            &format!("Draft per tine ({})", note(scenario)),
            out,
            "forces",
        )
        .map_err(err)?,
    );

    // the stretch crossed at full depth and left by the implement by the end
    let (lo, _) = prepared.implement.mesh.bounds();
    let x0 = prepared.schedule.reference_working_m.x;
    let end_ref = prepared.schedule.reference_end_m.x;
    let rear_at_end = end_ref + (lo.x - prepared.implement.reference_point_local_m.x);
    let mut x1 = rear_at_end - cell;
    if x1 < x0 + 2.0 * cell {
        warnings.push(format!(
            "the implement still stands over the stretch crossed at full depth ({x0:.3}–{end_ref:.3} m) at the end; the sections are taken under it (lengthen the bin for a clear stretch)"
        ));
        x1 = end_ref;
    }
    let stations: Vec<f64> = (0..3)
        .map(|i| x0 + (i as f64 + 0.5) / 3.0 * (x1 - x0))
        .collect();
    let (rest_pos, rest_r) = at_rest(
        &after.position_m,
        &after.velocity_m_per_s,
        &after.radius_m,
        AT_REST_SPEED_M_PER_S,
    )
    .map_err(err)?;
    let mut measures = Vec::new();
    let mut first = None;
    for &x in &stations {
        let sec = Section {
            x_m: x,
            half_thickness_m: cell,
            y_min_m: 0.0,
            y_max_m: bin.width_m,
            bin_width_m: cell,
        };
        let b = surface_profile(&before.position_m, &before.radius_m, &sec).map_err(err)?;
        let a = surface_profile(&rest_pos, &rest_r, &sec).map_err(err)?;
        measures.push(SectionMeasure::from_profiles(x, &b, &a, 0.5 * cell, deepest).map_err(err)?);
        first.get_or_insert((x, b, a));
    }
    let sections = Sections::new(measures).map_err(err)?;

    // disturbed region, by id (the store order changes over a run)
    let (before_pos, after_pos, radii) = if same_particles {
        (
            before.position_m.clone(),
            after.position_m.clone(),
            before.radius_m.clone(),
        )
    } else {
        let mut b = Vec::new();
        let mut a = Vec::new();
        let mut r = Vec::new();
        for (k, id) in before.id.iter().enumerate() {
            if let Ok(j) = after.id.binary_search(id) {
                b.push(before.position_m[k]);
                a.push(after.position_m[j]);
                r.push(before.radius_m[k]);
            }
        }
        (b, a, r)
    };
    let moved =
        disturbed_mask(&before_pos, &after_pos, &radii, Threshold::Radii(1.0)).map_err(err)?;
    let region = disturbed_region(
        &before_pos,
        &moved,
        &DisturbanceGrid {
            x_min_m: x0,
            x_max_m: x1,
            cell_m: cell,
            min_fraction: 0.5,
            surface_z_m: surface_z,
        },
    )
    .map_err(err)?;
    if let Some((x, b, a)) = &first {
        files.extend(
            plot_section(
                b,
                a,
                Some(&region),
                &format!(
                    "Cross-section at x = {:.0} cm ({})",
                    x * 100.0,
                    note(scenario)
                ),
                out,
                "section",
            )
            .map_err(err)?,
        );
    }
    let bulk = match (region.boundary_m.first(), region.boundary_m.last()) {
        (Some(l), Some(r)) if r[0] > l[0] => {
            let bx = ControlBox {
                min_m: DVec3::new(x0, l[0], surface_z - deepest),
                max_m: DVec3::new(x1, r[0], surface_z),
            };
            let fb = solid_fraction(&before.position_m, &before.radius_m, &bx).map_err(err)?;
            let fa = solid_fraction(&after.position_m, &after.radius_m, &bx).map_err(err)?;
            looseness_from_bulk_pct(fb, fa).ok()
        }
        _ => None,
    };

    let arrangement = scenario.implement();
    let kinds: Vec<(String, TineKind)> = arrangement
        .tines
        .iter()
        .map(|t| (t.name.clone(), t.kind))
        .collect();
    let a = &scenario.arrangement;
    let origin = prepared.schedule.reference_end_m;
    let summary = Summary::new(
        RunInfo {
            soilbin_version: VERSION.into(),
            seed: scenario.seed,
            scenario: opts.scenario_name.clone(),
            pattern: a.pattern.clone(),
            x_cm: a.x_cm,
            y_cm: a.y_cm,
            z_cm: a.z_cm,
            particles: sim.particles.len(),
            dt_s: sim.dt_s,
            steps: timing.steps_this_call,
            wall_s: timing.run_wall_s,
        },
        &steady,
        &kinds,
        &sections,
        bulk,
        &region,
        ModelFrame {
            origin_y_m: origin.y,
            origin_z_m: surface_z - deepest,
        },
    )
    .map_err(err)?;
    let sj = out.join("summary.json");
    summary.write_json(&sj).map_err(err)?;
    files.push(sj);

    let facts = RunFacts {
        soilbin_version: VERSION.into(),
        seed: scenario.seed,
        scenario: opts.scenario_name.clone(),
        start_reading: scenario.schedule.start,
        penetration_s: prepared.schedule.penetration_s,
        advance_s: prepared.schedule.advance_s,
        bed_file: prepared.bed_path.display().to_string(),
        bed_reused: prepared.bed_reused,
        bed_wall_s: prepared.bed_build_wall_s,
        removed_bodies: prepared.removed_bodies,
        removed_spheres: prepared.removed_spheres,
        spheres_at_start: before.id.len(),
        spheres_at_end: after.id.len(),
        spheres_left_bin: after
            .position_m
            .iter()
            .filter(|&&p| !in_bin(bin, p))
            .count(),
        stations_x_m: stations,
        steps_this_call: timing.steps_this_call,
        run_wall_s: timing.run_wall_s,
        warnings,
    };
    let rj = out.join("run.json");
    std::fs::write(
        &rj,
        serde_json::to_string_pretty(&facts).map_err(err)? + "\n",
    )
    .map_err(|e| err(format!("{}: {e}", rj.display())))?;
    files.push(rj);
    files.push(out.join("particles.pvd"));
    for stem in ["velocity_side", "velocity_cross"] {
        for ext in ["vti", "png", "svg"] {
            let p = out.join(format!("{stem}.{ext}"));
            if p.exists() {
                files.push(p);
            }
        }
    }
    Ok(RunReport {
        summary,
        facts,
        series,
        steady,
        sim,
        same_particles,
        files,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::implement_tool::{assemble, BinFrame};
    use crate::kinematics::{plan, Kinematics};
    use crate::tine_mesh::TineShapes;
    use implement::{Arrangement, Pattern};

    #[test]
    fn the_window_closes_when_the_wedges_meet_the_end_wall() {
        let arr = Arrangement::preset(Pattern::W, 0.43, 0.40, 0.28, 0.60).unwrap();
        let imp = assemble(&arr, &TineShapes::default(), &Default::default()).unwrap();
        let s = plan(&imp, &BinFrame::PAPER, &Kinematics::default()).unwrap();
        let v = 0.83;
        // the tool stops at the wall: 1.5 x 28 cm ahead is 0.506 s of travel
        let r = steady_rule(&s, 0.02, 0.28, 0.0, v);
        assert!((r.end_margin_s - 0.42 / v).abs() < 1e-12);
        assert_eq!(r.penetration_end_s, s.penetration_s);
        assert!((r.lag_s - 0.3f64.min(0.3 * s.advance_s)).abs() < 1e-12);
        // stopping 32 cm short leaves 10 cm to travel
        let r = steady_rule(&s, 0.02, 0.28, 0.32, v);
        assert!((r.end_margin_s - 0.10 / v).abs() < 1e-12);
        // a wedge that never reaches the wall: the fixed margin
        let r = steady_rule(&s, 0.02, 0.05, 0.32, v);
        assert!((r.end_margin_s - 0.1f64.min(0.1 * s.advance_s)).abs() < 1e-12);
    }
}
