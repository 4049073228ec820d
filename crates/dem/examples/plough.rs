//! A plate ploughing through a few thousand clumps: the bed is built on a
//! jittered lattice of two- and three-sphere clumps, settles under gravity,
//! then a vertical steel plate descends into it at 0.15 m/s and advances at
//! 0.83 m/s (the paper's speeds). Writes a .pvd series with the particles and
//! the moving mesh (ParaView: open `plough.pvd`) and `plough.csv` with the
//! force and torque on the plate over time.
//!
//! `cargo run --release -p dem --example plough -- [--out DIR] [--clumps N] [--every STEPS]`

use std::path::PathBuf;
use std::time::Instant;

use dem::clump::ClumpSpec;
use dem::output::{DiagnosticsCsv, VtkSeries};
use dem::sim::Scene;
use dem::tool::{Axis, MotionSegment, Pose, ToolSpec};
use dem::{box_walls, Interaction, Material, MaterialTable, SimConfig, Simulation};
use geometry::{ClumpTemplate, TriangleMesh};
use glam::{DQuat, DVec3};
use rand::{RngExt, SeedableRng};

const SEED: u64 = 2025_1885;

fn top_of(sim: &Simulation) -> f64 {
    (0..sim.particles.len())
        .map(|k| sim.particles.position_m[k].z + sim.particles.radius_m[k])
        .fold(0.0, f64::max)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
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
            rolling_friction: 0.0,
            surface_energy_j_per_m2: 0.0,
        },
    );
    let r = 0.004;
    let templates = vec![
        ClumpTemplate::new(&[
            (DVec3::new(-0.4 * r, 0.0, 0.0), r),
            (DVec3::new(0.4 * r, 0.0, 0.0), r),
        ])?,
        ClumpTemplate::new(&[
            (DVec3::new(0.0, 0.0, 0.0), r),
            (DVec3::new(0.9 * r, 0.0, 0.0), 0.8 * r),
            (DVec3::new(0.0, 0.9 * r, 0.0), 0.8 * r),
        ])?,
    ];
    let spacing = 2.0
        * templates
            .iter()
            .map(|t| t.bounding_radius_m)
            .fold(0.0, f64::max)
        * 1.02;
    let (lx, ly) = (0.40, 0.16);
    let (nx, ny) = ((lx / spacing) as usize, (ly / spacing) as usize);
    let nz = target_clumps.div_ceil(nx * ny);
    let lz = (nz as f64 + 1.0) * spacing + 0.1;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(SEED);
    let mut clumps = Vec::new();
    'fill: for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                if clumps.len() == target_clumps {
                    break 'fill;
                }
                let centre = DVec3::new(
                    (i as f64 + 0.5) * spacing,
                    (j as f64 + 0.5) * spacing,
                    (k as f64 + 0.5) * spacing,
                );
                let axis = DVec3::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                );
                let q = DQuat::from_axis_angle(
                    axis.try_normalize().unwrap_or(DVec3::Z),
                    rng.random::<f64>() * std::f64::consts::TAU,
                );
                clumps.push(ClumpSpec::at(clumps.len() % 2, centre, q, 0));
            }
        }
    }
    let walls = box_walls(DVec3::ZERO, DVec3::new(lx, ly, lz), 1, true);
    let config = SimConfig::default();
    let mut sim = Simulation::from_scene(
        config.clone(),
        materials.clone(),
        Scene {
            clump_templates: templates.clone(),
            clumps,
            walls: walls.clone(),
            ..Scene::default()
        },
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

    // settle until the bed is nearly at rest
    let t0 = Instant::now();
    let mut settle_steps = 0u64;
    loop {
        sim.run(500)?;
        settle_steps += 500;
        let ke_per_clump = sim.kinetic_energy_j() / sim.clumps.len() as f64;
        if ke_per_clump < 1e-8 || settle_steps >= 40_000 {
            eprintln!(
                "settled {settle_steps} steps ({:.2} s simulated) in {:.1} s wall, KE/clump {ke_per_clump:.2e} J",
                sim.time_s,
                t0.elapsed().as_secs_f64()
            );
            break;
        }
    }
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
        clump_templates: templates,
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
        sim.step_once()?;
        steps += 1;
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
