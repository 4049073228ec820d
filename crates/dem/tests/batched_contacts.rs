//! The batched contact path (no cohesion, EDEM constant rolling torque) gives
//! the same bytes as the scalar path. Without rolling friction the constant and
//! the relative rolling models are the same law, but only the first runs in
//! batches, so two runs that differ only in that choice must agree exactly —
//! including a crowded sphere with more candidates than one batch holds.

use dem::{box_walls, Interaction, Material, MaterialTable, RollingModel, SimConfig, Simulation};
use dem::{ContactModels, SphereSpec};
use glam::DVec3;

fn run(rolling: RollingModel) -> Simulation {
    let inter = Interaction {
        restitution: 0.5,
        friction: 0.4,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    };
    let m = Material::new("grain", 2500.0, 1e7, 0.3);
    let table = MaterialTable::new(vec![m.clone(), m], inter);
    let centre = DVec3::splat(0.1);
    let (big, small) = (0.03, 0.003);
    let mut spheres = vec![SphereSpec::at(centre, big, 0)];
    // a shell of small spheres on the big one: some pressed in, some just apart
    let n_shell = 300;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    for k in 0..n_shell {
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / n_shell as f64;
        let rho = (1.0 - z * z).sqrt();
        let phi = golden * k as f64;
        let dir = DVec3::new(rho * phi.cos(), rho * phi.sin(), z);
        let gap = if k % 3 == 0 { -2e-5 } else { 4e-4 };
        let x = centre + dir * (big + small + gap);
        spheres.push(SphereSpec {
            // thrown at the big sphere, a little off-centre (sliding and spin)
            velocity_m_per_s: -0.2 * dir + DVec3::new(0.0, 0.01 * (k % 5) as f64, 0.0),
            ..SphereSpec::at(x, small, 0)
        });
    }
    let cfg = SimConfig {
        models: ContactModels {
            rolling,
            ..Default::default()
        },
        ..SimConfig::default()
    };
    let walls = box_walls(DVec3::ZERO, DVec3::splat(0.2), 1, true);
    let mut sim = Simulation::new(cfg, table, &spheres, walls).unwrap();
    // the big sphere holds more candidates as body i than one batch
    let big_index = sim.index_of(0) as u32;
    let crowded = sim.contacts.pairs.iter().filter(|e| e.i == big_index);
    assert!(crowded.count() > dem::contact::batch::LANES);
    let mut touching = Vec::new();
    for _ in 0..10 {
        touching.push(sim.pair_contacts_touching());
        sim.run(30).unwrap();
    }
    // pressed pairs at first, then the impacts of the thrown spheres
    assert!(
        touching[0] > 50,
        "the test needs touching pairs: {touching:?}"
    );
    assert!(touching[1..].iter().sum::<usize>() > 50, "{touching:?}");
    sim
}

#[test]
fn batched_path_matches_scalar_path_bit_for_bit() {
    let batched = run(RollingModel::ConstantTorque);
    let scalar = run(RollingModel::RelativeConstantTorque);
    assert!(
        batched.rebuilds > 1,
        "the run must rebuild the contact list"
    );
    assert_eq!(batched.state_bytes(), scalar.state_bytes());
}
