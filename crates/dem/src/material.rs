//! Materials (bulk elastic properties) and the per-material-pair parameter
//! table. Pair parameters (E*, G*, damping factor, friction, rolling friction,
//! surface energy) are mixed once at set-up, never per contact.

use serde::{Deserialize, Serialize};

use crate::error::{DemError, Result};

/// Bulk properties of one material. Walls may be rigid (`young_modulus_pa = +inf`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub name: String,
    pub density_kg_per_m3: f64,
    pub young_modulus_pa: f64,
    pub poisson_ratio: f64,
}

impl Material {
    pub fn new(
        name: &str,
        density_kg_per_m3: f64,
        young_modulus_pa: f64,
        poisson_ratio: f64,
    ) -> Self {
        Material {
            name: name.to_string(),
            density_kg_per_m3,
            young_modulus_pa,
            poisson_ratio,
        }
    }

    /// Build from the shear modulus (EDEM's input), E = 2G(1+ν).
    pub fn from_shear_modulus(
        name: &str,
        density_kg_per_m3: f64,
        shear_modulus_pa: f64,
        poisson_ratio: f64,
    ) -> Self {
        Self::new(
            name,
            density_kg_per_m3,
            2.0 * shear_modulus_pa * (1.0 + poisson_ratio),
            poisson_ratio,
        )
    }

    /// A rigid wall material (infinite modulus): contacts use only the particle's compliance.
    pub fn rigid(name: &str, poisson_ratio: f64) -> Self {
        Self::new(name, f64::INFINITY, f64::INFINITY, poisson_ratio)
    }

    pub fn shear_modulus_pa(&self) -> f64 {
        self.young_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Range checks; `rigid_allowed` lets walls carry an infinite modulus.
    pub fn validate(&self, rigid_allowed: bool) -> Result<()> {
        let f = |what: &str| format!("material '{}' {}", self.name, what);
        let e = self.young_modulus_pa;
        if e.is_nan() || e <= 0.0 || (e.is_infinite() && !rigid_allowed) {
            return Err(DemError::invalid(
                f("young_modulus_pa"),
                format!("{e} (must be positive and finite)"),
            ));
        }
        let nu = self.poisson_ratio;
        if nu.is_nan() || nu <= -1.0 || nu >= 0.5 {
            return Err(DemError::invalid(
                f("poisson_ratio"),
                format!("{nu} (must be in (-1, 0.5))"),
            ));
        }
        let rho = self.density_kg_per_m3;
        if !rigid_allowed && (rho.is_nan() || rho <= 0.0 || rho.is_infinite()) {
            return Err(DemError::invalid(
                f("density_kg_per_m3"),
                format!("{rho} (must be positive and finite)"),
            ));
        }
        if rigid_allowed && (rho.is_nan() || rho <= 0.0) {
            return Err(DemError::invalid(
                f("density_kg_per_m3"),
                format!("{rho} (must be positive)"),
            ));
        }
        Ok(())
    }
}

/// Interaction properties of one material pair (what EDEM calls the "interaction").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interaction {
    /// Coefficient of restitution, in (0, 1].
    pub restitution: f64,
    /// Static (Coulomb) friction coefficient μ_s.
    pub friction: f64,
    /// Rolling friction coefficient μ_r (dimensionless).
    pub rolling_friction: f64,
    /// JKR surface energy γ, EDEM's meaning (per surface; W = 2γ). 0 = no cohesion.
    pub surface_energy_j_per_m2: f64,
}

impl Default for Interaction {
    fn default() -> Self {
        Interaction {
            restitution: 0.5,
            friction: 0.5,
            rolling_friction: 0.0,
            surface_energy_j_per_m2: 0.0,
        }
    }
}

impl Interaction {
    pub fn validate(&self, pair: &str) -> Result<()> {
        let e = self.restitution;
        if !(e > 0.0 && e <= 1.0) {
            return Err(DemError::invalid(
                format!("{pair} restitution"),
                format!("{e} (must be in (0, 1])"),
            ));
        }
        for (name, v) in [
            ("friction", self.friction),
            ("rolling_friction", self.rolling_friction),
            ("surface_energy_j_per_m2", self.surface_energy_j_per_m2),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(DemError::invalid(
                    format!("{pair} {name}"),
                    format!("{v} (must be >= 0 and finite)"),
                ));
            }
        }
        Ok(())
    }
}

/// Normal-force model for pairs with a positive surface energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum CohesionModel {
    /// EDEM's printed JKR (version 1): one curve for approach and separation.
    #[default]
    Jkr,
    /// Attraction only after first touch (as LAMMPS `jkr`, EDEM's version 2 family).
    JkrHysteretic,
}

/// Rolling-resistance model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum RollingModel {
    /// EDEM "standard": constant directional torque −μ_r F_n R_i ω̂_i per particle.
    #[default]
    ConstantTorque,
    /// LIGGGHTS `cdt`: −μ_r R* F_n ω̂_rel with the relative spin ω_i − ω_j, less its
    /// component along the contact normal (LIGGGHTS' default, `torsionTorque off`),
    /// equal and opposite on the two bodies (for like-for-like comparisons with
    /// LIGGGHTS). Walls: ω_rel = ω_i and R* = R_i.
    RelativeConstantTorque,
    /// Elastic–plastic spring–dashpot (EDEM type C, Ai et al. 2011), damping ratio η_r.
    ElasticPlastic { damping_ratio: f64 },
}

/// Mixed parameters of one material pair, used by the contact laws.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairParameters {
    /// E*, 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j.
    pub effective_modulus_pa: f64,
    /// G*, 1/G* = (2−ν_i)/G_i + (2−ν_j)/G_j.
    pub effective_shear_modulus_pa: f64,
    /// 2√(5/6)·|β|, β = ln e / √(ln²e + π²): the damping force is this × √(S m*) × v.
    pub damping_factor: f64,
    pub friction: f64,
    pub rolling_friction: f64,
    pub surface_energy_j_per_m2: f64,
    pub restitution: f64,
    /// √(S_t/S_n) = √(4G*/E*): the tangential dashpot is this × the normal one.
    pub tangential_damping_ratio: f64,
}

/// 2√(5/6)|β(e)|: EDEM's Hertz–Mindlin damping factor.
pub fn damping_factor(restitution: f64) -> f64 {
    let ln_e = restitution.ln();
    let beta = ln_e / (ln_e * ln_e + std::f64::consts::PI * std::f64::consts::PI).sqrt();
    2.0 * (5.0f64 / 6.0).sqrt() * beta.abs()
}

fn inverse_modulus(m: &Material) -> f64 {
    if m.young_modulus_pa.is_infinite() {
        0.0
    } else {
        (1.0 - m.poisson_ratio * m.poisson_ratio) / m.young_modulus_pa
    }
}

fn inverse_shear(m: &Material) -> f64 {
    if m.young_modulus_pa.is_infinite() {
        0.0
    } else {
        (2.0 - m.poisson_ratio) / m.shear_modulus_pa()
    }
}

/// Mix two materials and their interaction once.
pub fn mix(a: &Material, b: &Material, inter: &Interaction) -> PairParameters {
    let e_star = 1.0 / (inverse_modulus(a) + inverse_modulus(b));
    let g_star = 1.0 / (inverse_shear(a) + inverse_shear(b));
    PairParameters {
        effective_modulus_pa: e_star,
        effective_shear_modulus_pa: g_star,
        tangential_damping_ratio: (4.0 * g_star / e_star).sqrt(),
        damping_factor: damping_factor(inter.restitution),
        friction: inter.friction,
        rolling_friction: inter.rolling_friction,
        surface_energy_j_per_m2: inter.surface_energy_j_per_m2,
        restitution: inter.restitution,
    }
}

/// All materials (particles and walls share one index space) and the mixed pair table.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MaterialTable {
    pub materials: Vec<Material>,
    /// Row-major n×n interaction properties (symmetric).
    pub interactions: Vec<Interaction>,
    /// Row-major n×n mixed parameters (symmetric).
    pub pairs: Vec<PairParameters>,
}

impl MaterialTable {
    /// A table with every pair set to `default_interaction`.
    pub fn new(materials: Vec<Material>, default_interaction: Interaction) -> Self {
        let n = materials.len();
        let mut t = MaterialTable {
            materials,
            interactions: vec![default_interaction; n * n],
            pairs: Vec::new(),
        };
        t.remix();
        t
    }

    pub fn len(&self) -> usize {
        self.materials.len()
    }

    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// Set one pair's interaction (both orders) and re-mix.
    pub fn set_interaction(&mut self, a: usize, b: usize, inter: Interaction) {
        let n = self.len();
        self.interactions[a * n + b] = inter;
        self.interactions[b * n + a] = inter;
        self.remix();
    }

    fn remix(&mut self) {
        let n = self.len();
        self.pairs = (0..n * n)
            .map(|k| {
                mix(
                    &self.materials[k / n],
                    &self.materials[k % n],
                    &self.interactions[k],
                )
            })
            .collect();
    }

    #[inline(always)]
    pub fn pair(&self, a: usize, b: usize) -> &PairParameters {
        &self.pairs[a * self.materials.len() + b]
    }

    /// Check every material and interaction; `wall_materials` may be rigid.
    pub fn validate(&self, wall_materials: &[usize]) -> Result<()> {
        for (k, m) in self.materials.iter().enumerate() {
            m.validate(wall_materials.contains(&k))?;
        }
        let n = self.len();
        for a in 0..n {
            for b in a..n {
                let label = format!(
                    "interaction '{}'-'{}'",
                    self.materials[a].name, self.materials[b].name
                );
                self.interactions[a * n + b].validate(&label)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_spheres_mix_to_the_textbook_effective_moduli() {
        let m = Material::from_shear_modulus("s", 2050.0, 1e6, 0.3);
        let p = mix(&m, &m, &Interaction::default());
        // E = 2G(1 + ν) = 2.6e6 Pa: E* = E / (2(1 − ν²)) = 1.4286e6 Pa and
        // G* = G / (2(2 − ν)) = 2.941e5 Pa for G = 1e6 Pa, ν = 0.3
        assert!((p.effective_modulus_pa - 2.6e6 / (2.0 * (1.0 - 0.09))).abs() < 1e-6);
        assert!((p.effective_shear_modulus_pa - 1e6 / (2.0 * 1.7)).abs() < 1e-6);
    }

    #[test]
    fn rigid_wall_keeps_only_the_particle_compliance() {
        let m = Material::new("s", 2700.0, 70e9, 0.33);
        let w = Material::rigid("w", 0.33);
        let p = mix(&m, &w, &Interaction::default());
        assert!((p.effective_modulus_pa - 70e9 / (1.0 - 0.33 * 0.33)).abs() < 1.0);
    }

    #[test]
    fn damping_factor_is_zero_for_elastic_and_grows_as_e_falls() {
        assert_eq!(damping_factor(1.0), 0.0);
        assert!(damping_factor(0.2) > damping_factor(0.5));
        // β(0.5) = ln 0.5/√(ln²0.5+π²) = −0.2155
        assert!((damping_factor(0.5) - 2.0 * (5.0f64 / 6.0).sqrt() * 0.215_45).abs() < 1e-4);
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let m = Material::new("soil", 2000.0, 1e7, 0.5);
        let e = m.validate(false).unwrap_err().to_string();
        assert!(e.contains("poisson_ratio"), "{e}");
        let m = Material::new("soil", 2000.0, -1.0, 0.3);
        assert!(m
            .validate(false)
            .unwrap_err()
            .to_string()
            .contains("young_modulus_pa"));
        let i = Interaction {
            restitution: 1.2,
            ..Default::default()
        };
        assert!(i
            .validate("x")
            .unwrap_err()
            .to_string()
            .contains("restitution"));
        let i = Interaction {
            restitution: 0.0,
            ..Default::default()
        };
        assert!(i.validate("x").is_err());
    }
}
