//! Jittered simple-cubic lattices: a start for a packing that is to fall and
//! settle. Each coordinate of a regular lattice gets an independent uniform
//! jitter, so that the columns buckle instead of standing as perfect stacks.
//! The result is a [`DataFile`] (box and atoms), the same form as a particle
//! file read from disk, so a generated start and a read one build the same way.

use glam::DVec3;
use rand::RngExt;
use rand::SeedableRng;

use crate::data_file::{Atom, DataFile};

/// A lattice of `counts` monodisperse spheres, `spacing_m` apart, inside a box
/// from the origin to the lattice's extent plus `headroom_m` above it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JitteredLattice {
    /// Spheres along x, y and z.
    pub counts: [usize; 3],
    /// Distance between neighbouring lattice sites; the first site sits half a
    /// spacing from the box's lower corner.
    pub spacing_m: f64,
    /// Half-width of the uniform jitter added to each coordinate.
    pub jitter_m: f64,
    pub radius_m: f64,
    pub density_kg_per_m3: f64,
    /// Free space between the lattice's top and the box's top.
    pub headroom_m: f64,
}

impl JitteredLattice {
    /// Atoms in x-fastest order with ids from 1, jitter drawn from a PCG-64
    /// stream seeded with `seed` (x, y, z of each site in turn), so a seed
    /// gives the same positions on every machine and thread count.
    pub fn generate(&self, seed: u64) -> DataFile {
        let [nx, ny, nz] = self.counts;
        let (spacing, jitter) = (self.spacing_m, self.jitter_m);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let mut atoms = Vec::with_capacity(nx * ny * nz);
        let mut id = 0;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    id += 1;
                    let mut site =
                        |v: usize| (v as f64 + 0.5) * spacing + rng.random_range(-jitter..jitter);
                    let x = site(i);
                    let y = site(j);
                    let z = site(k);
                    atoms.push(Atom {
                        id,
                        atom_type: 1,
                        diameter_m: 2.0 * self.radius_m,
                        density_kg_per_m3: self.density_kg_per_m3,
                        position_m: DVec3::new(x, y, z),
                    });
                }
            }
        }
        DataFile {
            box_lo_m: DVec3::ZERO,
            box_hi_m: DVec3::new(
                nx as f64 * spacing,
                ny as f64 * spacing,
                nz as f64 * spacing + self.headroom_m,
            ),
            atoms,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sites_stay_within_the_jitter_and_the_seed_fixes_them() {
        let lattice = JitteredLattice {
            counts: [3, 2, 4],
            spacing_m: 0.021,
            jitter_m: 2e-4,
            radius_m: 0.01,
            density_kg_per_m3: 2050.0,
            headroom_m: 0.3,
        };
        let a = lattice.generate(7);
        assert_eq!(a.atoms.len(), 24);
        assert_eq!(a.box_hi_m, DVec3::new(0.063, 0.042, 4.0 * 0.021 + 0.3));
        // atom 6 is site (2, 1, 0): x-fastest order
        let site = DVec3::new(2.5, 1.5, 0.5) * 0.021;
        assert_eq!(a.atoms[5].id, 6);
        let d = a.atoms[5].position_m - site;
        assert!(d.abs().max_element() <= 2e-4, "{d}");
        assert!(d.length() > 0.0, "the site is jittered");
        assert_eq!(a, lattice.generate(7));
        assert_ne!(a, lattice.generate(8));
    }
}
