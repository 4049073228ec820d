//! `soilbin bench blade`: the `blade` case of `shared/peers/`. The settled bed
//! (`data/bed.data`, 24 795 spheres) in its 1.197 × 0.609 m box, the box blade of
//! `data/blade.stl` (0.03 × 0.2 × 0.4 m) placed exactly as the peers' `run.sh`
//! places it, the spheres in its start slot deleted exactly as LIGGGHTS's
//! `region slot` + `delete_atoms` does, then +0.83 m/s in x for 2400 steps.
//! Reports throughput and the force of the particles on the blade every
//! 10 steps, with its mean over the peers' reference window.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use dem::data_file::DataFile;
use dem::settle::{self, Variant};
use dem::tool::{Axis, MotionSegment, Pose, ToolSpec};

use super::{peak_rss_mib, peers_dir, SOILBIN_VERSION};

/// Steps of the peers' run (0.738 s at dt = 3.07373e-4 s).
pub const STEPS: u64 = 2400;
pub const SPEED_M_PER_S: f64 = 0.83;
/// Lower edge of the blade below the bed top.
pub const DEPTH_M: f64 = 0.15;
/// Rear face (−x side) of the blade at the start.
pub const REAR_X_M: f64 = 0.15;
/// Blade box, x (thickness) × y (width) × z (height).
pub const BLADE_SIZE_M: [f64; 3] = [0.03, 0.2, 0.4];
/// `run.sh` clears a slot 10.5 mm (R + 0.5 mm) beyond every blade face but the top.
pub const SLOT_MARGIN_M: f64 = 0.0105;
/// The peers README's reference window for the mean blade force (steady ploughing).
pub const WINDOW_S: (f64, f64) = (0.3, 0.738);
/// The windows of `blade_force.py` (the README's blade force table).
pub const README_WINDOWS_S: [(f64, f64); 2] = [(0.1, 0.3), (0.5, 0.74)];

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
    #[arg(long, default_value = "soft")]
    variant: String,
    /// Rolling friction: liggghts (the peers' case law, LIGGGHTS cdt: relative spin,
    /// R*, no torsion part; default) or edem (constant torque on each body's own
    /// spin, lever R_i ~ 2 R*: twice the case's limit torque, and a static regime).
    #[arg(long, default_value = "liggghts")]
    rolling: String,
    /// Settled bed data file (default: shared/peers/data/bed.data).
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
    /// Blade STL (default: shared/peers/data/blade.stl; without it the same box is built in code).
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

/// `format!("{x:.6}")` read back: what `run.sh` does to the bed top and the blade origin.
fn round6(x: f64) -> f64 {
    format!("{x:.6}").parse().expect("a formatted f64 parses")
}

/// Blade origin (lower rear corner, −x −y −z) and the slot of spheres to delete.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub bed_top_m: f64,
    pub origin_m: [f64; 3],
    pub slot_lo_m: [f64; 3],
    pub slot_hi_m: [f64; 3],
}

/// `run.sh blade`: ZTOP = max(z + R) to 6 decimals, BY0 = LY/2 − 0.1 and
/// BZ0 = ZTOP − depth to 6 decimals; the slot is the blade ± 0.0105 m up to the
/// box top. Same f64 operations in the same order, so the bounds are bit-equal
/// to the ones LIGGGHTS reads.
pub fn placement(bed: &DataFile) -> Placement {
    let top = bed
        .atoms
        .iter()
        .map(|a| a.position_m.z + 0.5 * a.diameter_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let bed_top_m = round6(top);
    let ly = bed.box_hi_m.y - bed.box_lo_m.y;
    let bx0 = REAR_X_M;
    let by0 = round6(bed.box_lo_m.y + ly / 2.0 - 0.1);
    let bz0 = round6(bed_top_m - DEPTH_M);
    let r = SLOT_MARGIN_M;
    let [tx, wy, _] = BLADE_SIZE_M;
    Placement {
        bed_top_m,
        origin_m: [bx0, by0, bz0],
        slot_lo_m: [bx0 - r, by0 - r, bz0 - r],
        slot_hi_m: [bx0 + tx + r, by0 + wy + r, bed.box_hi_m.z],
    }
}

/// LAMMPS `region block` membership: inclusive on every bound.
fn in_slot(x: [f64; 3], p: &Placement) -> bool {
    (0..3).all(|k| x[k] >= p.slot_lo_m[k] && x[k] <= p.slot_hi_m[k])
}

/// The bed without the spheres whose centre lies in the slot; returns the deleted count.
pub fn clear_slot(bed: &mut DataFile, p: &Placement) -> usize {
    let before = bed.atoms.len();
    bed.atoms.retain(|a| !in_slot(a.position_m.to_array(), p));
    before - bed.atoms.len()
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
    let default = peers_dir().map(|d| d.join("data/blade.stl"));
    let path = stl
        .map(Path::to_path_buf)
        .or(default.filter(|p| p.is_file()));
    let (mesh, source) = match path {
        Some(p) => (
            // the mesh error already names the file and its cause: one line
            geometry::read_stl(&p).map_err(|e| anyhow::anyhow!("stl: {e}"))?,
            p.display().to_string(),
        ),
        None => (
            geometry::TriangleMesh::axis_aligned_box([0.0; 3].into(), BLADE_SIZE_M.into())?,
            "built-in box 0.03 x 0.2 x 0.4 m".to_string(),
        ),
    };
    let (lo, hi) = mesh.bounds();
    let (lo, hi) = (lo.to_array(), hi.to_array());
    if (0..3).any(|k| lo[k].abs() > 1e-9 || (hi[k] - BLADE_SIZE_M[k]).abs() > 1e-9) {
        bail!(
            "stl: {source} spans {lo:?} .. {hi:?} m; the peers' blade is the box [0, 0, 0] .. {BLADE_SIZE_M:?} m (run.sh's slot assumes it)"
        );
    }
    for w in mesh.warnings() {
        eprintln!("warning: blade mesh: {w:?}");
    }
    Ok((mesh, source))
}

/// The simulation with the blade as tool 0: the bed as in `settle::build` (the
/// peers' skin, gravity, dt = 0.2 T_R, open-top box walls of material 1).
fn build(
    bed: &DataFile,
    variant: Variant,
    mut config: dem::SimConfig,
    tool: ToolSpec,
) -> anyhow::Result<dem::Simulation> {
    if let Some(a) = bed
        .atoms
        .iter()
        .find(|a| (a.density_kg_per_m3 - settle::DENSITY_KG_PER_M3).abs() > 1e-9)
    {
        bail!(
            "invalid atom {} density: {} (this case expects {})",
            a.id,
            a.density_kg_per_m3,
            settle::DENSITY_KG_PER_M3
        );
    }
    let spheres = bed
        .atoms
        .iter()
        .map(|a| dem::SphereSpec::at(a.position_m, 0.5 * a.diameter_m, 0))
        .collect();
    config.skin_m = 0.002;
    config.gravity_m_per_s2 = [0.0, 0.0, -9.81].into();
    let scene = dem::sim::Scene {
        spheres,
        walls: dem::box_walls(bed.box_lo_m, bed.box_hi_m, 1, true),
        tools: vec![tool],
        ..Default::default()
    };
    Ok(dem::Simulation::from_scene(
        config,
        settle::materials(variant),
        scene,
    )?)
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

/// The rolling law named on the command line. The peers' case specifies
/// LIGGGHTS' `cdt` (limit torque mu_r R* |F_n| on the relative spin), which is
/// soilbin's `RelativeConstantTorque`; EDEM's law has the lever R_i ~ 2 R*.
fn rolling_model(name: &str) -> anyhow::Result<dem::RollingModel> {
    Ok(match name {
        "liggghts" => dem::RollingModel::RelativeConstantTorque,
        "edem" => dem::RollingModel::ConstantTorque,
        other => bail!("invalid rolling: '{other}' (expected liggghts or edem)"),
    })
}

pub fn run(a: BladeArgs) -> anyhow::Result<()> {
    let variant = Variant::parse(&a.variant)?;
    if a.force_every == 0 {
        bail!("invalid force-every: 0 (must be at least 1)");
    }
    let rolling = rolling_model(&a.rolling)?;
    let t_setup = Instant::now();
    let data_path = match &a.data {
        Some(p) => p.clone(),
        None => peers_dir()
            .map(|d| d.join("data/bed.data"))
            .filter(|p| p.is_file())
            .context("data: shared/peers/data/bed.data not found (pass --data FILE or set SOILBIN_PEERS)")?,
    };
    let mut bed = dem::data_file::read(&data_path)?;
    let bed_particles = bed.atoms.len();
    let place = placement(&bed);
    let deleted = clear_slot(&mut bed, &place);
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
    let mut sim = dem::with_threads(a.threads, || build(&bed, variant, cfg, tool))?
        .with_context(|| format!("building the blade case from {}", data_path.display()))?;
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    sim.warnings.clear();
    let n = sim.particles.len();
    eprintln!(
        "blade {}: bed {} spheres ({}), {} deleted in the slot, N = {}; blade origin {:?} m (bed top {} m), {} m/s in x; dt = {:.6e} s, {} steps",
        variant.name(),
        bed_particles,
        data_path.display(),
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
    let mut stage_s = serde_json::Map::new();
    for st in dem::timing::STAGES {
        let v = if st == dem::timing::Stage::Output {
            output_s
        } else {
            sim.timers.seconds(st)
        };
        stage_s.insert(st.name().to_string(), serde_json::json!(v));
    }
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
        "data_source": data_path.display().to_string(),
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
    use dem::data_file::Atom;

    fn atom(id: u64, x: f64, y: f64, z: f64) -> Atom {
        Atom {
            id,
            atom_type: 1,
            diameter_m: 0.02,
            density_kg_per_m3: 2050.0,
            position_m: [x, y, z].into(),
        }
    }

    #[test]
    fn placement_and_slot_follow_run_sh() {
        // top sphere at z = 0.2775 -> bed top 0.2875, blade bottom 0.1375
        let mut bed = DataFile {
            box_lo_m: [0.0; 3].into(),
            box_hi_m: [1.197, 0.609, 0.615].into(),
            atoms: vec![
                atom(1, 0.5, 0.1, 0.2775),
                // on the slot's inclusive x bound 0.15 - 0.0105 and inside in y, z: deleted
                atom(2, 0.15 - 0.0105, 0.3, 0.2),
                // just outside the slot's lower z bound 0.1375 - 0.0105: kept
                atom(3, 0.16, 0.3, 0.1269),
                // inside, among the top spheres: deleted
                atom(4, 0.16, 0.3, 0.2775),
                // outside in y (slot 0.194 .. 0.415): kept
                atom(5, 0.16, 0.4151, 0.2),
            ],
        };
        let p = placement(&bed);
        assert_eq!(p.bed_top_m, 0.2875);
        assert_eq!(p.origin_m, [0.15, 0.2045, 0.1375]);
        assert_eq!(p.slot_hi_m[2], 0.615);
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-15);
        assert!(
            close(p.slot_lo_m, [0.1395, 0.194, 0.127]),
            "{:?}",
            p.slot_lo_m
        );
        assert!(
            close(p.slot_hi_m, [0.1905, 0.415, 0.615]),
            "{:?}",
            p.slot_hi_m
        );
        assert_eq!(clear_slot(&mut bed, &p), 2);
        let kept: Vec<u64> = bed.atoms.iter().map(|a| a.id).collect();
        assert_eq!(kept, vec![1, 3, 5]);
    }

    #[test]
    fn peers_bed_loses_the_185_spheres_liggghts_deletes() {
        // the shipped bed; LIGGGHTS logs "Deleted 185 atoms, new total = 24610"
        // tests run in crates/cli: the peers sit beside the repository
        let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/peers");
        let Some(dir) = peers_dir().or(Some(beside).filter(|d| d.join("data/bed.data").is_file()))
        else {
            eprintln!("shared/peers not found: skipped");
            return;
        };
        let mut bed = dem::data_file::read(&dir.join("data/bed.data")).unwrap();
        assert_eq!(bed.atoms.len(), 24_795);
        let p = placement(&bed);
        assert_eq!(p.bed_top_m, 0.287547); // bed.data.info's ZTOP
        assert_eq!(clear_slot(&mut bed, &p), 185);
        assert_eq!(bed.atoms.len(), 24_610);
    }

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
        assert_eq!(
            rolling_model(&a.rolling).unwrap(),
            dem::RollingModel::RelativeConstantTorque
        );
        assert_eq!(
            rolling_model("edem").unwrap(),
            dem::RollingModel::ConstantTorque
        );
        assert!(rolling_model("cdt2").is_err());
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
