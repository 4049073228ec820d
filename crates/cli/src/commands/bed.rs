//! `soilbin bed build [SCENARIO.toml] [--out FILE] [--threads T]`: build the
//! scenario's settled soil bed alone (or find it already built), print what it
//! holds. Thin: the work is `tillage::bed`.

use std::path::PathBuf;

use anyhow::{anyhow, Context};
use tillage::bed;
use tillage::scenario::Scenario;

/// Options of `soilbin bed`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand, Debug)]
enum Action {
    /// Build the layered bed of a scenario (reused when one with the same inputs exists).
    Build(BuildArgs),
}

#[derive(clap::Args, Debug)]
struct BuildArgs {
    /// Scenario file (default: the built-in default scenario, scenarios/default.toml).
    scenario: Option<PathBuf>,
    /// Write the bed here instead of the scenario's bed cache folder
    /// (`bed-<key>.ckpt`); a JSON side file goes beside it.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Worker threads (default: the scenario's, else all cores).
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.action {
        Action::Build(a) => build(a),
    }
}

fn build(a: BuildArgs) -> anyhow::Result<()> {
    let scenario = match &a.scenario {
        Some(p) => Scenario::read(p)?,
        None => Scenario::builtin_default(),
    };
    let spec = scenario.bed_spec();
    let threads = a.threads.or(scenario.threads);
    let cache = PathBuf::from(&scenario.outputs.bed_cache_dir);
    let out = a.out.clone();
    let bed = dem::with_threads(threads, || {
        dem::with_workers_awake(|| bed::build_or_load(&spec, &cache, out.as_deref(), true))
    })?
    .map_err(|e| anyhow!(e))
    .context("bed build")?;
    let r = &bed.report;
    eprintln!(
        "{} {} ({} bodies, {} spheres, dt = {:.3e} s = {:.2} T_R)",
        if bed.reused { "reused" } else { "built" },
        bed.path.display(),
        r.bodies,
        r.spheres,
        r.dt_s,
        r.dt_s / r.rayleigh_time_s
    );
    for l in &r.layers {
        eprintln!(
            "  {:>3}  z {:.3}-{:.3} m  {:>7} bodies {:>8} spheres  packing {:.3}  fills {}  trimmed {}",
            l.name,
            l.z_bottom_m,
            l.z_top_m,
            l.bodies,
            l.spheres,
            l.packing_fraction,
            l.fills,
            l.bodies_trimmed
        );
    }
    eprintln!(
        "  {} settle steps ({} cohesive, {}), build {:.1} s wall on {} threads",
        r.steps,
        r.cohesive_settle_steps,
        if r.settled {
            "at rest"
        } else {
            "rest criterion not reached"
        },
        r.build_wall_s,
        r.threads
    );
    println!("{}", bed.path.display());
    Ok(())
}
