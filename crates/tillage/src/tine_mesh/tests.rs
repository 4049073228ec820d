//! Table 1 must come back out of the meshes.

use geometry::read_stl_bytes;
use implement::{TineGeometry, TineKind};

use super::measure::{self, closedness};
use super::stl::to_ascii_stl;
use super::*;

const TABLE: TineGeometry = TineGeometry::TABLE_1;

fn assert_watertight(mesh: &TriangleMesh, what: &str) {
    let c = closedness(mesh);
    assert!(c.is_watertight(), "{what}: {c:?}");
    assert!(mesh.warnings().is_empty(), "{what}: {:?}", mesh.warnings());
    // a few hundred triangles at most: it is a DEM collider
    assert!(c.triangles <= 400, "{what}: {} triangles", c.triangles);
}

#[test]
fn both_tines_are_closed_and_outward_at_every_resolution() {
    for segments in [2, 4, 12, 24] {
        let shapes = TineShapes::with_fillet_segments(segments);
        for kind in [TineKind::BrokenLine, TineKind::WingedAuxiliary] {
            let mesh = shapes.mesh(kind, kind.as_str()).unwrap();
            assert_watertight(&mesh, &format!("{kind:?} at {segments} segments"));
        }
    }
}

#[test]
fn broken_line_volume_is_thickness_times_profile_area() {
    let shape = BrokenLineShape::default();
    let outline = shape.profile().unwrap().outline();
    let area: f64 = (0..outline.len())
        .map(|i| {
            let (a, b) = (outline[i], outline[(i + 1) % outline.len()]);
            0.5 * (a[0] * b[1] - b[0] * a[1])
        })
        .sum();
    assert!(area > 0.0, "outline must be counter-clockwise");
    let v = shape.mesh("b").unwrap().enclosed_volume();
    assert!((v - area * TABLE.broken_line.thickness_m).abs() < 1e-12 * v.max(1.0));
}

#[test]
fn broken_line_dimensions_measured_from_the_mesh() {
    let t = TABLE.broken_line;
    for segments in [6, 12, 24] {
        let mut shape = BrokenLineShape {
            fillet_segments: segments,
            ..Default::default()
        };
        let m = measure::broken_line(&shape.mesh("b").unwrap());
        // flat faces and straight edges: these are exact up to rounding
        assert!((m.thickness_m - t.thickness_m).abs() < 1e-12, "{m:?}");
        assert!((m.shank_width_m - t.shank_width_m).abs() < 1e-12, "{m:?}");
        assert!(
            (m.penetration_angle_deg - t.penetration_angle_deg).abs() < 1e-9,
            "{m:?}"
        );
        assert_eq!(m.lowest_below_tip_m, 0.0);
        // every fillet vertex lies on the arc, so the fit returns R (the
        // chords sag inside it by R(1 − cos(Δφ/2)), which the fit does not see)
        assert_eq!(m.fillet_vertices, segments as usize + 1);
        assert!(
            (m.fillet_radius_m - t.fillet_radius_m).abs() < 1e-9,
            "{m:?}"
        );
        assert!(m.fillet_fit_rms_m < 1e-9);
        assert!(
            (m.vertical_run_m - (t.straight_length_m + shape.top_extension_m)).abs() < 1e-12,
            "{m:?}"
        );
        shape.top_extension_m = 0.0;
        let m = measure::broken_line(&shape.mesh("b").unwrap());
        assert!(
            (m.vertical_run_m - t.straight_length_m).abs() < 1e-12,
            "{m:?}"
        );
    }
}

#[test]
fn broken_line_fillet_turns_from_the_tip_angle_to_vertical() {
    // height of the fillet's top above the tip: tip face rise + R cos θ
    let s = BrokenLineShape::default();
    let theta = s.table.penetration_angle_deg.to_radians();
    let p = s.profile().unwrap();
    let expected = s.tip_face_length_m * theta.sin() + s.table.fillet_radius_m * theta.cos();
    assert!((p.leading_m[0][1] - expected).abs() < 1e-12);
    let m = measure::broken_line(&s.mesh("b").unwrap());
    assert!(
        (m.height_m - (expected + s.table.straight_length_m + s.top_extension_m)).abs() < 1e-12
    );
}

#[test]
fn auxiliary_dimensions_measured_from_the_mesh() {
    let t = TABLE.auxiliary;
    let shape = WingedAuxiliaryShape::default();
    let m = measure::winged_auxiliary(&shape.mesh("a").unwrap());
    for (what, got, want) in [
        ("thickness", m.thickness_m, t.thickness_m),
        ("shank width", m.shank_width_m, t.shank_width_m),
        ("tip width", m.tip_width_m, t.tip_width_m),
        ("tip length", m.tip_length_m, t.tip_length_m),
        ("wing span", m.wing_span_m, t.wing_width_m),
        ("height", m.height_m, shape.shank_height_m),
    ] {
        assert!((got - want).abs() < 1e-12, "{what}: {got} vs {want}");
    }
    assert!((m.penetration_angle_deg - t.penetration_angle_deg).abs() < 1e-9);
    assert!((m.share_top_angle_deg - t.penetration_angle_deg).abs() < 1e-9);
    assert_eq!(m.lowest_below_tip_m, 0.0);
}

#[test]
fn shapes_that_cannot_be_built_are_refused_naming_the_field() {
    let mut b = BrokenLineShape::default();
    b.table.fillet_radius_m = -1.0;
    let e = b.mesh("b").unwrap_err().to_string();
    assert!(e.contains("fillet_radius_m"), "{e}");
    let a = WingedAuxiliaryShape {
        shank_height_m: 0.05,
        ..Default::default()
    };
    let e = a.mesh("a").unwrap_err().to_string();
    assert!(e.contains("shank_height_m"), "{e}");
    let mut a = WingedAuxiliaryShape::default();
    a.table.wing_width_m = 0.05;
    assert!(a.mesh("a").is_err());
}

#[test]
fn stl_round_trip_keeps_vertices_and_part_names() {
    let shapes = TineShapes::default();
    let b = shapes.mesh(TineKind::BrokenLine, "left broken").unwrap();
    let a = shapes.mesh(TineKind::WingedAuxiliary, "aux").unwrap();
    let both = TriangleMesh::merge_parts(&[("left_broken", &b), ("aux", &a)]).unwrap();
    let back = read_stl_bytes(to_ascii_stl(&both).as_bytes(), "round trip").unwrap();
    assert_eq!(back.part_names(), both.part_names());
    assert_eq!(back.triangle_count(), both.triangle_count());
    assert_eq!(back.enclosed_volume(), both.enclosed_volume());
    assert!(closedness(&back).is_watertight());
}
