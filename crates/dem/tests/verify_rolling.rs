//! The rolling-friction groups of `soilbin verify` as tests: a sphere on an
//! incline under EDEM's constant torque stays at rest below the rolling
//! resistance angle and rolls with the rigid-body deceleration above it; a pile
//! with μ_r = 0.3 comes to rest and the wall reactions carry its weight.

#[test]
fn rolling_friction_incline() {
    dem::verify::assert_group("rolling_friction_incline");
}

#[test]
fn statics_pile_rolling() {
    dem::verify::assert_group("statics_pile_rolling");
}
