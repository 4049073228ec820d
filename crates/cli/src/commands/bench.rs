//! `soilbin bench settle|blade`: throughput on the peer cases of the
//! `bench-cases` crate (same data file, box, time step and step count as the
//! LIGGGHTS/LAMMPS decks under `bench/`), and `soilbin bench case` to write
//! those decks' input files. The contact laws are soilbin's own; the rolling law
//! defaults to the one the peers' cases specify (limit torque mu_r R* |F_n| on
//! the relative spin, LIGGGHTS `cdt`), so that a bench run is the peers' case
//! and not a neighbouring one. `--rolling edem` runs the same case with EDEM's
//! law (lever R_i, about 2 R*), soilbin's default for tillage scenarios.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context};
use bench_cases::case_files::DEFAULT_SEED;
use bench_cases::settle::{self, Variant};

use super::SOILBIN_VERSION;

/// Most steps run between two checks for Ctrl-C when checkpointing (about a
/// second on the 100k case).
const INTERRUPT_CHECK_STEPS: u64 = 50;

mod blade;
mod case;
mod tillage;

/// Options of `soilbin bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: BenchCommand,
}

#[derive(clap::Subcommand, Debug)]
enum BenchCommand {
    /// Spheres settling from the peers' jittered lattice into an open box.
    Settle(SettleArgs),
    /// The peers' box blade ploughing through their settled bed (force on the blade, throughput).
    Blade(blade::BladeArgs),
    /// The tillage scenario's clump bed ploughed by its implement (the real workload).
    Tillage(tillage::TillageArgs),
    /// Write the cases' input files for the LIGGGHTS/LAMMPS decks (lattice, blade STL, parameters).
    Case(case::CaseArgs),
}

/// Rolling friction law of `bench settle`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Rolling {
    /// The case's law, LIGGGHTS cdt: relative spin, R*, no torsion part.
    Liggghts,
    /// EDEM's constant torque on each body's own spin, lever R_i.
    Edem,
    /// Elastic-plastic spring (damping ratio 0.3).
    Epsd,
}

impl Rolling {
    fn model(self) -> dem::RollingModel {
        match self {
            Rolling::Liggghts => dem::RollingModel::RelativeConstantTorque,
            Rolling::Edem => dem::RollingModel::ConstantTorque,
            Rolling::Epsd => dem::RollingModel::ElasticPlastic { damping_ratio: 0.3 },
        }
    }
}

#[derive(clap::Args, Debug)]
struct SettleArgs {
    /// 20000, 100000 or 400000 (the peers' 19 600 / 102 400 / 409 600 lattices).
    #[arg(long, default_value_t = 100_000)]
    particles: usize,
    #[arg(long, default_value_t = settle::DEFAULT_STEPS)]
    steps: u64,
    /// soft (G = 1e6 Pa), stiff (G = 1e8 Pa) or coh (soft + JKR, gamma = 1.2 J/m2).
    #[arg(long, value_enum, default_value_t = Variant::Soft)]
    variant: Variant,
    /// Rolling friction: liggghts (the peers' case law, LIGGGHTS cdt: relative spin,
    /// R*, no torsion part; default), edem (constant torque on each body's own
    /// spin, lever R_i) or epsd (elastic-plastic spring).
    #[arg(long, value_enum, default_value_t = Rolling::Liggghts)]
    rolling: Rolling,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Re-sort the particle store by cell every N neighbour rebuilds (memory
    /// locality; 0 = never; default: the engine's). Changes the summation order,
    /// so the last bits of the results.
    #[arg(long, value_name = "N")]
    sort_every_rebuilds: Option<u32>,
    /// Particle data file (the lattice files' format); default: the case's
    /// lattice, generated as `soilbin bench case lattice` writes it.
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
    /// Write a .vtu per frame and a .pvd series into DIR.
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
    /// Steps between VTK frames and CSV rows (default: steps/10).
    #[arg(long)]
    output_every: Option<u64>,
    /// CSV of global diagnostics (kinetic energy, contacts, wall forces).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Checkpoint file, written every --checkpoint-every steps, at the end and on Ctrl-C.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    #[arg(long, default_value_t = 0)]
    checkpoint_every: u64,
    /// Continue from a checkpoint instead of the lattice (runs --steps more steps).
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Print the stage timings table to stderr.
    #[arg(long)]
    timings: bool,
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        BenchCommand::Settle(a) => settle_bench(a),
        BenchCommand::Blade(a) => blade::run(a),
        BenchCommand::Tillage(a) => tillage::run(a),
        BenchCommand::Case(a) => case::run(a),
    }
}

/// Peak resident memory of this process (VmHWM), MiB.
/// Seconds per stage for the JSON, with the caller's output time.
fn stage_seconds(
    sim: &dem::Simulation,
    output_s: f64,
) -> serde_json::Map<String, serde_json::Value> {
    dem::timing::STAGES
        .iter()
        .map(|&st| {
            let v = if st == dem::timing::Stage::Output {
                output_s
            } else {
                sim.timers.seconds(st)
            };
            (st.name().to_string(), serde_json::json!(v))
        })
        .collect()
}

/// The stage timings table (with the caller's output time) on stderr.
fn print_timings(sim: &dem::Simulation, output_s: f64) {
    let mut t = sim.timers.clone();
    t.totals[dem::timing::Stage::Output as usize] = std::time::Duration::from_secs_f64(output_s);
    eprint!("{}", t.table());
    eprintln!("neighbour rebuilds: {}", sim.rebuilds);
}

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<f64>().ok())
            })
        })
        .map(|kib| kib / 1024.0)
        .unwrap_or(f64::NAN)
}

fn settle_bench(a: SettleArgs) -> anyhow::Result<()> {
    let variant = a.variant;
    let t_setup = Instant::now();
    let (mut sim, source) = if let Some(ck) = &a.resume {
        (
            dem::checkpoint::load(ck)?,
            format!("checkpoint {}", ck.display()),
        )
    } else {
        let counts = settle::lattice_for_particles(a.particles)?;
        let (data, source) = if let Some(p) = &a.data {
            (dem::data_file::read(p)?, p.display().to_string())
        } else {
            let [nx, ny, nz] = counts;
            (
                settle::lattice(counts, DEFAULT_SEED)?,
                format!("lattice {nx}x{ny}x{nz} seed {DEFAULT_SEED} (as `soilbin bench case lattice` writes it)"),
            )
        };
        let cfg = dem::SimConfig {
            models: dem::ContactModels {
                rolling: a.rolling.model(),
                ..Default::default()
            },
            sort_every_rebuilds: a
                .sort_every_rebuilds
                .unwrap_or(dem::SimConfig::default().sort_every_rebuilds),
            ..dem::SimConfig::default()
        };
        let sim = dem::with_threads(a.threads, || settle::build(&data, variant, cfg))??;
        (sim, source)
    };
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    sim.warnings.clear();
    eprintln!(
        "settle {}: {} particles, dt = {:.6e} s ({:.3} T_R, T_R = {:.6e} s), {} steps, data: {}",
        variant.name(),
        sim.particles.len(),
        sim.dt_s,
        sim.dt_s / sim.rayleigh_time_s,
        sim.rayleigh_time_s,
        a.steps,
        source
    );
    let setup_s = t_setup.elapsed().as_secs_f64();
    let every = a.output_every.unwrap_or((a.steps / 10).max(1)).max(1);
    let mut series = match &a.vtk {
        Some(d) => Some(dem::output::VtkSeries::new(d, "settle")?),
        None => None,
    };
    let mut csv = match &a.csv {
        Some(p) => Some(dem::output::DiagnosticsCsv::create(p, &sim)?),
        None => None,
    };
    if a.checkpoint.is_some() {
        dem::interrupt::flag();
    }
    let threads = dem::with_threads(a.threads, dem::current_threads)?;
    let start_step = sim.step;
    let t_loop = Instant::now();
    let mut output_s = 0.0;
    let result: anyhow::Result<()> = dem::with_threads(a.threads, || {
        // the other workers busy-wait between the step's parallel regions
        dem::with_workers_awake(|| {
            if let Some(s) = series.as_mut() {
                s.write_frame(&sim)?;
            }
            if let Some(c) = csv.as_mut() {
                c.record(&sim)?;
            }
            let mut k = 0;
            while k < a.steps {
                // run up to the next output, checkpoint or Ctrl-C check in one go
                // (`run` fuses each step's first half into the previous gather)
                let mut next = (k / every + 1) * every;
                if a.checkpoint.is_some() {
                    if let Some(q) = k.checked_div(a.checkpoint_every) {
                        next = next.min((q + 1) * a.checkpoint_every);
                    }
                    next = next.min(k + INTERRUPT_CHECK_STEPS);
                }
                let next = next.min(a.steps);
                sim.run(next - k)?;
                k = next;
                let t_out = Instant::now();
                if k % every == 0 || k == a.steps {
                    if let Some(s) = series.as_mut() {
                        s.write_frame(&sim)?;
                    }
                    if let Some(c) = csv.as_mut() {
                        c.record(&sim)?;
                    }
                }
                if let Some(ck) = &a.checkpoint {
                    if (a.checkpoint_every > 0 && k % a.checkpoint_every == 0) || k == a.steps {
                        dem::checkpoint::save(&sim, ck)?;
                    }
                    if dem::interrupt::requested() {
                        dem::checkpoint::save(&sim, ck)?;
                        bail!(
                            "interrupted at step {}: checkpoint written to {}",
                            sim.step,
                            ck.display()
                        );
                    }
                }
                output_s += t_out.elapsed().as_secs_f64();
            }
            Ok(())
        })
    })?;
    let wall_s = t_loop.elapsed().as_secs_f64();
    result.with_context(|| "settle run stopped (last frame and checkpoint kept)")?;
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    let steps_done = sim.step - start_step;
    let n = sim.particles.len();
    let ps = n as f64 * steps_done as f64 / wall_s;
    if a.timings {
        print_timings(&sim, output_s);
    }
    let stage = |s: dem::timing::Stage| sim.timers.seconds(s);
    use dem::timing::Stage;
    let out = serde_json::json!({
        "soilbin_version": SOILBIN_VERSION,
        "case": "settle",
        "variant": variant.name(),
        "rolling": format!("{:?}", sim.config.models.rolling),
        "sort_every_rebuilds": sim.config.sort_every_rebuilds,
        "particles": n,
        "steps": steps_done,
        "threads": threads,
        "dt_s": sim.dt_s,
        "rayleigh_time_s": sim.rayleigh_time_s,
        "wall_s": wall_s,
        "setup_s": setup_s,
        "particle_steps_per_s": ps,
        "contacts_end": sim.pair_contacts_touching(),
        "pair_candidates_end": sim.pair_candidates(),
        "wall_contacts_end": sim.wall_contacts_touching(),
        "kinetic_energy_end_j": sim.kinetic_energy_j(),
        "peak_rss_mib": peak_rss_mib(),
        "neighbor_rebuilds": sim.rebuilds,
        "data_source": source,
        "stage_s": {
            "first_half_step": stage(Stage::FirstHalf),
            "neighbor_rebuild": stage(Stage::Neighbor),
            "contact_forces": stage(Stage::ContactForce),
            "gather_second_half": stage(Stage::GatherIntegrate),
            "wall_reactions": stage(Stage::Walls),
            "output": output_s,
        },
        "vtk_pvd": series.as_ref().map(|s| s.pvd_path().display().to_string()),
    });
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "settle {} N={} steps={} threads={} dt={:.6e} s wall={:.2} s  {:.3e} particle-steps/s  contacts_end={}  KE_end={:.4e} J  peak_rss={:.1} MiB",
            variant.name(),
            n,
            steps_done,
            threads,
            sim.dt_s,
            wall_s,
            ps,
            out["contacts_end"],
            sim.kinetic_energy_j(),
            peak_rss_mib()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<SettleArgs, clap::Error> {
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            settle: SettleArgs,
        }
        let argv = std::iter::once("settle").chain(args.iter().copied());
        <Cli as clap::Parser>::try_parse_from(argv).map(|c| c.settle)
    }

    #[test]
    fn settle_options_keep_their_spellings_and_defaults() {
        let a = parse(&[]).unwrap();
        assert_eq!(
            (a.variant, a.rolling, a.particles, a.steps),
            (Variant::Soft, Rolling::Liggghts, 100_000, 2000)
        );
        for (word, v) in [
            ("soft", Variant::Soft),
            ("stiff", Variant::Stiff),
            ("coh", Variant::Coh),
        ] {
            assert_eq!(parse(&["--variant", word]).unwrap().variant, v);
            assert_eq!(v.name(), word);
        }
        for (word, r) in [
            ("liggghts", Rolling::Liggghts),
            ("edem", Rolling::Edem),
            ("epsd", Rolling::Epsd),
        ] {
            assert_eq!(parse(&["--rolling", word]).unwrap().rolling, r);
        }
        assert!(parse(&["--variant", "hard"]).is_err());
        assert!(parse(&["--rolling", "cdt"]).is_err());
    }
}
