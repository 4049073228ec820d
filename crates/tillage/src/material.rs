//! The soil of Table 2 (Liu et al. 2025): three layers Az / E / Cy with their
//! particle sizes, bulk properties and interactions, the steel of the tines,
//! the clump shapes the particles are made of, and the two scale factors that
//! make a bin affordable (coarse-graining and a lowered shear modulus).
//!
//! Table 2 lost the multipliers of two rows in print; [`Table2Reading`] holds
//! the reading chosen (docs/tillage.md, "Materials of Table 2"). Everything
//! here is SI; depths are measured down from the original soil surface.

use dem::insert::SizeClass;
use dem::{Interaction, Material, MaterialTable};
use geometry::ClumpTemplate;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Shape of the multi-sphere clump of one particle class; every member sphere
/// has the class radius r.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ClumpShape {
    /// One sphere (no clump).
    Sphere,
    /// Two spheres, centres r apart (aspect ratio 1.5): the cheapest shape that
    /// resists rolling by its form as well as by rolling friction.
    #[default]
    Pair,
    /// Three spheres, centres on an equilateral triangle of side r (a flat,
    /// more angular crumb).
    Triangle,
}

impl ClumpShape {
    /// Member spheres (centre, radius) of a clump of member radius `radius_m`.
    pub fn spheres(self, radius_m: f64) -> Vec<(DVec3, f64)> {
        let r = radius_m;
        match self {
            ClumpShape::Sphere => vec![(DVec3::ZERO, r)],
            ClumpShape::Pair => vec![
                (DVec3::new(-0.5 * r, 0.0, 0.0), r),
                (DVec3::new(0.5 * r, 0.0, 0.0), r),
            ],
            ClumpShape::Triangle => {
                // circumradius of an equilateral triangle of side r
                let c = r / 3f64.sqrt();
                (0..3)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 3.0;
                        (DVec3::new(c * a.cos(), c * a.sin(), 0.0), r)
                    })
                    .collect()
            }
        }
    }

    /// Spheres per clump.
    pub fn sphere_count(self) -> usize {
        match self {
            ClumpShape::Sphere => 1,
            ClumpShape::Pair => 2,
            ClumpShape::Triangle => 3,
        }
    }

    /// The clump template (mass properties per unit density) for member radius `radius_m`.
    pub fn template(self, radius_m: f64) -> Result<ClumpTemplate, String> {
        ClumpTemplate::new(&self.spheres(radius_m)).map_err(|e| e.to_string())
    }
}

/// One particle class of a layer: member radius, share of the layer's solid
/// volume, clump shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticleClass {
    /// Member-sphere radius at scale 1 (Table 2's "particle radius"), m.
    pub radius_m: f64,
    /// Share of the layer's solid volume; the classes of a layer sum to 1.
    pub volume_fraction: f64,
    pub shape: ClumpShape,
}

/// Interaction of soil with one counterpart (the same soil, or steel).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactProperties {
    pub restitution: f64,
    pub static_friction: f64,
    pub rolling_friction: f64,
    /// JKR surface energy γ, EDEM's meaning (per surface, W = 2γ), J/m².
    pub surface_energy_j_per_m2: f64,
}

impl ContactProperties {
    fn interaction(&self, cohesion: bool, surface_energy_factor: f64) -> Interaction {
        Interaction {
            restitution: self.restitution,
            friction: self.static_friction,
            rolling_friction: self.rolling_friction,
            surface_energy_j_per_m2: if cohesion {
                self.surface_energy_j_per_m2 * surface_energy_factor
            } else {
                0.0
            },
        }
    }
}

/// One soil layer: depth band, particles, bulk properties, interactions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilLayer {
    /// "Az", "E" or "Cy" (the horizon's name).
    pub name: String,
    /// Depth of the layer's top below the soil surface, m.
    pub top_depth_m: f64,
    /// Depth of the layer's bottom below the soil surface, m (the bin floor
    /// cuts it when the bin is shallower).
    pub bottom_depth_m: f64,
    pub classes: Vec<ParticleClass>,
    pub density_kg_per_m3: f64,
    pub poisson_ratio: f64,
    /// Shear modulus at stiffness scale 1, Pa.
    pub shear_modulus_pa: f64,
    pub soil_soil: ContactProperties,
    pub soil_steel: ContactProperties,
}

/// The tines' steel (Table 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Steel {
    pub density_kg_per_m3: f64,
    pub poisson_ratio: f64,
    pub shear_modulus_pa: f64,
}

impl Steel {
    /// ρ 7865 kg/m³, ν 0.3, G 7.9·10¹⁰ Pa (Table 2 prints "(1010) 7.9").
    pub const TABLE_2: Steel = Steel {
        density_kg_per_m3: 7865.0,
        poisson_ratio: 0.3,
        shear_modulus_pa: 7.9e10,
    };
}

/// How the two damaged rows of Table 2 are read: the printed numbers are
/// multiplied by these.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table2Reading {
    /// The shear modulus row prints 100 / 300 / 300 / 400 "Pa"; read as MPa.
    pub shear_modulus_unit_pa: f64,
    /// The density row prints 2.05 / 2.1 / 2.1 / 2.3 "kg/m³"; read as 10³ kg/m³.
    pub density_unit_kg_per_m3: f64,
}

impl Default for Table2Reading {
    fn default() -> Self {
        Table2Reading {
            shear_modulus_unit_pa: 1e6,
            density_unit_kg_per_m3: 1e3,
        }
    }
}

/// Coarse-graining and softening of a bin.
///
/// - `particle_scale` s ≥ 1 multiplies every particle radius. After Thakur,
///   Ooi & Ahmadian (2016) and Feng & Owen (2014), the contact stiffness must
///   grow with d and the adhesive force with d² for the bulk response to stay
///   the same: Hertz with the modulus kept does the first (at overlaps ∝ d the
///   force grows with d², the stress is unchanged); for JKR, whose pull-off
///   force is 3πγR*, the surface energy is multiplied by s. Density, Poisson
///   ratio and the friction coefficients are kept. Weight grows with s³, so
///   the ratio of adhesion to weight falls as 1/s while cohesive stress
///   (pull-off / d²) is kept.
/// - `stiffness_scale` κ ∈ (0, 1] multiplies the soil shear modulus (steel is
///   kept). The Rayleigh step grows as 1/√κ (dt ∝ R√(ρ/G)); static contact
///   forces are set by weight and the tool and do not change, but overlaps
///   grow as κ^(−2/3) and impact forces fall as κ^(1/5) (Hertz).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scaling {
    pub particle_scale: f64,
    pub stiffness_scale: f64,
}

impl Default for Scaling {
    fn default() -> Self {
        Scaling {
            particle_scale: 1.0,
            stiffness_scale: 1.0,
        }
    }
}

impl Scaling {
    /// Radius of a class at this scale, m.
    pub fn radius_m(&self, radius_at_scale_1_m: f64) -> f64 {
        radius_at_scale_1_m * self.particle_scale
    }

    /// Factor on the surface energy (= s).
    pub fn surface_energy_factor(&self) -> f64 {
        self.particle_scale
    }

    /// Factor on the time step at a fixed Rayleigh fraction: s/√κ.
    pub fn time_step_factor(&self) -> f64 {
        self.particle_scale / self.stiffness_scale.sqrt()
    }

    pub fn validate(&self) -> Result<(), String> {
        let s = self.particle_scale;
        if !(s.is_finite() && s >= 1.0) {
            return Err(format!("particle_scale {s} (must be >= 1)"));
        }
        let k = self.stiffness_scale;
        if !(k.is_finite() && k > 0.0 && k <= 1.0) {
            return Err(format!("stiffness_scale {k} (must be in (0, 1])"));
        }
        Ok(())
    }
}

/// The mixing rule between two layers (where layers meet): restitution and
/// both friction coefficients are the arithmetic mean of the two layers'
/// soil–soil values; the surface energy is the geometric mean √(γ_a γ_b),
/// the Berthelot (Girifalco–Good) rule for the work of adhesion between two
/// different surfaces. Between a layer and itself it gives the layer's values.
pub fn mix_layers(a: &ContactProperties, b: &ContactProperties) -> ContactProperties {
    ContactProperties {
        restitution: 0.5 * (a.restitution + b.restitution),
        static_friction: 0.5 * (a.static_friction + b.static_friction),
        rolling_friction: 0.5 * (a.rolling_friction + b.rolling_friction),
        surface_energy_j_per_m2: (a.surface_energy_j_per_m2 * b.surface_energy_j_per_m2).sqrt(),
    }
}

/// All materials of a bin: the soil layers (top first), the tines' steel and
/// the bin walls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilBinMaterials {
    pub layers: Vec<SoilLayer>,
    pub steel: Steel,
}

/// Indices into the [`MaterialTable`] of [`SoilBinMaterials::material_table`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaterialIndices {
    /// Layer k has material k.
    pub layers: usize,
    /// The tines.
    pub steel: usize,
    /// The bin's floor and side walls.
    pub bin_wall: usize,
}

impl SoilBinMaterials {
    /// Table 2 as read by `reading`. Columns: Az (0–50 mm, r 10 mm), E (50–200
    /// mm, r 10 and 12 mm, two columns with the same properties), Cy (200–800
    /// mm, r 10 mm). The JKR row's four values 1.2 / 3.7 / 3.7 / 5.9 J/m² are one
    /// per column: 1.2 for Az, 3.7 for both E columns (10 and 12 mm), 5.9 for
    /// Cy. The table gives one surface-energy row; it is applied to soil–steel
    /// too (the paper adopts JKR for the soil's adhesion to the implement).
    /// Clump shapes are not in the paper: Az and Cy are two-sphere pairs, E's
    /// blend (half the volume each) three-sphere triangles.
    pub fn table_2(reading: &Table2Reading) -> Self {
        let g = reading.shear_modulus_unit_pa;
        let rho = reading.density_unit_kg_per_m3;
        let steel = |e: f64, mu: f64, mu_r: f64, gamma: f64| ContactProperties {
            restitution: e,
            static_friction: mu,
            rolling_friction: mu_r,
            surface_energy_j_per_m2: gamma,
        };
        let az = SoilLayer {
            name: "Az".into(),
            top_depth_m: 0.0,
            bottom_depth_m: 0.05,
            classes: vec![ParticleClass {
                radius_m: 0.010,
                volume_fraction: 1.0,
                shape: ClumpShape::Pair,
            }],
            density_kg_per_m3: 2.05 * rho,
            poisson_ratio: 0.28,
            shear_modulus_pa: 100.0 * g,
            soil_soil: steel(0.4, 0.4, 0.2, 1.2),
            soil_steel: steel(0.5, 0.45, 0.08, 1.2),
        };
        let e = SoilLayer {
            name: "E".into(),
            top_depth_m: 0.05,
            bottom_depth_m: 0.20,
            classes: vec![
                ParticleClass {
                    radius_m: 0.010,
                    volume_fraction: 0.5,
                    shape: ClumpShape::Triangle,
                },
                ParticleClass {
                    radius_m: 0.012,
                    volume_fraction: 0.5,
                    shape: ClumpShape::Triangle,
                },
            ],
            density_kg_per_m3: 2.1 * rho,
            poisson_ratio: 0.36,
            shear_modulus_pa: 300.0 * g,
            soil_soil: steel(0.6, 0.5, 0.4, 3.7),
            soil_steel: steel(0.5, 0.5, 0.1, 3.7),
        };
        let cy = SoilLayer {
            name: "Cy".into(),
            top_depth_m: 0.20,
            bottom_depth_m: 0.80,
            classes: vec![ParticleClass {
                radius_m: 0.010,
                volume_fraction: 1.0,
                shape: ClumpShape::Pair,
            }],
            density_kg_per_m3: 2.3 * rho,
            poisson_ratio: 0.36,
            shear_modulus_pa: 400.0 * g,
            soil_soil: steel(0.6, 0.55, 0.5, 5.9),
            soil_steel: steel(0.5, 0.55, 0.1, 5.9),
        };
        SoilBinMaterials {
            layers: vec![az, e, cy],
            steel: Steel::TABLE_2,
        }
    }

    pub fn indices(&self) -> MaterialIndices {
        MaterialIndices {
            layers: self.layers.len(),
            steel: self.layers.len(),
            bin_wall: self.layers.len() + 1,
        }
    }

    /// Index of the layer named `name`.
    pub fn layer_index(&self, name: &str) -> Option<usize> {
        self.layers.iter().position(|l| l.name == name)
    }

    /// Range checks, naming the layer and the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.layers.is_empty() {
            return Err("no soil layers".into());
        }
        let mut depth = 0.0;
        for l in &self.layers {
            let f = |what: &str, v: f64| format!("layer {} {what} {v}", l.name);
            if (l.top_depth_m - depth).abs() > 1e-9 {
                return Err(format!(
                    "layer {} top_depth {} m: layers must follow each other from the surface without a gap (expected {} m)",
                    l.name, l.top_depth_m, depth
                ));
            }
            if !(l.bottom_depth_m > l.top_depth_m && l.bottom_depth_m.is_finite()) {
                return Err(f("bottom_depth_m", l.bottom_depth_m) + " (must be below its top)");
            }
            depth = l.bottom_depth_m;
            if l.classes.is_empty() {
                return Err(format!("layer {} has no particle classes", l.name));
            }
            let mut sum = 0.0;
            for c in &l.classes {
                if !(c.radius_m > 0.0 && c.radius_m.is_finite()) {
                    return Err(f("radius_m", c.radius_m) + " (must be positive)");
                }
                if !(c.volume_fraction > 0.0 && c.volume_fraction <= 1.0) {
                    return Err(f("volume_fraction", c.volume_fraction) + " (must be in (0, 1])");
                }
                sum += c.volume_fraction;
            }
            if (sum - 1.0).abs() > 1e-6 {
                return Err(format!(
                    "layer {} volume fractions sum to {sum} (must be 1)",
                    l.name
                ));
            }
            let m = Material::from_shear_modulus(
                &l.name,
                l.density_kg_per_m3,
                l.shear_modulus_pa,
                l.poisson_ratio,
            );
            m.validate(false).map_err(|e| e.to_string())?;
            for (what, p) in [("soil-soil", &l.soil_soil), ("soil-steel", &l.soil_steel)] {
                p.interaction(true, 1.0)
                    .validate(&format!("layer {} {what}", l.name))
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    }

    /// The engine's table at `scaling`: layer k is material k, then steel, then
    /// the bin wall (steel's bulk properties, the layers' soil–steel restitution
    /// and friction, no adhesion, so that the walls do not hold the bed up).
    /// `cohesion = false` sets every surface energy to zero (packing).
    pub fn material_table(&self, scaling: &Scaling, cohesion: bool) -> MaterialTable {
        let idx = self.indices();
        let mut materials: Vec<Material> = self
            .layers
            .iter()
            .map(|l| {
                Material::from_shear_modulus(
                    &l.name,
                    l.density_kg_per_m3,
                    l.shear_modulus_pa * scaling.stiffness_scale,
                    l.poisson_ratio,
                )
            })
            .collect();
        let s = &self.steel;
        materials.push(Material::from_shear_modulus(
            "steel",
            s.density_kg_per_m3,
            s.shear_modulus_pa,
            s.poisson_ratio,
        ));
        materials.push(Material::from_shear_modulus(
            "bin_wall",
            s.density_kg_per_m3,
            s.shear_modulus_pa,
            s.poisson_ratio,
        ));
        let mut table = MaterialTable::new(materials, Interaction::default());
        let factor = scaling.surface_energy_factor();
        for (a, la) in self.layers.iter().enumerate() {
            for (b, lb) in self.layers.iter().enumerate().skip(a) {
                let p = mix_layers(&la.soil_soil, &lb.soil_soil);
                table.set_interaction(a, b, p.interaction(cohesion, factor));
            }
            table.set_interaction(a, idx.steel, la.soil_steel.interaction(cohesion, factor));
            table.set_interaction(a, idx.bin_wall, la.soil_steel.interaction(false, factor));
        }
        table
    }

    /// The insertion size classes of layer `k` at `scaling` (material k).
    pub fn size_classes(&self, k: usize, scaling: &Scaling) -> Result<Vec<SizeClass>, String> {
        self.layers[k]
            .classes
            .iter()
            .map(|c| {
                SizeClass::clump(
                    &c.shape.spheres(scaling.radius_m(c.radius_m)),
                    c.volume_fraction,
                    k,
                )
                .map_err(|e| e.to_string())
            })
            .collect()
    }

    /// Largest member radius of any layer at `scaling`, m.
    pub fn largest_radius_m(&self, scaling: &Scaling) -> f64 {
        self.layers
            .iter()
            .flat_map(|l| l.classes.iter())
            .map(|c| scaling.radius_m(c.radius_m))
            .fold(0.0, f64::max)
    }

    /// Smallest member radius of any layer at `scaling`, m.
    pub fn smallest_radius_m(&self, scaling: &Scaling) -> f64 {
        self.layers
            .iter()
            .flat_map(|l| l.classes.iter())
            .map(|c| scaling.radius_m(c.radius_m))
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem::contact::jkr;

    fn table() -> SoilBinMaterials {
        SoilBinMaterials::table_2(&Table2Reading::default())
    }

    /// Most tensile force along EDEM's JKR curve, found by a scan of the
    /// contact radius (the curve's minimum is at a³ = 9πγR*²/(4E*)).
    fn pull_off_n(e_star: f64, r_star: f64, gamma: f64) -> f64 {
        let a0 = jkr::radius_scale_m(e_star, r_star, gamma);
        (1..20_000)
            .map(|k| jkr::force_of_contact_radius(e_star, r_star, gamma, a0 * k as f64 * 1e-4))
            .fold(f64::INFINITY, f64::min)
            .abs()
    }

    #[test]
    fn table_2_reading_and_layers() {
        let t = table();
        t.validate().unwrap();
        let names: Vec<&str> = t.layers.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, ["Az", "E", "Cy"]);
        assert_eq!(t.layers[0].shear_modulus_pa, 1e8);
        assert_eq!(t.layers[2].shear_modulus_pa, 4e8);
        assert!((t.layers[1].density_kg_per_m3 - 2100.0).abs() < 1e-9);
        let gammas: Vec<f64> = t
            .layers
            .iter()
            .map(|l| l.soil_soil.surface_energy_j_per_m2)
            .collect();
        assert_eq!(gammas, [1.2, 3.7, 5.9]);
        let radii: Vec<f64> = t.layers[1].classes.iter().map(|c| c.radius_m).collect();
        assert_eq!(radii, [0.010, 0.012]);
    }

    #[test]
    fn mixing_rule_between_layers() {
        let t = table();
        let m = t.material_table(&Scaling::default(), true);
        let n = m.len();
        let az_e = m.interactions[1];
        assert!((az_e.friction - 0.45).abs() < 1e-12);
        assert!((az_e.restitution - 0.5).abs() < 1e-12);
        assert!((az_e.surface_energy_j_per_m2 - (1.2f64 * 3.7).sqrt()).abs() < 1e-12);
        // a layer with itself keeps its own values; the table is symmetric
        assert_eq!(m.interactions[n + 1].surface_energy_j_per_m2, 3.7);
        assert_eq!(m.interactions[1], m.interactions[n]);
        // no adhesion to the bin walls; none at all while packing
        let idx = t.indices();
        assert_eq!(m.interactions[idx.bin_wall].surface_energy_j_per_m2, 0.0);
        assert_eq!(m.interactions[idx.steel].surface_energy_j_per_m2, 1.2);
        let dry = t.material_table(&Scaling::default(), false);
        assert!(dry
            .interactions
            .iter()
            .all(|i| i.surface_energy_j_per_m2 == 0.0));
        dry.validate(&[]).unwrap();
    }

    #[test]
    fn stiffness_scale_lowers_the_soil_modulus_and_lengthens_the_step() {
        let t = table();
        let soft = Scaling {
            particle_scale: 1.0,
            stiffness_scale: 0.01,
        };
        let m = t.material_table(&soft, true);
        assert!((m.materials[0].shear_modulus_pa() - 1e6).abs() < 1e-3);
        // steel is kept
        assert!((m.materials[t.indices().steel].shear_modulus_pa() - 7.9e10).abs() < 1.0);
        let tr = |g: f64| dem::timestep::rayleigh_time_sphere_s(0.01, 2050.0, g, 0.28);
        let ratio = tr(m.materials[0].shear_modulus_pa()) / tr(1e8);
        assert!((ratio - soft.time_step_factor()).abs() < 1e-9, "{ratio}");
    }

    #[test]
    fn coarse_graining_scales_pull_off_with_the_square_of_the_size() {
        // Thakur et al. (2016): adhesive force ∝ d², contact force at similar
        // overlap ∝ d² (stiffness ∝ d), so stresses are scale-free.
        let t = table();
        let s = 2.5;
        let coarse = Scaling {
            particle_scale: s,
            stiffness_scale: 1.0,
        };
        for k in 0..t.layers.len() {
            let fine = t.material_table(&Scaling::default(), true);
            let big = t.material_table(&coarse, true);
            let r = t.layers[k].classes[0].radius_m;
            let (p1, p2) = (fine.pair(k, k), big.pair(k, k));
            let f1 = pull_off_n(p1.effective_modulus_pa, 0.5 * r, p1.surface_energy_j_per_m2);
            let f2 = pull_off_n(
                p2.effective_modulus_pa,
                0.5 * coarse.radius_m(r),
                p2.surface_energy_j_per_m2,
            );
            assert!((f2 / f1 - s * s).abs() < 1e-3 * s * s, "{}", f2 / f1);
            // and the closed form 3πγR*
            let expect = 3.0 * std::f64::consts::PI * p1.surface_energy_j_per_m2 * 0.5 * r;
            assert!((f1 - expect).abs() < 1e-3 * expect, "{f1} {expect}");
            // Hertz at overlaps ∝ d: F = 4/3 E* √R* δ^1.5 grows with s²
            let hertz = |e: f64, rs: f64, d: f64| 4.0 / 3.0 * e * rs.sqrt() * d.powf(1.5);
            let h1 = hertz(p1.effective_modulus_pa, 0.5 * r, 0.01 * r);
            let h2 = hertz(p2.effective_modulus_pa, 0.5 * s * r, 0.01 * s * r);
            assert!((h2 / h1 - s * s).abs() < 1e-9);
        }
        // the radii of the classes follow
        let c = t.size_classes(1, &coarse).unwrap();
        let r_max = c[1]
            .template
            .spheres_body
            .iter()
            .map(|x| x.1)
            .fold(0.0, f64::max);
        assert!((r_max - 0.012 * s).abs() < 1e-12);
    }

    #[test]
    fn clump_shapes_have_their_sphere_counts_and_touching_members() {
        for shape in [ClumpShape::Sphere, ClumpShape::Pair, ClumpShape::Triangle] {
            let sp = shape.spheres(0.01);
            assert_eq!(sp.len(), shape.sphere_count());
            for a in 0..sp.len() {
                for b in a + 1..sp.len() {
                    assert!(((sp[a].0 - sp[b].0).length() - 0.01).abs() < 1e-12);
                }
            }
            let t = shape.template(0.01).unwrap();
            assert!(t.volume_m3 > 0.0);
        }
    }

    #[test]
    fn bad_values_name_the_layer() {
        let mut t = table();
        t.layers[1].classes[0].volume_fraction = 0.7;
        assert!(t.validate().unwrap_err().contains("layer E"));
        let mut t = table();
        t.layers[2].poisson_ratio = 0.6;
        assert!(t.validate().unwrap_err().contains("poisson"));
        assert!(Scaling {
            particle_scale: 0.5,
            stiffness_scale: 1.0
        }
        .validate()
        .is_err());
    }
}
