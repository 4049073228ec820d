//! Tests of the step pipeline: history across rebuilds, the one-material
//! shortcut, fused runs against single steps, and the same bits on any
//! thread count and block order.

use super::*;
use crate::clump::NO_CLUMP;
use crate::material::{Interaction, Material, MaterialTable};
use glam::DQuat;

/// One frictional, non-cohesive grain material of shear modulus `g_pa`.
fn grain_table(g_pa: f64) -> MaterialTable {
    MaterialTable::new(
        vec![Material::new("grain", 2500.0, g_pa, 0.3)],
        Interaction {
            restitution: 0.5,
            friction: 0.5,
            rolling_friction: 0.1,
            surface_energy_j_per_m2: 0.0,
        },
    )
}

/// Two pressed spheres sheared against each other, plus a third far away.
fn sheared_pair() -> Simulation {
    let table = grain_table(1e8);
    let r = 0.01;
    let spheres = [
        SphereSpec {
            // approaching (the contact lasts ~27 steps) and shearing
            velocity_m_per_s: DVec3::new(0.05, 0.01, 0.0),
            ..SphereSpec::at(DVec3::new(0.3, 0.0, 0.0), r, 0)
        },
        SphereSpec::at(DVec3::new(0.3 + 2.0 * r - 1e-6, 0.0, 0.0), r, 0),
        SphereSpec::at(DVec3::new(0.0, 0.0, 0.0), r, 0),
    ];
    let cfg = SimConfig {
        gravity_m_per_s2: DVec3::ZERO,
        ..SimConfig::default()
    };
    Simulation::new(cfg, table, &spheres, vec![]).unwrap()
}

fn history_of(sim: &Simulation, a: u32, b: u32) -> DVec3 {
    let ids = &sim.particles.id;
    for (k, e) in sim.contacts.pairs.iter().enumerate() {
        let (x, y) = (ids[e.i as usize], ids[e.j as usize]);
        if (x, y) == (a, b) {
            return sim.contacts.pair_history[k].tangential_m;
        }
        if (x, y) == (b, a) {
            return -sim.contacts.pair_history[k].tangential_m;
        }
    }
    panic!("pair {a}-{b} not in the contact list");
}

#[test]
fn tangential_history_survives_rebuild_and_resort() {
    let mut sim = sheared_pair();
    sim.run(8).unwrap();
    let before = history_of(&sim, 0, 1);
    assert!(
        before.length() > 0.0,
        "the shear must have loaded the spring"
    );
    // a rebuild with a re-sort changes the index order of the store here
    sim.rebuild_neighbors_and_sort();
    assert_eq!(history_of(&sim, 0, 1), before);
    // and the contact continues exactly as without the rebuild
    let mut reference = sheared_pair();
    reference.run(8).unwrap();
    sim.run(5).unwrap();
    reference.run(5).unwrap();
    for id in 0..3 {
        let (a, b) = (sim.index_of(id), reference.index_of(id));
        assert_eq!(
            sim.particles.position_m[a],
            reference.particles.position_m[b]
        );
        assert_eq!(
            sim.particles.angular_velocity_rad_per_s[a],
            reference.particles.angular_velocity_rad_per_s[b]
        );
    }
    assert_eq!(history_of(&sim, 0, 1), history_of(&reference, 0, 1));
}

/// A jittered column of spheres dropping into a box: contacts, walls and
/// several neighbour rebuilds within a few hundred steps.
fn falling_column() -> Simulation {
    falling_column_of(grain_table(1e6), |_| 0)
}

/// [`falling_column`] with its materials: sphere k is of `material(k)`.
fn falling_column_of(table: MaterialTable, material: impl Fn(u32) -> usize) -> Simulation {
    let mut spheres = Vec::new();
    for k in 0..160u32 {
        let (a, b, c) = (k % 4, (k / 4) % 4, k / 16);
        // a fixed, irregular jitter and size spread (no RNG needed)
        let jitter = 1e-3 * ((k * 7919 % 13) as f64 / 13.0 - 0.5);
        let r = 0.009 + 0.0004 * (k % 5) as f64;
        spheres.push(SphereSpec::at(
            DVec3::new(
                0.015 + 0.0235 * a as f64 + jitter,
                0.015 + 0.0235 * b as f64 - jitter,
                0.012 + 0.0235 * c as f64,
            ),
            r,
            material(k),
        ));
    }
    let walls = crate::wall::box_walls(DVec3::ZERO, DVec3::new(0.105, 0.105, 0.5), 0, true);
    Simulation::new(SimConfig::default(), table, &spheres, walls).unwrap()
}

/// With one particle material the batch takes the pair parameters once per
/// batch; with two (here identical) materials it takes them per contact.
/// Both must give the same bits.
#[test]
fn one_material_shortcut_gives_the_bits_of_per_contact_parameters() {
    let one = grain_table(1e6);
    let grain = one.materials[0].clone();
    let mut twin = grain.clone();
    twin.name = "grain twin".into();
    let two = MaterialTable::new(vec![grain, twin], one.interactions[0]);
    let mut a = falling_column();
    let mut b = falling_column_of(two, |k| (k % 3 == 0) as usize);
    a.run(600).unwrap();
    b.run(600).unwrap();
    assert!(a.pair_contacts_touching() > 100);
    let bits = |s: &Simulation| {
        let p = &s.particles;
        let v: Vec<[u64; 3]> = p
            .position_m
            .iter()
            .chain(&p.velocity_m_per_s)
            .chain(&p.angular_velocity_rad_per_s)
            .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
            .collect();
        v
    };
    assert_eq!(bits(&a), bits(&b));
}

/// `make()` run for `steps` by `run` and by single steps; both must have
/// rebuilt and touched (at least `touching` pairs at the end).
fn run_and_single_steps(
    make: impl Fn() -> Simulation,
    steps: u64,
    touching: usize,
) -> (Simulation, Simulation) {
    let (mut fused, mut single) = (make(), make());
    fused.run(steps).unwrap();
    for _ in 0..steps {
        single.step_once().unwrap();
    }
    assert!(
        fused.rebuilds > 3,
        "the case must rebuild ({} rebuilds)",
        fused.rebuilds
    );
    let n = fused.pair_contacts_touching();
    assert!(n > touching, "{n} pair contacts");
    (fused, single)
}

#[test]
fn fused_run_gives_the_bits_of_single_steps() {
    let (fused, single) = run_and_single_steps(falling_column, 1000, 100);
    assert_eq!(fused.state_bytes(), single.state_bytes());
    assert_eq!(fused.kinetic_energy_j(), single.kinetic_energy_j());
}

/// Spheres in a scattered store order that is never re-sorted, so many
/// pairs cross contact blocks by every route (`neighbor::j_share_route`):
/// one, two and three threads must give the same bits. The order is a
/// hashed shuffle, so a particle's neighbours lie in any blocks and many
/// particles get three or more shares by one route (with two, the order of
/// the additions could not show). Blocks of 256 particles are done so fast
/// that a second thread seldom takes one before the first thread has done
/// the blocks before it, so the test also runs the blocks last to first.
#[test]
fn unsorted_store_gives_the_same_bits_on_any_thread_count() {
    let make = || {
        let mut spheres = Vec::new();
        let n = 12 * 12 * 14;
        for m in 0..n {
            let (a, b, c) = (m % 12, (m / 12) % 12, m / 144);
            let jitter = 1e-3 * ((m * 7919 % 13) as f64 / 13.0 - 0.5);
            spheres.push(SphereSpec::at(
                DVec3::new(
                    0.012 + 0.0205 * a as f64 + jitter,
                    0.012 + 0.0205 * b as f64 - jitter,
                    0.012 + 0.0205 * c as f64,
                ),
                0.009 + 0.0003 * (m % 5) as f64,
                0,
            ));
        }
        let walls = crate::wall::box_walls(DVec3::ZERO, DVec3::new(0.25, 0.25, 0.5), 0, true);
        let config = SimConfig {
            sort_every_rebuilds: 0,
            ..SimConfig::default()
        };
        let mut sim = Simulation::new(config, grain_table(1e6), &spheres, walls).unwrap();
        // scramble the store (set-up sorts it by cell): sorted by a hash of k
        let mut order: Vec<u32> = (0..n as u32).collect();
        order.sort_by_key(|&k| {
            (k as u64 + 1)
                .wrapping_mul(0x9e37_79b9_7f4a_7c15)
                .rotate_left(29)
        });
        sim.particles
            .permute(&order, &mut crate::particles::PermuteScratch::default());
        sim.rebuild_neighbors();
        sim
    };
    let run = |threads: usize, reverse_blocks: bool| {
        crate::with_threads(Some(threads), || {
            let mut sim = make();
            sim.reverse_blocks = reverse_blocks;
            sim.run(600).unwrap();
            // the j side as the last contact stage used it
            let slotted = sim.adjacency.j_live.len();
            (sim.state_bytes(), sim.pair_contacts_touching(), slotted)
        })
        .unwrap()
    };
    let (one, touching, _) = run(1, false);
    let (two, _, slotted) = run(2, false);
    let (three, _, _) = run(3, false);
    // a schedule that threads rarely take on so small a system
    let (backwards, _, _) = run(1, true);
    assert!(touching > 1000, "{touching} touching pairs");
    assert!(slotted > 50, "{slotted} buffered pairs with j-side slots");
    assert!(
        one == two && one == three,
        "the bits depend on the thread count"
    );
    assert!(
        one == backwards,
        "the bits depend on the order of the blocks"
    );
}

/// Two- and three-sphere clumps and free spheres falling into a box, spun
/// at the start (rotation, contacts between clumps, rebuilds with re-sorts).
fn falling_clumps() -> Simulation {
    let pair = ClumpTemplate::new(&[
        (DVec3::new(-0.004, 0.0, 0.0), 0.006),
        (DVec3::new(0.004, 0.0, 0.0), 0.005),
    ])
    .unwrap();
    let triple = ClumpTemplate::new(&[
        (DVec3::new(-0.005, 0.0, 0.0), 0.005),
        (DVec3::new(0.0, 0.004, 0.0), 0.005),
        (DVec3::new(0.005, 0.0, 0.001), 0.004),
    ])
    .unwrap();
    let mut clumps = Vec::new();
    let mut spheres = Vec::new();
    for k in 0..72u32 {
        let (a, b, c) = (k % 3, (k / 3) % 3, k / 9);
        let x = DVec3::new(
            0.02 + 0.026 * a as f64 + 1e-3 * (k % 5) as f64,
            0.02 + 0.026 * b as f64,
            0.02 + 0.026 * c as f64,
        );
        if k % 6 == 5 {
            spheres.push(SphereSpec::at(x, 0.007, 0));
            continue;
        }
        let q = DQuat::from_euler(glam::EulerRot::XYZ, 0.3 * k as f64, 0.7, -0.2 * k as f64);
        clumps.push(ClumpSpec {
            angular_velocity_rad_per_s: DVec3::new(3.0, -2.0, 1.0 + (k % 4) as f64),
            ..ClumpSpec::at((k % 2) as usize, x, q, 0)
        });
    }
    let walls = crate::wall::box_walls(DVec3::ZERO, DVec3::new(0.1, 0.1, 0.5), 0, true);
    let config = SimConfig {
        sort_every_rebuilds: 2,
        ..SimConfig::default()
    };
    Simulation::from_scene(
        config,
        grain_table(1e6),
        Scene {
            spheres,
            clump_templates: vec![pair, triple],
            clumps,
            walls,
            ..Scene::default()
        },
    )
    .unwrap()
}

/// `run` leaves the members' velocities to the next step's first half
/// (and the spheres' first half leaves members alone): the same bits as
/// single steps, members included.
#[test]
fn fused_run_gives_the_bits_of_single_steps_with_clumps() {
    let (fused, single) = run_and_single_steps(falling_clumps, 1500, 50);
    assert_eq!(fused.state_bytes(), single.state_bytes());
    assert_eq!(
        fused.particles.velocity_m_per_s,
        single.particles.velocity_m_per_s
    );
    assert_eq!(
        fused.particles.angular_velocity_rad_per_s,
        single.particles.angular_velocity_rad_per_s
    );
    // after a run, every member moves with its body: v = v_c + ω × r
    let (p, c) = (&fused.particles, &fused.clumps);
    let mut members = 0;
    for k in 0..p.len() {
        let b = p.clump[k];
        if b == NO_CLUMP {
            continue;
        }
        let b = b as usize;
        let omega = c.angular_velocity_rad_per_s[b];
        let rigid = c.velocity_m_per_s[b] + omega.cross(p.position_m[k] - c.position_m[b]);
        let v = p.velocity_m_per_s[k];
        assert!(
            (v - rigid).length() <= 1e-9 * (1e-3 + rigid.length()),
            "member {k}: v {v}, body {rigid}"
        );
        assert_eq!(p.angular_velocity_rad_per_s[k], omega, "member {k}");
        members += 1;
    }
    assert!(members > 100, "{members} members");
}

/// `run_until` stops after the first step at whose end its condition holds,
/// with the bits (member velocities included) of single steps.
#[test]
fn run_until_stops_where_told_with_the_bits_of_single_steps() {
    let (mut until, mut single) = (falling_clumps(), falling_clumps());
    let done = until.run_until(5000, |s| s.step == 1234).unwrap();
    assert_eq!((done, until.step), (1234, 1234));
    for _ in 0..1234 {
        single.step_once().unwrap();
    }
    assert_eq!(until.state_bytes(), single.state_bytes());
    assert_eq!(
        until.particles.velocity_m_per_s,
        single.particles.velocity_m_per_s
    );
    // and without a stop it runs every step
    assert_eq!(until.run_until(7, |_| false).unwrap(), 7);
    assert_eq!(until.step, 1241);
    // the stage timers count each step's work once
    let w = until.timers.work;
    assert_eq!(w.steps, 1241);
    assert_eq!(w.sphere_steps, 1241 * until.particles.len() as u64);
    assert_eq!(w.clump_steps, 1241 * until.clumps.len() as u64);
    assert!(w.pair_candidate_steps > 0 && w.wall_candidate_steps > 0);
}

/// After a run with cell sorts the clumps are numbered in the order their
/// first members appear in the store, and `setup_order` still lists them as
/// the scene gave them (by template, here).
#[test]
fn clumps_are_renumbered_in_store_order_and_keep_their_setup_order() {
    let mut sim = falling_clumps();
    // the scene's clumps: bodies k = 0..72 but every sixth, template k % 2
    let templates_at_setup: Vec<u32> = (0..72).filter(|k| k % 6 != 5).map(|k| k % 2).collect();
    sim.run(1500).unwrap();
    assert!(sim.rebuilds >= 4, "{} rebuilds", sim.rebuilds);
    let c = &sim.clumps;
    let mut seen = vec![false; c.len()];
    let mut next = 0;
    for &k in &sim.particles.clump {
        if k != NO_CLUMP && !seen[k as usize] {
            assert_eq!(k as usize, next, "clump numbers follow the store");
            seen[k as usize] = true;
            next += 1;
        }
    }
    assert_eq!(next, c.len());
    assert!(
        c.first_member_id.windows(2).any(|w| w[0] > w[1]),
        "the case must renumber its clumps"
    );
    let order = c.setup_order();
    let templates: Vec<u32> = order.iter().map(|&k| c.template[k]).collect();
    assert_eq!(templates, templates_at_setup);
    let numbers = c.setup_numbers();
    for (rank, &k) in order.iter().enumerate() {
        assert_eq!(numbers[k] as usize, rank);
    }
    // every member still belongs to its body: at its offset from the centre
    let p = &sim.particles;
    for k in 0..p.len() {
        if p.clump[k] != NO_CLUMP {
            let b = p.clump[k] as usize;
            let r = c.orientation[b] * p.body_offset_m[k];
            assert!((c.position_m[b] + r - p.position_m[k]).length() < 1e-12);
        }
    }
}
