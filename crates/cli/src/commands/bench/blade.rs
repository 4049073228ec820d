//! `soilbin bench blade`: the peers' `blade` case (`bench_cases::blade`). The
//! settled bed (`bench/data/bed.data`, 24 795 spheres, built in) in its
//! 1.197 × 0.609 m box, the box blade of `bench/data/blade.stl`
//! (0.03 × 0.2 × 0.4 m) placed exactly as the LIGGGHTS deck places it, the
//! spheres in its start slot deleted exactly as LIGGGHTS's `region slot` +
//! `delete_atoms` does, then +0.83 m/s in x for 2400 steps. Reports throughput
//! and the force of the particles on the blade every 10 steps, with its mean
//! over the peers' reference window.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use bench_cases::blade::{
    self as case, BLADE_SIZE_M, README_WINDOWS_S, SPEED_M_PER_S, STEPS, WINDOW_S,
};
use bench_cases::settle::{self, Variant};
use dem::tool::{Axis, MotionSegment, Pose, ToolSpec};

use super::{peak_rss_mib, SOILBIN_VERSION};

/// Rolling friction law of `bench blade`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Rolling {
    /// The case's law, LIGGGHTS cdt: limit torque mu_r R* |F_n| on the relative spin.
    Liggghts,
    /// EDEM's constant torque on each body's own spin, lever R_i ~ 2 R*.
    Edem,
}

impl Rolling {
    fn model(self) -> dem::RollingModel {
        match self {
            Rolling::Liggghts => dem::RollingModel::RelativeConstantTorque,
            Rolling::Edem => dem::RollingModel::ConstantTorque,
        }
    }
}

/// Options of `soilbin bench blade`.
#[derive(clap::Args, Debug)]
pub struct BladeArgs {
    #[arg(long, default_value_t = STEPS)]
    steps: u64,
    /// Time step as a fraction of the Rayleigh step (the peers' case: 0.2; for
    /// time-step convergence studies, with --steps scaled to keep 0.738 s).
    #[arg(long, default_value_t = 0.2)]
    rayleigh_fraction: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Re-sort the particle store by cell every N neighbour rebuilds (memory
    /// locality; 0 = never; default: the engine's). Changes the summation order,
    /// so the last bits of the results.
    #[arg(long, value_name = "N")]
    sort_every_rebuilds: Option<u32>,
    /// soft (G = 1e6 Pa, the peers' case), stiff (G = 1e8 Pa) or coh (soft + JKR between particles).
    #[arg(long, value_enum, default_value_t = Variant::Soft)]
    variant: Variant,
    /// Rolling friction: liggghts (the peers' case law, LIGGGHTS cdt: relative spin,
    /// R*, no torsion part; default) or edem (constant torque on each body's own
    /// spin, lever R_i ~ 2 R*: twice the case's limit torque, and a static regime).
    #[arg(long, value_enum, default_value_t = Rolling::Liggghts)]
    rolling: Rolling,
    /// Settled bed data file (default: the built-in bench/data/bed.data).
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
    /// Blade STL (default: the built-in bench/data/blade.stl).
    #[arg(long, value_name = "FILE")]
    stl: Option<PathBuf>,
    /// CSV of the blade force (step, t_s, fx_n, fy_n, fz_n, contacts, blade_x_m), written at the end.
    #[arg(long, value_name = "FILE")]
    force_csv: Option<PathBuf>,
    /// Steps between force samples (the peers print every 10).
    #[arg(long, default_value_t = 10)]
    force_every: u64,
    /// Print the stage timings table to stderr.
    #[arg(long)]
    timings: bool,
    #[arg(long)]
    json: bool,
}

/// User + system CPU time of this process (all threads) so far, s: fields 14 and
/// 15 of /proc/self/stat in USER_HZ ticks (100 per second on Linux). On a shared
/// machine it tells contention from slowness.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the command name (field 2) may hold spaces; fields after its ')' are plain
    let rest = &stat[stat.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// One force sample (force of the particles on the blade, world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceSample {
    pub step: u64,
    /// step × dt, as LIGGGHTS's `elapsed*dt`.
    pub time_s: f64,
    pub force_n: [f64; 3],
    pub contacts: u32,
    pub blade_x_m: f64,
}

/// Mean force over samples with lo ≤ t < hi (`blade_force.py`'s rule) and their count.
pub fn window_mean(samples: &[ForceSample], lo_s: f64, hi_s: f64) -> Option<([f64; 3], usize)> {
    let sel: Vec<&ForceSample> = samples
        .iter()
        .filter(|s| s.time_s >= lo_s && s.time_s < hi_s)
        .collect();
    if sel.is_empty() {
        return None;
    }
    let mut sum = [0.0; 3];
    for s in &sel {
        for (a, f) in sum.iter_mut().zip(s.force_n) {
            *a += f;
        }
    }
    Some((sum.map(|v| v / sel.len() as f64), sel.len()))
}

fn write_force_csv(path: &Path, samples: &[ForceSample]) -> anyhow::Result<()> {
    let mut s = String::from("step,t_s,fx_n,fy_n,fz_n,contacts,blade_x_m\n");
    for r in samples {
        s.push_str(&format!(
            "{},{:.8e},{:.10e},{:.10e},{:.10e},{},{:.8e}\n",
            r.step, r.time_s, r.force_n[0], r.force_n[1], r.force_n[2], r.contacts, r.blade_x_m
        ));
    }
    let mut f = std::fs::File::create(path)
        .with_context(|| format!("force_csv: cannot create {}", path.display()))?;
    f.write_all(s.as_bytes())
        .with_context(|| format!("force_csv: cannot write {}", path.display()))?;
    Ok(())
}

/// The blade mesh in its local frame (origin at the lower rear corner).
fn blade_mesh(stl: Option<&Path>) -> anyhow::Result<(geometry::TriangleMesh, String)> {
    // the mesh error already names the file and its cause: one line
    let (mesh, source) = match stl {
        Some(p) => (
            geometry::read_stl(p).map_err(|e| anyhow::anyhow!("stl: {e}"))?,
            p.display().to_string(),
        ),
        None => (
            geometry::read_stl_bytes(case::BLADE_STL.as_bytes(), case::BLADE_STL_NAME)
                .map_err(|e| anyhow::anyhow!("stl: {e}"))?,
            case::BLADE_STL_NAME.to_string(),
        ),
    };
    let (lo, hi) = mesh.bounds();
    let (lo, hi) = (lo.to_array(), hi.to_array());
    if (0..3).any(|k| lo[k].abs() > 1e-9 || (hi[k] - BLADE_SIZE_M[k]).abs() > 1e-9) {
        bail!(
            "stl: {source} spans {lo:?} .. {hi:?} m; the peers' blade is the box [0, 0, 0] .. {BLADE_SIZE_M:?} m (the deleted slot assumes it)"
        );
    }
    for w in mesh.warnings() {
        eprintln!("warning: blade mesh: {w:?}");
    }
    Ok((mesh, source))
}

/// What the run reads from the blade after a step.
struct BladeState {
    load: dem::tool::ToolLoad,
    /// World bounding box of the blade.
    lo_m: [f64; 3],
    hi_m: [f64; 3],
    origin_m: [f64; 3],
}

fn blade_state(sim: &dem::Simulation) -> BladeState {
    let t = &sim.tools[0];
    let (lo, hi) = t.world_bounds();
    BladeState {
        load: t.load,
        lo_m: lo.to_array(),
        hi_m: hi.to_array(),
        origin_m: t.pose.position_m.to_array(),
    }
}

pub fn run(a: BladeArgs) -> anyhow::Result<()> {
    let variant = a.variant;
    if a.force_every == 0 {
        bail!("invalid force-every: 0 (must be at least 1)");
    }
    let rolling = a.rolling.model();
    let t_setup = Instant::now();
    let (mut bed, data_source) = match &a.data {
        Some(p) => (dem::data_file::read(p)?, p.display().to_string()),
        None => (case::bed()?, case::BED_DATA_NAME.to_string()),
    };
    let bed_particles = bed.atoms.len();
    let place = case::placement(&bed);
    let deleted = case::clear_slot(&mut bed, &place);
    let (mesh, stl_source) = blade_mesh(a.stl.as_deref())?;
    let end_x = bed.box_hi_m.x - BLADE_SIZE_M[0] - settle::RADIUS_M;
    let tool = ToolSpec {
        name: "blade".into(),
        mesh,
        // material 1: the peers' wall material, same data as the particles (LIGGGHTS type 1)
        material: 1,
        pose: Pose::at(place.origin_m.into()),
        // torque about the lower rear corner
        reference_point_local_m: [0.0; 3].into(),
        // LIGGGHTS moves the mesh for ever; here it stops a radius short of the far wall
        segments: vec![MotionSegment::translate_until(
            [SPEED_M_PER_S, 0.0, 0.0].into(),
            Axis::X,
            end_x,
        )],
    };
    let cfg = dem::SimConfig {
        models: dem::ContactModels {
            rolling,
            ..Default::default()
        },
        // the shipped bed was settled by LIGGGHTS with soft spheres: pair
        // overlaps up to 11.4 %, floor overlaps up to 9.2 % of R
        start_overlap_limit_fraction: 0.15,
        rayleigh_fraction: a.rayleigh_fraction,
        sort_every_rebuilds: a
            .sort_every_rebuilds
            .unwrap_or(dem::SimConfig::default().sort_every_rebuilds),
        ..dem::SimConfig::default()
    };
    let mut sim = dem::with_threads(a.threads, || case::build(&bed, variant, cfg, tool))?
        .with_context(|| format!("building the blade case from {data_source}"))?;
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    sim.warnings.clear();
    let n = sim.particles.len();
    eprintln!(
        "blade {}: bed {} spheres ({}), {} deleted in the slot, N = {}; blade origin {:?} m (bed top {} m), {} m/s in x; dt = {:.6e} s, {} steps",
        variant.name(),
        bed_particles,
        data_source,
        deleted,
        n,
        place.origin_m,
        place.bed_top_m,
        SPEED_M_PER_S,
        sim.dt_s,
        a.steps
    );
    let setup_s = t_setup.elapsed().as_secs_f64();
    let threads = dem::with_threads(a.threads, dem::current_threads)?;
    let every = a.force_every;
    let dt = sim.dt_s;
    let mut samples: Vec<ForceSample> = Vec::with_capacity((a.steps / every + 1) as usize);
    let mut inside_max = 0usize;
    let mut output_s = 0.0;
    let start_step = sim.step;
    let cpu0 = process_cpu_s();
    let t_loop = Instant::now();
    dem::with_threads(a.threads, || {
        // the other workers busy-wait between the step's parallel regions
        dem::with_workers_awake(|| -> anyhow::Result<()> {
            let mut k = 0;
            while k < a.steps {
                // one go up to the next force sample (`run` fuses each step's
                // first half into the previous gather)
                let next = ((k / every + 1) * every).min(a.steps);
                sim.run(next - k)?;
                k = next;
                if k % every == 0 {
                    let t_out = Instant::now();
                    let tool = blade_state(&sim);
                    let (lo, hi) = (tool.lo_m, tool.hi_m);
                    // a centre inside the blade means a sphere went through a face
                    let inside = sim
                        .particles
                        .position_m
                        .iter()
                        .filter(|x| {
                            let x = x.to_array();
                            (0..3).all(|k| x[k] > lo[k] && x[k] < hi[k])
                        })
                        .count();
                    inside_max = inside_max.max(inside);
                    samples.push(ForceSample {
                        step: k,
                        time_s: k as f64 * dt,
                        force_n: tool.load.force_n.to_array(),
                        contacts: tool.load.contacts,
                        blade_x_m: tool.origin_m[0],
                    });
                    output_s += t_out.elapsed().as_secs_f64();
                }
            }
            Ok(())
        })
    })??;
    let wall_s = t_loop.elapsed().as_secs_f64();
    let cpu_s = cpu0.zip(process_cpu_s()).map(|(a, b)| b - a);
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    let steps_done = sim.step - start_step;
    let ps = n as f64 * steps_done as f64 / wall_s;
    if let Some(p) = &a.force_csv {
        write_force_csv(p, &samples)?;
    }
    if a.timings {
        super::print_timings(&sim, output_s);
    }
    let win = window_mean(&samples, WINDOW_S.0, WINDOW_S.1);
    let stage_s = super::stage_seconds(&sim, output_s);
    let readme_windows: Vec<serde_json::Value> = README_WINDOWS_S
        .iter()
        .map(|&(lo, hi)| {
            let m = window_mean(&samples, lo, hi);
            serde_json::json!({
                "t_lo_s": lo, "t_hi_s": hi,
                "mean_fx_n": m.map(|m| m.0[0]), "mean_fy_n": m.map(|m| m.0[1]), "mean_fz_n": m.map(|m| m.0[2]),
            })
        })
        .collect();
    let fx = samples.iter().map(|s| s.force_n[0]);
    let fx_min = fx.clone().fold(f64::INFINITY, f64::min);
    let fx_max = fx.fold(f64::NEG_INFINITY, f64::max);
    let max_jump = samples
        .windows(2)
        .map(|w| (w[1].force_n[0] - w[0].force_n[0]).abs())
        .fold(0.0, f64::max);
    let tool = blade_state(&sim);
    let out = serde_json::json!({
        "soilbin_version": SOILBIN_VERSION,
        "case": "blade",
        "variant": variant.name(),
        "rolling": format!("{:?}", sim.config.models.rolling),
        "sort_every_rebuilds": sim.config.sort_every_rebuilds,
        "particles": n,
        "bed_particles": bed_particles,
        "particles_deleted": deleted,
        "steps": steps_done,
        "threads": threads,
        "dt_s": dt,
        "rayleigh_time_s": sim.rayleigh_time_s,
        "wall_s": wall_s,
        "setup_s": setup_s,
        "particle_steps_per_s": ps,
        "loop_cpu_s": cpu_s,
        // the command-line contract's name (architecture.md) for the same window mean
        "mean_tool_force_x_n": win.map(|w| w.0[0]),
        "mean_fx_window_n": win.map(|w| w.0[0]),
        "mean_fy_window_n": win.map(|w| w.0[1]),
        "mean_fz_window_n": win.map(|w| w.0[2]),
        "window": {"t_lo_s": WINDOW_S.0, "t_hi_s": WINDOW_S.1, "samples": win.map_or(0, |w| w.1)},
        "readme_windows": readme_windows,
        "force_every_steps": every,
        "fx_min_n": fx_min,
        "fx_max_n": fx_max,
        "fx_max_jump_between_samples_n": max_jump,
        "particles_inside_blade_max": inside_max,
        "blade": {
            "origin_start_m": place.origin_m,
            "origin_end_m": tool.origin_m,
            "bed_top_m": place.bed_top_m,
            "speed_m_per_s": SPEED_M_PER_S,
            "stl": stl_source,
        },
        "blade_contacts_end": tool.load.contacts,
        "contacts_end": sim.pair_contacts_touching(),
        "kinetic_energy_end_j": sim.kinetic_energy_j(),
        "peak_rss_mib": peak_rss_mib(),
        "neighbor_rebuilds": sim.rebuilds,
        "data_source": data_source,
        "force_csv": a.force_csv.as_ref().map(|p| p.display().to_string()),
        "stage_s": stage_s,
    });
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let fmt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.1}"));
        println!(
            "blade {} N={} steps={} threads={} dt={:.6e} s wall={:.2} s  {:.3e} particle-steps/s  mean Fx over t in [{}, {}) s = {} N  peak_rss={:.1} MiB",
            variant.name(),
            n,
            steps_done,
            threads,
            dt,
            wall_s,
            ps,
            WINDOW_S.0,
            WINDOW_S.1,
            fmt(win.map(|w| w.0[0])),
            peak_rss_mib()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_rolling_law_is_the_peers_case_law() {
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            blade: BladeArgs,
        }
        let a = <Cli as clap::Parser>::try_parse_from(["blade"])
            .unwrap()
            .blade;
        assert_eq!(a.rolling.model(), dem::RollingModel::RelativeConstantTorque);
        assert_eq!(a.variant, Variant::Soft);
        let edem = <Cli as clap::Parser>::try_parse_from(["blade", "--rolling", "edem"])
            .unwrap()
            .blade;
        assert_eq!(edem.rolling.model(), dem::RollingModel::ConstantTorque);
        assert!(<Cli as clap::Parser>::try_parse_from(["blade", "--rolling", "cdt2"]).is_err());
        assert!(<Cli as clap::Parser>::try_parse_from(["blade", "--rolling", "epsd"]).is_err());
    }

    #[test]
    fn window_mean_uses_half_open_window() {
        let s = |step: u64, t: f64, fx: f64| ForceSample {
            step,
            time_s: t,
            force_n: [fx, 0.0, 2.0 * fx],
            contacts: 0,
            blade_x_m: 0.0,
        };
        let samples = [
            s(1, 0.2, 100.0),
            s(2, 0.3, -1.0),
            s(3, 0.5, -3.0),
            s(4, 0.738, 50.0),
        ];
        let (m, k) = window_mean(&samples, 0.3, 0.738).unwrap();
        assert_eq!(k, 2);
        assert_eq!(m, [-2.0, 0.0, -4.0]);
        assert!(window_mean(&samples, 0.8, 0.9).is_none());
    }
}
