//! An insertion as engine input: free spheres, clumps, or a whole scene.

use glam::DVec3;

use geometry::ClumpTemplate;

use super::spec::Insertion;
use crate::clump::ClumpSpec;
use crate::error::{DemError, Result};
use crate::particles::SphereSpec;
use crate::sim::Scene;
use crate::wall::Wall;

impl Insertion {
    /// One line for logs.
    pub fn summary(&self) -> String {
        format!(
            "inserted {} particles (per class {:?}), packing fraction {:.4}, {} attempts, seed {}",
            self.placements.len(),
            self.counts,
            self.packing_fraction,
            self.attempts,
            self.seed
        )
    }

    /// Solid-volume share of each class as placed.
    pub fn volume_fractions(&self) -> Vec<f64> {
        self.counts
            .iter()
            .zip(&self.classes)
            .map(|(&n, c)| n as f64 * c.template.volume_m3 / self.solid_volume_m3)
            .collect()
    }

    /// Number share of each class as placed.
    pub fn number_fractions(&self) -> Vec<f64> {
        let n = self.placements.len() as f64;
        self.counts.iter().map(|&c| c as f64 / n).collect()
    }

    /// World centres and radii of every member sphere, in placement order.
    pub fn member_spheres(&self) -> Vec<(DVec3, f64)> {
        let mut out = Vec::new();
        for p in &self.placements {
            for &(c, r) in &self.classes[p.class].template.spheres_body {
                out.push((p.position_m + p.orientation * c, r));
            }
        }
        out
    }

    /// Free spheres for [`Simulation::new`](crate::Simulation::new); every class must be a one-sphere
    /// template (the sphere centre is the centre of mass).
    pub fn sphere_specs(&self) -> Result<Vec<SphereSpec>> {
        if let Some((k, c)) = self
            .classes
            .iter()
            .enumerate()
            .find(|(_, c)| c.template.spheres_body.len() != 1)
        {
            return Err(DemError::invalid(
                format!("classes[{k}].template"),
                format!(
                    "has {} spheres; use clump_specs or scene for clumps",
                    c.template.spheres_body.len()
                ),
            ));
        }
        Ok(self
            .placements
            .iter()
            .map(|p| {
                let c = &self.classes[p.class];
                SphereSpec::at(p.position_m, c.template.spheres_body[0].1, c.material)
            })
            .collect())
    }

    /// The class templates, in class order (template index = class index).
    pub fn templates(&self) -> Vec<ClumpTemplate> {
        self.classes.iter().map(|c| c.template.clone()).collect()
    }

    /// Every particle as a clump at rest (template index = class index, see
    /// [`Insertion::templates`]), one-sphere templates included.
    pub fn clump_specs(&self) -> Vec<ClumpSpec> {
        self.placements
            .iter()
            .map(|p| {
                ClumpSpec::at(
                    p.class,
                    p.position_m,
                    p.orientation,
                    self.classes[p.class].material,
                )
            })
            .collect()
    }

    /// A scene with one-sphere classes as free spheres and the others as
    /// clumps (templates renumbered to the multi-sphere classes only).
    pub fn scene(&self, walls: Vec<Wall>) -> Scene {
        let mut template_of_class = vec![usize::MAX; self.classes.len()];
        let mut clump_templates = Vec::new();
        for (k, c) in self.classes.iter().enumerate() {
            if c.template.spheres_body.len() > 1 {
                template_of_class[k] = clump_templates.len();
                clump_templates.push(c.template.clone());
            }
        }
        let mut spheres = Vec::new();
        let mut clumps = Vec::new();
        for p in &self.placements {
            let c = &self.classes[p.class];
            if template_of_class[p.class] == usize::MAX {
                spheres.push(SphereSpec::at(
                    p.position_m,
                    c.template.spheres_body[0].1,
                    c.material,
                ));
            } else {
                clumps.push(ClumpSpec::at(
                    template_of_class[p.class],
                    p.position_m,
                    p.orientation,
                    c.material,
                ));
            }
        }
        Scene {
            spheres,
            clump_templates,
            clumps,
            walls,
            ..Scene::default()
        }
    }
}
