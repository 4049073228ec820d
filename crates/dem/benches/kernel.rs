//! Criterion benchmark of the contact kernel alone: the batched law over one
//! full batch of touching sphere pairs (both batched rolling laws) and the
//! scalar law on the same pairs, in contacts per second.
//!
//! The inputs sit in L1, so this measures the arithmetic alone, free of the
//! memory traffic of a whole step (docs/dem.md, Benchmark). The pairs mimic a
//! settled bed: overlaps up to 1 % of R, sticking and sliding contacts, spin
//! everywhere. The scalar law sees the same 64 pairs every iteration, so its
//! branches are better predicted here than in a real step.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dem::contact::batch::{BatchInput, BatchRolling, PairBatch, LANES};
use dem::contact::{evaluate, ContactHistory, ContactModels};
use dem::material::mix;
use dem::{Interaction, Material, RollingModel};
use glam::DVec3;
use rand::{RngExt, SeedableRng};

fn vec3(rng: &mut rand_pcg::Pcg64, s: f64) -> DVec3 {
    DVec3::new(
        rng.random_range(-s..s),
        rng.random_range(-s..s),
        rng.random_range(-s..s),
    )
}

fn inputs() -> Vec<BatchInput> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    (0..LANES)
        .map(|_| {
            let n = vec3(&mut rng, 1.0).normalize();
            let r = 0.01;
            let d = n * (2.0 * r - rng.random_range(1e-6..1e-4));
            BatchInput {
                separation_m: d,
                distance2_m2: d.length_squared(),
                radius_i_m: r,
                radius_j_m: r,
                mass_i_kg: 0.0105,
                mass_j_kg: 0.0105,
                velocity_i_m_per_s: vec3(&mut rng, 0.05),
                velocity_j_m_per_s: vec3(&mut rng, 0.05),
                omega_i_rad_per_s: vec3(&mut rng, 2.0),
                omega_j_rad_per_s: vec3(&mut rng, 2.0),
                // from well inside the Coulomb cone to far beyond it
                tangential_m: vec3(&mut rng, 1e-5),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let soil = Material::new("soil", 2500.0, 1e6, 0.3);
    let p = mix(
        &soil,
        &soil,
        &Interaction {
            restitution: 0.3,
            friction: 0.5,
            rolling_friction: 0.1,
            surface_energy_j_per_m2: 0.0,
        },
    );
    let dt = 3.07e-4;
    let pairs = inputs();
    let mut full = PairBatch::default();
    for (l, x) in pairs.iter().enumerate() {
        full.push(x, &p, l as u32, 0);
    }
    let mut g = c.benchmark_group("contact_kernel");
    g.throughput(Throughput::Elements(LANES as u64));
    for (name, law) in [
        ("batched_edem_rolling", BatchRolling::Edem),
        ("batched_relative_rolling", BatchRolling::Relative),
    ] {
        let mut batch = full.clone();
        g.bench_function(name, |b| {
            b.iter(|| {
                // the same start every time (evaluate overwrites the history)
                batch.tangential_m = full.tangential_m;
                batch.evaluate(dt, law);
                batch.force_i_n[0][0]
            })
        });
    }
    for (name, rolling) in [
        ("scalar_edem_rolling", RollingModel::ConstantTorque),
        (
            "scalar_relative_rolling",
            RollingModel::RelativeConstantTorque,
        ),
    ] {
        let models = ContactModels {
            rolling,
            ..ContactModels::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sum = DVec3::ZERO;
                for x in &pairs {
                    let old = ContactHistory {
                        tangential_m: x.tangential_m,
                        ..Default::default()
                    };
                    // the kinematics are part of the batched kernel, so time them here too
                    let (f, _) = evaluate(&p, &models, &x.kinematics(), &old, dt);
                    sum += f.force_i_n;
                }
                sum
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
