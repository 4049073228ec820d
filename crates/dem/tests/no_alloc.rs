//! A steady-state step does not allocate: a counting allocator watches a run
//! that includes neighbour rebuilds and cell re-sorts, after a warm-up that has
//! grown every buffer (buffers keep spare capacity, so a list that creeps up by
//! a few entries does not reallocate each rebuild).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is process-wide: the tests take turns.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn steady_state_steps_do_not_allocate() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    use dem::{box_walls, Interaction, Material, MaterialTable, SimConfig, Simulation, SphereSpec};
    use glam::DVec3;
    // one thread: rayon's own pool start-up is not part of the step
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        // a frictional elastic gas in a box: statistically steady, rebuilding often
        let mut spheres = Vec::new();
        for k in 0..1000u32 {
            let (i, j, l) = (k % 10, (k / 10) % 10, k / 100);
            let x = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, l as f64 + 0.5) * 0.03;
            let h = (k.wrapping_mul(2654435761) % 1000) as f64 / 1000.0 - 0.5;
            let v = DVec3::new(h, 0.7 * h - 0.2, 0.3 - h);
            spheres.push(SphereSpec {
                velocity_m_per_s: v,
                ..SphereSpec::at(x, 0.005, 0)
            });
        }
        let inter = Interaction {
            restitution: 1.0,
            friction: 0.3,
            rolling_friction: 0.1,
            surface_energy_j_per_m2: 0.0,
        };
        let m = Material::new("grain", 2500.0, 1e7, 0.3);
        let table = MaterialTable::new(vec![m.clone(), m], inter);
        let cfg = SimConfig {
            gravity_m_per_s2: DVec3::ZERO,
            skin_m: 0.001,
            ..SimConfig::default()
        };
        let walls = box_walls(DVec3::ZERO, DVec3::splat(0.3), 1, false);
        let mut sim = Simulation::new(cfg, table, &spheres, walls).unwrap();
        sim.run(3000).unwrap();
        let rebuilds = sim.rebuilds;
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        sim.run(1000).unwrap();
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        assert!(
            sim.rebuilds > rebuilds + 10,
            "the window must contain neighbour rebuilds and re-sorts"
        );
        assert_eq!(
            after - before,
            0,
            "allocations during 1000 steady-state steps"
        );
    });
}

#[test]
fn steady_state_steps_with_clumps_and_a_turning_tool_do_not_allocate() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    use dem::clump::ClumpSpec;
    use dem::sim::Scene;
    use dem::tool::{MotionSegment, Pose, SegmentEnd, ToolSpec};
    use dem::{box_walls, Interaction, Material, MaterialTable, SimConfig, Simulation};
    use geometry::{ClumpTemplate, TriangleMesh};
    use glam::{DQuat, DVec3};
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        // two-sphere clumps in a box, stirred by a paddle turning about the box axis
        let r = 0.005;
        let template = ClumpTemplate::new(&[
            (DVec3::new(-0.4 * r, 0.0, 0.0), r),
            (DVec3::new(0.4 * r, 0.0, 0.0), r),
        ])
        .unwrap();
        let mut clumps = Vec::new();
        for k in 0..500u32 {
            let (i, j, l) = (k % 10, (k / 10) % 10, k / 100);
            let x = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, l as f64 + 0.5) * 0.03;
            let h = (k.wrapping_mul(2654435761) % 1000) as f64 / 1000.0 - 0.5;
            clumps.push(ClumpSpec {
                velocity_m_per_s: DVec3::new(h, 0.7 * h - 0.2, 0.3 - h),
                angular_velocity_rad_per_s: DVec3::new(3.0 * h, 1.0, -2.0 * h),
                ..ClumpSpec::at(0, x, DQuat::from_rotation_z(h), 0)
            });
        }
        let inter = Interaction {
            restitution: 0.9,
            friction: 0.3,
            rolling_friction: 0.1,
            surface_energy_j_per_m2: 0.0,
        };
        let m = Material::new("grain", 2500.0, 1e7, 0.3);
        let table = MaterialTable::new(vec![m.clone(), m], inter);
        let cfg = SimConfig {
            gravity_m_per_s2: DVec3::ZERO,
            skin_m: 0.001,
            ..SimConfig::default()
        };
        let paddle = TriangleMesh::axis_aligned_box(
            DVec3::new(-0.1, -0.01, 0.0),
            DVec3::new(0.1, 0.01, 0.15),
        )
        .unwrap();
        let tool = ToolSpec {
            name: "paddle".into(),
            mesh: paddle,
            material: 1,
            pose: Pose::at(DVec3::new(0.15, 0.15, 0.0)),
            reference_point_local_m: DVec3::ZERO,
            segments: vec![MotionSegment {
                linear_velocity_m_per_s: DVec3::ZERO,
                angular_velocity_rad_per_s: DVec3::new(0.0, 0.0, 2.0),
                end: SegmentEnd::Duration { seconds: 1e3 },
            }],
        };
        let scene = Scene {
            clump_templates: vec![template],
            clumps,
            walls: box_walls(DVec3::ZERO, DVec3::splat(0.3), 1, false),
            tools: vec![tool],
            ..Scene::default()
        };
        let mut sim = Simulation::from_scene(cfg, table, scene).unwrap();
        sim.run(4000).unwrap();
        let rebuilds = sim.rebuilds;
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let mut paddle_contacts = 0u64;
        for _ in 0..1000 {
            sim.step_once().unwrap();
            paddle_contacts += sim.tools[0].load.contacts as u64;
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        assert!(
            sim.rebuilds > rebuilds + 5,
            "the window must contain rebuilds"
        );
        assert!(paddle_contacts > 100, "the paddle must be stirring");
        assert_eq!(
            after - before,
            0,
            "allocations during 1000 steps with clumps and a tool"
        );
    });
}
