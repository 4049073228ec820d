//! `soilbin bench tillage [SCENARIO]`: throughput on the real workload, the
//! tillage scenario's settled clump bed (JKR, EDEM rolling) with the implement
//! on its schedule from t = 0, for a fixed number of steps. The bed comes from
//! the scenario's cache (built first if absent, not timed). Prints
//! particle-steps per second, the stage table in nanoseconds per unit of work
//! (`--timings`) and the implement's mean draft over the run, so that
//! `bench/compare-tillage.sh` can set it against another code.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{anyhow, bail};
use tillage::scenario::{Scenario, DEFAULT_SCENARIO_ORIGIN};

use super::{peak_rss_mib, SOILBIN_VERSION};

/// Options of `soilbin bench tillage`.
#[derive(clap::Args, Debug)]
pub struct TillageArgs {
    /// Scenario file (default: the built-in default scenario).
    scenario: Option<PathBuf>,
    /// Steps from t = 0 (the default scenario penetrates for 1.9 s = 4600
    /// steps; 2000 steps take its tines 12 cm into the bed).
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Steps between draft samples.
    #[arg(long, default_value_t = 10)]
    force_every: u64,
    /// Print the stage timings table to stderr.
    #[arg(long)]
    timings: bool,
    #[arg(long)]
    json: bool,
}

pub fn run(a: TillageArgs) -> anyhow::Result<()> {
    if a.force_every == 0 {
        bail!("invalid force-every: 0 (must be at least 1)");
    }
    let (scenario, name) = match &a.scenario {
        Some(p) => (Scenario::read(p)?, p.display().to_string()),
        None => (
            Scenario::builtin_default(),
            DEFAULT_SCENARIO_ORIGIN.to_string(),
        ),
    };
    let t_setup = Instant::now();
    let (prepared, mut sim) =
        dem::with_threads(a.threads, || tillage::run::prepare(&scenario, true))?
            .map_err(|e| anyhow!(e))?;
    let setup_s = t_setup.elapsed().as_secs_f64();
    let n = sim.particles.len();
    let threads = dem::with_threads(a.threads, dem::current_threads)?;
    eprintln!(
        "tillage {name}: {n} spheres in {} clumps, dt = {:.6e} s, {} steps, {threads} threads (bed {})",
        sim.clumps.len(),
        sim.dt_s,
        a.steps,
        prepared.bed_path.display()
    );
    let mut drafts = Vec::new();
    let t_loop = Instant::now();
    dem::with_threads(a.threads, || {
        dem::with_workers_awake(|| -> anyhow::Result<()> {
            let mut k = 0;
            while k < a.steps && !sim.tools[0].finished() {
                let next = ((k / a.force_every + 1) * a.force_every).min(a.steps);
                sim.run(next - k)?;
                k = next;
                drafts.push(sim.tools[0].load.force_n.x);
            }
            Ok(())
        })
    })??;
    let wall_s = t_loop.elapsed().as_secs_f64();
    let steps = sim.step;
    let ps = n as f64 * steps as f64 / wall_s;
    // the soil's force on the tool opposes travel (+x): draft is its −x part
    let mean_draft_n = -drafts.iter().sum::<f64>() / drafts.len().max(1) as f64;
    if a.timings {
        super::print_timings(&sim, 0.0);
    }
    let stage_s = super::stage_seconds(&sim, 0.0);
    let mut stage_ns = serde_json::Map::new();
    for st in dem::timing::STAGES {
        let (_, unit) = st.work_unit(&sim.timers.work);
        stage_ns.insert(
            st.name().into(),
            serde_json::json!({ "ns": sim.timers.ns_per_unit(st), "per": unit }),
        );
    }
    let w = &sim.timers.work;
    let out = serde_json::json!({
        "soilbin_version": SOILBIN_VERSION,
        "case": "tillage",
        "scenario": name,
        "seed": scenario.seed,
        "particles": n,
        "clumps": sim.clumps.len(),
        "steps": steps,
        "threads": threads,
        "dt_s": sim.dt_s,
        "wall_s": wall_s,
        "setup_s": setup_s,
        "particle_steps_per_s": ps,
        "mean_draft_n": mean_draft_n,
        "pair_candidates_per_step": w.pair_candidate_steps as f64 / w.steps.max(1) as f64,
        "contacts_end": sim.pair_contacts_touching(),
        "peak_rss_mib": peak_rss_mib(),
        "neighbor_rebuilds": sim.rebuilds,
        "stage_s": stage_s,
        "stage_ns_per_unit": stage_ns,
    });
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "tillage N={n} steps={steps} threads={threads} dt={:.6e} s wall={wall_s:.2} s  {ps:.3e} particle-steps/s  mean draft {mean_draft_n:.1} N  rebuilds={}  peak_rss={:.1} MiB",
            sim.dt_s,
            sim.rebuilds,
            peak_rss_mib()
        );
    }
    Ok(())
}
