//! The sphere–tool contact pass: each candidate sphere's contacts with the
//! mesh (in parallel, into per-candidate slots), then the loads on the tool,
//! the forces on the particles and the carried history (sequentially, in
//! candidate order, so the sums do not depend on the thread count).

use std::cell::RefCell;

use glam::DVec3;
use rayon::prelude::*;

use geometry::{MeshContact, MeshContactScratch};

use crate::contact::geometry::{
    cohesive_reach_m, rigid_point_velocity_m_per_s, sphere_on_surface, SphereState,
};
use crate::contact::{self, ContactForces, ContactModels, StoredHistory};
use crate::material::MaterialTable;
use crate::particles::ParticleStore;

use super::{Tool, ToolHistory, ToolLoad, MAX_CONTACTS_PER_SPHERE};

/// One sphere–tool contact evaluated this step.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct SlotContact {
    key: u32,
    part: u16,
    forces: ContactForces,
    /// Point on the mesh, world frame.
    point_m: DVec3,
    history: StoredHistory,
    rolling_nm: DVec3,
    active: bool,
}

/// The contacts of one candidate sphere with one tool this step.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CandidateSlot {
    count: u8,
    contacts: [SlotContact; MAX_CONTACTS_PER_SPHERE],
}

thread_local! {
    static SCRATCH: RefCell<(MeshContactScratch, Vec<MeshContact>)> = RefCell::new(Default::default());
}

impl Tool {
    /// Evaluate this tool's contacts with its candidates. The forces on the
    /// particles are added (in candidate order) to `applied_force_n`,
    /// `applied_torque_nm` and (EDEM rolling magnitudes) `applied_rolling_nm`,
    /// which the gather adds to the particles; the loads on the tool are summed
    /// in the same order.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn contact_pass(
        &mut self,
        particles: &ParticleStore,
        materials: &MaterialTable,
        models: &ContactModels,
        dt_s: f64,
        applied_force_n: &mut [DVec3],
        applied_torque_nm: &mut [DVec3],
        applied_rolling_nm: &mut [f64],
    ) {
        let collider = self.collider.clone();
        let mut slots = std::mem::take(&mut self.slots);
        slots.resize(self.candidates.len(), CandidateSlot::default());
        let tool_mat = self.material;
        let pose = self.pose;
        let p = particles;
        let history = &self.history;
        // the tool's rigid motion, once per pass (velocity_at's terms)
        let reference = self.reference_point_m();
        let (v_ref, w_tool) = (
            self.linear_velocity_m_per_s,
            self.angular_velocity_rad_per_s,
        );
        let epsd = matches!(
            models.rolling,
            crate::material::RollingModel::ElasticPlastic { .. }
        );
        slots
            .par_iter_mut()
            .zip(self.candidates.par_iter())
            .with_min_len(64)
            .for_each(|(slot, &k)| {
                let i = k as usize;
                let params = materials.pair(p.material[i] as usize, tool_mat);
                let ri = p.radius_m[i];
                let reach = cohesive_reach_m(params, ri);
                let sphere = SphereState::of(p, i);
                slot.count = 0;
                SCRATCH.with(|cell| {
                    let (scratch, found) = &mut *cell.borrow_mut();
                    let centre_local = pose.to_local(p.position_m[i]);
                    collider.sphere_contacts(centre_local, ri, reach, scratch, found);
                    let id = p.id[i];
                    for c in found.iter().take(MAX_CONTACTS_PER_SPHERE) {
                        let n = pose.orientation * c.normal;
                        let point = pose.to_world(c.point);
                        let overlap = c.overlap_m;
                        let old = history
                            .binary_search_by(|h| (h.particle_id, h.key).cmp(&(id, c.key)))
                            .ok()
                            .map(|x| history[x]);
                        let surface_velocity =
                            rigid_point_velocity_m_per_s(v_ref, w_tool, reference, point);
                        let k = sphere_on_surface(
                            &sphere,
                            p.inv_inertia_per_kg_m2[i],
                            n,
                            overlap,
                            surface_velocity,
                            epsd,
                        );
                        let h = old.map_or_else(Default::default, |o| {
                            o.history.with_rolling(o.rolling_nm)
                        });
                        let (f, nh) = contact::evaluate(params, models, &k, &h, dt_s);
                        let s = &mut slot.contacts[slot.count as usize];
                        *s = SlotContact {
                            key: c.key,
                            part: c.part,
                            forces: f,
                            point_m: point,
                            history: StoredHistory::from(&nh),
                            rolling_nm: nh.rolling_nm,
                            active: nh.is_active() || f.force_i_n != DVec3::ZERO,
                        };
                        slot.count += 1;
                    }
                });
            });
        // sequential, in candidate order: loads, applied forces, next history
        let mut load = ToolLoad::default();
        for l in &mut self.part_loads {
            *l = ToolLoad::default();
        }
        self.next_history.clear();
        for (slot, &k) in slots.iter().zip(&self.candidates) {
            let i = k as usize;
            // in the collider's order (by triangle id): fixed for a given state
            for c in &slot.contacts[..slot.count as usize] {
                if !c.active {
                    continue;
                }
                let f = c.forces.force_i_n;
                applied_force_n[i] += f;
                applied_torque_nm[i] += c.forces.torque_i_nm;
                applied_rolling_nm[i] += c.forces.rolling_i_nm;
                let on_tool = -f;
                let torque = (c.point_m - reference).cross(on_tool);
                load.force_n += on_tool;
                load.torque_nm += torque;
                load.contacts += 1;
                if let Some(pl) = self.part_loads.get_mut(c.part as usize) {
                    pl.force_n += on_tool;
                    pl.torque_nm += torque;
                    pl.contacts += 1;
                }
                if c.history.is_active() || c.rolling_nm != DVec3::ZERO {
                    self.next_history.push(ToolHistory {
                        particle_id: p.id[i],
                        key: c.key,
                        history: c.history,
                        rolling_nm: c.rolling_nm,
                    });
                }
            }
        }
        self.next_history
            .sort_unstable_by_key(|h| (h.particle_id, h.key));
        std::mem::swap(&mut self.history, &mut self.next_history);
        self.load = load;
        self.slots = slots;
    }
}

/// Force, torque and EDEM rolling moment of the tools on each particle this
/// step (zero off the tools' candidates; the gather adds them). Sized only
/// when there are tools (56 B a particle).
#[derive(Clone, Debug, Default)]
pub(crate) struct ToolBuffers {
    pub force_n: Vec<DVec3>,
    pub torque_nm: Vec<DVec3>,
    pub rolling_nm: Vec<f64>,
}

impl ToolBuffers {
    /// Zeroed buffers for `n` particles.
    pub(crate) fn for_particles(n: usize) -> Self {
        ToolBuffers {
            force_n: vec![DVec3::ZERO; n],
            torque_nm: vec![DVec3::ZERO; n],
            rolling_nm: vec![0.0; n],
        }
    }
}

/// Contacts of all tools: loads on the tools and forces on the particles
/// (into the per-particle tool buffers).
pub(crate) fn tool_contacts(
    tools: &mut [Tool],
    particles: &ParticleStore,
    materials: &MaterialTable,
    models: &ContactModels,
    dt_s: f64,
    buffers: &mut ToolBuffers,
) {
    for t in tools {
        t.contact_pass(
            particles,
            materials,
            models,
            dt_s,
            &mut buffers.force_n,
            &mut buffers.torque_nm,
            &mut buffers.rolling_nm,
        );
    }
}

/// Zero the per-particle tool buffers after the gather has added them.
pub(crate) fn clear_tool_buffers(tools: &[Tool], buffers: &mut ToolBuffers) {
    for t in tools {
        for &k in &t.candidates {
            let k = k as usize;
            buffers.force_n[k] = DVec3::ZERO;
            buffers.torque_nm[k] = DVec3::ZERO;
            buffers.rolling_nm[k] = 0.0;
        }
    }
}
