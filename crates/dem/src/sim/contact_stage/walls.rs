//! Sphere–wall contacts (each contact independent, in parallel) and the
//! walls' reactions.

use glam::DVec3;
use rayon::prelude::*;

use crate::contact::geometry::{sphere_on_surface, SphereState};
use crate::contact::{self, ContactForces, ContactModels, StoredHistory};
use crate::material::MaterialTable;
use crate::neighbor::WallEntry;
use crate::particles::ParticleStore;
use crate::wall::Wall;

/// What the wall contacts read.
pub(super) struct WallStage<'a> {
    pub particles: &'a ParticleStore,
    pub walls: &'a [Wall],
    pub materials: &'a MaterialTable,
    pub models: ContactModels,
    pub dt_s: f64,
    /// The list carries elastic–plastic rolling springs.
    pub rolling_springs: bool,
}

impl WallStage<'_> {
    /// One sphere–wall contact: its forces into `out`, its history (and
    /// rolling spring, if the list carries them) updated.
    #[inline]
    fn contact(
        &self,
        e: &WallEntry,
        h: &mut StoredHistory,
        roll: Option<&mut DVec3>,
        out: &mut ContactForces,
    ) {
        let p = self.particles;
        let i = e.i as usize;
        let w = &self.walls[e.wall as usize];
        let params = self.materials.pair(p.material[i] as usize, w.material);
        let ri = p.radius_m[i];
        let overlap = ri - w.distance_m(p.position_m[i]);
        if params.surface_energy_j_per_m2 == 0.0 && overlap <= 0.0 {
            *out = ContactForces::default();
            if h.is_active() {
                *h = StoredHistory::default();
            }
            if let Some(r) = roll {
                *r = DVec3::ZERO;
            }
            return;
        }
        let sphere = SphereState::of(p, i);
        let k = sphere_on_surface(
            &sphere,
            p.inv_inertia_per_kg_m2[i],
            w.normal,
            overlap,
            w.velocity_m_per_s,
            self.rolling_springs,
        );
        let old = h.with_rolling(roll.as_ref().map_or(DVec3::ZERO, |r| **r));
        let (f, nh) = contact::evaluate(params, &self.models, &k, &old, self.dt_s);
        *out = f;
        *h = StoredHistory::from(&nh);
        if let Some(r) = roll {
            *r = nh.rolling_nm;
        }
    }
}

/// Every sphere–wall contact of `entries` into `forces`; `rolling` is the
/// list's rolling springs (empty without them).
pub(super) fn wall_contacts(
    s: &WallStage,
    entries: &[WallEntry],
    history: &mut [StoredHistory],
    rolling: &mut [DVec3],
    forces: &mut [ContactForces],
) {
    if s.rolling_springs {
        entries
            .par_iter()
            .zip(history.par_iter_mut())
            .zip(rolling.par_iter_mut())
            .zip(forces.par_iter_mut())
            .with_min_len(2048)
            .for_each(|(((e, h), r), out)| s.contact(e, h, Some(r), out));
    } else {
        entries
            .par_iter()
            .zip(history.par_iter_mut())
            .zip(forces.par_iter_mut())
            .with_min_len(2048)
            .for_each(|((e, h), out)| s.contact(e, h, None, out));
    }
}

/// Force of the particles on each wall: minus the sum of its contacts' forces
/// on the particles, in list order.
pub(crate) fn wall_reactions(
    entries: &[WallEntry],
    forces: &[ContactForces],
    wall_force_n: &mut [DVec3],
) {
    for f in wall_force_n.iter_mut() {
        *f = DVec3::ZERO;
    }
    for (e, c) in entries.iter().zip(forces) {
        wall_force_n[e.wall as usize] -= c.force_i_n;
    }
}
