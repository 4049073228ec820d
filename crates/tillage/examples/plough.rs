//! A plate ploughing through a few thousand clumps: two- and three-sphere
//! clumps are inserted at random (seeded), settle under gravity to a
//! kinetic-energy criterion,
//! then a vertical steel plate descends into it at 0.15 m/s and advances at
//! 0.83 m/s (the paper's speeds). Writes a .pvd series with the particles and
//! the moving mesh (ParaView: open `plough.pvd`) and `plough.csv` with the
//! force and torque on the plate over time.
//!
//! `cargo run --release -p tillage --example plough -- [--out DIR] [--clumps N] [--every STEPS]`

use std::path::PathBuf;
use std::time::Instant;

use dem::clump::ClumpSpec;
use dem::insert::{
    insert, settle_to_rest, Amount, FractionBasis, InsertSpec, Method, SettleCriterion, SizeClass,
};
use dem::output::{DiagnosticsCsv, VtkSeries};
use dem::sim::Scene;
use dem::tool::{Axis, MotionSegment, Pose, ToolSpec};
use dem::{box_walls, Interaction, Material, MaterialTable, SimConfig, Simulation};
use geometry::TriangleMesh;
use glam::DVec3;

const SEED: u64 = 2025_1885;

fn top_of(sim: &Simulation) -> f64 {
    (0..sim.particles.len())
        .map(|k| sim.particles.position_m[k].z + sim.particles.radius_m[k])
        .fold(0.0, f64::max)
}

type AnyError = Box<dyn std::error::Error + Send + Sync>;

fn main() -> Result<(), AnyError> {
    // in a pool of its own, with the other workers kept awake between the
    // step's parallel regions (as `soilbin bench` does): stepping from outside
    // a pool hands every region to the pool and sleeps on it (docs/dem.md)
    dem::with_threads(None, || dem::with_workers_awake(run))?
}

fn run() -> Result<(), AnyError> {
    let mut out = PathBuf::from("out/plough");
    let mut target_clumps = 3000usize;
    let mut every = 200u64;
    let args: Vec<String> = std::env::args().skip(1).collect();
    for pair in args.chunks(2) {
        let v = pair
            .get(1)
            .ok_or_else(|| format!("{} needs a value", pair[0]))?;
        match pair[0].as_str() {
            "--out" => out = v.into(),
            "--clumps" => target_clumps = v.parse()?,
            "--every" => every = v.parse()?,
            other => return Err(format!("unknown option {other}").into()),
        }
    }
    std::fs::create_dir_all(&out)?;

    // soil-like clumps (soft, to keep the example quick) and a steel plate
    let soil = Material::new("soil", 2600.0, 5e6, 0.3);
    let steel = Material::new("steel", 7800.0, 5e7, 0.3);
    let materials = MaterialTable::new(
        vec![soil, steel],
        Interaction {
            restitution: 0.4,
            friction: 0.5,
            rolling_friction: 0.1,
            surface_energy_j_per_m2: 0.0,
        },
    );
    // two- and three-sphere clumps, half of the volume each, placed at random
    // (seeded) in the lower part of the box up to a packing fraction of 0.3
    let r = 0.004;
    let (lx, ly, fill_h) = (0.40, 0.16, 0.12);
    let classes = vec![
        SizeClass::clump(
            &[
                (DVec3::new(-0.4 * r, 0.0, 0.0), r),
                (DVec3::new(0.4 * r, 0.0, 0.0), r),
            ],
            0.5,
            0,
        )?,
        SizeClass::clump(
            &[
                (DVec3::new(0.0, 0.0, 0.0), r),
                (DVec3::new(0.9 * r, 0.0, 0.0), 0.8 * r),
                (DVec3::new(0.0, 0.9 * r, 0.0), 0.8 * r),
            ],
            0.5,
            0,
        )?,
    ];
    let insertion = insert(&InsertSpec {
        region_lo_m: DVec3::ZERO,
        region_hi_m: DVec3::new(lx, ly, fill_h),
        classes,
        basis: FractionBasis::Volume,
        amount: Amount::Count(target_clumps),
        method: Method::RANDOM,
        seed: SEED,
    })?;
    eprintln!("{}", insertion.summary());
    let walls = box_walls(DVec3::ZERO, DVec3::new(lx, ly, fill_h + 0.2), 1, true);
    let config = SimConfig::default();
    let mut sim = Simulation::from_scene(
        config.clone(),
        materials.clone(),
        insertion.scene(walls.clone()),
    )?;
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "{} clumps ({} spheres), dt = {:.3e} s ({:.2} T_R), seed {SEED}",
        sim.clumps.len(),
        sim.particles.len(),
        sim.dt_s,
        sim.dt_s / sim.rayleigh_time_s
    );

    // settle until the bed is nearly at rest: 1e-4 m g R per clump
    let t0 = Instant::now();
    let clump_mass = sim.clumps.mass_kg[0];
    let fall_steps = ((2.0 * fill_h / 9.81).sqrt() / sim.dt_s) as u64;
    let report = settle_to_rest(
        &mut sim,
        &SettleCriterion {
            kinetic_energy_per_particle_j: 1e-4 * clump_mass * 9.81 * r,
            check_every_steps: 250,
            min_steps: fall_steps,
            max_steps: 100_000,
        },
    )?;
    eprintln!(
        "settled in {} steps ({:.2} s simulated, {:.1} s wall), KE per clump {:.2e} J",
        report.steps,
        report.time_s,
        t0.elapsed().as_secs_f64(),
        report.kinetic_energy_per_particle_j
    );
    eprintln!("bed top at {:.4} m", top_of(&sim));
    let top = (0..sim.particles.len())
        .map(|k| sim.particles.position_m[k].z + sim.particles.radius_m[k])
        .fold(0.0, f64::max);

    // the plate: 1 cm thick, 8 cm wide, 12 cm tall, its lower edge 1 cm above the bed;
    // descend to half the bed depth, then advance until its front is 10 cm from the end
    let (px, py, pz) = (0.01, 0.08, 0.12);
    let plate = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::new(px, py, pz))?;
    let start = DVec3::new(0.05, 0.5 * (ly - py), top + 0.01);
    let tool = ToolSpec {
        name: "plate".into(),
        mesh: plate,
        material: 1,
        pose: Pose::at(start),
        // the middle of the lower edge: the point whose depth and travel we prescribe
        reference_point_local_m: DVec3::new(0.5 * px, 0.5 * py, 0.0),
        segments: vec![
            MotionSegment::translate_until(DVec3::new(0.0, 0.0, -0.15), Axis::Z, 0.5 * top),
            MotionSegment::translate_until(
                DVec3::new(0.83, 0.0, 0.0),
                Axis::X,
                lx - 0.1 - 0.5 * px,
            ),
        ],
    };
    // rebuild with the tool from the settled state (same particles, same velocities)
    let mut scene = Scene {
        clump_templates: sim.clumps.templates.clone(),
        walls,
        tools: vec![tool],
        ..Scene::default()
    };
    for c in 0..sim.clumps.len() {
        scene.clumps.push(ClumpSpec {
            template: sim.clumps.template[c] as usize,
            position_m: sim.clumps.position_m[c],
            orientation: sim.clumps.orientation[c],
            velocity_m_per_s: sim.clumps.velocity_m_per_s[c],
            angular_velocity_rad_per_s: sim.clumps.angular_velocity_rad_per_s[c],
            material: 0,
        });
    }
    let mut config = config;
    config.dt_s = Some(sim.dt_s);
    let mut sim = Simulation::from_scene(config, materials, scene)?;
    let mut vtk = VtkSeries::new(&out, "plough")?;
    let mut csv = DiagnosticsCsv::create(&out.join("plough.csv"), &sim)?;
    vtk.write_frame(&sim)?;
    csv.record(&sim)?;
    let t0 = Instant::now();
    let mut steps = 0u64;
    while !sim.tools[0].finished() {
        // whole runs up to the next CSV row (`run` fuses the steps), one step
        // at a time near the end of the schedule so that the run stops on the
        // step the plate does
        let near_end = sim.tools[0].time_left_s() < 20.0 * sim.dt_s;
        let to_row = 10 - steps % 10;
        let to_frame = if every == 0 {
            u64::MAX
        } else {
            every - steps % every
        };
        let chunk = if near_end { 1 } else { to_row.min(to_frame) };
        sim.run(chunk)?;
        steps += chunk;
        if steps.is_multiple_of(10) {
            csv.record(&sim)?;
        }
        if steps.is_multiple_of(every) {
            vtk.write_frame(&sim)?;
        }
    }
    vtk.write_frame(&sim)?;
    csv.record(&sim)?;
    let wall = t0.elapsed().as_secs_f64();
    eprintln!(
        "ploughed {steps} steps ({:.3} s simulated) in {wall:.1} s wall ({:.3e} particle-steps/s); last plate force {:.2?} N",
        steps as f64 * sim.dt_s,
        steps as f64 * sim.particles.len() as f64 / wall,
        sim.tools[0].load.force_n.to_array()
    );
    eprint!("{}", sim.timers.table());
    eprintln!(
        "wrote {} and {}",
        vtk.pvd_path().display(),
        out.join("plough.csv").display()
    );
    Ok(())
}
