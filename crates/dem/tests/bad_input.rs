//! Bad input is refused before the run starts, with the field named; an
//! unstable run stops naming the step and the particle.

use dem::{
    box_walls, DemError, Interaction, Material, MaterialTable, SimConfig, Simulation, SphereSpec,
};
use glam::DVec3;

fn table(e: f64, nu: f64, restitution: f64) -> MaterialTable {
    let m = Material::new("grain", 2500.0, e, nu);
    MaterialTable::new(
        vec![m.clone(), m],
        Interaction {
            restitution,
            ..Default::default()
        },
    )
}

fn two(spheres: [SphereSpec; 2], t: MaterialTable, cfg: SimConfig) -> Result<Simulation, DemError> {
    let walls = box_walls(DVec3::splat(-0.1), DVec3::splat(0.1), 1, false);
    Simulation::new(cfg, t, &spheres, walls)
}

fn pair(dx: f64) -> [SphereSpec; 2] {
    [
        SphereSpec::at(DVec3::new(-dx, 0.0, 0.0), 0.01, 0),
        SphereSpec::at(DVec3::new(dx, 0.0, 0.0), 0.01, 0),
    ]
}

fn err(r: Result<Simulation, DemError>) -> String {
    r.expect_err("must be refused").to_string()
}

#[test]
fn bad_materials_name_the_field() {
    let c = SimConfig::default;
    assert!(err(two(pair(0.02), table(-1e7, 0.3, 0.5), c())).contains("young_modulus_pa"));
    assert!(err(two(pair(0.02), table(1e7, 0.5, 0.5), c())).contains("poisson_ratio"));
    assert!(err(two(pair(0.02), table(1e7, 0.3, 0.0), c())).contains("restitution"));
    assert!(err(two(pair(0.02), table(1e7, 0.3, 1.5), c())).contains("restitution"));
    assert!(err(two(pair(0.02), table(f64::NAN, 0.3, 0.5), c())).contains("young_modulus_pa"));
}

#[test]
fn bad_particles_name_the_field() {
    let t = || table(1e7, 0.3, 0.5);
    let mut s = pair(0.02);
    s[1].radius_m = -0.01;
    assert!(err(two(s, t(), SimConfig::default())).contains("radius_m"));
    let mut s = pair(0.02);
    s[0].velocity_m_per_s.x = f64::NAN;
    assert!(err(two(s, t(), SimConfig::default())).contains("velocity_m_per_s"));
    let mut s = pair(0.02);
    s[0].position_m.z = 0.5;
    let e = err(two(s, t(), SimConfig::default()));
    assert!(e.contains("outside wall"), "{e}");
    // 6 % of a radius overlap between the spheres
    let e = err(two(pair(0.01 - 0.0003), t(), SimConfig::default()));
    assert!(e.contains("overlaps particle") && e.contains("5 %"), "{e}");
    // 4 % is accepted
    two(pair(0.01 - 0.0002), t(), SimConfig::default()).expect("4 % overlap is allowed");
}

#[test]
fn time_step_limits() {
    let t = || table(1e7, 0.3, 0.5);
    let probe = two(pair(0.02), t(), SimConfig::default()).unwrap();
    let tr = probe.rayleigh_time_s;
    assert!((probe.dt_s - 0.2 * tr).abs() < 1e-18, "default is 0.2 T_R");
    let cfg = |dt: f64| SimConfig {
        dt_s: Some(dt),
        ..SimConfig::default()
    };
    assert!(err(two(pair(0.02), t(), cfg(1.01 * tr))).contains("dt_s"));
    let warned = two(pair(0.02), t(), cfg(0.5 * tr)).unwrap();
    assert!(warned.warnings.iter().any(|w| w.contains("Rayleigh")));
    assert!(two(pair(0.02), t(), cfg(0.25 * tr))
        .unwrap()
        .warnings
        .is_empty());
}

#[test]
fn unstable_run_names_step_and_particle() {
    let t = table(1e7, 0.3, 0.5);
    // a body force no contact can hold: the first step exceeds the speed bound
    let cfg = SimConfig {
        max_speed_m_per_s: 300.0,
        gravity_m_per_s2: DVec3::new(0.0, 0.0, -1e7),
        ..SimConfig::default()
    };
    let mut sim = two(pair(0.02), t, cfg).unwrap();
    let e = sim.run(100).expect_err("must stop").to_string();
    assert!(
        e.contains("unstable at step 1") && e.contains("particle 0"),
        "{e}"
    );
    assert_eq!(sim.step, 1, "no step after the unstable one");
}

mod tools_and_checkpoints {
    use dem::sim::Scene;
    use dem::tool::{Axis, MotionSegment, Pose, ToolSpec};
    use dem::{box_walls, Interaction, Material, MaterialTable, SimConfig, Simulation, SphereSpec};
    use geometry::TriangleMesh;
    use glam::DVec3;

    fn materials() -> MaterialTable {
        MaterialTable::new(
            vec![
                Material::new("soil", 2500.0, 1e7, 0.3),
                Material::new("steel", 7800.0, 1e8, 0.3),
            ],
            Interaction::default(),
        )
    }

    fn scene(segments: Vec<MotionSegment>) -> Scene {
        Scene {
            spheres: vec![SphereSpec::at(DVec3::new(0.5, 0.5, 0.05), 0.01, 0)],
            walls: box_walls(DVec3::ZERO, DVec3::ONE, 1, true),
            tools: vec![ToolSpec {
                name: "blade".into(),
                mesh: TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::new(0.03, 0.2, 0.4))
                    .unwrap(),
                material: 1,
                pose: Pose::at(DVec3::new(0.1, 0.4, 0.2)),
                reference_point_local_m: DVec3::ZERO,
                segments,
            }],
            ..Scene::default()
        }
    }

    fn err(s: Scene) -> String {
        Simulation::from_scene(SimConfig::default(), materials(), s)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_schedule_that_never_ends_or_leaves_the_domain_is_refused() {
        let e = err(scene(vec![MotionSegment::translate_until(
            DVec3::new(-0.83, 0.0, 0.0),
            Axis::X,
            0.9,
        )]));
        assert!(
            e.contains("tool 'blade' motion segment 1") && e.contains("never ends"),
            "{e}"
        );
        let e = err(scene(vec![MotionSegment::translate_until(
            DVec3::new(0.83, 0.0, 0.0),
            Axis::X,
            1.5,
        )]));
        assert!(
            e.contains("leaves the domain") && e.contains("x_max"),
            "{e}"
        );
        // a schedule that stays inside is fine
        Simulation::from_scene(
            SimConfig::default(),
            materials(),
            scene(vec![MotionSegment::translate_until(
                DVec3::new(0.83, 0.0, 0.0),
                Axis::X,
                0.8,
            )]),
        )
        .unwrap();
    }

    #[test]
    fn a_rigid_tool_is_accepted_a_rigid_particle_is_not() {
        let rigid = MaterialTable::new(
            vec![
                Material::new("soil", 2500.0, 1e7, 0.3),
                Material::rigid("steel", 0.3),
            ],
            Interaction::default(),
        );
        Simulation::from_scene(SimConfig::default(), rigid.clone(), scene(vec![])).unwrap();
        let mut s = scene(vec![]);
        s.spheres[0].material = 1;
        let e = Simulation::from_scene(SimConfig::default(), rigid, s)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains("steel"), "{e}");
    }

    #[test]
    fn a_tool_with_a_bad_material_is_refused() {
        let mut s = scene(vec![]);
        s.tools[0].material = 7;
        let e = err(s);
        assert!(e.contains("tool 'blade' material"), "{e}");
    }

    #[test]
    fn truncated_or_foreign_checkpoints_are_refused() {
        let sim = Simulation::from_scene(
            SimConfig::default(),
            materials(),
            scene(vec![MotionSegment::translate_for(DVec3::X * 0.1, 0.5)]),
        )
        .unwrap();
        let bytes = dem::checkpoint::to_bytes(&sim);
        let e = dem::checkpoint::from_bytes(&bytes[..bytes.len() / 2], "half.ckpt")
            .unwrap_err()
            .to_string();
        assert!(e.contains("half.ckpt") && e.contains("corrupt"), "{e}");
        let mut other = bytes.clone();
        other[16..20].copy_from_slice(&1u32.to_le_bytes());
        let e = dem::checkpoint::from_bytes(&other, "old.ckpt")
            .unwrap_err()
            .to_string();
        assert!(e.contains("format version 1"), "{e}");
        let e = dem::checkpoint::from_bytes(b"not a checkpoint at all", "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad magic"), "{e}");
        // and the intact one loads
        dem::checkpoint::from_bytes(&bytes, "ok.ckpt").unwrap();
    }

    #[test]
    fn open_meshes_warn_but_run() {
        let plate = TriangleMesh::rectangular_plate(
            DVec3::new(0.2, 0.2, 0.3),
            DVec3::X * 0.3,
            DVec3::Y * 0.3,
            3,
            3,
        )
        .unwrap();
        let mut s = scene(vec![]);
        s.tools[0].mesh = plate;
        s.tools[0].pose = Pose::at(DVec3::ZERO);
        let sim = Simulation::from_scene(SimConfig::default(), materials(), s).unwrap();
        assert!(
            sim.warnings.iter().any(|w| w.contains("tool 'blade'")),
            "{:?}",
            sim.warnings
        );
    }
}
