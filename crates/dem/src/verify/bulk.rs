//! Many-particle checks: energy conservation of an elastic frictionless gas,
//! wall reactions of a pile at rest (without and with rolling friction, under
//! each rolling law), and determinism (thread count, restart).

use glam::DVec3;
use rand::RngExt;
use rand::SeedableRng;

use super::check::Check;
use crate::checkpoint;
use crate::lattice::JitteredLattice;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{SimConfig, Simulation};
use crate::wall::box_walls;

/// Seed of every random set-up in this module (recorded in the check names' docs).
pub const SEED: u64 = 20261212;

/// Sphere radius of the lattice piles and the determinism case.
const RADIUS_M: f64 = 0.01;
/// Sphere density of the lattice piles and the determinism case.
const DENSITY_KG_PER_M3: f64 = 2050.0;
/// Lattice spacing: a 1 mm gap between neighbours, so nothing touches at the start.
const SPACING_M: f64 = 0.021;
/// Jitter half-width per coordinate, so the columns buckle instead of standing.
const JITTER_M: f64 = 2.0e-4;
/// Free space above the lattice inside the box.
const HEADROOM_M: f64 = 0.30;

/// An `n_side`³ jittered lattice of the spheres above (seeded with [`SEED`]).
fn cubic_lattice(n_side: usize) -> crate::data_file::DataFile {
    JitteredLattice {
        counts: [n_side; 3],
        spacing_m: SPACING_M,
        jitter_m: JITTER_M,
        radius_m: RADIUS_M,
        density_kg_per_m3: DENSITY_KG_PER_M3,
        headroom_m: HEADROOM_M,
    }
    .generate(SEED)
}

pub fn energy_gas() -> Vec<Check> {
    let r = 0.005;
    let spacing = 0.03;
    let n_side = 10;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(SEED);
    let mut spheres = Vec::new();
    for k in 0..n_side {
        for j in 0..n_side {
            for i in 0..n_side {
                let x = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * spacing;
                let v = DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                ) * 0.5;
                spheres.push(SphereSpec {
                    velocity_m_per_s: v,
                    ..SphereSpec::at(x, r, 0)
                });
            }
        }
    }
    let inter = Interaction {
        restitution: 1.0,
        friction: 0.0,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    };
    let m = Material::new("elastic", 2500.0, 1e7, 0.3);
    let table = MaterialTable::new(vec![m.clone(), m], inter);
    let lx = n_side as f64 * spacing;
    let cfg = SimConfig {
        rayleigh_fraction: 0.05,
        gravity_m_per_s2: DVec3::ZERO,
        skin_m: 0.2 * r,
        ..SimConfig::default()
    };
    let walls = box_walls(DVec3::ZERO, DVec3::splat(lx), 1, false);
    let mut sim = Simulation::new(cfg, table, &spheres, walls).expect("valid gas");
    let e0 = sim.kinetic_energy_j() + sim.elastic_energy_j();
    let mut worst = 0.0f64;
    let mut collisions_seen = 0usize;
    for k in 0..10_000 {
        sim.step_once().expect("stable gas");
        if k % 10 == 0 {
            let e = sim.kinetic_energy_j() + sim.elastic_energy_j();
            worst = worst.max((e - e0).abs() / e0);
            collisions_seen += sim.pair_contacts_touching();
        }
    }
    vec![
        Check::abs(
            "energy_gas_conservation",
            "max |E(t) - E0| / E0 over 10 000 steps, 1000 spheres, e = 1, mu = 0, dt = 0.05 T_R",
            "1",
            0.0,
            worst,
            1e-4,
        ),
        // guards against a vacuous pass: the gas must actually collide
        Check::abs(
            "energy_gas_collisions_sampled",
            "touching pairs summed over samples (must be > 0: the gas collides)",
            "1",
            1.0,
            (collisions_seen > 0) as u8 as f64,
            0.0,
        ),
    ]
}

pub fn statics_pile() -> Vec<Check> {
    let data = cubic_lattice(6);
    let inter = Interaction {
        restitution: 0.2,
        friction: 0.5,
        // without rolling friction; the piles with it are `statics_pile_rolling`
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    };
    let m = Material::from_shear_modulus("soft", 2050.0, 1e6, 0.3);
    let table = MaterialTable::new(vec![m.clone(), m], inter);
    let spheres: Vec<SphereSpec> = data
        .atoms
        .iter()
        .map(|a| SphereSpec::at(a.position_m, 0.5 * a.diameter_m, 0))
        .collect();
    let walls = box_walls(data.box_lo_m, data.box_hi_m, 1, true);
    let mut sim =
        Simulation::new(SimConfig::default(), table, &spheres, walls).expect("valid pile");
    let weight: f64 = sim.particles.mass_kg.iter().sum::<f64>() * 9.81;
    let mut steps = 0;
    // settle, then require rest: kinetic energy below 1e-9 of the pile's m g R
    while steps < 40_000 {
        sim.run(500).expect("stable pile");
        steps += 500;
        if steps >= 3000 && sim.kinetic_energy_j() < 1e-9 * weight * 0.01 {
            break;
        }
    }
    let total: DVec3 = sim.wall_force_n.iter().copied().sum();
    vec![
        Check::rel(
            "statics_pile_wall_reaction",
            "sum of wall reactions (downward) = weight of 216 spheres at rest",
            "N",
            weight,
            -total.z,
            1e-3,
        ),
        Check::abs(
            "statics_pile_horizontal_reaction",
            "|horizontal sum of wall reactions| / weight",
            "1",
            0.0,
            total.truncate().length() / weight,
            1e-3,
        ),
    ]
}

/// Spheres of the statics pile with rolling friction: six layers of the 6×6
/// lattice, every second layer a 5×5 one shifted by half a spacing in x and y,
/// so the spheres drop into the pockets of the layer below (inclined contacts
/// that need friction and rolling resistance to hold, not vertical columns).
fn staggered_pile() -> (Vec<SphereSpec>, Vec<crate::wall::Wall>) {
    let s = SPACING_M;
    let r = RADIUS_M;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(SEED);
    let mut spheres = Vec::new();
    for k in 0..6 {
        let (n, shift) = if k % 2 == 0 { (6, 0.5) } else { (5, 1.0) };
        for j in 0..n {
            for i in 0..n {
                let mut c =
                    |v: usize, sh: f64| (v as f64 + sh) * s + rng.random_range(-JITTER_M..JITTER_M);
                let x = c(i, shift);
                let y = c(j, shift);
                let z = c(k, 0.5);
                spheres.push(SphereSpec::at(DVec3::new(x, y, z), r, 0));
            }
        }
    }
    let hi = DVec3::new(6.0 * s, 6.0 * s, 6.0 * s + HEADROOM_M);
    (spheres, box_walls(DVec3::ZERO, hi, 1, true))
}

/// Rest criterion of the rolling-friction statics checks: kinetic energy below
/// 1e-9 of the pile's weight × sphere radius, J per N·m.
pub const REST_KE_PER_WEIGHT_RADIUS: f64 = 1e-9;

/// A pile with rolling friction (μ_r = 0.3 between particles and on the walls)
/// comes to rest under EDEM's constant torque and under the elastic–plastic law:
/// the wall reactions then carry its weight and the kinetic energy falls below
/// [`REST_KE_PER_WEIGHT_RADIUS`].
pub fn statics_pile_rolling() -> Vec<Check> {
    use crate::material::RollingModel;
    let mut rows = Vec::new();
    // The elastic–plastic law runs at 0.1 T_R: at the default 0.2 T_R this pile
    // keeps a KE ~ 1e-9..1e-7 J vibration under it and also with mu_r = 0 (a
    // time-step limit of the tangential/rotational modes of spheres with up to 8
    // contacts, not of the rolling law: at 0.15 and 0.1 T_R both rest; the EDEM
    // law rests at 0.2 T_R because sticking locks those rotations);
    // docs/rolling-friction.md.
    for (label, model, rayleigh_fraction, max_steps) in [
        ("edem", RollingModel::ConstantTorque, 0.2, 40_000),
        (
            "elastic_plastic",
            RollingModel::ElasticPlastic { damping_ratio: 0.3 },
            0.1,
            80_000,
        ),
    ] {
        let inter = Interaction {
            restitution: 0.2,
            friction: 0.5,
            rolling_friction: 0.3,
            surface_energy_j_per_m2: 0.0,
        };
        let m = Material::from_shear_modulus("soft", 2050.0, 1e6, 0.3);
        let table = MaterialTable::new(vec![m.clone(), m], inter);
        let (spheres, walls) = staggered_pile();
        let cfg = SimConfig {
            models: crate::contact::ContactModels {
                rolling: model,
                ..Default::default()
            },
            rayleigh_fraction,
            ..SimConfig::default()
        };
        let mut sim = Simulation::new(cfg, table, &spheres, walls).expect("valid pile");
        let weight: f64 = sim.particles.mass_kg.iter().sum::<f64>() * 9.81;
        let rest = REST_KE_PER_WEIGHT_RADIUS * weight * RADIUS_M;
        let mut steps = 0;
        while steps < max_steps {
            sim.run(500).expect("stable pile");
            steps += 500;
            if steps >= 3000 && sim.kinetic_energy_j() < rest {
                break;
            }
        }
        let total: DVec3 = sim.wall_force_n.iter().copied().sum();
        let n = sim.particles.len();
        rows.push(Check::rel(
            &format!("statics_pile_rolling_{label}_wall_reaction"),
            &format!(
                "sum of wall reactions (downward) = weight of {n} spheres at rest, mu_r = 0.3"
            ),
            "N",
            weight,
            -total.z,
            1e-3,
        ));
        rows.push(Check::abs(
            &format!("statics_pile_rolling_{label}_horizontal_reaction"),
            "|horizontal sum of wall reactions| / weight",
            "1",
            0.0,
            total.truncate().length() / weight,
            1e-3,
        ));
        rows.push(Check::abs(
            &format!("statics_pile_rolling_{label}_kinetic_energy"),
            &format!(
                "kinetic energy / (weight x R) at the end ({steps} steps at {rayleigh_fraction} T_R, at most {max_steps})"
            ),
            "1",
            0.0,
            sim.kinetic_energy_j() / (weight * RADIUS_M),
            REST_KE_PER_WEIGHT_RADIUS,
        ));
        // guard: the staggered layers must have dropped into a pile (inclined
        // contacts), not stood as columns (one contact below each sphere)
        let per_sphere = 2.0 * sim.pair_contacts_touching() as f64 / n as f64;
        rows.push(Check::abs(
            &format!("statics_pile_rolling_{label}_contacts_per_sphere_above_3"),
            &format!("touching pair contacts per sphere = {per_sphere:.2} (must exceed 3)"),
            "1",
            1.0,
            (per_sphere > 3.0) as u8 as f64,
            0.0,
        ));
    }
    rows
}

/// A small cohesive settle (4096 spheres, JKR + rolling friction) for the
/// determinism checks.
fn determinism_case() -> Simulation {
    determinism_case_of(Cohesion::Jkr, crate::material::RollingModel::ConstantTorque)
}

/// Whether the spheres of the determinism case stick to each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cohesion {
    None,
    /// JKR, surface energy 1.2 J/m² between particles (walls non-cohesive).
    Jkr,
}

/// The 16³ lattice dropped into an open-top box: soft spheres (G = 1e6 Pa,
/// ν = 0.3), e = 0.4, μ = 0.4, μ_r = 0.2, walls of the same material, skin
/// 2 mm, dt = 0.2 T_R. Without cohesion the pairs run the batched contact
/// kernel (EDEM and relative-spin rolling), with it the scalar law.
fn determinism_case_of(cohesion: Cohesion, rolling: crate::material::RollingModel) -> Simulation {
    let data = cubic_lattice(16);
    let shear_modulus_pa = 1e6;
    let poisson = 0.3;
    let particle =
        Material::from_shear_modulus("particle", DENSITY_KG_PER_M3, shear_modulus_pa, poisson);
    let wall = Material::from_shear_modulus("wall", DENSITY_KG_PER_M3, shear_modulus_pa, poisson);
    let base = Interaction {
        restitution: 0.4,
        friction: 0.4,
        rolling_friction: 0.2,
        surface_energy_j_per_m2: 0.0,
    };
    let mut table = MaterialTable::new(vec![particle, wall], base);
    if cohesion == Cohesion::Jkr {
        table.set_interaction(
            0,
            0,
            Interaction {
                surface_energy_j_per_m2: 1.2,
                ..base
            },
        );
    }
    let spheres: Vec<SphereSpec> = data
        .atoms
        .iter()
        .map(|a| SphereSpec::at(a.position_m, 0.5 * a.diameter_m, 0))
        .collect();
    let cfg = SimConfig {
        models: crate::contact::ContactModels {
            rolling,
            ..Default::default()
        },
        skin_m: 0.002,
        gravity_m_per_s2: DVec3::new(0.0, 0.0, -9.81),
        rayleigh_fraction: 0.2,
        ..SimConfig::default()
    };
    let walls = box_walls(data.box_lo_m, data.box_hi_m, 1, true);
    Simulation::new(cfg, table, &spheres, walls).expect("valid case")
}

/// The batched-kernel cases of the determinism checks: (label, cohesion, rolling, steps).
fn batched_cases() -> [(&'static str, Cohesion, crate::material::RollingModel, u64); 2] {
    use crate::material::RollingModel;
    [
        (
            "_batched_edem",
            Cohesion::None,
            RollingModel::ConstantTorque,
            BATCHED_STEPS,
        ),
        (
            "_batched_relative_rolling",
            Cohesion::None,
            RollingModel::RelativeConstantTorque,
            BATCHED_STEPS,
        ),
    ]
}

/// Long enough for the soft lattice to land and form contacts.
const BATCHED_STEPS: u64 = 600;

fn differing_bytes(a: &[u8], b: &[u8]) -> f64 {
    let d = a.iter().zip(b).filter(|(x, y)| x != y).count() + a.len().abs_diff(b.len());
    d as f64
}

/// Run `sim()` for `steps` steps on a pool of `threads` threads: (state bytes,
/// touching pairs at the end).
fn run_on_threads(
    threads: usize,
    sim: impl Fn() -> Simulation + Sync,
    steps: u64,
) -> (Vec<u8>, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        let mut sim = sim();
        sim.run(steps).expect("stable");
        (sim.state_bytes(), sim.pair_contacts_touching())
    })
}

pub fn determinism_threads() -> Vec<Check> {
    let run = |threads: usize| run_on_threads(threads, determinism_case, 300);
    let (one, contacts) = run(1);
    let (two, _) = run(2);
    let (three, _) = run(3);
    let mut rows = vec![
        Check::abs(
            "determinism_threads_1_vs_2",
            "bytes of the state that differ after 300 steps, 1 vs 2 threads",
            "bytes",
            0.0,
            differing_bytes(&one, &two),
            0.0,
        ),
        Check::abs(
            "determinism_threads_1_vs_3",
            "bytes of the state that differ after 300 steps, 1 vs 3 threads",
            "bytes",
            0.0,
            differing_bytes(&one, &three),
            0.0,
        ),
        Check::abs(
            "determinism_threads_contacts_present",
            "touching pairs at the end (must be > 0 for the check to mean anything)",
            "1",
            1.0,
            (contacts > 0) as u8 as f64,
            0.0,
        ),
    ];
    for (label, cohesion, model, steps) in batched_cases() {
        let run = |threads: usize| {
            run_on_threads(threads, || determinism_case_of(cohesion, model), steps)
        };
        let (one, contacts) = run(1);
        let (two, _) = run(2);
        rows.push(Check::abs(
            &format!("determinism_threads{label}_1_vs_2"),
            &format!("bytes of the state that differ after {steps} steps, 1 vs 2 threads"),
            "bytes",
            0.0,
            differing_bytes(&one, &two),
            0.0,
        ));
        rows.push(Check::abs(
            &format!("determinism_threads{label}_contacts_present"),
            "touching pairs at the end (must be > 0 for the check to mean anything)",
            "1",
            1.0,
            (contacts > 0) as u8 as f64,
            0.0,
        ));
    }
    rows
}

pub fn determinism_restart() -> Vec<Check> {
    use crate::material::RollingModel;
    let mut rows = Vec::new();
    let scalar = [
        ("", Cohesion::Jkr, RollingModel::ConstantTorque, 300),
        (
            "_elastic_plastic_rolling",
            Cohesion::Jkr,
            RollingModel::ElasticPlastic { damping_ratio: 0.3 },
            300,
        ),
    ];
    for (label, cohesion, model, steps) in scalar.into_iter().chain(batched_cases()) {
        let mut straight = determinism_case_of(cohesion, model);
        straight.run(steps).expect("stable");
        let mut first = determinism_case_of(cohesion, model);
        first.run(steps / 2).expect("stable");
        let dir =
            std::env::temp_dir().join(format!("soilbin-verify-{}{label}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let path = dir.join("restart.ckpt");
        checkpoint::save(&first, &path).expect("write checkpoint");
        drop(first);
        let mut resumed = checkpoint::load(&path).expect("read checkpoint");
        let _ = std::fs::remove_dir_all(&dir);
        resumed.run(steps - steps / 2).expect("stable");
        rows.push(Check::abs(
            &format!("determinism_restart{label}"),
            &format!(
                "bytes that differ: checkpoint at step {} + resume to {steps} vs uninterrupted {steps}",
                steps / 2
            ),
            "bytes",
            0.0,
            differing_bytes(&straight.state_bytes(), &resumed.state_bytes()),
            0.0,
        ));
    }
    rows
}
