//! What a pair contact hands to its body j, and where: straight into body
//! j's per-particle sums when one task owns them, else into a j-ordered
//! buffer that the gather reads (`neighbor::j_share_route`).

use glam::DVec3;

/// What a pair contact hands to body j, stored in j order so the gather reads
/// it sequentially.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct JSide {
    pub force_i_n: DVec3,
    pub torque_j_nm: DVec3,
    /// EDEM rolling-torque magnitude on j (applied per body in the gather).
    pub rolling_j_nm: f64,
}

/// One particle's sum of body j's shares (the force is subtracted), summed
/// from zero in the contact stage's visiting order.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct JSum {
    pub force_n: DVec3,
    pub torque_nm: DVec3,
    pub rolling_nm: f64,
}

impl JSum {
    #[inline]
    pub(crate) fn add(&mut self, side: &JSide) {
        self.force_n -= side.force_i_n;
        self.torque_nm += side.torque_j_nm;
        self.rolling_nm += side.rolling_j_nm;
    }
}

/// Body j's shares summed straight into per-particle sums instead of a
/// j-ordered buffer that is written and read back: per particle an `inside`
/// sum and a `from_previous` sum beside it (`neighbor::j_share_route`). A pair
/// inside one contact block adds to `inside`, which the block's task owns; a
/// pair whose body j lies in the next block adds to j's `from_previous`, which
/// only the task of the block before j's writes; any other pair goes to the
/// j-ordered buffer. Every thread count takes the same route for each pair,
/// and the gather adds the parts in one fixed order, so the bits are the same
/// for any thread count. The gather also zeroes them.
#[derive(Clone, Debug, Default)]
pub(crate) struct DirectJ {
    /// Particle j's `inside` sum at `sums[2 j]`, its `from_previous` sum at
    /// `sums[2 j + 1]` (so that one pair's update touches one place).
    pub sums: Vec<JSum>,
}
