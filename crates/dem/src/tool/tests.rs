//! Tests of the tools' motion schedules.

use super::*;
use crate::material::{Interaction, Material};

fn table() -> MaterialTable {
    MaterialTable::new(
        vec![
            Material::new("soil", 2500.0, 1e7, 0.3),
            Material::new("steel", 7800.0, 7e10, 0.3),
        ],
        Interaction::default(),
    )
}

fn blade(segments: Vec<MotionSegment>) -> Result<Tool> {
    let mesh = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::new(0.03, 0.2, 0.4)).unwrap();
    Tool::new(
        ToolSpec {
            name: "blade".into(),
            mesh,
            material: 1,
            pose: Pose::at(DVec3::new(0.1, 0.2, 0.3)),
            reference_point_local_m: DVec3::ZERO,
            segments,
        },
        &table(),
    )
}

#[test]
fn descend_then_advance_lands_on_the_targets() {
    let mut t = blade(vec![
        MotionSegment::translate_until(DVec3::new(0.0, 0.0, -0.15), Axis::Z, 0.15),
        MotionSegment::translate_until(DVec3::new(0.83, 0.0, 0.0), Axis::X, 0.5),
    ])
    .unwrap();
    let dt = 1e-3;
    // 0.15 m down at 0.15 m/s = 1 s, then 0.4 m at 0.83 m/s = 0.4819 s
    let total = 1.0 + 0.4 / 0.83;
    assert!(
        (t.time_left_s() - total).abs() < 1e-12,
        "{}",
        t.time_left_s()
    );
    let mut steps = 0;
    while !t.finished() {
        t.advance(dt);
        steps += 1;
        assert!(steps < 10_000);
        // the time left falls with the clock, in either segment
        let left = t.time_left_s();
        let expected = (total - steps as f64 * dt).max(0.0);
        assert!(
            (left - expected).abs() < 1e-9,
            "step {steps}: {left} s left"
        );
    }
    assert_eq!(t.time_left_s(), 0.0);
    let r = t.reference_point_m();
    assert!((r - DVec3::new(0.5, 0.2, 0.15)).length() < 1e-12, "{r}");
    assert_eq!(steps, (1.0f64 / dt + 0.4 / 0.83 / dt).ceil() as usize);
    // halfway through the descent the velocity is the descent's
    let mut t2 = blade(vec![MotionSegment::translate_until(
        DVec3::new(0.0, 0.0, -0.15),
        Axis::Z,
        0.15,
    )])
    .unwrap();
    t2.advance(0.5);
    assert_eq!(t2.linear_velocity_m_per_s, DVec3::new(0.0, 0.0, -0.15));
    assert!((t2.reference_point_m().z - 0.225).abs() < 1e-15);
}

#[test]
fn a_schedule_that_never_ends_is_refused() {
    let e = blade(vec![MotionSegment::translate_until(
        DVec3::new(0.0, 0.0, 0.15),
        Axis::Z,
        0.15,
    )])
    .unwrap_err()
    .to_string();
    assert!(e.contains("never ends"), "{e}");
    let e = blade(vec![MotionSegment::translate_for(DVec3::X, f64::INFINITY)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("duration"), "{e}");
}

#[test]
fn rotation_about_the_reference_point_keeps_it_fixed() {
    let mesh = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::ONE).unwrap();
    let mut t = Tool::new(
        ToolSpec {
            name: "rotor".into(),
            mesh,
            material: 1,
            pose: Pose::at(DVec3::new(1.0, 2.0, 3.0)),
            reference_point_local_m: DVec3::splat(0.5),
            segments: vec![MotionSegment {
                linear_velocity_m_per_s: DVec3::ZERO,
                angular_velocity_rad_per_s: DVec3::new(0.0, 0.0, std::f64::consts::PI),
                end: SegmentEnd::Duration { seconds: 0.5 },
            }],
        },
        &table(),
    )
    .unwrap();
    let r0 = t.reference_point_m();
    for _ in 0..100 {
        t.advance(0.005);
    }
    assert!((t.reference_point_m() - r0).length() < 1e-12);
    // a quarter turn about z: local x now points along world y
    let x = t.pose.orientation * DVec3::X;
    assert!((x - DVec3::Y).length() < 1e-12, "{x}");
    assert!(t.finished());
    assert_eq!(t.angular_velocity_rad_per_s, DVec3::ZERO);
    // material velocity at a point 1 m off the axis during the turn
    let mut t3 = t.clone();
    t3.progress = ScheduleProgress::default();
    t3.refresh_velocity();
    let v = t3.velocity_at(r0 + DVec3::X);
    assert!((v - DVec3::new(0.0, std::f64::consts::PI, 0.0)).length() < 1e-12);
}
