//! Diagnostic for rolling friction in a resting pile: the statics pile of
//! `verify` (216 spheres, 6×6×6 lattice, soft, μ = 0.5, e = 0.2) with a chosen
//! rolling law, printing translational and rotational kinetic energy, the
//! fastest particle and the wall reactions as the pile settles.
//!
//! `cargo run --release -p dem --example rolling_rest -- [--rolling edem|liggghts|epsd|none]
//!  [--mu-r 0.3] [--steps 40000] [--every 2000] [--fraction 0.2] [--n 6]`
//!
//! Environment: `STAGGER=1` drops every second layer shifted by half a spacing
//! (the pile of `statics_pile_rolling`), `ETA=x` sets the elastic–plastic
//! damping ratio (default 0.3), `DUMP=1` lists the twelve particles with the
//! most rotational energy at the end with their touching contacts.

use dem::lattice::JitteredLattice;
use dem::{Interaction, Material, MaterialTable, RollingModel, SimConfig, Simulation};
use glam::DVec3;

/// The verify piles' spheres and lattice: R = 10 mm, 21 mm spacing (1 mm gaps),
/// ±0.2 mm jitter, 0.3 m of headroom in the box.
const RADIUS_M: f64 = 0.01;
const SPACING_M: f64 = 0.021;
const JITTER_M: f64 = 2.0e-4;
const HEADROOM_M: f64 = 0.30;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut rolling = RollingModel::ConstantTorque;
    let mut mu_r = 0.3;
    let mut steps = 40_000u64;
    let mut every = 2000u64;
    let mut fraction = 0.2;
    let mut n = 6usize;
    let args: Vec<String> = std::env::args().skip(1).collect();
    for pair in args.chunks(2) {
        let v = pair.get(1).ok_or("missing value")?;
        match pair[0].as_str() {
            "--rolling" => {
                rolling = match v.as_str() {
                    "edem" => RollingModel::ConstantTorque,
                    "liggghts" => RollingModel::RelativeConstantTorque,
                    "epsd" => RollingModel::ElasticPlastic {
                        damping_ratio: std::env::var("ETA")
                            .ok()
                            .and_then(|v| v.parse().ok())
                            .unwrap_or(0.3),
                    },
                    "none" => {
                        mu_r = 0.0;
                        RollingModel::ConstantTorque
                    }
                    o => return Err(format!("rolling {o}").into()),
                }
            }
            "--mu-r" => mu_r = v.parse()?,
            "--steps" => steps = v.parse()?,
            "--every" => every = v.parse()?,
            "--fraction" => fraction = v.parse()?,
            "--n" => n = v.parse()?,
            o => return Err(format!("unknown option {o}").into()),
        }
    }
    let data = JitteredLattice {
        counts: [n; 3],
        spacing_m: SPACING_M,
        jitter_m: JITTER_M,
        radius_m: RADIUS_M,
        density_kg_per_m3: 2050.0,
        headroom_m: HEADROOM_M,
    }
    .generate(20261212);
    let inter = Interaction {
        restitution: 0.2,
        friction: 0.5,
        rolling_friction: mu_r,
        surface_energy_j_per_m2: 0.0,
    };
    let m = Material::from_shear_modulus("soft", 2050.0, 1e6, 0.3);
    let table = MaterialTable::new(vec![m.clone(), m], inter);
    let mut spheres: Vec<dem::SphereSpec> = data
        .atoms
        .iter()
        .map(|a| dem::SphereSpec::at(a.position_m, 0.5 * a.diameter_m, 0))
        .collect();
    let mut walls = dem::box_walls(data.box_lo_m, data.box_hi_m, 1, true);
    if std::env::var("STAGGER").is_ok() {
        use rand::{RngExt, SeedableRng};
        let s = SPACING_M;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(20261212);
        spheres.clear();
        for k in 0..n {
            let (m, shift) = if k % 2 == 0 { (n, 0.5) } else { (n - 1, 1.0) };
            for j in 0..m {
                for i in 0..m {
                    let mut c = |v: usize, sh: f64| {
                        (v as f64 + sh) * s + rng.random_range(-JITTER_M..JITTER_M)
                    };
                    let x = c(i, shift);
                    let y = c(j, shift);
                    let z = c(k, 0.5);
                    spheres.push(dem::SphereSpec::at(DVec3::new(x, y, z), RADIUS_M, 0));
                }
            }
        }
        let hi = DVec3::new(n as f64 * s, n as f64 * s, n as f64 * s + HEADROOM_M);
        walls = dem::box_walls(DVec3::ZERO, hi, 1, true);
    }
    let cfg = SimConfig {
        rayleigh_fraction: fraction,
        models: dem::ContactModels {
            rolling,
            ..Default::default()
        },
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(cfg, table, &spheres, walls)?;
    let weight: f64 = sim.particles.mass_kg.iter().sum::<f64>() * 9.81;
    println!(
        "dt {:.4e} s, weight {weight:.6} N, model {rolling:?}, mu_r {mu_r}",
        sim.dt_s
    );
    println!("step  KE_trans_J  KE_rot_J  max_v_m/s(id)  max_w_rad/s(id)  pair_touch  wallz/W-1  rebuilds");
    let mut done = 0;
    while done < steps {
        sim.run(every)?;
        done += every;
        let p = &sim.particles;
        let (mut kt, mut kr) = (0.0, 0.0);
        let (mut vmax, mut vid, mut wmax, mut wid) = (0.0f64, 0u32, 0.0f64, 0u32);
        for k in 0..p.len() {
            let v = p.velocity_m_per_s[k];
            let w = p.angular_velocity_rad_per_s[k];
            kt += 0.5 * p.mass_kg[k] * v.length_squared();
            kr += 0.5 * w.length_squared() / p.inv_inertia_per_kg_m2[k];
            if v.length() > vmax {
                vmax = v.length();
                vid = p.id[k];
            }
            if w.length() > wmax {
                wmax = w.length();
                wid = p.id[k];
            }
        }
        let total: DVec3 = sim.wall_force_n.iter().copied().sum();
        println!(
            "{done:6} {kt:.3e} {kr:.3e} {vmax:.3e}({vid}) {wmax:.3e}({wid}) {} {:+.2e} {}",
            sim.pair_contacts_touching(),
            -total.z / weight - 1.0,
            sim.rebuilds
        );
    }
    if std::env::var("DUMP").is_ok() {
        let p = &sim.particles;
        let mut idx: Vec<usize> = (0..p.len()).collect();
        idx.sort_by(|&a, &b| {
            let ka = p.angular_velocity_rad_per_s[a].length_squared() / p.inv_inertia_per_kg_m2[a];
            let kb = p.angular_velocity_rad_per_s[b].length_squared() / p.inv_inertia_per_kg_m2[b];
            kb.partial_cmp(&ka).unwrap()
        });
        for &k in idx.iter().take(12) {
            let touching: Vec<String> = sim
                .contacts
                .pairs
                .iter()
                .filter(|e| e.i as usize == k || e.j as usize == k)
                .filter_map(|e| {
                    let o = if e.i as usize == k { e.j } else { e.i } as usize;
                    let d = p.position_m[k] - p.position_m[o];
                    (d.length() < p.radius_m[k] + p.radius_m[o]).then(|| {
                        let n = d.normalize();
                        format!(
                            "n=({:+.2},{:+.2},{:+.2}) w_o=({:+.2},{:+.2},{:+.2})",
                            n.x,
                            n.y,
                            n.z,
                            p.angular_velocity_rad_per_s[o].x,
                            p.angular_velocity_rad_per_s[o].y,
                            p.angular_velocity_rad_per_s[o].z
                        )
                    })
                })
                .collect();
            let walls = sim
                .contacts
                .walls
                .iter()
                .filter(|e| {
                    e.i as usize == k
                        && sim.walls[e.wall as usize].distance_m(p.position_m[k]) < p.radius_m[k]
                })
                .count();
            let w = p.angular_velocity_rad_per_s[k];
            println!(
                "id {} z {:.4} w ({:+.3},{:+.3},{:+.3}) v {:.2e} walls {walls} pairs {}",
                p.id[k],
                p.position_m[k].z,
                w.x,
                w.y,
                w.z,
                p.velocity_m_per_s[k].length(),
                touching.len()
            );
            for t in touching {
                println!("    {t}");
            }
        }
    }
    Ok(())
}
