//! The rolling-friction statics group of `soilbin verify` as a test: piles
//! with μ_r = 0.3 under EDEM's constant torque and the elastic–plastic law come
//! to rest and the wall reactions carry their weight.

#[test]
fn statics_pile_rolling() {
    dem::verify::assert_group("statics_pile_rolling");
}
