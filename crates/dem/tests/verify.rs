//! The verification suite as tests: each group of `soilbin verify` is one test,
//! running exactly the code the CLI runs.

#[test]
fn chung_ooi_1() {
    dem::verify::assert_group("chung_ooi_1");
}

#[test]
fn chung_ooi_2() {
    dem::verify::assert_group("chung_ooi_2");
}

#[test]
fn chung_ooi_3() {
    dem::verify::assert_group("chung_ooi_3");
}

#[test]
fn chung_ooi_4() {
    dem::verify::assert_group("chung_ooi_4");
}

#[test]
fn chung_ooi_5() {
    dem::verify::assert_group("chung_ooi_5");
}

#[test]
fn chung_ooi_6() {
    dem::verify::assert_group("chung_ooi_6");
}

#[test]
fn chung_ooi_7() {
    dem::verify::assert_group("chung_ooi_7");
}

#[test]
fn chung_ooi_8() {
    dem::verify::assert_group("chung_ooi_8");
}

#[test]
fn restitution_sphere_sphere() {
    dem::verify::assert_group("restitution_sphere_sphere");
}

#[test]
fn restitution_sphere_wall() {
    dem::verify::assert_group("restitution_sphere_wall");
}

#[test]
fn jkr_pull_off() {
    dem::verify::assert_group("jkr_pull_off");
}

#[test]
fn jkr_approach() {
    dem::verify::assert_group("jkr_approach");
}

#[test]
fn incline() {
    dem::verify::assert_group("incline");
}

#[test]
fn rolling_resistance() {
    dem::verify::assert_group("rolling_resistance");
}

#[test]
fn energy_gas() {
    dem::verify::assert_group("energy_gas");
}

#[test]
fn statics_pile() {
    dem::verify::assert_group("statics_pile");
}

#[test]
fn determinism_threads() {
    dem::verify::assert_group("determinism_threads");
}

#[test]
fn determinism_restart() {
    dem::verify::assert_group("determinism_restart");
}

#[test]
fn mesh_plane_bounce() {
    dem::verify::assert_group("mesh_plane_bounce");
}

#[test]
fn mesh_shared_edges() {
    dem::verify::assert_group("mesh_shared_edges");
}

#[test]
fn mesh_moving_plate() {
    dem::verify::assert_group("mesh_moving_plate");
}

#[test]
fn momentum_tools() {
    dem::verify::assert_group("momentum_tools");
}

#[test]
fn clump_torque_free() {
    dem::verify::assert_group("clump_torque_free");
}

#[test]
fn clump_precession() {
    dem::verify::assert_group("clump_precession");
}

#[test]
fn clump_inertia() {
    dem::verify::assert_group("clump_inertia");
}

#[test]
fn clump_drop() {
    dem::verify::assert_group("clump_drop");
}

#[test]
fn determinism_clumps_tools() {
    dem::verify::assert_group("determinism_clumps_tools");
}

#[test]
fn mesh_rolling_friction() {
    dem::verify::assert_group("mesh_rolling_friction");
}

#[test]
fn clump_mesh_vs_wall() {
    dem::verify::assert_group("clump_mesh_vs_wall");
}

#[test]
fn mesh_part_loads() {
    dem::verify::assert_group("mesh_part_loads");
}
