//! Contact laws as pure functions: kinematics of one contact + mixed pair
//! parameters + history → forces, torques and new history. The same law serves
//! sphere–sphere, sphere–wall and sphere–triangle (mesh tool) contacts; their
//! kinematics come from [`geometry`].

pub mod batch;
pub(crate) mod geometry;
pub mod hertz_mindlin;
pub mod jkr;
pub mod rolling;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::material::{CohesionModel, PairParameters, RollingModel};
use hertz_mindlin::{hertz_normal, mindlin_tangential, rotate_into_plane, NormalForce};

/// The models in force for a whole simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct ContactModels {
    pub cohesion: CohesionModel,
    pub rolling: RollingModel,
}

/// Per-contact state carried from step to step (and across neighbour rebuilds).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactHistory {
    /// Tangential spring displacement (i relative to j), m.
    pub tangential_m: DVec3,
    /// Elastic–plastic rolling spring torque on i, N·m.
    pub rolling_nm: DVec3,
    /// The surfaces have touched since the contact was last cut (hysteretic JKR).
    pub touched: bool,
}

impl ContactHistory {
    /// Whether anything must be carried over a rebuild.
    #[inline]
    pub fn is_active(&self) -> bool {
        self.touched || self.tangential_m != DVec3::ZERO || self.rolling_nm != DVec3::ZERO
    }
}

/// What the contact list keeps per contact: the tangential spring and the
/// touched flag (32 bytes). The rolling spring lives in its own array, present
/// only when the elastic–plastic rolling model is on.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StoredHistory {
    pub tangential_m: DVec3,
    pub touched: bool,
}

impl StoredHistory {
    #[inline]
    pub fn is_active(&self) -> bool {
        self.touched || self.tangential_m != DVec3::ZERO
    }

    #[inline]
    pub fn with_rolling(&self, rolling_nm: DVec3) -> ContactHistory {
        ContactHistory {
            tangential_m: self.tangential_m,
            rolling_nm,
            touched: self.touched,
        }
    }
}

impl From<&ContactHistory> for StoredHistory {
    #[inline]
    fn from(h: &ContactHistory) -> Self {
        StoredHistory {
            tangential_m: h.tangential_m,
            touched: h.touched,
        }
    }
}

/// Geometry and kinematics of one contact, as the engine measures it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactKinematics {
    /// Unit normal pointing from j towards i.
    pub normal: DVec3,
    /// δ = R_i + R_j − distance (negative = gap), m.
    pub overlap_m: f64,
    pub effective_radius_m: f64,
    pub effective_mass_kg: f64,
    /// Lever arms of the tangential force: the undeformed radii R_i, R_j (as
    /// LAMMPS/LIGGGHTS; 0 for a wall), m.
    pub lever_i_m: f64,
    pub lever_j_m: f64,
    /// Centre-to-contact distances for rolling friction (EDEM: R_i − δ/2, wall R_i − δ), m.
    pub rolling_lever_i_m: f64,
    pub rolling_lever_j_m: f64,
    /// Velocity of i's surface relative to j's at the contact point, m/s.
    pub relative_velocity_m_per_s: DVec3,
    pub omega_i_rad_per_s: DVec3,
    pub omega_j_rad_per_s: DVec3,
    /// Rolling inertia I_r for the elastic–plastic rolling dashpot, kg·m².
    pub rolling_inertia_kg_m2: f64,
}

/// Forces of one contact.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactForces {
    /// Force on i (j gets −force_i), N.
    pub force_i_n: DVec3,
    pub torque_i_nm: DVec3,
    pub torque_j_nm: DVec3,
    /// Magnitudes μ_r F_n R of EDEM's standard rolling torque on i and on j
    /// (`RollingModel::ConstantTorque` only; not in the torques above): the
    /// integrator applies their sum per body along −ω̂ of that body, implicitly
    /// (see [`rolling::constant_torque_implicit`]), N·m.
    pub rolling_i_nm: f64,
    pub rolling_j_nm: f64,
}

/// Cut-off overlap of a pair: 0 for non-cohesive pairs, δ_c < 0 for JKR pairs.
#[inline]
pub fn interaction_threshold_m(p: &PairParameters, effective_radius_m: f64) -> f64 {
    if p.surface_energy_j_per_m2 > 0.0 {
        jkr::cutoff_overlap_m(
            p.effective_modulus_pa,
            effective_radius_m,
            p.surface_energy_j_per_m2,
        )
    } else {
        0.0
    }
}

/// Evaluate one contact. Returns the forces and the new history; a contact out of
/// range returns zero forces and a cleared history.
#[inline(always)]
pub fn evaluate(
    p: &PairParameters,
    models: &ContactModels,
    k: &ContactKinematics,
    history: &ContactHistory,
    dt_s: f64,
) -> (ContactForces, ContactHistory) {
    let scales = if p.surface_energy_j_per_m2 > 0.0 {
        let (e, r, g) = (
            p.effective_modulus_pa,
            k.effective_radius_m,
            p.surface_energy_j_per_m2,
        );
        let cutoff_overlap_m = jkr::cutoff_overlap_m(e, r, g);
        if k.overlap_m < cutoff_overlap_m {
            // beyond the cut-off: spare the second cube root
            return (ContactForces::default(), ContactHistory::default());
        }
        Some(jkr::JkrScales {
            cutoff_overlap_m,
            radius_scale_m: jkr::radius_scale_m(e, r, g),
        })
    } else {
        None
    };
    evaluate_scaled(p, models, k, history, dt_s, scales)
}

/// [`evaluate`] with a cohesive pair's [`jkr::JkrScales`] given (they must be
/// `JkrScales::of` this pair's E*, R*, γ; `None` for a non-cohesive pair):
/// the same bits without the two cube roots.
#[inline(always)]
pub fn evaluate_scaled(
    p: &PairParameters,
    models: &ContactModels,
    k: &ContactKinematics,
    history: &ContactHistory,
    dt_s: f64,
    jkr_scales: Option<jkr::JkrScales>,
) -> (ContactForces, ContactHistory) {
    let overlap_rate = -k.relative_velocity_m_per_s.dot(k.normal);
    let mut touched = history.touched;
    let normal: NormalForce = if let Some(scales) = jkr_scales {
        let e = p.effective_modulus_pa;
        let g = p.surface_energy_j_per_m2;
        let r = k.effective_radius_m;
        if k.overlap_m < scales.cutoff_overlap_m {
            return (ContactForces::default(), ContactHistory::default());
        }
        if k.overlap_m >= 0.0 {
            touched = true;
        }
        if models.cohesion == CohesionModel::JkrHysteretic && !touched {
            return (ContactForces::default(), ContactHistory::default());
        }
        let (f, a) = jkr::jkr_force_scaled(scales.radius_scale_m, r, g, k.overlap_m);
        let stiffness = 2.0 * e * a;
        let c = p.damping_factor * (stiffness * k.effective_mass_kg).sqrt();
        NormalForce {
            total_n: f + c * overlap_rate,
            limit_n: jkr::repulsive_part_n(e, r, a),
            stiffness_n_per_m: stiffness,
            contact_radius_m: a,
            damping_n_s_per_m: c,
        }
    } else {
        if k.overlap_m <= 0.0 {
            return (ContactForces::default(), ContactHistory::default());
        }
        hertz_normal(
            p,
            k.effective_radius_m,
            k.effective_mass_kg,
            k.overlap_m,
            overlap_rate,
        )
    };

    let n = k.normal;
    let v_t = k.relative_velocity_m_per_s - (k.relative_velocity_m_per_s.dot(n)) * n;
    let tangential = mindlin_tangential(
        p,
        normal.contact_radius_m,
        normal.damping_n_s_per_m,
        rotate_into_plane(history.tangential_m, n),
        v_t,
        dt_s,
        normal.limit_n,
    );
    let force = normal.total_n * n + tangential.force_n;
    // torque = r × F with r = −lever_i n (i) and +lever_j n (j, which feels −F)
    let arm = n.cross(tangential.force_n);
    let mut torque_i = -k.lever_i_m * arm;
    let mut torque_j = -k.lever_j_m * arm;
    let mut rolling_hist = DVec3::ZERO;
    let (mut rolling_i, mut rolling_j) = (0.0, 0.0);
    if p.rolling_friction > 0.0 {
        match models.rolling {
            RollingModel::ConstantTorque => {
                rolling_i = rolling::constant_torque_moment_nm(
                    p.rolling_friction,
                    normal.limit_n,
                    k.rolling_lever_i_m,
                );
                rolling_j = rolling::constant_torque_moment_nm(
                    p.rolling_friction,
                    normal.limit_n,
                    k.rolling_lever_j_m,
                );
            }
            RollingModel::RelativeConstantTorque => {
                let w = k.omega_i_rad_per_s - k.omega_j_rad_per_s;
                let t = rolling::relative_constant_torque(
                    p.rolling_friction,
                    normal.limit_n,
                    k.effective_radius_m,
                    w,
                    n,
                );
                torque_i += t;
                torque_j -= t;
            }
            RollingModel::ElasticPlastic { damping_ratio } => {
                let w = k.omega_i_rad_per_s - k.omega_j_rad_per_s;
                let w_roll = w - w.dot(n) * n;
                let r = rolling::elastic_plastic(
                    p.rolling_friction,
                    k.effective_radius_m,
                    normal.stiffness_n_per_m,
                    normal.limit_n,
                    rotate_into_plane(history.rolling_nm, n),
                    w_roll,
                    k.rolling_inertia_kg_m2,
                    damping_ratio,
                    dt_s,
                );
                torque_i += r.torque_nm;
                torque_j -= r.torque_nm;
                rolling_hist = r.history_nm;
            }
        }
    }
    (
        ContactForces {
            force_i_n: force,
            torque_i_nm: torque_i,
            torque_j_nm: torque_j,
            rolling_i_nm: rolling_i,
            rolling_j_nm: rolling_j,
        },
        ContactHistory {
            tangential_m: tangential.history_m,
            rolling_nm: rolling_hist,
            touched,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{mix, Interaction, Material, MaterialTable};

    fn kin(overlap: f64, v: DVec3) -> ContactKinematics {
        ContactKinematics {
            normal: DVec3::Z,
            overlap_m: overlap,
            effective_radius_m: 0.005,
            effective_mass_kg: 1e-3,
            lever_i_m: 0.01,
            lever_j_m: 0.01,
            rolling_lever_i_m: 0.01,
            rolling_lever_j_m: 0.01,
            relative_velocity_m_per_s: v,
            omega_i_rad_per_s: DVec3::ZERO,
            omega_j_rad_per_s: DVec3::ZERO,
            rolling_inertia_kg_m2: 1e-8,
        }
    }

    #[test]
    fn no_jkr_pair_with_radii_up_to_one_metre_reaches_past_the_gap_bound() {
        // the contact stage skips a cohesive pair farther apart than the
        // bound; it may only if `evaluate` would give nothing there
        use crate::contact::geometry::cohesive_gap_bound_m;
        for (young, gamma) in [(1e6, 0.5), (2.6e6, 5.9), (1e8, 1.2), (2e11, 10.0)] {
            let m = Material::new("a", 2500.0, young, 0.3);
            let coh = Interaction {
                surface_energy_j_per_m2: gamma,
                ..Interaction::default()
            };
            let table = MaterialTable::new(vec![m.clone()], coh);
            let bound = cohesive_gap_bound_m(&table);
            let p = mix(&m, &m, &coh);
            for r_star in [1e-4, 1e-3, 0.0125, 0.1, 0.5, 1.0] {
                let reach = -jkr::cutoff_overlap_m(p.effective_modulus_pa, r_star, gamma);
                assert!(
                    reach > 0.0 && reach < bound,
                    "{young} {gamma} {r_star}: {reach} vs {bound}"
                );
                let mut k = kin(-bound, DVec3::new(0.1, 0.0, -0.2));
                k.effective_radius_m = r_star;
                let (f, h) = evaluate(
                    &p,
                    &ContactModels::default(),
                    &k,
                    &ContactHistory::default(),
                    1e-6,
                );
                assert_eq!(f, ContactForces::default());
                assert_eq!(h, ContactHistory::default());
            }
            // and it is a bound, not far from the widest reach at 1 m
            let widest = -jkr::cutoff_overlap_m(p.effective_modulus_pa, 1.0, gamma);
            assert!(bound < 1.02 * widest);
        }
    }

    #[test]
    fn swapping_bodies_reverses_the_force() {
        let m = Material::new("a", 2500.0, 1e8, 0.25);
        let p = mix(&m, &m, &Interaction::default());
        let models = ContactModels::default();
        let k1 = kin(1e-5, DVec3::new(0.1, 0.05, -0.2));
        let mut k2 = k1;
        k2.normal = -k1.normal;
        k2.relative_velocity_m_per_s = -k1.relative_velocity_m_per_s;
        let (f1, _) = evaluate(&p, &models, &k1, &ContactHistory::default(), 1e-6);
        let (f2, _) = evaluate(&p, &models, &k2, &ContactHistory::default(), 1e-6);
        assert!((f1.force_i_n + f2.force_i_n).length() < 1e-12 * f1.force_i_n.length());
    }

    #[test]
    fn non_cohesive_contact_ends_at_zero_overlap_and_clears_history() {
        let m = Material::new("a", 2500.0, 1e8, 0.25);
        let p = mix(&m, &m, &Interaction::default());
        let h = ContactHistory {
            tangential_m: DVec3::X,
            ..Default::default()
        };
        let (f, h2) = evaluate(
            &p,
            &ContactModels::default(),
            &kin(-1e-9, DVec3::ZERO),
            &h,
            1e-6,
        );
        assert_eq!(f.force_i_n, DVec3::ZERO);
        assert!(!h2.is_active());
    }

    #[test]
    fn liggghts_rolling_is_equal_and_opposite_on_relative_spin() {
        let m = Material::new("a", 2500.0, 1e8, 0.25);
        let inter = Interaction {
            rolling_friction: 0.2,
            ..Default::default()
        };
        let p = mix(&m, &m, &inter);
        let mut k = kin(1e-5, DVec3::ZERO);
        k.omega_i_rad_per_s = DVec3::new(3.0, 0.0, 0.0);
        k.omega_j_rad_per_s = DVec3::new(3.0, 0.0, 0.0);
        let models = ContactModels {
            rolling: RollingModel::RelativeConstantTorque,
            ..Default::default()
        };
        // co-rotating: no relative spin, no rolling torque (unlike EDEM's standard model)
        let (f, _) = evaluate(&p, &models, &k, &ContactHistory::default(), 1e-6);
        assert_eq!(f.torque_i_nm, DVec3::ZERO);
        k.omega_j_rad_per_s = DVec3::ZERO;
        let (f, _) = evaluate(&p, &models, &k, &ContactHistory::default(), 1e-6);
        let fn_elastic = 4.0 / 3.0 * p.effective_modulus_pa * 0.005f64.sqrt() * 1e-5f64.powf(1.5);
        assert!((f.torque_i_nm.x + 0.2 * fn_elastic * 0.005).abs() < 1e-12);
        assert_eq!(f.torque_i_nm, -f.torque_j_nm);
    }

    #[test]
    fn hysteretic_jkr_attracts_only_after_touching() {
        let m = Material::new("a", 2500.0, 1e7, 0.25);
        let inter = Interaction {
            surface_energy_j_per_m2: 3.7,
            restitution: 1.0,
            ..Default::default()
        };
        let p = mix(&m, &m, &inter);
        let gap = 0.5 * interaction_threshold_m(&p, 0.005);
        let hyst = ContactModels {
            cohesion: CohesionModel::JkrHysteretic,
            ..Default::default()
        };
        let (f, _) = evaluate(
            &p,
            &hyst,
            &kin(gap, DVec3::ZERO),
            &ContactHistory::default(),
            1e-6,
        );
        assert_eq!(f.force_i_n, DVec3::ZERO);
        let (f, _) = evaluate(
            &p,
            &ContactModels::default(),
            &kin(gap, DVec3::ZERO),
            &ContactHistory::default(),
            1e-6,
        );
        assert!(f.force_i_n.z < 0.0, "default JKR attracts across the gap");
        let touched = ContactHistory {
            touched: true,
            ..Default::default()
        };
        let (f, _) = evaluate(&p, &hyst, &kin(gap, DVec3::ZERO), &touched, 1e-6);
        assert!(f.force_i_n.z < 0.0);
    }
}
