//! The common non-cohesive contact laws — Hertz–Mindlin without cohesion plus
//! either EDEM's constant rolling torque (its magnitudes, [`BatchRolling::Edem`])
//! or LIGGGHTS' relative-spin constant torque ([`BatchRolling::Relative`]) —
//! evaluated for a batch of touching contacts at a time, structure of arrays and
//! branch-free, so the compiler can run several contacts per vector
//! instruction. Every lane performs exactly the floating point operations of
//! [`super::evaluate`] in the same order (selects instead of branches, no fused
//! multiply–add), so the results are the same bits; a test checks this against
//! the scalar law for both rolling models. Cohesion and the elastic–plastic
//! rolling spring stay on the scalar path.

use glam::DVec3;

use super::jkr::{self, JkrScales};
use super::{ContactKinematics, ContactModels};
use crate::material::{CohesionModel, MaterialTable, PairParameters, RollingModel};

/// The rolling law a batch evaluates (chosen once per contact stage).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchRolling {
    /// `RollingModel::ConstantTorque`: the magnitudes μ_r F_n R_i, R_j go out in
    /// `rolling_i_nm`/`rolling_j_nm`; the torques hold the tangential part only.
    Edem,
    /// `RollingModel::RelativeConstantTorque`: −μ_r F_n R* ω̂_rel less its
    /// torsion part, added to torque i and subtracted from torque j; the
    /// magnitudes are 0.
    Relative,
}

impl BatchRolling {
    /// The batched law for these models and materials, or `None` where the
    /// scalar law must run (elastic–plastic rolling, hysteretic JKR). With any
    /// cohesive pair ([`needs_cohesive_kernel`]) the batch runs
    /// [`PairBatch::evaluate_cohesive`].
    pub fn for_models(models: &ContactModels, materials: &MaterialTable) -> Option<Self> {
        if needs_cohesive_kernel(materials) && models.cohesion != CohesionModel::Jkr {
            return None;
        }
        match models.rolling {
            RollingModel::ConstantTorque => Some(BatchRolling::Edem),
            RollingModel::RelativeConstantTorque => Some(BatchRolling::Relative),
            RollingModel::ElasticPlastic { .. } => None,
        }
    }
}

/// Whether any pair of the table is cohesive, so that batches need
/// [`PairBatch::evaluate_cohesive`].
pub fn needs_cohesive_kernel(materials: &MaterialTable) -> bool {
    materials
        .pairs
        .iter()
        .any(|q| q.surface_energy_j_per_m2 != 0.0)
}

/// Contacts per batch.
pub const LANES: usize = 64;

/// Inputs and outputs of up to [`LANES`] contacts (structure of arrays).
#[derive(Clone)]
pub struct PairBatch {
    pub len: usize,
    // inputs: the two bodies (x_i − x_j, its squared length, radii, masses, velocities)
    pub separation_m: [[f64; LANES]; 3],
    pub distance2_m2: [f64; LANES],
    pub radius_i_m: [f64; LANES],
    pub radius_j_m: [f64; LANES],
    pub mass_i_kg: [f64; LANES],
    pub mass_j_kg: [f64; LANES],
    pub velocity_i: [[f64; LANES]; 3],
    pub velocity_j: [[f64; LANES]; 3],
    pub omega_i: [[f64; LANES]; 3],
    pub omega_j: [[f64; LANES]; 3],
    /// Tangential history on entry, the new one on return.
    pub tangential_m: [[f64; LANES]; 3],
    // inputs: pair parameters
    pub modulus_pa: [f64; LANES],
    pub shear_modulus_pa: [f64; LANES],
    pub damping_factor: [f64; LANES],
    pub friction: [f64; LANES],
    pub rolling_friction: [f64; LANES],
    pub tangential_damping_ratio: [f64; LANES],
    // inputs of the cohesive kernel ([`PairBatch::evaluate_cohesive`]): per
    // lane γ (0: a Hertz lane), the pair's JKR scales, the touched flag
    pub surface_energy_j_per_m2: [f64; LANES],
    pub cutoff_overlap_m: [f64; LANES],
    pub radius_scale_m: [f64; LANES],
    /// Touched flag on entry, the new one on return (cohesive kernel only).
    pub touched: [bool; LANES],
    // outputs
    pub force_i_n: [[f64; LANES]; 3],
    pub torque_i_nm: [[f64; LANES]; 3],
    pub torque_j_nm: [[f64; LANES]; 3],
    /// Magnitudes μ_r F_n R of EDEM's rolling torque on i and j (applied per body
    /// by the integrator; 0 with [`BatchRolling::Relative`]), N·m.
    pub rolling_i_nm: [f64; LANES],
    pub rolling_j_nm: [f64; LANES],
    /// δ = R_i + R_j − distance, m (an output, for the caller's history rule).
    pub overlap_m: [f64; LANES],
    // bookkeeping of the caller: pair index, owner particle
    pub pair: [u32; LANES],
    pub owner: [u32; LANES],
}

impl Default for PairBatch {
    fn default() -> Self {
        let z = [0.0; LANES];
        let z3 = [z; 3];
        PairBatch {
            len: 0,
            separation_m: z3,
            distance2_m2: z,
            radius_i_m: z,
            radius_j_m: z,
            mass_i_kg: z,
            mass_j_kg: z,
            velocity_i: z3,
            velocity_j: z3,
            overlap_m: z,
            omega_i: z3,
            omega_j: z3,
            tangential_m: z3,
            modulus_pa: z,
            shear_modulus_pa: z,
            damping_factor: z,
            friction: z,
            rolling_friction: z,
            tangential_damping_ratio: z,
            surface_energy_j_per_m2: z,
            cutoff_overlap_m: z,
            radius_scale_m: z,
            touched: [false; LANES],
            force_i_n: z3,
            torque_i_nm: z3,
            torque_j_nm: z3,
            rolling_i_nm: z,
            rolling_j_nm: z,
            pair: [0; LANES],
            owner: [0; LANES],
        }
    }
}

/// Lane `l` of a structure-of-arrays vector.
#[inline]
fn lane(v: &[[f64; LANES]; 3], l: usize) -> DVec3 {
    DVec3::new(v[0][l], v[1][l], v[2][l])
}

/// One sphere pair's state, as [`PairBatch::push`] takes it.
#[derive(Clone, Copy, Debug)]
pub struct BatchInput {
    /// x_i − x_j and its squared length (`length_squared`), m, m².
    pub separation_m: DVec3,
    pub distance2_m2: f64,
    pub radius_i_m: f64,
    pub radius_j_m: f64,
    pub mass_i_kg: f64,
    pub mass_j_kg: f64,
    pub velocity_i_m_per_s: DVec3,
    pub velocity_j_m_per_s: DVec3,
    pub omega_i_rad_per_s: DVec3,
    pub omega_j_rad_per_s: DVec3,
    pub tangential_m: DVec3,
}

impl BatchInput {
    /// The contact kinematics of this pair ([`super::geometry::sphere_sphere`];
    /// the batch repeats its operations lane by lane). Rolling inertia is left at 0.
    #[inline]
    pub fn kinematics(&self) -> ContactKinematics {
        super::geometry::sphere_sphere(self)
    }
}

impl PairBatch {
    #[inline]
    pub fn is_full(&self) -> bool {
        self.len == LANES
    }

    /// Append one contact (the batch must not be full).
    #[inline]
    pub fn push(&mut self, c: &BatchInput, p: &PairParameters, pair: u32, owner: u32) {
        let l = self.len;
        self.push_kinematics(c, pair, owner);
        self.modulus_pa[l] = p.effective_modulus_pa;
        self.shear_modulus_pa[l] = p.effective_shear_modulus_pa;
        self.damping_factor[l] = p.damping_factor;
        self.friction[l] = p.friction;
        self.rolling_friction[l] = p.rolling_friction;
        self.tangential_damping_ratio[l] = p.tangential_damping_ratio;
    }

    /// Append one contact for [`Self::evaluate_cohesive`]: its pair
    /// parameters, its JKR scales (`JkrScales::of` the pair's E*, R*, γ;
    /// `None` for a pair without cohesion) and its touched flag.
    #[inline]
    pub fn push_cohesive(
        &mut self,
        c: &BatchInput,
        p: &PairParameters,
        scales: Option<JkrScales>,
        touched: bool,
        pair: u32,
        owner: u32,
    ) {
        let l = self.len;
        self.push(c, p, pair, owner);
        self.surface_energy_j_per_m2[l] = p.surface_energy_j_per_m2;
        let s = scales.unwrap_or(JkrScales {
            cutoff_overlap_m: 0.0,
            radius_scale_m: 0.0,
        });
        self.cutoff_overlap_m[l] = s.cutoff_overlap_m;
        self.radius_scale_m[l] = s.radius_scale_m;
        self.touched[l] = touched;
    }

    /// Set every lane's pair parameters to `p`: where all contacts share one
    /// material pair, [`Self::push_kinematics`] then appends a contact without
    /// writing them each time.
    pub fn fill_parameters(&mut self, p: &PairParameters) {
        self.modulus_pa = [p.effective_modulus_pa; LANES];
        self.shear_modulus_pa = [p.effective_shear_modulus_pa; LANES];
        self.damping_factor = [p.damping_factor; LANES];
        self.friction = [p.friction; LANES];
        self.rolling_friction = [p.rolling_friction; LANES];
        self.tangential_damping_ratio = [p.tangential_damping_ratio; LANES];
    }

    /// Append one contact but leave its lane's pair parameters as they are
    /// (set by [`Self::fill_parameters`]); the batch must not be full.
    #[inline]
    pub fn push_kinematics(&mut self, c: &BatchInput, pair: u32, owner: u32) {
        let l = self.len;
        assert!(l < LANES);
        let vectors = [
            (&mut self.separation_m, c.separation_m),
            (&mut self.velocity_i, c.velocity_i_m_per_s),
            (&mut self.velocity_j, c.velocity_j_m_per_s),
            (&mut self.omega_i, c.omega_i_rad_per_s),
            (&mut self.omega_j, c.omega_j_rad_per_s),
            (&mut self.tangential_m, c.tangential_m),
        ];
        for (dst, v) in vectors {
            dst[0][l] = v.x;
            dst[1][l] = v.y;
            dst[2][l] = v.z;
        }
        self.distance2_m2[l] = c.distance2_m2;
        self.radius_i_m[l] = c.radius_i_m;
        self.radius_j_m[l] = c.radius_j_m;
        self.mass_i_kg[l] = c.mass_i_kg;
        self.mass_j_kg[l] = c.mass_j_kg;
        self.pair[l] = pair;
        self.owner[l] = owner;
        self.len = l + 1;
    }

    #[inline]
    pub fn force_i(&self, l: usize) -> DVec3 {
        lane(&self.force_i_n, l)
    }

    #[inline]
    pub fn torque_i(&self, l: usize) -> DVec3 {
        lane(&self.torque_i_nm, l)
    }

    #[inline]
    pub fn torque_j(&self, l: usize) -> DVec3 {
        lane(&self.torque_j_nm, l)
    }

    #[inline]
    pub fn rolling_i(&self, l: usize) -> f64 {
        self.rolling_i_nm[l]
    }

    #[inline]
    pub fn rolling_j(&self, l: usize) -> f64 {
        self.rolling_j_nm[l]
    }

    #[inline]
    pub fn tangential(&self, l: usize) -> DVec3 {
        lane(&self.tangential_m, l)
    }

    /// Evaluate the first `len` lanes (non-cohesive Hertz–Mindlin + the rolling
    /// law `rolling`); a lane with `overlap_m <= 0` gives zero force and history.
    pub fn evaluate(&mut self, dt_s: f64, rolling: BatchRolling) {
        match rolling {
            BatchRolling::Edem => self.evaluate_dispatch::<false, false>(dt_s),
            BatchRolling::Relative => self.evaluate_dispatch::<true, false>(dt_s),
        }
    }

    /// [`Self::evaluate`] for lanes pushed by [`Self::push_cohesive`]: a lane
    /// with γ > 0 takes EDEM's JKR (`CohesionModel::Jkr`) and is in range down
    /// to its cut-off overlap, where it gives zero force and a cleared
    /// history; the others take Hertz. The touched flags are updated.
    pub fn evaluate_cohesive(&mut self, dt_s: f64, rolling: BatchRolling) {
        match rolling {
            BatchRolling::Edem => self.evaluate_dispatch::<false, true>(dt_s),
            BatchRolling::Relative => self.evaluate_dispatch::<true, true>(dt_s),
        }
    }

    #[inline(always)]
    fn evaluate_dispatch<const RELATIVE: bool, const COHESIVE: bool>(&mut self, dt_s: f64) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above)
                unsafe { self.evaluate_avx2::<RELATIVE, COHESIVE>(dt_s) };
                return;
            }
        }
        self.evaluate_generic::<RELATIVE, COHESIVE>(dt_s);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn evaluate_avx2<const RELATIVE: bool, const COHESIVE: bool>(&mut self, dt_s: f64) {
        self.evaluate_generic::<RELATIVE, COHESIVE>(dt_s);
    }

    /// The stable-branch roots u of the JKR lanes in range
    /// ([`jkr::scaled_root`], iteration by iteration across the lanes so that
    /// their divisions overlap; each lane stops where the scalar loop stops,
    /// so the roots have its bits). Other lanes get 0.
    #[inline(always)]
    fn jkr_roots(&self, len: usize, root: &mut [f64; LANES]) {
        let mut d = [0.0; LANES];
        let mut done = [true; LANES];
        for l in 0..len {
            let (ri, rj) = (self.radius_i_m[l], self.radius_j_m[l]);
            let (mi, mj) = (self.mass_i_kg[l], self.mass_j_kg[l]);
            let sum = ri + rj;
            let overlap = sum - self.distance2_m2[l].sqrt();
            let inv = 1.0 / (sum * (mi + mj));
            let effective_radius = ri * rj * (mi + mj) * inv;
            let a_scale = self.radius_scale_m[l];
            let d_scale = a_scale * a_scale / effective_radius;
            let live = self.surface_energy_j_per_m2[l] > 0.0 && overlap >= self.cutoff_overlap_m[l];
            d[l] = if live { overlap / d_scale } else { 0.0 };
            done[l] = !live;
            root[l] = jkr::CBRT_2 + d[l].max(0.0).sqrt().sqrt();
        }
        for _ in 0..jkr::ROOT_ITERATIONS {
            let mut all = true;
            for l in 0..len {
                let u = root[l];
                let f = u * u * u * u - 2.0 * u - d[l];
                let df = 4.0 * u * u * u - 2.0;
                let step = f / df;
                let next = u - step;
                let converged = step.abs() <= 1e-15 * next;
                root[l] = if done[l] { u } else { next };
                done[l] = done[l] || converged;
                all &= done[l];
            }
            if all {
                break;
            }
        }
    }

    /// `RELATIVE` picks the rolling law at compile time (see [`BatchRolling`]),
    /// `COHESIVE` the JKR lanes of [`Self::evaluate_cohesive`].
    #[inline(always)]
    fn evaluate_generic<const RELATIVE: bool, const COHESIVE: bool>(&mut self, dt_s: f64) {
        let len = self.len.min(LANES);
        let mut root = [0.0; LANES];
        if COHESIVE {
            self.jkr_roots(len, &mut root);
        }
        let [dx, dy, dz] = &self.separation_m;
        let [vix, viy, viz] = &self.velocity_i;
        let [vjx, vjy, vjz] = &self.velocity_j;
        let [wix, wiy, wiz] = &self.omega_i;
        let [wjx, wjy, wjz] = &self.omega_j;
        let [hx, hy, hz] = &mut self.tangential_m;
        let [fx, fy, fz] = &mut self.force_i_n;
        let [tix, tiy, tiz] = &mut self.torque_i_nm;
        let [tjx, tjy, tjz] = &mut self.torque_j_nm;
        for l in 0..len {
            // kinematics, as the engine's scalar path computes them
            let (ri, rj) = (self.radius_i_m[l], self.radius_j_m[l]);
            let (mi, mj) = (self.mass_i_kg[l], self.mass_j_kg[l]);
            let sum = ri + rj;
            let dist = self.distance2_m2[l].sqrt();
            let inv_dist = 1.0 / dist;
            let (nx, ny, nz) = (dx[l] * inv_dist, dy[l] * inv_dist, dz[l] * inv_dist);
            let overlap = sum - dist;
            // v + ω × (∓R n), with glam's cross product
            let (ax, ay, az) = (-ri * nx, -ri * ny, -ri * nz);
            let (wx, wy, wz) = (wix[l], wiy[l], wiz[l]);
            let vi = (
                vix[l] + (wy * az - ay * wz),
                viy[l] + (wz * ax - az * wx),
                viz[l] + (wx * ay - ax * wy),
            );
            let (bx, by, bz) = (rj * nx, rj * ny, rj * nz);
            let (wx, wy, wz) = (wjx[l], wjy[l], wjz[l]);
            let vj = (
                vjx[l] + (wy * bz - by * wz),
                vjy[l] + (wz * bx - bz * wx),
                vjz[l] + (wx * by - bx * wy),
            );
            let (vx, vy, vz) = (vi.0 - vj.0, vi.1 - vj.1, vi.2 - vj.2);
            let inv = 1.0 / (sum * (mi + mj));
            let effective_radius = ri * rj * (mi + mj) * inv;
            let effective_mass = mi * mj * sum * inv;
            let (rli, rlj) = (ri - 0.5 * overlap, rj - 0.5 * overlap);
            self.overlap_m[l] = overlap;
            let e = self.modulus_pa[l];
            // the scalar law's dot products: (x·x + y·y) + z·z
            let v_dot_n = vx * nx + vy * ny + vz * nz;
            let overlap_rate = -v_dot_n;
            // Hertz normal force, or on a JKR lane the printed JKR curve
            // (`contact::evaluate_scaled`'s operations)
            let jkr_lane = COHESIVE && self.surface_energy_j_per_m2[l] > 0.0;
            let (a, elastic) = if jkr_lane {
                let u = root[l];
                let u3 = u * u * u;
                let gamma = self.surface_energy_j_per_m2[l];
                let f = std::f64::consts::PI
                    * gamma
                    * effective_radius
                    * (4.0 / 3.0 * u3 * u3 - 4.0 * u3);
                (self.radius_scale_m[l] * u * u, f)
            } else {
                let a = (effective_radius * overlap).sqrt();
                (a, 4.0 / 3.0 * e * a * overlap)
            };
            let stiffness = 2.0 * e * a;
            let c = self.damping_factor[l] * (stiffness * effective_mass).sqrt();
            let total = elastic + c * overlap_rate;
            // the Coulomb and rolling limits' normal force: the elastic force,
            // or JKR's repulsive (Hertzian) part
            let limit_n = if jkr_lane {
                4.0 * e * a * a * a / (3.0 * effective_radius)
            } else {
                elastic
            };
            let in_range = if jkr_lane {
                overlap >= self.cutoff_overlap_m[l]
            } else {
                overlap > 0.0
            };
            // tangential velocity and the history rotated into the contact plane
            let (vtx, vty, vtz) = (vx - v_dot_n * nx, vy - v_dot_n * ny, vz - v_dot_n * nz);
            let (ohx, ohy, ohz) = (hx[l], hy[l], hz[l]);
            let len2 = ohx * ohx + ohy * ohy + ohz * ohz;
            let h_dot_n = ohx * nx + ohy * ny + ohz * nz;
            let (px, py, pz) = (ohx - h_dot_n * nx, ohy - h_dot_n * ny, ohz - h_dot_n * nz);
            let p2 = px * px + py * py + pz * pz;
            let scale = (len2 / p2).sqrt();
            let (rhx, rhy, rhz) = if len2 == 0.0 {
                (ohx, ohy, ohz)
            } else if p2 == 0.0 {
                (0.0, 0.0, 0.0)
            } else {
                (px * scale, py * scale, pz * scale)
            };
            // Mindlin spring, dashpot and Coulomb limit
            let st = 8.0 * self.shear_modulus_pa[l] * a;
            let damping = c * self.tangential_damping_ratio[l];
            let (xix, xiy, xiz) = (rhx + vtx * dt_s, rhy + vty * dt_s, rhz + vtz * dt_s);
            let (trx, try_, trz) = (
                -st * xix - damping * vtx,
                -st * xiy - damping * vty,
                -st * xiz - damping * vtz,
            );
            let limit = self.friction[l] * limit_n;
            let t2 = trx * trx + try_ * try_ + trz * trz;
            let sliding = t2 > limit * limit;
            let degenerate = t2 == 0.0 || limit == 0.0;
            let cap = limit / t2.sqrt();
            let (cfx, cfy, cfz) = (trx * cap, try_ * cap, trz * cap);
            let (chx, chy, chz) = if st > 0.0 {
                (-cfx / st, -cfy / st, -cfz / st)
            } else {
                (0.0, 0.0, 0.0)
            };
            let (ftx, fty, ftz, nhx, nhy, nhz) = if !sliding {
                (trx, try_, trz, xix, xiy, xiz)
            } else if degenerate {
                (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            } else {
                (cfx, cfy, cfz, chx, chy, chz)
            };
            // force and the torques of the tangential force
            let (ax, ay, az) = (
                ny * ftz - fty * nz,
                nz * ftx - ftz * nx,
                nx * fty - ftx * ny,
            );
            let (li, lj) = (-ri, -rj);
            let (mut ix, mut iy, mut iz) = (li * ax, li * ay, li * az);
            let (mut jx, mut jy, mut jz) = (lj * ax, lj * ay, lj * az);
            let mur = self.rolling_friction[l];
            let (mag_i, mag_j) = if RELATIVE {
                // LIGGGHTS' cdt: −μ_r F_n R* ω̂_rel (less its torsion part) on i,
                // the opposite on j, added
                // only where the scalar law adds it (μ_r > 0; a zero torque still
                // turns a −0 into +0 there)
                let (wx, wy, wz) = (wix[l] - wjx[l], wiy[l] - wjy[l], wiz[l] - wjz[l]);
                let w2 = wx * wx + wy * wy + wz * wz;
                let s = -mur * limit_n * effective_radius / w2.sqrt();
                let none = w2 == 0.0 || limit_n <= 0.0 || mur == 0.0;
                let (rx, ry, rz) = if none {
                    (0.0, 0.0, 0.0)
                } else {
                    (wx * s, wy * s, wz * s)
                };
                // less its torsion part (the scalar law's t − n (t·n))
                let t_dot_n = rx * nx + ry * ny + rz * nz;
                let (rx, ry, rz) = (rx - nx * t_dot_n, ry - ny * t_dot_n, rz - nz * t_dot_n);
                let add = mur > 0.0;
                (ix, iy, iz) = if add {
                    (ix + rx, iy + ry, iz + rz)
                } else {
                    (ix, iy, iz)
                };
                (jx, jy, jz) = if add {
                    (jx - rx, jy - ry, jz - rz)
                } else {
                    (jx, jy, jz)
                };
                (0.0, 0.0)
            } else if limit_n <= 0.0 {
                // EDEM's rolling torque: only its magnitude here (the integrator
                // applies the body's sum along its spin, implicitly)
                (0.0, 0.0)
            } else {
                (mur * limit_n * rli, mur * limit_n * rlj)
            };
            if COHESIVE {
                // JKR: touched once the surfaces meet, cleared out of range;
                // Hertz keeps the flag while touching
                let t = self.touched[l];
                self.touched[l] = in_range && if jkr_lane { t || overlap >= 0.0 } else { t };
            }
            let pick = |x: f64| if in_range { x } else { 0.0 };
            fx[l] = pick(total * nx + ftx);
            fy[l] = pick(total * ny + fty);
            fz[l] = pick(total * nz + ftz);
            tix[l] = pick(ix);
            tiy[l] = pick(iy);
            tiz[l] = pick(iz);
            tjx[l] = pick(jx);
            tjy[l] = pick(jy);
            tjz[l] = pick(jz);
            hx[l] = pick(nhx);
            hy[l] = pick(nhy);
            hz[l] = pick(nhz);
            self.rolling_i_nm[l] = pick(mag_i);
            self.rolling_j_nm[l] = pick(mag_j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::hertz_mindlin::{hertz_normal, mindlin_tangential, rotate_into_plane};
    use crate::contact::{evaluate, ContactHistory, ContactModels};
    use crate::material::{mix, Interaction, Material, MaterialTable, RollingModel};
    use rand::{RngExt, SeedableRng};

    fn vec3(rng: &mut rand_pcg::Pcg64, s: f64) -> DVec3 {
        DVec3::new(
            rng.random_range(-s..s),
            rng.random_range(-s..s),
            rng.random_range(-s..s),
        )
    }

    /// The bits of a vector (so that −0 and +0 differ).
    fn bits(v: DVec3) -> [u64; 3] {
        [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
    }

    /// Lane `l` of an evaluated batch has the bits of the scalar law's
    /// forces `f` and history `nh`.
    fn assert_lane_matches(
        batch: &PairBatch,
        l: usize,
        f: &crate::contact::ContactForces,
        nh: &ContactHistory,
        at: &str,
    ) {
        let at = format!("{at}, lane {l}");
        assert_eq!(bits(batch.force_i(l)), bits(f.force_i_n), "force, {at}");
        assert_eq!(
            bits(batch.torque_i(l)),
            bits(f.torque_i_nm),
            "torque i, {at}"
        );
        assert_eq!(
            bits(batch.torque_j(l)),
            bits(f.torque_j_nm),
            "torque j, {at}"
        );
        assert_eq!(
            bits(batch.tangential(l)),
            bits(nh.tangential_m),
            "history, {at}"
        );
        assert_eq!(
            batch.rolling_i(l).to_bits(),
            f.rolling_i_nm.to_bits(),
            "rolling i, {at}"
        );
        assert_eq!(
            batch.rolling_j(l).to_bits(),
            f.rolling_j_nm.to_bits(),
            "rolling j, {at}"
        );
    }

    /// Every lane gives the scalar law's bits (signs of zeros included), across
    /// sticking, sliding, zero history, zero spin, zero relative spin
    /// (co-rotating pairs), walls (no j stop) and no rolling friction.
    fn batch_matches_the_scalar_law(rolling: RollingModel, law: BatchRolling) {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let m = Material::new("grain", 2500.0, 1e7, 0.3);
        let params: Vec<PairParameters> = [0.0, 0.2]
            .iter()
            .flat_map(|&mur| {
                [0.0, 0.4].map(|mu| {
                    mix(
                        &m,
                        &m,
                        &Interaction {
                            restitution: 0.4,
                            friction: mu,
                            rolling_friction: mur,
                            surface_energy_j_per_m2: 0.0,
                        },
                    )
                })
            })
            .collect();
        let models = ContactModels {
            rolling,
            ..Default::default()
        };
        let table = MaterialTable::new(vec![m.clone()], Interaction::default());
        assert_eq!(BatchRolling::for_models(&models, &table), Some(law));
        let dt = 3e-5;
        let mut batch = PairBatch::default();
        let mut expected = Vec::new();
        let (mut sliding, mut sticking, mut co_rotating, mut rolling_torques) = (0, 0, 0, 0);
        for case in 0..20 * LANES {
            let n = vec3(&mut rng, 1.0).normalize();
            let (ri, rj) = (0.01, if case % 3 == 0 { 0.01 } else { 0.007 });
            let overlap = if case % 17 == 0 {
                -1e-6
            } else {
                rng.random_range(1e-7..1e-3)
            };
            let d = n * (ri + rj - overlap);
            let h = match case % 5 {
                0 => DVec3::ZERO,
                1 => n * 1e-5,
                _ => vec3(&mut rng, 1e-7 * 30f64.powi((case % 4) as i32)),
            };
            let zero_spin = case % 7 == 0;
            let wi = if zero_spin {
                DVec3::ZERO
            } else {
                vec3(&mut rng, 5.0)
            };
            // every 11th pair co-rotates: zero relative spin
            let wj = if case % 11 == 0 {
                wi
            } else {
                vec3(&mut rng, 5.0)
            };
            let input = BatchInput {
                separation_m: d,
                distance2_m2: d.length_squared(),
                radius_i_m: ri,
                radius_j_m: rj,
                mass_i_kg: rng.random_range(1e-3..1e-2),
                mass_j_kg: rng.random_range(1e-3..1e-2),
                velocity_i_m_per_s: vec3(&mut rng, 0.5),
                velocity_j_m_per_s: vec3(&mut rng, 0.5),
                omega_i_rad_per_s: wi,
                omega_j_rad_per_s: wj,
                tangential_m: h,
            };
            let k = input.kinematics();
            let p = &params[case % params.len()];
            if k.overlap_m > 0.0 && p.friction > 0.0 {
                let v = k.relative_velocity_m_per_s;
                let nf = hertz_normal(
                    p,
                    k.effective_radius_m,
                    k.effective_mass_kg,
                    k.overlap_m,
                    -v.dot(k.normal),
                );
                let t = mindlin_tangential(
                    p,
                    nf.contact_radius_m,
                    nf.damping_n_s_per_m,
                    rotate_into_plane(h, k.normal),
                    v - v.dot(k.normal) * k.normal,
                    dt,
                    nf.limit_n,
                );
                *(if t.sliding {
                    &mut sliding
                } else {
                    &mut sticking
                }) += 1;
            }
            if k.overlap_m > 0.0 && p.rolling_friction > 0.0 {
                if wi == wj {
                    co_rotating += 1;
                } else {
                    rolling_torques += 1;
                }
            }
            let old = ContactHistory {
                tangential_m: h,
                ..Default::default()
            };
            expected.push(evaluate(p, &models, &k, &old, dt));
            batch.push(&input, p, case as u32, 0);
            if batch.is_full() {
                batch.evaluate(dt, law);
                for (l, (f, nh)) in expected.drain(..).enumerate() {
                    assert_lane_matches(&batch, l, &f, &nh, &format!("{law:?}, case {case}"));
                }
                batch.len = 0;
            }
        }
        // both branches of the Coulomb limit and both of the relative-spin
        // torque were exercised
        assert!(
            sliding > 50 && sticking > 50,
            "{sliding} sliding, {sticking} sticking"
        );
        assert!(
            co_rotating > 20 && rolling_torques > 50,
            "{co_rotating} co-rotating, {rolling_torques} rolling"
        );
    }

    /// The cohesive kernel gives the scalar law's bits on JKR and Hertz lanes
    /// side by side: gaps beyond and inside the cut-off, overlaps, both
    /// touched flags, sticking and sliding, both rolling laws.
    fn cohesive_batch_matches_the_scalar_law(rolling: RollingModel, law: BatchRolling) {
        use crate::contact::jkr::JkrScales;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let m = Material::new("soil", 2100.0, 2.6e6, 0.3);
        let mut params = Vec::new();
        for gamma in [0.0, 1.2, 5.9] {
            for (mu, mur) in [(0.0, 0.0), (0.4, 0.0), (0.5, 0.3)] {
                params.push(mix(
                    &m,
                    &m,
                    &Interaction {
                        restitution: 0.4,
                        friction: mu,
                        rolling_friction: mur,
                        surface_energy_j_per_m2: gamma,
                    },
                ));
            }
        }
        let models = ContactModels {
            rolling,
            ..Default::default()
        };
        let dt = 3e-5;
        let mut batch = PairBatch::default();
        let mut expected = Vec::new();
        let (mut beyond, mut in_gap, mut sliding_jkr, mut touching) = (0, 0, 0, 0);
        for case in 0..30 * LANES {
            let p = &params[case % params.len()];
            let n = vec3(&mut rng, 1.0).normalize();
            let (ri, rj) = (0.01, if case % 3 == 0 { 0.01 } else { 0.012 });
            let (mi, mj) = (rng.random_range(1e-3..1e-2), rng.random_range(1e-3..1e-2));
            let inv = 1.0 / ((ri + rj) * (mi + mj));
            let r_star = ri * rj * (mi + mj) * inv;
            let cutoff = crate::contact::interaction_threshold_m(p, r_star);
            let overlap = match case % 4 {
                0 => rng.random_range(1.5 * cutoff.min(-1e-6)..0.0),
                _ => rng.random_range(-1e-7..3e-4),
            };
            let d = n * (ri + rj - overlap);
            let h = match case % 5 {
                0 => DVec3::ZERO,
                _ => vec3(&mut rng, 1e-7 * 30f64.powi((case % 4) as i32)),
            };
            let input = BatchInput {
                separation_m: d,
                distance2_m2: d.length_squared(),
                radius_i_m: ri,
                radius_j_m: rj,
                mass_i_kg: mi,
                mass_j_kg: mj,
                velocity_i_m_per_s: vec3(&mut rng, 0.5),
                velocity_j_m_per_s: vec3(&mut rng, 0.5),
                omega_i_rad_per_s: vec3(&mut rng, 5.0),
                omega_j_rad_per_s: if case % 11 == 0 {
                    DVec3::ZERO
                } else {
                    vec3(&mut rng, 5.0)
                },
                tangential_m: h,
            };
            let k = input.kinematics();
            let touched = case % 7 < 3;
            let old = ContactHistory {
                tangential_m: h,
                touched,
                ..Default::default()
            };
            let (f, nh) = evaluate(p, &models, &k, &old, dt);
            if p.surface_energy_j_per_m2 > 0.0 {
                if k.overlap_m < cutoff {
                    beyond += 1;
                } else if k.overlap_m < 0.0 {
                    in_gap += 1;
                } else {
                    touching += 1;
                    let t = f.force_i_n - f.force_i_n.dot(k.normal) * k.normal;
                    if p.friction > 0.0 && nh.tangential_m.length() < 0.999 * (h + 1e-30).length() {
                        sliding_jkr += (t.length() > 0.0) as usize;
                    }
                }
            }
            expected.push((f, nh));
            let scales = (p.surface_energy_j_per_m2 > 0.0).then(|| {
                JkrScales::of(
                    p.effective_modulus_pa,
                    k.effective_radius_m,
                    p.surface_energy_j_per_m2,
                )
            });
            batch.push_cohesive(&input, p, scales, touched, case as u32, 0);
            if batch.is_full() {
                batch.evaluate_cohesive(dt, law);
                for (l, (f, nh)) in expected.drain(..).enumerate() {
                    let at = format!("{law:?}, case {case}");
                    assert_lane_matches(&batch, l, &f, &nh, &at);
                    assert_eq!(batch.touched[l], nh.touched, "touched, {at}, lane {l}");
                }
                batch.len = 0;
            }
        }
        assert!(
            beyond > 50 && in_gap > 50 && touching > 200 && sliding_jkr > 20,
            "{beyond} beyond, {in_gap} in the gap, {touching} touching, {sliding_jkr} sliding"
        );
    }

    #[test]
    fn cohesive_batch_matches_the_scalar_law_bit_for_bit() {
        cohesive_batch_matches_the_scalar_law(RollingModel::ConstantTorque, BatchRolling::Edem);
        cohesive_batch_matches_the_scalar_law(
            RollingModel::RelativeConstantTorque,
            BatchRolling::Relative,
        );
    }

    #[test]
    fn batch_matches_the_scalar_law_bit_for_bit() {
        batch_matches_the_scalar_law(RollingModel::ConstantTorque, BatchRolling::Edem);
    }

    #[test]
    fn relative_rolling_batch_matches_the_scalar_law_bit_for_bit() {
        batch_matches_the_scalar_law(RollingModel::RelativeConstantTorque, BatchRolling::Relative);
    }

    #[test]
    fn hysteretic_cohesion_and_rolling_springs_stay_on_the_scalar_law() {
        let m = Material::new("grain", 2500.0, 1e7, 0.3);
        let mut table = MaterialTable::new(vec![m], Interaction::default());
        let spring = ContactModels {
            rolling: RollingModel::ElasticPlastic { damping_ratio: 0.3 },
            ..Default::default()
        };
        assert_eq!(BatchRolling::for_models(&spring, &table), None);
        assert!(!needs_cohesive_kernel(&table));
        table.set_interaction(
            0,
            0,
            Interaction {
                surface_energy_j_per_m2: 1.0,
                ..Default::default()
            },
        );
        assert!(needs_cohesive_kernel(&table));
        assert_eq!(
            BatchRolling::for_models(&ContactModels::default(), &table),
            Some(BatchRolling::Edem)
        );
        let hysteretic = ContactModels {
            cohesion: CohesionModel::JkrHysteretic,
            ..Default::default()
        };
        assert_eq!(BatchRolling::for_models(&hysteretic, &table), None);
    }
}
