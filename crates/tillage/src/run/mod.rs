//! The paper's DEM experiment end to end: scenario → settled bed (cached) →
//! implement tool on its schedule → the tool added to the bed, the bodies
//! that overlap its start pose removed → the run in two phases (penetrate,
//! advance) with the force on each tine sampled at the output interval,
//! checkpoints at an interval and on Ctrl-C, bit-exact resume → the field's
//! measurements and the output folder ([`outputs`]).
//!
//! The command line (`soilbin simulate`) is a thin shell over [`simulate`].
//! The kinematics reading and the file formats are in docs/tillage.md,
//! "Running a simulation".

pub mod outputs;
mod removal;
mod resume;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use thiserror::Error;

use dem::Simulation;

use crate::bed;
use crate::implement_tool::{assemble, BinFrame, ImplementMesh};
use crate::kinematics::{plan, Schedule};
use crate::measure::ForceSeries;
use crate::scenario::Scenario;
use crate::tine_mesh::TineShapes;

pub use outputs::RunReport;

/// The file name of the run's checkpoint inside the output folder.
pub const CHECKPOINT_FILE: &str = "run.ckpt";

/// Why a run could not start, go on or finish.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct RunError(pub String);

fn err(e: impl std::fmt::Display) -> RunError {
    RunError(e.to_string())
}

/// How progress is shown on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// Nothing (tests, `--json` callers that want a quiet stderr).
    Hidden,
    /// A bar when stderr is a terminal, plain lines otherwise.
    Auto,
}

/// How to run a scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The output folder (forces, summary, plots, frames, checkpoint).
    pub out_dir: PathBuf,
    /// Continue from the folder's checkpoint instead of starting afresh.
    pub resume: bool,
    pub progress: Progress,
    /// Stop as Ctrl-C does (checkpoint, [`Outcome::Interrupted`]) once the
    /// run has reached this step: how the resume test interrupts a run.
    pub stop_at_step: Option<u64>,
    /// The scenario's name in the outputs (its file, or the built-in default).
    pub scenario_name: String,
}

/// How a run ended.
#[derive(Debug)]
pub enum Outcome {
    Finished(Box<RunReport>),
    /// Stopped by Ctrl-C (or `stop_at_step`): the checkpoint holds the state.
    Interrupted {
        checkpoint: PathBuf,
        step: u64,
        time_s: f64,
    },
}

/// Everything a run needs before its first step.
pub struct Prepared {
    pub implement: ImplementMesh,
    pub schedule: Schedule,
    pub bin: BinFrame,
    /// Bodies of the bed that overlapped the tool's start pose, removed.
    pub removed_bodies: usize,
    pub removed_spheres: usize,
    pub bed_path: PathBuf,
    pub bed_reused: bool,
    pub bed_build_wall_s: f64,
}

/// The bed (built or loaded from the scenario's cache), the implement on its
/// schedule, and the t = 0 simulation (the bed with the tool at its start pose).
pub fn prepare(
    scenario: &Scenario,
    show_progress: bool,
) -> Result<(Prepared, Simulation), RunError> {
    let arrangement = scenario.implement();
    let implement = assemble(
        &arrangement,
        &TineShapes::default(),
        &std::collections::BTreeMap::new(),
    )
    .map_err(err)?;
    let bin = scenario.bin_frame();
    let schedule = plan(&implement, &bin, &scenario.kinematics()).map_err(err)?;
    let spec = scenario.bed_spec();
    let cache = PathBuf::from(&scenario.outputs.bed_cache_dir);
    let t0 = Instant::now();
    let bed = bed::build_or_load(&spec, &cache, None, show_progress).map_err(err)?;
    let bed_build_wall_s = t0.elapsed().as_secs_f64();
    let mut scene = bed::scene_of(&bed.sim);
    let removed = removal::remove_overlapping(&bed.sim, &mut scene, &implement, &schedule);
    let steel = spec.materials.indices().steel;
    scene.tools.push(implement.tool_spec(
        "implement",
        steel,
        schedule.start_pose,
        schedule.segments.clone(),
    ));
    let config = dem::SimConfig {
        dt_s: Some(bed.sim.dt_s),
        ..spec.config()
    };
    let sim = Simulation::from_scene(config, bed.sim.materials().clone(), scene).map_err(err)?;
    Ok((
        Prepared {
            implement,
            schedule,
            bin,
            removed_bodies: removed.bodies,
            removed_spheres: removed.spheres,
            bed_path: bed.path,
            bed_reused: bed.reused,
            bed_build_wall_s,
        },
        sim,
    ))
}

/// The phase of the run at time `t_s`.
pub fn phase_at(schedule: &Schedule, t_s: f64) -> &'static str {
    if t_s < schedule.penetration_s {
        "penetrate"
    } else {
        "advance"
    }
}

/// Steps between two samples of an interval (at least one).
fn steps_per(interval_s: f64, dt_s: f64) -> u64 {
    ((interval_s / dt_s).round() as u64).max(1)
}

/// Force of the soil on each tine now, in part order.
fn part_forces(sim: &Simulation) -> Vec<DVec3> {
    sim.tools[0].part_loads.iter().map(|l| l.force_n).collect()
}

/// Run a scenario into `opts.out_dir`: from the start, or from the folder's
/// checkpoint with `opts.resume`. Ctrl-C (polled between steps) writes a
/// checkpoint and returns [`Outcome::Interrupted`].
pub fn simulate(scenario: &Scenario, opts: &RunOptions) -> Result<Outcome, RunError> {
    let out = &opts.out_dir;
    std::fs::create_dir_all(out).map_err(|e| err(format!("{}: {e}", out.display())))?;
    let shown = opts.progress == Progress::Auto;
    let lines = shown && !std::io::stderr().is_terminal();
    let say = |m: &str| {
        if shown {
            eprintln!("{m}");
        }
    };
    say("fill/settle: the bed (built unless the cache holds it)");
    let (prepared, sim0) = prepare(scenario, shown)?;
    say(&format!(
        "bed {} {} ({} spheres); {} bodies ({} spheres) overlapping the tool's start pose removed",
        if prepared.bed_reused {
            "reused"
        } else {
            "built"
        },
        prepared.bed_path.display(),
        sim0.particles.len() + prepared.removed_spheres,
        prepared.removed_bodies,
        prepared.removed_spheres
    ));
    let before = outputs::Snapshot::of(&sim0);
    let parts: Vec<String> = prepared.implement.mesh.part_names().to_vec();
    let ckpt = out.join(CHECKPOINT_FILE);
    let key = scenario.run_key();
    let (mut sim, mut series) = if opts.resume {
        let sim = dem::checkpoint::load(&ckpt).map_err(err)?;
        let series = resume::load_series(&resume::series_path(&ckpt), &key, &parts, sim.time_s)?;
        say(&format!(
            "resumed from {} at t = {:.3} s (step {})",
            ckpt.display(),
            sim.time_s,
            sim.step
        ));
        (sim, series)
    } else {
        let mut series = ForceSeries::new(parts.clone()).map_err(err)?;
        series
            .push_forces_on_tool(0.0, &part_forces(&sim0), DVec3::X)
            .map_err(err)?;
        (sim0, series)
    };
    let dt = sim.dt_s;
    let sample_every = steps_per(scenario.outputs.interval_s, dt);
    let ckpt_every = (scenario.outputs.checkpoint_interval_s > 0.0)
        .then(|| steps_per(scenario.outputs.checkpoint_interval_s, dt));
    let frame_every = (scenario.outputs.frame_interval_s > 0.0)
        .then(|| steps_per(scenario.outputs.frame_interval_s, dt));
    let total_steps = (prepared.schedule.total_s() / dt).ceil() as u64;
    let mut frames = outputs::Frames::new(out, scenario.seed)?;
    dem::interrupt::flag();
    let bar = progress_bar(shown && !lines, total_steps);
    let t_wall = Instant::now();
    let start_step = sim.step;
    let mut last_line = Instant::now();
    let velocity_step = outputs::velocity_snapshot_step(&prepared.schedule, dt);
    if !opts.resume {
        frames.write(&sim)?;
    }
    let result = dem::with_workers_awake(|| -> Result<Option<u64>, RunError> {
        while !sim.tools[0].finished() {
            let k = sim.step;
            let mut next = (k / sample_every + 1) * sample_every;
            for every in [ckpt_every, frame_every].into_iter().flatten() {
                next = next.min((k / every + 1) * every);
            }
            if velocity_step > k {
                next = next.min(velocity_step);
            }
            if let Some(stop) = opts.stop_at_step.filter(|&s| s > k) {
                next = next.min(stop);
            }
            // a few hundred steps at most between two looks at Ctrl-C
            next = next.min(k + 200);
            // the schedule ends inside a step; stop stepping once it has
            let n = sim
                .run_until(next.saturating_sub(sim.step), |s| s.tools[0].finished())
                .map_err(err)?;
            let k = sim.step;
            if n == 0 {
                break;
            }
            if k % sample_every == 0 || sim.tools[0].finished() {
                series
                    .push_forces_on_tool(sim.time_s, &part_forces(&sim), DVec3::X)
                    .map_err(err)?;
            }
            if k == velocity_step {
                outputs::write_velocity_slices(&sim, &prepared, scenario, out)?;
            }
            if frame_every.is_some_and(|e| k % e == 0) {
                frames.write(&sim)?;
            }
            let stop = dem::interrupt::requested() || opts.stop_at_step.is_some_and(|s| k >= s);
            if ckpt_every.is_some_and(|e| k % e == 0) || stop {
                resume::save(&sim, &series, &key, &ckpt)?;
            }
            if stop {
                return Ok(Some(k));
            }
            let rate = (k - start_step) as f64 * sim.particles.len() as f64
                / t_wall.elapsed().as_secs_f64().max(1e-9);
            let eta_s =
                (total_steps.saturating_sub(k)) as f64 * sim.particles.len() as f64 / rate.max(1.0);
            let msg = format!(
                "{:<9} t = {:.3}/{:.3} s  {:.2e} particle-steps/s  ETA {:.0} s",
                phase_at(&prepared.schedule, sim.time_s),
                sim.time_s,
                prepared.schedule.total_s(),
                rate,
                eta_s
            );
            bar.set_position(k.min(total_steps));
            bar.set_message(msg.clone());
            if lines && last_line.elapsed().as_secs_f64() > 10.0 {
                eprintln!("{msg}");
                last_line = Instant::now();
            }
        }
        Ok(None)
    });
    bar.finish_and_clear();
    if let Some(step) = result? {
        return Ok(Outcome::Interrupted {
            checkpoint: ckpt,
            step,
            time_s: sim.time_s,
        });
    }
    let run_wall_s = t_wall.elapsed().as_secs_f64();
    frames.write(&sim)?;
    resume::save(&sim, &series, &key, &ckpt)?;
    let steps_this_call = sim.step - start_step;
    say(&format!(
        "advance done at t = {:.3} s, {} steps ({} in this call) in {:.1} s",
        sim.time_s, sim.step, steps_this_call, run_wall_s
    ));
    let report = outputs::finish(
        scenario,
        opts,
        &prepared,
        &before,
        sim,
        series,
        outputs::Timing {
            run_wall_s,
            steps_this_call,
        },
    )?;
    Ok(Outcome::Finished(Box::new(report)))
}

fn progress_bar(show: bool, len: u64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("[{bar:30}] {pos}/{len} steps {msg} ({elapsed})")
            .expect("a valid progress template")
            .progress_chars("=> "),
    );
    bar
}

/// Whether a position lies inside the bin's box (the open top counts as
/// inside up to any height: soil thrown up is still in the bin).
pub fn in_bin(bin: &BinFrame, p: DVec3) -> bool {
    (0.0..=bin.length_m).contains(&p.x) && (0.0..=bin.width_m).contains(&p.y) && p.z >= 0.0
}

/// The output folder's checkpoint path.
pub fn checkpoint_path(out_dir: &Path) -> PathBuf {
    out_dir.join(CHECKPOINT_FILE)
}
