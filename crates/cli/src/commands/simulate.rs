//! `soilbin simulate [SCENARIO.toml] [--out DIR] [--threads T] [--resume] [--json]`:
//! the DEM of an implement in a soil bin, end to end. Thin: the work is
//! `tillage::run`.

use std::path::PathBuf;

use anyhow::{anyhow, bail, Context};
use tillage::run::{self, Outcome, Progress, RunOptions};
use tillage::scenario::{Scenario, DEFAULT_SCENARIO_ORIGIN};

/// Options of `soilbin simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario file (default: the built-in default scenario, scenarios/default.toml).
    scenario: Option<PathBuf>,
    /// Output folder (default: the scenario's `[outputs] dir`, else `out/simulate`).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: the scenario's, else all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Continue from the checkpoint in the output folder.
    #[arg(long)]
    resume: bool,
    /// Print the summary as JSON on stdout (and nothing else there).
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let (scenario, name) = match &a.scenario {
        Some(p) => (Scenario::read(p)?, p.display().to_string()),
        None => (
            Scenario::builtin_default(),
            DEFAULT_SCENARIO_ORIGIN.to_string(),
        ),
    };
    let out = a
        .out
        .clone()
        .or_else(|| scenario.outputs.dir.as_ref().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("out/simulate"));
    if a.resume && !run::checkpoint_path(&out).exists() {
        bail!(
            "--resume: no checkpoint {} to continue from",
            run::checkpoint_path(&out).display()
        );
    }
    let opts = RunOptions {
        out_dir: out,
        resume: a.resume,
        progress: Progress::Auto,
        stop_at_step: None,
        scenario_name: name,
    };
    let threads = a.threads.or(scenario.threads);
    let outcome = dem::with_threads(threads, || run::simulate(&scenario, &opts))?
        .map_err(|e| anyhow!(e))
        .context("simulate")?;
    match outcome {
        Outcome::Interrupted {
            checkpoint,
            step,
            time_s,
        } => Err(anyhow!(
            "interrupted at t = {time_s:.3} s (step {step}); checkpoint written to {}; continue with --resume",
            checkpoint.display()
        )),
        Outcome::Finished(r) => {
            let s = &r.summary;
            let f = &r.facts;
            for w in &f.warnings {
                eprintln!("warning: {w}");
            }
            eprintln!(
                "{} spheres ({} bodies / {} spheres removed at the start, {} outside the bin at the end), dt = {:.3e} s, {} steps in {:.1} s ({:.2e} particle-steps/s)",
                s.particles,
                f.removed_bodies,
                f.removed_spheres,
                f.spheres_left_bin,
                s.dt_s,
                s.steps,
                s.wall_s,
                s.particle_steps_per_s
            );
            eprintln!(
                "draft {:.0} ± {:.0} N (window {:.2}–{:.2} s, drift {:.3}); lateral {:.0} N",
                s.draft_n,
                s.draft_sd_n,
                s.steady_window.start_s,
                s.steady_window.end_s,
                s.steady_window.drift_fraction,
                s.lateral_n
            );
            for t in &s.tines {
                eprintln!("  {:<22} draft {:>8.0} ± {:.0} N", t.name, t.draft_n, t.draft_sd_n);
            }
            let opt = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.2}"));
            eprintln!(
                "looseness {} % (bulk {} %), furrow width {:.1} cm, disturbed area {:.0} cm²",
                opt(s.looseness_pct),
                opt(s.looseness_bulk_pct),
                s.furrow_width_cm,
                s.disturbance_area_cm2
            );
            eprintln!("files in {}", opts.out_dir.display());
            if a.json {
                println!("{}", s.to_json()?);
            }
            Ok(())
        }
    }
}
