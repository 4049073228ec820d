//! Insertion factory and settling: no overlaps (brute force over member
//! spheres), everything inside the region, class fractions honoured,
//! determinism by seed, the packing fractions each method reaches, bad input
//! named by field, and a bed settled under gravity to a kinetic-energy criterion.

use std::time::Instant;

use dem::insert::settle_to_rest;
use dem::insert::{
    insert, Amount, FractionBasis, InsertSpec, Insertion, Method, SettleCriterion, SizeClass,
};
use dem::{box_walls, Interaction, Material, MaterialTable, SimConfig, Simulation};
use glam::DVec3;

fn spheres_spec(
    radius_m: f64,
    side_m: f64,
    amount: Amount,
    method: Method,
    seed: u64,
) -> InsertSpec {
    InsertSpec {
        region_lo_m: DVec3::ZERO,
        region_hi_m: DVec3::splat(side_m),
        classes: vec![SizeClass::sphere(radius_m, 1.0, 0).unwrap()],
        basis: FractionBasis::Volume,
        amount,
        method,
        seed,
    }
}

/// Two- and three-sphere clumps (elongated, so the member test matters).
fn clump_classes() -> Vec<SizeClass> {
    let r = 0.004;
    vec![
        SizeClass::clump(
            &[
                (DVec3::new(-0.6 * r, 0.0, 0.0), r),
                (DVec3::new(0.6 * r, 0.0, 0.0), r),
            ],
            0.6,
            0,
        )
        .unwrap(),
        SizeClass::clump(
            &[
                (DVec3::new(-1.2 * r, 0.0, 0.0), 0.8 * r),
                (DVec3::ZERO, 0.8 * r),
                (DVec3::new(1.2 * r, 0.3 * r, 0.0), 0.8 * r),
            ],
            0.4,
            1,
        )
        .unwrap(),
    ]
}

/// Worst overlap between member spheres of different particles (brute force),
/// and the worst protrusion of a member out of the region (both m, ≤ 0 = fine).
fn worst_overlap_and_protrusion(ins: &Insertion, lo: DVec3, hi: DVec3) -> (f64, f64) {
    let mut owner = Vec::new();
    for (k, p) in ins.placements.iter().enumerate() {
        for _ in &ins.classes[p.class].template.spheres_body {
            owner.push(k);
        }
    }
    let s = ins.member_spheres();
    let mut overlap = f64::NEG_INFINITY;
    let mut protrusion = f64::NEG_INFINITY;
    for a in 0..s.len() {
        let (xa, ra) = s[a];
        protrusion = protrusion
            .max((lo - (xa - ra)).max_element())
            .max(((xa + ra) - hi).max_element());
        for b in a + 1..s.len() {
            if owner[a] != owner[b] {
                overlap = overlap.max(ra + s[b].1 - (xa - s[b].0).length());
            }
        }
    }
    (overlap, protrusion)
}

#[test]
fn random_monodisperse_spheres_reach_0_35_without_overlap() {
    let side_m = 0.2;
    let t = Instant::now();
    let ins = insert(&spheres_spec(
        0.005,
        side_m,
        Amount::PackingFraction(0.35),
        Method::RANDOM,
        7,
    ))
    .unwrap();
    let secs = t.elapsed().as_secs_f64();
    let (overlap, protrusion) =
        worst_overlap_and_protrusion(&ins, DVec3::ZERO, DVec3::splat(side_m));
    println!(
        "{} in {secs:.3} s; worst overlap {overlap:e} m, protrusion {protrusion:e} m",
        ins.summary()
    );
    assert!(
        (ins.packing_fraction - 0.35).abs() < 1e-3,
        "{}",
        ins.packing_fraction
    );
    assert!(overlap <= 0.0, "overlap {overlap} m");
    assert!(protrusion <= 0.0, "protrusion {protrusion} m");
    // Recomputed from the spheres, not taken from the report.
    let solid: f64 = ins
        .sphere_specs()
        .unwrap()
        .iter()
        .map(|s| 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3))
        .sum();
    assert!((solid / side_m.powi(3) - 0.35).abs() < 1e-3);
}

#[test]
fn random_clumps_test_member_spheres_not_bounding_spheres() {
    let (lo, hi) = (DVec3::ZERO, DVec3::new(0.12, 0.12, 0.1));
    let spec = InsertSpec {
        region_lo_m: lo,
        region_hi_m: hi,
        classes: clump_classes(),
        basis: FractionBasis::Volume,
        amount: Amount::PackingFraction(0.3),
        method: Method::RANDOM,
        seed: 11,
    };
    let ins = insert(&spec).unwrap();
    let (overlap, protrusion) = worst_overlap_and_protrusion(&ins, lo, hi);
    // Pairs whose bounding spheres overlap: a bounding-sphere test would have refused them.
    let mut bounding_overlaps = 0;
    for (a, pa) in ins.placements.iter().enumerate() {
        for pb in &ins.placements[a + 1..] {
            let reach = ins.classes[pa.class].template.bounding_radius_m
                + ins.classes[pb.class].template.bounding_radius_m;
            if (pa.position_m - pb.position_m).length() < reach {
                bounding_overlaps += 1;
            }
        }
    }
    println!(
        "{}; worst member overlap {overlap:e} m, protrusion {protrusion:e} m, {bounding_overlaps} pairs with overlapping bounding spheres",
        ins.summary()
    );
    assert!(overlap <= 0.0 && protrusion <= 0.0);
    assert!(bounding_overlaps > 100);
    assert!((ins.packing_fraction - 0.3).abs() < 0.01);
}

#[test]
fn volume_and_number_fractions_are_honoured() {
    let (lo, hi) = (DVec3::ZERO, DVec3::splat(0.12));
    let radii = [0.002, 0.004, 0.006];
    let fractions = [0.2, 0.3, 0.5];
    let classes: Vec<SizeClass> = radii
        .iter()
        .zip(fractions)
        .enumerate()
        .map(|(k, (&r, f))| SizeClass::sphere(r, f, k).unwrap())
        .collect();
    let mut spec = InsertSpec {
        region_lo_m: lo,
        region_hi_m: hi,
        classes,
        basis: FractionBasis::Volume,
        amount: Amount::PackingFraction(0.3),
        method: Method::RANDOM,
        seed: 3,
    };
    let ins = insert(&spec).unwrap();
    let (overlap, protrusion) = worst_overlap_and_protrusion(&ins, lo, hi);
    let vf = ins.volume_fractions();
    println!("{}; volume fractions {vf:?}", ins.summary());
    assert!(overlap <= 0.0 && protrusion <= 0.0);
    for k in 0..3 {
        // Whole particles only: within one particle per class (±1 of class k,
        // and ±1 of each class in the total).
        let one = (ins.classes[k].template.volume_m3
            + ins
                .classes
                .iter()
                .map(|c| c.template.volume_m3)
                .sum::<f64>())
            / ins.solid_volume_m3;
        assert!(
            (vf[k] - fractions[k]).abs() <= one,
            "class {k}: {} vs {}",
            vf[k],
            fractions[k]
        );
        let placed = ins.placements.iter().filter(|p| p.class == k).count();
        assert_eq!(placed, ins.counts[k]);
        // Material per class carried to the specs.
        assert!(ins
            .sphere_specs()
            .unwrap()
            .iter()
            .filter(|s| s.material == k)
            .all(|s| s.radius_m == radii[k]));
    }
    assert!((ins.packing_fraction - 0.3).abs() < 0.005);

    spec.basis = FractionBasis::Number;
    spec.amount = Amount::Count(3001);
    spec.region_hi_m = DVec3::splat(0.2);
    let ins = insert(&spec).unwrap();
    let nf = ins.number_fractions();
    println!("{}; number fractions {nf:?}", ins.summary());
    assert_eq!(ins.placements.len(), 3001);
    for k in 0..3 {
        assert!(
            (nf[k] - fractions[k]).abs() <= 1.0 / 3001.0,
            "class {k}: {}",
            nf[k]
        );
    }
}

#[test]
fn same_seed_same_placements_other_seed_differs() {
    let spec = |seed| InsertSpec {
        region_lo_m: DVec3::ZERO,
        region_hi_m: DVec3::splat(0.08),
        classes: clump_classes(),
        basis: FractionBasis::Volume,
        amount: Amount::Count(300),
        method: Method::RANDOM,
        seed,
    };
    let a = insert(&spec(5)).unwrap();
    let b = insert(&spec(5)).unwrap();
    let c = insert(&spec(6)).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.seed, 5);
    assert_eq!(a.counts, c.counts);
    let moved = a
        .placements
        .iter()
        .zip(&c.placements)
        .filter(|(p, q)| p.position_m != q.position_m && p.orientation != q.orientation)
        .count();
    assert_eq!(moved, a.placements.len());

    let lat = |seed| {
        insert(&InsertSpec {
            method: Method::Lattice {
                jitter_fraction: 0.1,
            },
            amount: Amount::Count(50),
            ..spec(seed)
        })
        .unwrap()
    };
    assert_eq!(lat(5), lat(5));
    assert_ne!(lat(5).placements, lat(6).placements);
}

#[test]
fn clump_orientations_are_uniform_on_so3() {
    // Dilute, so neither walls nor neighbours bias the orientations.
    let spec = InsertSpec {
        region_lo_m: DVec3::ZERO,
        region_hi_m: DVec3::splat(0.4),
        classes: vec![SizeClass {
            fraction: 1.0,
            ..clump_classes().remove(0)
        }],
        basis: FractionBasis::Volume,
        amount: Amount::Count(4000),
        method: Method::RANDOM,
        seed: 1,
    };
    let ins = insert(&spec).unwrap();
    let n = ins.placements.len() as f64;
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        let v: Vec<DVec3> = ins
            .placements
            .iter()
            .map(|p| p.orientation * axis)
            .collect();
        let mean = v.iter().copied().sum::<DVec3>() / n;
        let second = v.iter().map(|u| u * u).sum::<DVec3>() / n;
        // Uniform direction: mean 0 (σ = sqrt(1/3n)), ⟨u_i²⟩ = 1/3 (σ = sqrt(4/45n)).
        let (s1, s2) = ((1.0 / (3.0 * n)).sqrt(), (4.0 / (45.0 * n)).sqrt());
        println!("axis {axis}: mean {mean}, second moments {second}");
        assert!(mean.abs().max_element() < 4.0 * s1, "{mean}");
        assert!(
            (second - DVec3::splat(1.0 / 3.0)).abs().max_element() < 4.0 * s2,
            "{second}"
        );
    }
}

#[test]
fn lattice_with_jitter_is_dense_and_overlap_free() {
    let (lo, hi) = (DVec3::ZERO, DVec3::new(0.2, 0.2, 0.15));
    let r = 0.005;
    let j = 0.05;
    let spec = InsertSpec {
        method: Method::Lattice { jitter_fraction: j },
        region_hi_m: hi,
        ..spheres_spec(r, 0.2, Amount::PackingFraction(0.44), Method::RANDOM, 9)
    };
    let ins = insert(&spec).unwrap();
    let (overlap, protrusion) = worst_overlap_and_protrusion(&ins, lo, hi);
    // Displacement from the nearest lattice site: jittered, but within j·R.
    let spacing = 2.0 * r * (1.0 + j);
    let xs: Vec<f64> = ins.placements.iter().map(|p| p.position_m.z).collect();
    let z0 = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let dev: Vec<f64> = xs
        .iter()
        .map(|z| {
            let s = (z - (r + j * r)) / spacing;
            (s - s.round()).abs() * spacing
        })
        .collect();
    let max_dev = dev.iter().copied().fold(0.0, f64::max);
    println!(
        "{}; worst overlap {overlap:e} m, protrusion {protrusion:e} m, lowest z {z0}, max z jitter {max_dev:e} m",
        ins.summary()
    );
    assert!(overlap <= 0.0 && protrusion <= 0.0);
    assert!((ins.packing_fraction - 0.44).abs() < 1e-3);
    assert!(max_dev <= j * r * (1.0 + 1e-9) && max_dev > 0.5 * j * r);

    // A full lattice of equal spheres: π/6 / (1 + j)³ of the lattice's own box.
    let full = InsertSpec {
        region_hi_m: DVec3::splat(10.0 * spacing),
        amount: Amount::Count(1000),
        ..spec.clone()
    };
    let ins = insert(&full).unwrap();
    let expected = std::f64::consts::PI / 6.0 / (1.0 + j).powi(3);
    println!("full lattice: {}, expected {expected:.4}", ins.summary());
    assert!((ins.packing_fraction - expected).abs() < 1e-9);
    let more = insert(&InsertSpec {
        amount: Amount::Count(1001),
        ..full
    })
    .unwrap_err()
    .to_string();
    assert!(
        more.contains("amount.count") && more.contains("holds 1000"),
        "{more}"
    );

    // Clumps on a lattice: random orientations, bounding spheres keep them apart.
    let clumps = InsertSpec {
        region_lo_m: lo,
        region_hi_m: DVec3::new(0.1, 0.1, 0.2),
        classes: clump_classes(),
        basis: FractionBasis::Volume,
        amount: Amount::Count(200),
        method: Method::Lattice {
            jitter_fraction: 0.2,
        },
        seed: 2,
    };
    let ins = insert(&clumps).unwrap();
    let (overlap, protrusion) = worst_overlap_and_protrusion(&ins, lo, DVec3::new(0.1, 0.1, 0.2));
    println!("lattice clumps: {}", ins.summary());
    assert!(overlap <= 0.0 && protrusion <= 0.0);
    assert_eq!(ins.placements.len(), 200);
}

#[test]
fn bad_input_is_one_line_naming_the_field() {
    let good = spheres_spec(0.005, 0.1, Amount::PackingFraction(0.2), Method::RANDOM, 1);
    let check = |spec: InsertSpec, field: &str| {
        let e = insert(&spec).expect_err(field).to_string();
        println!("{e}");
        assert!(e.contains(field), "{e} should name {field}");
        assert!(!e.contains('\n'), "{e}");
    };
    assert!(insert(&good).is_ok());
    check(
        InsertSpec {
            classes: vec![],
            ..good.clone()
        },
        "classes",
    );
    let mut two = good.clone();
    two.classes.push(SizeClass::sphere(0.003, 0.5, 0).unwrap());
    check(two.clone(), "classes[..].fraction");
    two.classes[0].fraction = f64::NAN;
    check(two.clone(), "classes[0].fraction");
    two.classes[0].fraction = -0.5;
    check(two, "classes[0].fraction");
    check(
        InsertSpec {
            region_hi_m: DVec3::new(0.1, -0.1, 0.1),
            ..good.clone()
        },
        "region_hi_m",
    );
    check(
        InsertSpec {
            region_lo_m: DVec3::new(f64::NAN, 0.0, 0.0),
            ..good.clone()
        },
        "region_lo_m",
    );
    check(
        InsertSpec {
            region_hi_m: DVec3::new(0.1, 0.1, 0.008),
            ..good.clone()
        },
        "classes[0].template",
    );
    check(
        InsertSpec {
            amount: Amount::PackingFraction(0.8),
            ..good.clone()
        },
        "amount.packing_fraction",
    );
    check(
        InsertSpec {
            amount: Amount::Count(0),
            ..good.clone()
        },
        "amount.count",
    );
    check(
        InsertSpec {
            method: Method::Lattice {
                jitter_fraction: -0.1,
            },
            ..good.clone()
        },
        "method.jitter_fraction",
    );
    check(
        InsertSpec {
            method: Method::Random {
                attempts_per_particle: 0,
            },
            ..good.clone()
        },
        "method.attempts_per_particle",
    );
    // Above what random placement reaches: fails within the budget, saying how far it got.
    let e = insert(&InsertSpec {
        amount: Amount::PackingFraction(0.5),
        method: Method::Random {
            attempts_per_particle: 2000,
        },
        ..good.clone()
    })
    .unwrap_err()
    .to_string();
    println!("{e}");
    assert!(e.contains("amount.packing_fraction") && e.contains("packing fraction reached 0.3"));
    assert!(!e.contains('\n'));
    // Lattice too small for the target.
    let e = insert(&InsertSpec {
        amount: Amount::PackingFraction(0.6),
        method: Method::Lattice {
            jitter_fraction: 0.0,
        },
        ..good.clone()
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("amount.packing_fraction") && e.contains("lattice holds"),
        "{e}"
    );
    // Clumps are not spheres.
    let clumps = insert(&InsertSpec {
        classes: clump_classes(),
        amount: Amount::Count(10),
        ..good
    })
    .unwrap();
    let e = clumps.sphere_specs().unwrap_err().to_string();
    assert!(e.contains("classes[0].template"), "{e}");
}

#[test]
fn hundred_thousand_spheres_insert_in_seconds() {
    // 100 000 spheres of R = 5 mm at packing fraction 0.35.
    let volume = 4.0 / 3.0 * std::f64::consts::PI * 0.005f64.powi(3);
    let side_m = (100_000.0 * volume / 0.35f64).cbrt();
    let t = Instant::now();
    let ins = insert(&spheres_spec(
        0.005,
        side_m,
        Amount::Count(100_000),
        Method::RANDOM,
        42,
    ))
    .unwrap();
    let secs = t.elapsed().as_secs_f64();
    println!(
        "100k: {} in {secs:.2} s (side {side_m:.4} m)",
        ins.summary()
    );
    assert_eq!(ins.placements.len(), 100_000);
    assert!((ins.packing_fraction - 0.35).abs() < 1e-3);
    // Spot check against a grid-free test: the last 200 placed against all.
    let s = ins.member_spheres();
    for a in s.len() - 200..s.len() {
        for b in 0..a {
            assert!((s[a].0 - s[b].0).length() >= s[a].1 + s[b].1, "{a} {b}");
        }
    }
}

/// Materials 0 and 1 grains, 2 the walls.
fn settle_materials() -> MaterialTable {
    let grain = Material::from_shear_modulus("grain", 2500.0, 1e7, 0.3);
    let wall = Material::from_shear_modulus("wall", 2500.0, 1e7, 0.3);
    // μ_r = 0: the constant-torque rolling model between particles can keep a
    // pile creeping (open issue), so this test settles without it.
    MaterialTable::new(
        vec![grain.clone(), grain, wall],
        Interaction {
            restitution: 0.3,
            friction: 0.5,
            rolling_friction: 0.0,
            surface_energy_j_per_m2: 0.0,
        },
    )
}

#[test]
fn a_bed_of_spheres_settles_to_the_kinetic_energy_criterion() {
    let (lo, hi) = (DVec3::ZERO, DVec3::new(0.08, 0.08, 0.16));
    let ins = insert(&InsertSpec {
        region_lo_m: lo,
        region_hi_m: hi,
        classes: vec![
            SizeClass::sphere(0.004, 0.5, 0).unwrap(),
            SizeClass::sphere(0.005, 0.5, 0).unwrap(),
        ],
        basis: FractionBasis::Volume,
        amount: Amount::Count(400),
        method: Method::RANDOM,
        seed: 4,
    })
    .unwrap();
    let spheres = ins.sphere_specs().unwrap();
    let walls = box_walls(lo, hi, 2, true);
    let mut sim =
        Simulation::new(SimConfig::default(), settle_materials(), &spheres, walls).unwrap();
    let mass = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.0045f64.powi(3);
    let criterion_j = 1e-4 * mass * 9.81 * 0.0045; // 1e-4 of m g R
    let fall_steps = ((2.0 * hi.z / 9.81).sqrt() / sim.dt_s).ceil() as u64;
    let criterion = SettleCriterion {
        kinetic_energy_per_particle_j: criterion_j,
        check_every_steps: 100,
        min_steps: fall_steps,
        max_steps: 40 * fall_steps,
    };
    let mut peak_ke = 0.0f64;
    let mut probe = Simulation::new(
        SimConfig::default(),
        settle_materials(),
        &spheres,
        box_walls(lo, hi, 2, true),
    )
    .unwrap();
    for _ in 0..fall_steps / 50 {
        probe.run(50).unwrap();
        peak_ke = peak_ke.max(probe.kinetic_energy_j());
    }
    let t = Instant::now();
    let rep = settle_to_rest(&mut sim, &criterion).unwrap();
    let top = sim
        .particles
        .position_m
        .iter()
        .map(|x| x.z)
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "{}; settled: {rep:?} in {:.2} s wall; dt {:e} s; peak KE while falling {peak_ke:.3e} J; criterion {criterion_j:.3e} J; top sphere z {top:.4} m",
        ins.summary(),
        t.elapsed().as_secs_f64(),
        sim.dt_s
    );
    // Rough bed density: solid volume over floor area × highest sphere top.
    let top_surface = (0..sim.particles.len())
        .map(|k| sim.particles.position_m[k].z + sim.particles.radius_m[k])
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "bed packing fraction (solid / (area x highest top)) {:.3}",
        ins.solid_volume_m3 / (hi.x * hi.y * top_surface)
    );
    assert!(rep.kinetic_energy_per_particle_j < criterion_j);
    assert_eq!(rep.kinetic_energy_j, sim.kinetic_energy_j());
    assert_eq!(rep.bodies, 400);
    assert!(peak_ke / 400.0 > 1e3 * criterion_j, "the bed really fell");
    // Settled, not stuck where it was inserted: a bed at ~0.55 packing is
    // far lower than the 0.16 m region filled at 0.14.
    assert!(top < 0.09, "top {top}");

    // The same run with a step limit too small: a clear error naming max_steps.
    let mut short = Simulation::new(
        SimConfig::default(),
        settle_materials(),
        &spheres,
        box_walls(lo, hi, 2, true),
    )
    .unwrap();
    let e = settle_to_rest(
        &mut short,
        &SettleCriterion {
            max_steps: fall_steps,
            ..criterion
        },
    )
    .unwrap_err()
    .to_string();
    println!("{e}");
    assert!(
        e.contains("max_steps") && e.contains("kinetic energy per particle"),
        "{e}"
    );
}

#[test]
fn a_bed_of_clumps_settles_to_the_kinetic_energy_criterion() {
    let (lo, hi) = (DVec3::ZERO, DVec3::new(0.07, 0.07, 0.12));
    let ins = insert(&InsertSpec {
        region_lo_m: lo,
        region_hi_m: hi,
        classes: clump_classes(),
        basis: FractionBasis::Volume,
        amount: Amount::PackingFraction(0.2),
        method: Method::RANDOM,
        seed: 8,
    })
    .unwrap();
    let scene = ins.scene(box_walls(lo, hi, 2, true));
    assert!(scene.spheres.is_empty());
    assert_eq!(scene.clumps.len(), ins.placements.len());
    assert_eq!(scene.clump_templates.len(), 2);
    let bodies = ins.placements.len();
    let mut sim = Simulation::from_scene(SimConfig::default(), settle_materials(), scene).unwrap();
    // Criterion 1e-4 m g R for the lighter clump (R = its bounding radius).
    let light = &ins.classes[1].template;
    let criterion_j = 1e-4 * 2500.0 * light.volume_m3 * 9.81 * light.bounding_radius_m;
    let fall_steps = ((2.0 * hi.z / 9.81).sqrt() / sim.dt_s).ceil() as u64;
    let criterion = SettleCriterion {
        kinetic_energy_per_particle_j: criterion_j,
        check_every_steps: 100,
        min_steps: fall_steps,
        max_steps: 40 * fall_steps,
    };
    let z0: f64 = sim.clumps.position_m.iter().map(|x| x.z).sum::<f64>() / bodies as f64;
    let t = Instant::now();
    let rep = settle_to_rest(&mut sim, &criterion).unwrap();
    let z1: f64 = sim.clumps.position_m.iter().map(|x| x.z).sum::<f64>() / bodies as f64;
    println!(
        "{}; settled: {rep:?} in {:.2} s wall; dt {:e} s; criterion {criterion_j:.3e} J; mean clump z {z0:.4} -> {z1:.4} m",
        ins.summary(),
        t.elapsed().as_secs_f64(),
        sim.dt_s
    );
    assert_eq!(rep.bodies, bodies);
    assert!(rep.kinetic_energy_per_particle_j < criterion_j);
    assert!(z1 < 0.6 * z0, "the bed fell: {z0} -> {z1}");
}

#[test]
fn scene_places_members_where_the_insertion_put_them() {
    let (lo, hi) = (DVec3::ZERO, DVec3::splat(0.08));
    let mut classes = vec![SizeClass::sphere(0.003, 0.4, 0).unwrap()];
    classes.push(SizeClass {
        fraction: 0.6,
        ..clump_classes().remove(1)
    });
    let ins = insert(&InsertSpec {
        region_lo_m: lo,
        region_hi_m: hi,
        classes,
        basis: FractionBasis::Volume,
        amount: Amount::PackingFraction(0.3),
        method: Method::RANDOM,
        seed: 21,
    })
    .unwrap();
    let scene = ins.scene(box_walls(lo, hi, 2, true));
    assert_eq!(scene.spheres.len(), ins.counts[0]);
    assert_eq!(scene.clumps.len(), ins.counts[1]);
    assert_eq!(scene.clump_templates.len(), 1);
    assert!(scene
        .spheres
        .iter()
        .all(|s| s.material == 0 && s.radius_m == 0.003));
    assert!(scene
        .clumps
        .iter()
        .all(|c| c.material == 1 && c.template == 0));
    let specs = ins.clump_specs();
    assert!(specs
        .iter()
        .zip(&ins.placements)
        .all(|(c, p)| c.template == p.class
            && c.position_m == p.position_m
            && c.orientation == p.orientation));
    // The engine's member spheres (its own body → world convention) are the
    // insertion's, and it sees no overlap.
    let sim = Simulation::from_scene(SimConfig::default(), settle_materials(), scene).unwrap();
    let mine = ins.member_spheres();
    assert_eq!(sim.particles.len(), mine.len());
    let p = &sim.particles;
    let worst_miss = (0..p.len())
        .map(|k| {
            mine.iter()
                .filter(|m| m.1 == p.radius_m[k])
                .map(|m| (m.0 - p.position_m[k]).length())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    let worst = sim.worst_pair_overlap().map_or(f64::NEG_INFINITY, |w| w.2);
    println!(
        "{}; worst member position mismatch {worst_miss:e} m, engine's worst overlap fraction {worst:e}",
        ins.summary()
    );
    assert!(worst_miss < 1e-12);
    assert!(worst <= 1e-9);
}
