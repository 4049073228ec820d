//! A small run of the peers' settle case (soft variant) that writes a .pvd
//! series and times the stages, stepping one step at a time:
//!
//! `cargo run --release -p bench-cases --example settle -- [--particles 20000] [--steps 2000]
//!  [--threads T] [--data FILE] [--vtk DIR] [--every N] [--sort-every REBUILDS]
//!  [--rolling edem|liggghts|epsd]`
//!
//! Without `--data` it starts from the case's lattice (the file the peers' decks
//! read), as `soilbin bench settle` does.

use std::path::PathBuf;
use std::time::Instant;

/// Peak resident memory (VmHWM), MiB.
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut particles = 20_000usize;
    let mut steps = 2000u64;
    let mut threads = None;
    let mut data: Option<PathBuf> = None;
    let mut vtk: Option<PathBuf> = None;
    let mut every = 0u64;
    let mut sort_every = dem::SimConfig::default().sort_every_rebuilds;
    let mut rolling = dem::RollingModel::ConstantTorque;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut k = 0;
    while k < args.len() {
        let v = args
            .get(k + 1)
            .cloned()
            .ok_or_else(|| format!("{} needs a value", args[k]))?;
        match args[k].as_str() {
            "--particles" => particles = v.parse()?,
            "--steps" => steps = v.parse()?,
            "--threads" => threads = Some(v.parse()?),
            "--data" => data = Some(v.into()),
            "--vtk" => vtk = Some(v.into()),
            "--every" => every = v.parse()?,
            "--sort-every" => sort_every = v.parse()?,
            "--rolling" => {
                rolling = match v.as_str() {
                    "edem" => dem::RollingModel::ConstantTorque,
                    "liggghts" => dem::RollingModel::RelativeConstantTorque,
                    "epsd" => dem::RollingModel::ElasticPlastic { damping_ratio: 0.3 },
                    other => return Err(format!("unknown rolling model {other}").into()),
                }
            }
            other => return Err(format!("unknown option {other}").into()),
        }
        k += 2;
    }
    let counts = bench_cases::settle::lattice_for_particles(particles)?;
    let data = match data {
        Some(p) => dem::data_file::read(&p)?,
        None => bench_cases::settle::lattice(counts, bench_cases::case_files::DEFAULT_SEED)?,
    };
    let every = if every == 0 {
        (steps / 10).max(1)
    } else {
        every
    };
    dem::with_threads(threads, || -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let cfg = dem::SimConfig {
            sort_every_rebuilds: sort_every,
            models: dem::ContactModels {
                rolling,
                ..Default::default()
            },
            ..dem::SimConfig::default()
        };
        let mut sim = bench_cases::settle::build(&data, bench_cases::Variant::Soft, cfg)?;
        let mut series = match &vtk {
            Some(d) => Some(dem::output::VtkSeries::new(d, "settle")?),
            None => None,
        };
        if let Some(s) = series.as_mut() {
            s.write_frame(&sim)?;
        }
        let t = Instant::now();
        for step in 1..=steps {
            sim.step_once()?;
            if step % every == 0 {
                if let Some(s) = series.as_mut() {
                    s.write_frame(&sim)?;
                }
            }
        }
        let wall = t.elapsed().as_secs_f64();
        eprint!("{}", sim.timers.table());
        println!(
            "N={} steps={} threads={} dt={:.6e} s wall={:.2} s {:.3e} particle-steps/s candidates={} contacts={} KE={:.4e} J rebuilds={} peak_rss_mib={:.1}",
            sim.particles.len(),
            steps,
            dem::current_threads(),
            sim.dt_s,
            wall,
            sim.particles.len() as f64 * steps as f64 / wall,
            sim.contacts.pairs.len(),
            sim.pair_contacts_touching(),
            sim.kinetic_energy_j(),
            sim.rebuilds,
            peak_rss_mib()
        );
        if let Some(s) = &series {
            println!("series: {}", s.pvd_path().display());
        }
        Ok(())
    })?
    .map_err(|e| e.to_string())?;
    Ok(())
}
