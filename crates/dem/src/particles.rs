//! Particle store as structure of arrays. Every sphere carries a stable `id`
//! (survives spatial re-sorting) and a `body` id: a free sphere is its own
//! body; the member spheres of a clump (a rigid group of spheres, no contacts
//! inside it) share their clump's.

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{DemError, Result};
use crate::material::MaterialTable;

/// Marks a sphere that is its own body (not a clump member).
pub const NO_CLUMP: u32 = u32::MAX;

/// One sphere as the user specifies it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereSpec {
    pub position_m: DVec3,
    pub velocity_m_per_s: DVec3,
    pub angular_velocity_rad_per_s: DVec3,
    pub radius_m: f64,
    pub material: usize,
}

impl SphereSpec {
    pub fn at(position_m: DVec3, radius_m: f64, material: usize) -> Self {
        SphereSpec {
            position_m,
            velocity_m_per_s: DVec3::ZERO,
            angular_velocity_rad_per_s: DVec3::ZERO,
            radius_m,
            material,
        }
    }
}

/// Checks shared by spheres and clumps: finite position, velocity and angular
/// velocity, an existing material; errors name the field via `field`.
pub(crate) fn check_body_state(
    field: &dyn Fn(&str) -> String,
    [position, velocity, angular_velocity]: [DVec3; 3],
    material: usize,
    materials: &MaterialTable,
) -> Result<()> {
    for (name, v) in [
        ("position_m", position),
        ("velocity_m_per_s", velocity),
        ("angular_velocity_rad_per_s", angular_velocity),
    ] {
        if !v.is_finite() {
            return Err(DemError::invalid(field(name), format!("{v} (not finite)")));
        }
    }
    if material >= materials.len() {
        return Err(DemError::invalid(
            field("material"),
            format!("{material} (no such material)"),
        ));
    }
    Ok(())
}

/// Reusable buffers of [`ParticleStore::permute`].
#[derive(Clone, Debug, Default)]
pub(crate) struct PermuteScratch {
    u32s: Vec<u32>,
    u16s: Vec<u16>,
    f64s: Vec<f64>,
    vectors: Vec<DVec3>,
}

/// Structure of arrays; index order may change at neighbour rebuilds (cell sort).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ParticleStore {
    pub id: Vec<u32>,
    pub body: Vec<u32>,
    pub material: Vec<u16>,
    pub radius_m: Vec<f64>,
    pub mass_kg: Vec<f64>,
    pub inv_mass_per_kg: Vec<f64>,
    pub inv_inertia_per_kg_m2: Vec<f64>,
    pub position_m: Vec<DVec3>,
    pub velocity_m_per_s: Vec<DVec3>,
    pub angular_velocity_rad_per_s: Vec<DVec3>,
    /// Clump index of a member sphere, [`NO_CLUMP`] for a free sphere.
    pub clump: Vec<u32>,
    /// Centre of a member sphere in its clump's body frame, m (zero for free spheres).
    pub body_offset_m: Vec<DVec3>,
    /// Force and torque of the current step (contacts + body forces).
    #[serde(skip)]
    pub force_n: Vec<DVec3>,
    #[serde(skip)]
    pub torque_nm: Vec<DVec3>,
    /// Sum of the EDEM rolling-torque magnitudes on a sphere this step, N·m: the
    /// contact stage writes its body-i share, the gather adds the rest and
    /// applies it to a free sphere; a clump member's sum goes to its clump.
    pub rolling_moment_nm: Vec<f64>,
}

impl ParticleStore {
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Append a validated sphere (density from its material).
    pub fn push(&mut self, s: &SphereSpec, materials: &MaterialTable) -> Result<()> {
        let k = self.len();
        let field = |f: &str| format!("particle {k} {f}");
        if !(s.radius_m > 0.0 && s.radius_m.is_finite()) {
            return Err(DemError::invalid(
                field("radius_m"),
                format!("{} (must be positive)", s.radius_m),
            ));
        }
        check_body_state(
            &field,
            [
                s.position_m,
                s.velocity_m_per_s,
                s.angular_velocity_rad_per_s,
            ],
            s.material,
            materials,
        )?;
        let rho = materials.materials[s.material].density_kg_per_m3;
        let mass = rho * 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3);
        let inertia = 0.4 * mass * s.radius_m * s.radius_m;
        self.id.push(k as u32);
        self.body.push(k as u32);
        self.material.push(s.material as u16);
        self.radius_m.push(s.radius_m);
        self.mass_kg.push(mass);
        self.inv_mass_per_kg.push(1.0 / mass);
        self.inv_inertia_per_kg_m2.push(1.0 / inertia);
        self.position_m.push(s.position_m);
        self.velocity_m_per_s.push(s.velocity_m_per_s);
        self.angular_velocity_rad_per_s
            .push(s.angular_velocity_rad_per_s);
        self.force_n.push(DVec3::ZERO);
        self.torque_nm.push(DVec3::ZERO);
        self.clump.push(NO_CLUMP);
        self.body_offset_m.push(DVec3::ZERO);
        self.rolling_moment_nm.push(0.0);
        Ok(())
    }

    /// Turn the last pushed sphere into a member of clump `clump` (body `body`):
    /// it carries the clump's mass (contact effective mass = the body's, as in
    /// EDEM) and the smallest principal moment (bounds of the rolling torque).
    pub(crate) fn make_last_member(
        &mut self,
        clump: u32,
        body: u32,
        offset_m: DVec3,
        clump_mass_kg: f64,
        smallest_moment_kg_m2: f64,
    ) {
        let k = self.len() - 1;
        self.clump[k] = clump;
        self.body[k] = body;
        self.body_offset_m[k] = offset_m;
        self.mass_kg[k] = clump_mass_kg;
        self.inv_mass_per_kg[k] = 1.0 / clump_mass_kg;
        self.inv_inertia_per_kg_m2[k] = 1.0 / smallest_moment_kg_m2;
    }

    /// Reorder all arrays by `order` (new index k takes old index order[k]);
    /// `scratch` keeps its capacity, so repeated sorts do not allocate.
    pub(crate) fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch) {
        use reorder as apply;
        let s = scratch;
        apply(&mut self.id, order, &mut s.u32s);
        apply(&mut self.body, order, &mut s.u32s);
        apply(&mut self.material, order, &mut s.u16s);
        apply(&mut self.radius_m, order, &mut s.f64s);
        apply(&mut self.mass_kg, order, &mut s.f64s);
        apply(&mut self.inv_mass_per_kg, order, &mut s.f64s);
        apply(&mut self.inv_inertia_per_kg_m2, order, &mut s.f64s);
        apply(&mut self.position_m, order, &mut s.vectors);
        apply(&mut self.velocity_m_per_s, order, &mut s.vectors);
        apply(&mut self.angular_velocity_rad_per_s, order, &mut s.vectors);
        apply(&mut self.force_n, order, &mut s.vectors);
        apply(&mut self.torque_nm, order, &mut s.vectors);
        apply(&mut self.clump, order, &mut s.u32s);
        apply(&mut self.body_offset_m, order, &mut s.vectors);
        apply(&mut self.rolling_moment_nm, order, &mut s.f64s);
    }

    /// Index of the particle with stable id `id` (linear scan; for tests and tools).
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.id.iter().position(|&x| x == id)
    }

    /// Translational + rotational kinetic energy of the free spheres (clump
    /// members excluded: see [`crate::clump::ClumpBodies::kinetic_energy_j`]), J
    /// (fixed summation order).
    pub fn kinetic_energy_j(&self) -> f64 {
        let mut e = 0.0;
        for k in 0..self.len() {
            if self.clump[k] != NO_CLUMP {
                continue;
            }
            e += 0.5 * self.mass_kg[k] * self.velocity_m_per_s[k].length_squared()
                + 0.5 * self.angular_velocity_rad_per_s[k].length_squared()
                    / self.inv_inertia_per_kg_m2[k];
        }
        e
    }
}

/// `v` reordered by `order` (new index k takes old index order[k]) through
/// `tmp`, which takes v's old buffer: every array of a type can pass through
/// one scratch buffer without allocating once all of them hold n.
pub(crate) fn reorder<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32], tmp: &mut Vec<T>) {
    assert_eq!(v.len(), order.len());
    tmp.clear();
    // the gather is the costly part (random reads); the indexed parallel
    // extend writes in place into the kept capacity
    let src = &*v;
    tmp.par_extend(
        order
            .par_iter()
            .with_min_len(4096)
            .map(|&o| src[o as usize]),
    );
    std::mem::swap(v, tmp);
}
