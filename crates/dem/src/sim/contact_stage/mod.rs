//! The contact stage: every sphere-pair contact (one task per contact block,
//! [`batched`] laws where they apply, else [`scalar`]) and every sphere–wall
//! contact ([`walls`]). A pair's body-i share goes into the particle's force
//! sums, which its block's task owns; its body-j share goes where
//! [`j_side`] says, for the gather to finish.

mod batched;
mod disjoint;
mod j_side;
mod pairs;
mod scalar;
mod walls;

use glam::DVec3;

use crate::contact::batch::BatchRolling;
use crate::contact::{ContactForces, ContactModels};
use crate::material::MaterialTable;
use crate::neighbor::{self, Adjacency, ContactList};
use crate::particles::ParticleStore;
use crate::wall::Wall;

pub(crate) use j_side::{DirectJ, JSide, JSum};
pub(crate) use walls::wall_reactions;

use batched::BatchedBlocks;
use pairs::{for_each_block, PairBuffers, PairStage, SphereArrays};
use scalar::ScalarBlocks;
use walls::{wall_contacts, WallStage};

/// The contact stage's buffers, kept between steps (the gather reads them).
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactBuffers {
    /// Body j's shares of the buffered pairs, by j slot.
    pub pair_j_side: Vec<JSide>,
    pub direct_j: DirectJ,
    /// Forces of the sphere–wall contacts, in wall-list order.
    pub wall_forces: Vec<ContactForces>,
}

impl ContactBuffers {
    /// One force slot per sphere–wall contact of the list.
    pub(crate) fn fit_walls(&mut self, wall_contacts: usize) {
        self.wall_forces
            .resize(wall_contacts, ContactForces::default());
    }
}

/// What the contact stage reads and writes.
pub(super) struct ContactStage<'a> {
    pub particles: &'a mut ParticleStore,
    pub materials: &'a MaterialTable,
    pub walls: &'a [Wall],
    pub contacts: &'a mut ContactList,
    pub adjacency: &'a mut Adjacency,
    pub buffers: &'a mut ContactBuffers,
    pub models: ContactModels,
    pub dt_s: f64,
    pub gravity_m_per_s2: DVec3,
    /// The list carries elastic–plastic rolling springs.
    pub rolling_springs: bool,
    /// [`crate::contact::geometry::cohesive_gap_bound_m`] of `materials`, m.
    pub cohesive_gap_bound_m: f64,
    /// A test hook: visit the contact blocks last to first.
    pub reverse_blocks: bool,
}

/// The contact stage: each particle's weight and body-i shares into its
/// `force_n`, `torque_nm` and `rolling_moment_nm`, body j's shares into the
/// j sums and the j-ordered buffer, the wall contacts' forces into the
/// buffers; every contact's history updated.
pub(super) fn contact_forces(c: ContactStage) {
    let n = c.particles.len();
    let block_shift = neighbor::contact_block_shift(n);
    let buffers = c.buffers;
    if buffers.direct_j.sums.len() != 2 * n {
        // zero, and kept zero by the gather, which takes them
        buffers.direct_j.sums = vec![JSum::default(); 2 * n];
    }
    c.adjacency.ensure_j_side(&c.contacts.pairs);
    let n_buffered = c.adjacency.j_live.len();
    if buffers.pair_j_side.len() != n_buffered {
        buffers.pair_j_side.resize(n_buffered, JSide::default());
    }
    let ParticleStore {
        position_m,
        velocity_m_per_s,
        angular_velocity_rad_per_s,
        radius_m,
        mass_kg,
        inv_inertia_per_kg_m2,
        material,
        clump,
        force_n,
        torque_nm,
        rolling_moment_nm,
        ..
    } = &mut *c.particles;
    let Adjacency {
        i_run,
        j_slot,
        j_live,
        ..
    } = &mut *c.adjacency;
    let list = &mut *c.contacts;
    let stage = PairStage::new(
        SphereArrays {
            pos: position_m,
            vel: velocity_m_per_s,
            omg: angular_velocity_rad_per_s,
            rad: radius_m,
            mass: mass_kg,
            inv_inertia: inv_inertia_per_kg_m2,
            mat: material,
            clump,
        },
        &list.pairs,
        i_run,
        PairBuffers {
            history: &mut list.pair_history,
            rolling: &mut list.pair_rolling,
            j_slot,
            j_live,
            j_side: &mut buffers.pair_j_side,
            sums: &mut buffers.direct_j.sums,
        },
        c.materials,
        c.models,
        c.dt_s,
        c.gravity_m_per_s2,
        c.rolling_springs,
        block_shift,
        c.cohesive_gap_bound_m,
    );
    // one task per contact block (it owns the block's `inside` sums)
    let block_len = 1usize << block_shift;
    // the common laws (Hertz or EDEM's JKR, EDEM's or LIGGGHTS' constant
    // rolling torque) run in batches
    if let Some(rolling_law) = BatchRolling::for_models(&c.models, c.materials) {
        let mat = stage.mat;
        let uniform = mat
            .first()
            .filter(|&&m0| mat.iter().all(|&m| m == m0))
            .map(|&m0| c.materials.pair(m0 as usize, m0 as usize));
        let task = BatchedBlocks {
            stage: &stage,
            rolling_law,
            cohesive: crate::contact::batch::needs_cohesive_kernel(c.materials),
            uniform,
            block_len,
        };
        for_each_block(
            &task,
            force_n,
            torque_nm,
            rolling_moment_nm,
            block_len,
            c.reverse_blocks,
        );
    } else {
        let task = ScalarBlocks {
            stage: &stage,
            block_len,
        };
        for_each_block(
            &task,
            force_n,
            torque_nm,
            rolling_moment_nm,
            block_len,
            c.reverse_blocks,
        );
    }
    let walls = WallStage {
        particles: c.particles,
        walls: c.walls,
        materials: c.materials,
        models: c.models,
        dt_s: c.dt_s,
        rolling_springs: c.rolling_springs,
    };
    wall_contacts(
        &walls,
        &list.walls,
        &mut list.wall_history,
        &mut list.wall_rolling,
        &mut buffers.wall_forces,
    );
}
