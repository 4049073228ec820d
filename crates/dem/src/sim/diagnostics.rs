//! What a caller reads off a simulation between steps: contact counts, the
//! worst overlap, energies, momentum, mass and the state's bytes (for the
//! determinism checks). None of it takes part in a step.

use glam::DVec3;

use crate::clump::NO_CLUMP;
use crate::contact::geometry::{hertz_elastic_energy_j, sphere_overlap_m};

use super::Simulation;

impl Simulation {
    /// The pair with the largest overlap as a fraction of the smaller radius:
    /// (stable id a, stable id b, fraction).
    pub fn worst_pair_overlap(&self) -> Option<(u32, u32, f64)> {
        let p = &self.particles;
        let mut worst: Option<(u32, u32, f64)> = None;
        for e in &self.contacts.pairs {
            let (i, j) = (e.i as usize, e.j as usize);
            let d = sphere_overlap_m(
                p.position_m[i],
                p.radius_m[i],
                p.position_m[j],
                p.radius_m[j],
            );
            let frac = d / p.radius_m[i].min(p.radius_m[j]);
            if worst.is_none_or(|w| frac > w.2) {
                worst = Some((p.id[i], p.id[j], frac));
            }
        }
        worst
    }

    /// Sphere–sphere pairs in the neighbour list now (touching or within the skin).
    pub fn pair_candidates(&self) -> usize {
        self.contacts.pairs.len()
    }

    /// Sphere–sphere contacts with positive overlap now.
    pub fn pair_contacts_touching(&self) -> usize {
        let p = &self.particles;
        self.contacts
            .pairs
            .iter()
            .filter(|e| {
                let (i, j) = (e.i as usize, e.j as usize);
                let s = p.radius_m[i] + p.radius_m[j];
                (p.position_m[i] - p.position_m[j]).length_squared() < s * s
            })
            .count()
    }

    /// Sphere–wall contacts with positive overlap now.
    pub fn wall_contacts_touching(&self) -> usize {
        let p = &self.particles;
        self.contacts
            .walls
            .iter()
            .filter(|e| {
                self.walls[e.wall as usize].distance_m(p.position_m[e.i as usize])
                    < p.radius_m[e.i as usize]
            })
            .count()
    }

    /// Hertz elastic energy stored in the touching contacts, J (8/15 E*√R* δ^{5/2}).
    pub(crate) fn elastic_energy_j(&self) -> f64 {
        let p = &self.particles;
        let mut e = 0.0;
        for c in &self.contacts.pairs {
            let (i, j) = (c.i as usize, c.j as usize);
            let d = sphere_overlap_m(
                p.position_m[i],
                p.radius_m[i],
                p.position_m[j],
                p.radius_m[j],
            );
            if d > 0.0 {
                let pp = self
                    .materials
                    .pair(p.material[i] as usize, p.material[j] as usize);
                let r = p.radius_m[i] * p.radius_m[j] / (p.radius_m[i] + p.radius_m[j]);
                e += hertz_elastic_energy_j(pp.effective_modulus_pa, r, d);
            }
        }
        for c in &self.contacts.walls {
            let i = c.i as usize;
            let w = &self.walls[c.wall as usize];
            let d = p.radius_m[i] - w.distance_m(p.position_m[i]);
            if d > 0.0 {
                let pp = self.materials.pair(p.material[i] as usize, w.material);
                e += hertz_elastic_energy_j(pp.effective_modulus_pa, p.radius_m[i], d);
            }
        }
        e
    }

    /// Gravitational potential energy −Σ m g·x over bodies (free spheres and clumps), J.
    pub fn potential_energy_j(&self) -> f64 {
        let g = self.config.gravity_m_per_s2;
        let p = &self.particles;
        let c = &self.clumps;
        (0..p.len())
            .filter(|&k| p.clump[k] == NO_CLUMP)
            .map(|k| -p.mass_kg[k] * g.dot(p.position_m[k]))
            .sum::<f64>()
            + c.setup_order()
                .into_iter()
                .map(|k| -c.mass_kg[k] * g.dot(c.position_m[k]))
                .sum::<f64>()
    }

    /// Kinetic energy of all bodies (free spheres and clumps), J.
    pub fn kinetic_energy_j(&self) -> f64 {
        self.particles.kinetic_energy_j() + self.clumps.kinetic_energy_j()
    }

    /// Total linear momentum of all bodies, kg·m/s (fixed summation order).
    pub(crate) fn momentum_kg_m_per_s(&self) -> DVec3 {
        let p = &self.particles;
        let mut total = DVec3::ZERO;
        for k in 0..p.len() {
            if p.clump[k] == NO_CLUMP {
                total += p.mass_kg[k] * p.velocity_m_per_s[k];
            }
        }
        for c in self.clumps.setup_order() {
            total += self.clumps.mass_kg[c] * self.clumps.velocity_m_per_s[c];
        }
        total
    }

    /// Total mass of all bodies, kg.
    pub(crate) fn total_mass_kg(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .filter(|&k| p.clump[k] == NO_CLUMP)
            .map(|k| p.mass_kg[k])
            .sum::<f64>()
            + self
                .clumps
                .setup_order()
                .into_iter()
                .map(|c| self.clumps.mass_kg[c])
                .sum::<f64>()
    }

    /// Index of the particle with stable id `id`.
    pub fn index_of(&self, id: u32) -> usize {
        self.particles
            .index_of(id)
            .expect("no particle with that id")
    }

    /// Bytes of the dynamic state (positions, velocities, spins, forces, contact
    /// list and history), for determinism checks.
    pub fn state_bytes(&self) -> Vec<u8> {
        let p = &self.particles;
        let mut out = Vec::new();
        for v in [
            &p.position_m,
            &p.velocity_m_per_s,
            &p.angular_velocity_rad_per_s,
            &p.force_n,
            &p.torque_nm,
        ] {
            for x in v.iter() {
                for c in x.to_array() {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        for id in &p.id {
            out.extend_from_slice(&id.to_le_bytes());
        }
        out.extend(postcard::to_allocvec(&self.contacts).expect("serialise contacts"));
        out.extend(postcard::to_allocvec(&self.clumps).expect("serialise clumps"));
        out.extend(postcard::to_allocvec(&self.tools).expect("serialise tools"));
        out.extend_from_slice(&self.step.to_le_bytes());
        out
    }
}
