//! The simulation and its step pipeline: first half-step (velocity Verlet) →
//! neighbour rebuild on the skin criterion → contact forces into a
//! contact-indexed buffer (parallel) → fixed-order gather per particle + body
//! forces + second half-step → wall reactions. Each stage is timed.
//!
//! Determinism: every contact is evaluated independently and every particle
//! sums its contacts in the order of the adjacency lists, which depend only on
//! the contact list; reductions are order-independent (max) or sequential. So
//! the bytes of the state do not depend on the number of threads.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use geometry::ClumpTemplate;

use crate::clump::{clump_members, ClumpBodies, ClumpSpec, NO_CLUMP};
use crate::contact::batch::{BatchInput, BatchRolling, PairBatch, LANES};
use crate::contact::{self, ContactForces, ContactKinematics, ContactModels, StoredHistory};
use crate::error::{DemError, Result};
use crate::material::{MaterialTable, RollingModel};
use crate::neighbor::{self, Adjacency, ContactList, NeighborScratch, WallEntry};
use crate::particles::{ParticleStore, SphereSpec};
use crate::timestep;
use crate::timing::{Stage, StageTimers};
use crate::tool::{check_tool_in_domain, Tool, ToolSpec};
use crate::wall::Wall;

/// Run settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Explicit time step; `None` = `rayleigh_fraction` × Rayleigh step.
    pub dt_s: Option<f64>,
    pub rayleigh_fraction: f64,
    pub gravity_m_per_s2: DVec3,
    /// Neighbour-list skin; rebuild when a particle moved more than half of it.
    pub skin_m: f64,
    /// A particle faster than this stops the run as unstable.
    pub max_speed_m_per_s: f64,
    /// Re-sort the particle store by cell every this many rebuilds (0 = never).
    pub sort_every_rebuilds: u32,
    pub models: ContactModels,
    /// Largest overlap allowed at set-up (particle–particle and particle–wall),
    /// as a fraction of the radius. 5 % by default; a bed settled elsewhere
    /// with soft particles may need more (the peers' blade bed has 11 %).
    #[serde(default = "default_start_overlap")]
    pub start_overlap_limit_fraction: f64,
}

fn default_start_overlap() -> f64 {
    OVERLAP_LIMIT_FRACTION
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            dt_s: None,
            rayleigh_fraction: 0.2,
            gravity_m_per_s2: DVec3::new(0.0, 0.0, -9.81),
            skin_m: 0.002,
            max_speed_m_per_s: 500.0,
            sort_every_rebuilds: 10,
            models: ContactModels::default(),
            start_overlap_limit_fraction: OVERLAP_LIMIT_FRACTION,
        }
    }
}

/// One particle's sum of body j's shares (the force is subtracted), summed
/// from zero in the contact stage's visiting order.
#[derive(Clone, Copy, Debug, Default)]
struct JSum {
    force_n: DVec3,
    torque_nm: DVec3,
    rolling_nm: f64,
}

impl JSum {
    #[inline]
    fn add(&mut self, side: &JSide) {
        self.force_n -= side.force_i_n;
        self.torque_nm += side.torque_j_nm;
        self.rolling_nm += side.rolling_j_nm;
    }
}

/// Body j's shares summed straight into per-particle sums instead of a
/// j-ordered buffer that is written and read back: per particle an `inside`
/// sum and a `from_previous` sum beside it (`neighbor::j_share_route`). A pair
/// inside one contact block adds to `inside`, which the block's task owns; a
/// pair whose body j lies in the next block adds to j's `from_previous`, which
/// only the task of the block before j's writes; any other pair goes to
/// `pair_j_side`. Every thread count takes the same route for each pair, and
/// the gather adds the parts in one fixed order, so the bits are the same for
/// any thread count. The gather also zeroes them.
#[derive(Clone, Debug, Default)]
struct DirectJ {
    /// Particle j's `inside` sum at `sums[2 j]`, its `from_previous` sum at
    /// `sums[2 j + 1]` (so that one pair's update touches one place).
    sums: Vec<JSum>,
}

/// One contact block's task: its index and its particles' force, torque and
/// EDEM rolling-moment outputs.
type BlockTask<'a> = (usize, ((&'a mut [DVec3], &'a mut [DVec3]), &'a mut [f64]));

/// Run `task` once per contact block of `block` consecutive particles, on the
/// pool's threads, with the block's index and its force, torque and EDEM
/// rolling-moment outputs; `reverse` (tests only) starts from the last block.
fn for_each_block(
    force_n: &mut [DVec3],
    torque_nm: &mut [DVec3],
    rolling_moment_nm: &mut [f64],
    block: usize,
    reverse: bool,
    task: impl Fn(BlockTask) + Sync + Send,
) {
    let tasks = force_n
        .par_chunks_mut(block)
        .zip(torque_nm.par_chunks_mut(block))
        .zip(rolling_moment_nm.par_chunks_mut(block))
        .enumerate();
    if reverse {
        tasks.rev().for_each(task);
    } else {
        tasks.for_each(task);
    }
}

/// What a pair contact hands to body j, stored in j order so the gather reads
/// it sequentially.
#[derive(Clone, Copy, Debug, Default)]
struct JSide {
    force_i_n: DVec3,
    torque_j_nm: DVec3,
    /// EDEM rolling-torque magnitude on j (applied per body in the gather).
    rolling_j_nm: f64,
}

/// Pairs ahead for which the contact stage asks the cache for body j's
/// position (the gain measured the same for 3 to 20).
const PREFETCH_AHEAD: usize = 6;

/// Hint the cache to load the position of pair `k`'s body j (no-op past the
/// end).
#[inline(always)]
fn prefetch(pos: &[DVec3], pairs: &[neighbor::PairEntry], k: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        if let Some(x) = pairs.get(k).and_then(|e| pos.get(e.j as usize)) {
            // SAFETY: a prefetch has no effect on memory; the pointer is valid anyway
            unsafe { _mm_prefetch((x as *const DVec3).cast::<i8>(), _MM_HINT_T0) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (pos, pairs, k);
}

/// Element access to a buffer from parallel workers that touch disjoint
/// elements (each contact's own history and j slot).
#[derive(Clone, Copy)]
struct Disjoint<T>(*mut T, usize);

// SAFETY: users only touch elements no other worker touches (see each call).
unsafe impl<T: Send> Send for Disjoint<T> {}
unsafe impl<T: Send> Sync for Disjoint<T> {}

impl<T> Disjoint<T> {
    fn new(v: &mut [T]) -> Self {
        Disjoint(v.as_mut_ptr(), v.len())
    }

    /// # Safety
    /// No other worker may access element `k` while the reference lives.
    #[inline]
    #[allow(clippy::mut_from_ref)]
    unsafe fn get_mut(&self, k: usize) -> &mut T {
        assert!(k < self.1);
        // SAFETY: in bounds (checked); exclusive by the caller's contract
        unsafe { &mut *self.0.add(k) }
    }

    /// Hint the cache to fetch element `k` (its first and last byte) for
    /// writing (a no-op past the end or off x86-64).
    #[inline(always)]
    fn prefetch_write(&self, k: usize) {
        #[cfg(target_arch = "x86_64")]
        if k < self.1 {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_ET0};
            // SAFETY: a prefetch has no effect on memory; both bytes are inside element k
            unsafe {
                let p = self.0.add(k).cast::<i8>();
                _mm_prefetch(p, _MM_HINT_ET0);
                _mm_prefetch(p.add(size_of::<T>() - 1), _MM_HINT_ET0);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = k;
    }

    /// # Safety
    /// No other worker may access element `k` meanwhile.
    #[inline]
    unsafe fn write(&self, k: usize, value: T) {
        assert!(k < self.1);
        // SAFETY: in bounds (checked); exclusive by the caller's contract
        unsafe { self.0.add(k).write(value) }
    }
}

/// The first half of a velocity-Verlet step for one particle: kick v and ω by
/// half a step with force `f` and torque `t`, drift x by a whole step; returns
/// the squared displacement from the rebuild reference `x0`. `step_fused` and
/// the fused gather both call it, so the two give the same bits.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn first_half(
    x: &mut DVec3,
    v: &mut DVec3,
    w: &mut DVec3,
    f: DVec3,
    t: DVec3,
    inv_mass: f64,
    inv_inertia: f64,
    x0: DVec3,
    dt: f64,
) -> f64 {
    let half = 0.5 * dt;
    *v += f * (half * inv_mass);
    *w += t * (half * inv_inertia);
    *x += *v * dt;
    (*x - x0).length_squared()
}

/// Everything placed in a simulation at the start.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Free spheres (each its own body).
    pub spheres: Vec<SphereSpec>,
    /// Clump templates (mass properties per unit density, members in the body frame).
    pub clump_templates: Vec<ClumpTemplate>,
    pub clumps: Vec<ClumpSpec>,
    pub walls: Vec<Wall>,
    pub tools: Vec<ToolSpec>,
}

/// The whole simulation state plus reusable buffers.
#[derive(Debug)]
pub struct Simulation {
    pub config: SimConfig,
    pub materials: MaterialTable,
    pub particles: ParticleStore,
    pub walls: Vec<Wall>,
    /// Rigid multi-sphere bodies; their member spheres are in `particles`.
    pub clumps: ClumpBodies,
    /// Triangle-mesh tools with prescribed motion.
    pub tools: Vec<Tool>,
    pub contacts: ContactList,
    pub dt_s: f64,
    pub rayleigh_time_s: f64,
    pub step: u64,
    pub time_s: f64,
    pub rebuilds: u64,
    /// Force of the particles on each wall in the last step, N.
    pub wall_force_n: Vec<DVec3>,
    /// Set-up and run warnings (time step, overlap), for the caller to print.
    pub warnings: Vec<String>,
    pub timers: StageTimers,
    pub(crate) reference_position_m: Vec<DVec3>,
    pub(crate) overlap_warned: bool,
    pub(crate) extra_m: f64,
    adjacency: Adjacency,
    scratch: NeighborScratch,
    pair_j_side: Vec<JSide>,
    direct_j: DirectJ,
    wall_forces: Vec<ContactForces>,
    /// Force, torque and EDEM rolling moment of the tools on each particle this
    /// step (zero off the tools; added in the gather).
    pub(crate) tool_force_n: Vec<DVec3>,
    pub(crate) tool_torque_nm: Vec<DVec3>,
    pub(crate) tool_rolling_nm: Vec<f64>,
    /// `Some(largest squared displacement)` while the last gather already did
    /// the next step's first half for the particles (`run` fuses the two passes
    /// over the particle arrays; never set between public calls).
    drifted: Option<f64>,
    /// Tests only: the contact stage visits its blocks last to first, which any
    /// schedule of the blocks on threads must be free to do without changing a
    /// bit (each of body j's sums has one writer block).
    #[cfg(test)]
    reverse_blocks: bool,
}

/// Largest overlap allowed at set-up and before a run warns, as a fraction of the radius.
pub const OVERLAP_LIMIT_FRACTION: f64 = 0.05;

impl Simulation {
    /// Validate the input, choose and check the time step, build the contact list
    /// and the step-0 forces.
    pub fn new(
        config: SimConfig,
        materials: MaterialTable,
        spheres: &[SphereSpec],
        walls: Vec<Wall>,
    ) -> Result<Self> {
        Self::from_scene(
            config,
            materials,
            Scene {
                spheres: spheres.to_vec(),
                walls,
                ..Scene::default()
            },
        )
    }

    /// [`Simulation::new`] for a whole scene: free spheres, clumps and tools.
    pub fn from_scene(config: SimConfig, materials: MaterialTable, scene: Scene) -> Result<Self> {
        let Scene {
            spheres: free_spheres,
            clump_templates,
            clumps: clump_specs,
            walls,
            tools: tool_specs,
        } = scene;
        if !config.gravity_m_per_s2.is_finite() {
            return Err(DemError::invalid("gravity_m_per_s2", "not finite"));
        }
        if !(config.skin_m > 0.0 && config.skin_m.is_finite()) {
            return Err(DemError::invalid(
                "skin_m",
                format!("{} (must be positive)", config.skin_m),
            ));
        }
        let start_limit = config.start_overlap_limit_fraction;
        if !(start_limit > 0.0 && start_limit < 1.0) {
            return Err(DemError::invalid(
                "start_overlap_limit_fraction",
                format!("{start_limit} (must be in (0, 1))"),
            ));
        }
        if !(config.rayleigh_fraction > 0.0 && config.rayleigh_fraction.is_finite()) {
            return Err(DemError::invalid(
                "rayleigh_fraction",
                format!("{}", config.rayleigh_fraction),
            ));
        }
        let wall_materials: Vec<usize> = walls.iter().map(|w| w.material).collect();
        for (k, w) in walls.iter().enumerate() {
            if w.material >= materials.len() {
                return Err(DemError::invalid(
                    format!("wall {k} material"),
                    "no such material",
                ));
            }
            if !(w.point_m.is_finite() && w.normal.is_finite() && w.velocity_m_per_s.is_finite()) {
                return Err(DemError::invalid(
                    format!("wall '{}'", w.name),
                    "not finite",
                ));
            }
        }
        let (spheres, clumps, members) =
            clump_members(&free_spheres, &clump_templates, &clump_specs, &materials)?;
        let particle_materials: Vec<usize> = spheres.iter().map(|s| s.material).collect();
        // walls and tools may be rigid (E = ∞); particles may not
        let rigid_ok: Vec<usize> = wall_materials
            .iter()
            .copied()
            .chain(tool_specs.iter().map(|t| t.material))
            .filter(|m| !particle_materials.contains(m))
            .collect();
        materials.validate(&rigid_ok)?;
        let mut particles = ParticleStore::default();
        for (k, s) in spheres.iter().enumerate() {
            particles.push(s, &materials)?;
            if let Some(m) = members.get(k.wrapping_sub(free_spheres.len())) {
                particles.make_last_member(m.0, m.1, m.2, m.3, m.4);
            }
        }
        let mut clumps = clumps;
        clumps.refresh_members(&particles.clump, &particles.id);
        let mut tools = Vec::with_capacity(tool_specs.len());
        let mut mesh_warnings = Vec::new();
        for spec in tool_specs {
            let t = Tool::new(spec, &materials)?;
            check_tool_in_domain(&t, &walls)?;
            for w in t.mesh().warnings() {
                mesh_warnings.push(format!("tool '{}': {w}", t.name));
            }
            tools.push(t);
        }
        for (k, s) in spheres.iter().enumerate() {
            for w in &walls {
                let d = w.distance_m(s.position_m);
                if d < 0.0 {
                    return Err(DemError::invalid(
                        format!("particle {k} position_m"),
                        format!("{} starts outside wall '{}'", s.position_m, w.name),
                    ));
                }
                if s.radius_m - d > start_limit * s.radius_m {
                    return Err(DemError::invalid(
                        format!("particle {k} position_m"),
                        format!(
                            "overlaps wall '{}' by {:.3} % of its radius (limit {} %, start_overlap_limit_fraction)",
                            w.name,
                            100.0 * (s.radius_m - d) / s.radius_m,
                            100.0 * start_limit
                        ),
                    ));
                }
            }
        }
        let rayleigh = timestep::rayleigh_time_s(&particles, &materials);
        let dt = config.dt_s.unwrap_or(config.rayleigh_fraction * rayleigh);
        let mut warnings = mesh_warnings;
        timestep::check(dt, rayleigh, &mut warnings)?;
        // the neighbour reach must cover the widest cohesive gap
        let r_max = particles.radius_m.iter().cloned().fold(0.0, f64::max);
        let mut gap = 0.0f64;
        for p in &materials.pairs {
            gap = gap.max(-contact::interaction_threshold_m(p, r_max));
        }
        let n = particles.len();
        let has_tools = !tools.is_empty();
        let mut sim = Simulation {
            extra_m: config.skin_m + gap,
            config,
            materials,
            particles,
            wall_force_n: vec![DVec3::ZERO; walls.len()],
            walls,
            clumps,
            tools,
            contacts: ContactList::default(),
            dt_s: dt,
            rayleigh_time_s: rayleigh,
            step: 0,
            time_s: 0.0,
            rebuilds: 0,
            warnings,
            timers: StageTimers::default(),
            reference_position_m: Vec::with_capacity(n),
            overlap_warned: false,
            adjacency: Adjacency::default(),
            scratch: NeighborScratch::default(),
            pair_j_side: Vec::new(),
            direct_j: DirectJ::default(),
            wall_forces: Vec::new(),
            // per-particle tool buffers only when there are tools (56 B a particle)
            tool_force_n: vec![DVec3::ZERO; if has_tools { n } else { 0 }],
            tool_torque_nm: vec![DVec3::ZERO; if has_tools { n } else { 0 }],
            tool_rolling_nm: vec![0.0; if has_tools { n } else { 0 }],
            drifted: None,
            #[cfg(test)]
            reverse_blocks: false,
        };
        // room for a dense packing (about 3.5 candidates per sphere in a half list)
        neighbor::reserve(&mut sim.contacts, &mut sim.scratch, 5 * n + 1024, n + 64);
        sim.adjacency.reserve(n, 5 * n + 1024);
        sim.rebuild_neighbors(true);
        if let Some((a, b, frac)) = sim.worst_pair_overlap() {
            if frac > start_limit {
                return Err(DemError::invalid(
                    format!("particle {a} position_m"),
                    format!(
                        "overlaps particle {b} by {:.3} % of a radius (limit {} %, start_overlap_limit_fraction)",
                        100.0 * frac,
                        100.0 * start_limit
                    ),
                ));
            }
        }
        sim.compute_contact_forces();
        sim.tool_contacts();
        sim.gather(false, false)?;
        sim.clear_tool_buffers();
        sim.clump_forces(false, true)?;
        sim.wall_reactions();
        Ok(sim)
    }

    /// Rebuild from a checkpointed state (no new contacts are searched, so the
    /// contact order — and every later force sum — is exactly the saved one).
    pub(crate) fn from_parts(parts: crate::checkpoint::State) -> Self {
        let r_max = parts.particles.radius_m.iter().cloned().fold(0.0, f64::max);
        let mut gap = 0.0f64;
        for p in &parts.materials.pairs {
            gap = gap.max(-contact::interaction_threshold_m(p, r_max));
        }
        let mut sim = Simulation {
            extra_m: parts.config.skin_m + gap,
            config: parts.config,
            materials: parts.materials,
            particles: parts.particles,
            walls: parts.walls,
            clumps: parts.clumps,
            tools: parts.tools,
            contacts: parts.contacts,
            dt_s: parts.dt_s,
            rayleigh_time_s: parts.rayleigh_time_s,
            step: parts.step,
            time_s: parts.time_s,
            rebuilds: parts.rebuilds,
            wall_force_n: parts.wall_force_n,
            warnings: Vec::new(),
            timers: StageTimers::default(),
            reference_position_m: parts.reference_position_m,
            overlap_warned: parts.overlap_warned,
            adjacency: Adjacency::default(),
            scratch: NeighborScratch::default(),
            pair_j_side: Vec::new(),
            direct_j: DirectJ::default(),
            wall_forces: Vec::new(),
            tool_force_n: Vec::new(),
            tool_torque_nm: Vec::new(),
            tool_rolling_nm: Vec::new(),
            drifted: None,
            #[cfg(test)]
            reverse_blocks: false,
        };
        let n = sim.particles.len();
        if !sim.tools.is_empty() {
            sim.tool_force_n.resize(n, DVec3::ZERO);
            sim.tool_torque_nm.resize(n, DVec3::ZERO);
            sim.tool_rolling_nm.resize(n, 0.0);
        }
        sim.clumps
            .refresh_members(&sim.particles.clump, &sim.particles.id);
        sim.adjacency.build(sim.particles.len(), &sim.contacts);
        sim.wall_forces
            .resize(sim.contacts.walls.len(), ContactForces::default());
        sim
    }

    pub(crate) fn reference_positions(&self) -> &[DVec3] {
        &self.reference_position_m
    }

    fn uses_rolling_springs(&self) -> bool {
        matches!(
            self.config.models.rolling,
            RollingModel::ElasticPlastic { .. }
        )
    }

    fn rebuild_neighbors(&mut self, force_sort: bool) {
        let sort = force_sort
            || (self.config.sort_every_rebuilds > 0
                && self
                    .rebuilds
                    .is_multiple_of(self.config.sort_every_rebuilds as u64));
        let rolling = self.uses_rolling_springs();
        neighbor::rebuild(
            &mut self.particles,
            &self.walls,
            &mut self.contacts,
            &mut self.scratch,
            &mut self.adjacency,
            self.extra_m,
            sort,
            rolling,
        );
        self.rebuilds += 1;
        self.reference_position_m.clear();
        self.reference_position_m.par_extend(
            self.particles
                .position_m
                .par_iter()
                .with_min_len(4096)
                .copied(),
        );
        if sort && !self.clumps.is_empty() {
            self.clumps
                .refresh_members(&self.particles.clump, &self.particles.id);
        }
        self.scan_tools(true);
        // (the j-ordered buffer is sized by the contact stage, which builds the
        // j side it describes)
        self.wall_forces
            .resize(self.contacts.walls.len(), ContactForces::default());
    }

    /// The pair with the largest overlap as a fraction of the smaller radius:
    /// (stable id a, stable id b, fraction).
    pub fn worst_pair_overlap(&self) -> Option<(u32, u32, f64)> {
        let p = &self.particles;
        let mut worst: Option<(u32, u32, f64)> = None;
        for e in &self.contacts.pairs {
            let (i, j) = (e.i as usize, e.j as usize);
            let d = p.radius_m[i] + p.radius_m[j] - (p.position_m[i] - p.position_m[j]).length();
            let frac = d / p.radius_m[i].min(p.radius_m[j]);
            if worst.is_none_or(|w| frac > w.2) {
                worst = Some((p.id[i], p.id[j], frac));
            }
        }
        worst
    }

    /// Advance one step.
    pub fn step_once(&mut self) -> Result<()> {
        self.step_fused(false)
    }

    /// One step; with `drift_next` (and no clumps, whose members the clump
    /// stage moves after the gather) the gather also does the next step's
    /// first half, which then skips its own pass over the particle arrays. The
    /// arithmetic is the same, so are the bits.
    fn step_fused(&mut self, drift_next: bool) -> Result<()> {
        let t0 = Instant::now();
        let dt = self.dt_s;
        let p = &mut self.particles;
        let reference = &self.reference_position_m;
        let max_disp2 = if let Some(d) = self.drifted.take() {
            d
        } else {
            p.position_m
                .par_iter_mut()
                .zip(p.velocity_m_per_s.par_iter_mut())
                .zip(p.angular_velocity_rad_per_s.par_iter_mut())
                .zip(p.force_n.par_iter())
                .zip(p.torque_nm.par_iter())
                .zip(p.inv_mass_per_kg.par_iter())
                .zip(p.inv_inertia_per_kg_m2.par_iter())
                .zip(reference.par_iter())
                .zip(p.clump.par_iter())
                .with_min_len(1024)
                .map(|((((((((x, v), w), f), t), im), ii), x0), &c)| {
                    // a clump member is placed from its body by the clump stage
                    if c != NO_CLUMP {
                        return 0.0;
                    }
                    first_half(x, v, w, *f, *t, *im, *ii, *x0, dt)
                })
                .reduce(|| 0.0, f64::max)
        };
        for t in &mut self.tools {
            t.advance(dt);
        }
        self.timers.add(Stage::FirstHalf, t0);
        let t0 = Instant::now();
        let max_disp2 = max_disp2.max(self.clump_first_half());
        self.timers.add(Stage::Clumps, t0);

        let t0 = Instant::now();
        let half_skin = 0.5 * self.config.skin_m;
        if max_disp2 > half_skin * half_skin {
            self.rebuild_neighbors(false);
            if !self.overlap_warned {
                if let Some((a, b, frac)) = self.worst_pair_overlap() {
                    if frac > OVERLAP_LIMIT_FRACTION {
                        self.overlap_warned = true;
                        self.warnings.push(format!(
                            "step {}: particles {a} and {b} overlap by {:.2} % of a radius (> 5 %): the time step or stiffness may be too coarse",
                            self.step + 1,
                            100.0 * frac
                        ));
                    }
                }
            }
        }
        self.scan_tools(false);
        self.timers.add(Stage::Neighbor, t0);

        let t0 = Instant::now();
        self.compute_contact_forces();
        self.timers.add(Stage::ContactForce, t0);

        let t0 = Instant::now();
        self.tool_contacts();
        self.timers.add(Stage::Tools, t0);

        let t0 = Instant::now();
        self.step += 1;
        self.time_s += self.dt_s;
        let drift = drift_next && self.clumps.is_empty();
        self.gather(true, drift)?;
        self.clear_tool_buffers();
        self.timers.add(Stage::GatherIntegrate, t0);
        let t0 = Instant::now();
        // (the members' velocities only when a caller may look at them: with
        // a step to follow, its first half places the members anyway)
        self.clump_forces(true, !drift_next)?;
        self.timers.add(Stage::Clumps, t0);

        let t0 = Instant::now();
        self.wall_reactions();
        self.timers.add(Stage::Walls, t0);
        Ok(())
    }

    /// Run `steps` steps: the same bits as `steps` calls of `step_once`, with
    /// each step's first half fused into the previous step's gather (one pass
    /// over the particle arrays fewer per step). The state afterwards is a
    /// whole step's, as after `step_once`.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        for k in 0..steps {
            if let Err(e) = self.step_fused(k + 1 < steps) {
                self.drifted = None;
                return Err(e);
            }
        }
        Ok(())
    }

    fn compute_contact_forces(&mut self) {
        #[cfg(test)]
        let reverse_blocks = self.reverse_blocks;
        #[cfg(not(test))]
        let reverse_blocks = false;
        let n = self.particles.len();
        let block_shift = neighbor::contact_block_shift(n);
        if self.direct_j.sums.len() != 2 * n {
            // zero, and kept zero by the gather, which takes them
            self.direct_j.sums = vec![JSum::default(); 2 * n];
        }
        self.adjacency.ensure_j_side(&self.contacts.pairs);
        let n_buffered = self.adjacency.j_live.len();
        if self.pair_j_side.len() != n_buffered {
            self.pair_j_side.resize(n_buffered, JSide::default());
        }
        let mats = &self.materials;
        let models = self.config.models;
        let dt = self.dt_s;
        let g = self.config.gravity_m_per_s2;
        let epsd = self.uses_rolling_springs();
        let ParticleStore {
            position_m: pos,
            velocity_m_per_s: vel,
            angular_velocity_rad_per_s: omg,
            radius_m: rad,
            mass_kg: mass,
            inv_inertia_per_kg_m2: inv_i,
            material: mat,
            clump,
            force_n,
            torque_nm,
            rolling_moment_nm,
            ..
        } = &mut self.particles;
        let (pos, vel, omg, rad, mass, inv_i, mat, clump) =
            (&*pos, &*vel, &*omg, &*rad, &*mass, &*inv_i, &*mat, &*clump);
        // gravity acts once on a clump's body, not on its members
        let weight = |i: usize| {
            if clump[i] == NO_CLUMP {
                mass[i] * g
            } else {
                DVec3::ZERO
            }
        };
        let Adjacency {
            i_run,
            j_slot,
            j_live,
            ..
        } = &mut self.adjacency;
        let (i_run, j_slot) = (&*i_run, &*j_slot);
        let list = &mut self.contacts;
        let pairs = &list.pairs;
        assert!(
            j_slot.len() == pairs.len()
                && self.pair_j_side.len() == j_live.len()
                && list.pair_history.len() == pairs.len()
                && (!epsd || list.pair_rolling.len() == pairs.len())
        );
        let j_side = Disjoint::new(&mut self.pair_j_side);
        let live = Disjoint::new(j_live);
        let sums = Disjoint::new(&mut self.direct_j.sums);
        // SAFETY (both closures): pair k and its slot belong to body i's run, which
        // the task of i's contact block handles; so do body j's `inside` sum if j
        // is in that block, and its `from_previous` sum if j is in the next block
        // (`neighbor::j_share_route`: no other task writes either)
        let hand_to_j = |k: usize, i: usize, j: usize, side: JSide| unsafe {
            let route = neighbor::j_share_route(i, j, block_shift);
            if route == neighbor::J_BUFFERED {
                let slot = j_slot[k] as usize;
                live.write(slot, 1);
                j_side.write(slot, side);
            } else {
                sums.get_mut(2 * j + route).add(&side);
            }
        };
        let apart = |k: usize, i: usize, j: usize| {
            if neighbor::j_share_route(i, j, block_shift) == neighbor::J_BUFFERED {
                unsafe { live.write(j_slot[k] as usize, 0) };
            }
        };
        let history = Disjoint::new(&mut list.pair_history);
        let rolling_springs = Disjoint::new(&mut list.pair_rolling);
        let scalar_particle = |i: usize| {
            let mut force = weight(i);
            let mut torque = DVec3::ZERO;
            let mut rolling = 0.0;
            let [a, len] = i_run[i];
            let (xi, vel_i, omg_i) = (pos[i], vel[i], omg[i]);
            let (ri, mi, mat_i) = (rad[i], mass[i], mat[i] as usize);
            let run = a as usize..(a + len) as usize;
            for (k, e) in run.clone().zip(&pairs[run]) {
                let j = e.j as usize;
                // SAFETY: the runs of `i_run` partition the pair list (checked when
                // the adjacency is built) and `j_slot` is one-to-one, so pair k
                // and its slot belong to this particle's run only.
                let h = unsafe { history.get_mut(k) };
                let params = mats.pair(mat_i, mat[j] as usize);
                let d = xi - pos[j];
                let dist2 = d.length_squared();
                let rj = rad[j];
                let sum = ri + rj;
                if params.surface_energy_j_per_m2 == 0.0 && dist2 >= sum * sum {
                    apart(k, i, j);
                    // most candidates are apart: write the history only if it holds something
                    if h.is_active() {
                        *h = StoredHistory::default();
                    }
                    if epsd {
                        unsafe { rolling_springs.write(k, DVec3::ZERO) };
                    }
                    continue;
                }
                let mj = mass[j];
                // the same kinematics as the batched path
                let mut kin = BatchInput {
                    separation_m: d,
                    distance2_m2: dist2,
                    radius_i_m: ri,
                    radius_j_m: rj,
                    mass_i_kg: mi,
                    mass_j_kg: mj,
                    velocity_i_m_per_s: vel_i,
                    velocity_j_m_per_s: vel[j],
                    omega_i_rad_per_s: omg_i,
                    omega_j_rad_per_s: omg[j],
                    tangential_m: h.tangential_m,
                }
                .kinematics();
                if epsd {
                    let (rli, rlj) = (kin.rolling_lever_i_m, kin.rolling_lever_j_m);
                    let x = 1.0 / inv_i[i] + mi * rli * rli;
                    let y = 1.0 / inv_i[j] + mj * rlj * rlj;
                    kin.rolling_inertia_kg_m2 = x * y / (x + y);
                }
                let old_roll = if epsd {
                    unsafe { *rolling_springs.get_mut(k) }
                } else {
                    DVec3::ZERO
                };
                let old = h.with_rolling(old_roll);
                let (f, nh) = contact::evaluate(params, &models, &kin, &old, dt);
                hand_to_j(
                    k,
                    i,
                    j,
                    JSide {
                        force_i_n: f.force_i_n,
                        torque_j_nm: f.torque_j_nm,
                        rolling_j_nm: f.rolling_j_nm,
                    },
                );
                force += f.force_i_n;
                torque += f.torque_i_nm;
                rolling += f.rolling_i_nm;
                *h = StoredHistory::from(&nh);
                if epsd {
                    unsafe { rolling_springs.write(k, nh.rolling_nm) };
                }
            }
            (force, torque, rolling)
        };
        // one task per contact block (it owns the block's `inside` sums)
        let block = 1usize << block_shift;
        // the common laws (no cohesion, EDEM's or LIGGGHTS' constant rolling torque) run in batches
        if let Some(rolling_law) = BatchRolling::for_models(&models, mats) {
            // one particle material (the common case): every contact has the same
            // pair parameters, set once per batch instead of once per contact
            let uniform = mat
                .first()
                .filter(|&&m0| mat.iter().all(|&m| m == m0))
                .map(|&m0| mats.pair(m0 as usize, m0 as usize));
            let task_body = |(task, ((force_out, torque_out), rolling_out)): BlockTask| {
                let first = task * block;
                let mut b = PairBatch::default();
                if let Some(p) = uniform {
                    b.fill_parameters(p);
                }
                // particles [pending, i) have their contacts in the batch
                let mut pending = first;
                // evaluate the batch, then sum each pending particle's share in run order
                let flush = |b: &mut PairBatch,
                             upto: usize,
                             pending: &mut usize,
                             force_out: &mut [DVec3],
                             torque_out: &mut [DVec3],
                             rolling_out: &mut [f64]| {
                    // body j's sums are scattered: ask for them before the
                    // kernel runs, so they are in cache when the shares are added
                    for l in 0..b.len {
                        let j = pairs[b.pair[l] as usize].j as usize;
                        let route = neighbor::j_share_route(b.owner[l] as usize, j, block_shift);
                        if route != neighbor::J_BUFFERED {
                            sums.prefetch_write(2 * j + route);
                        }
                    }
                    b.evaluate(dt, rolling_law);
                    let mut l = 0;
                    for q in *pending..upto {
                        let mut force = weight(q);
                        let mut torque = DVec3::ZERO;
                        let mut rolling = 0.0;
                        while l < b.len && b.owner[l] as usize == q {
                            let f = b.force_i(l);
                            force += f;
                            torque += b.torque_i(l);
                            rolling += b.rolling_i(l);
                            let k = b.pair[l] as usize;
                            // SAFETY: pair k and its slot belong to particle q's run,
                            // which only this task handles (see the scalar path)
                            hand_to_j(
                                k,
                                q,
                                pairs[k].j as usize,
                                JSide {
                                    force_i_n: f,
                                    torque_j_nm: b.torque_j(l),
                                    rolling_j_nm: b.rolling_j(l),
                                },
                            );
                            unsafe {
                                let h = history.get_mut(k);
                                *h = StoredHistory {
                                    tangential_m: b.tangential(l),
                                    touched: h.touched && b.overlap_m[l] > 0.0,
                                };
                            }
                            l += 1;
                        }
                        force_out[q - first] = force;
                        torque_out[q - first] = torque;
                        rolling_out[q - first] = rolling;
                    }
                    b.len = 0;
                    *pending = upto;
                };
                let count = force_out.len();
                for i in first..first + count {
                    let [a, len] = i_run[i];
                    if b.len + len as usize > LANES {
                        flush(&mut b, i, &mut pending, force_out, torque_out, rolling_out);
                    }
                    if len as usize > LANES {
                        // a crowded particle: one batch per LANES contacts would split its
                        // sum, so evaluate it with the scalar law (same bits)
                        let (f, t, r) = scalar_particle(i);
                        force_out[i - first] = f;
                        torque_out[i - first] = t;
                        rolling_out[i - first] = r;
                        pending = i + 1;
                        continue;
                    }
                    let (xi, vel_i, omg_i) = (pos[i], vel[i], omg[i]);
                    let (ri, mi, mat_i) = (rad[i], mass[i], mat[i] as usize);
                    for k in a as usize..(a + len) as usize {
                        let j = pairs[k].j as usize;
                        prefetch(pos, pairs, k + PREFETCH_AHEAD);
                        // SAFETY: as in the scalar path
                        let h = unsafe { history.get_mut(k) };
                        let d = xi - pos[j];
                        let dist2 = d.length_squared();
                        let rj = rad[j];
                        let sum = ri + rj;
                        if dist2 >= sum * sum {
                            apart(k, i, j);
                            if h.is_active() {
                                *h = StoredHistory::default();
                            }
                            continue;
                        }
                        let input = BatchInput {
                            separation_m: d,
                            distance2_m2: dist2,
                            radius_i_m: ri,
                            radius_j_m: rj,
                            mass_i_kg: mi,
                            mass_j_kg: mass[j],
                            velocity_i_m_per_s: vel_i,
                            velocity_j_m_per_s: vel[j],
                            omega_i_rad_per_s: omg_i,
                            omega_j_rad_per_s: omg[j],
                            tangential_m: h.tangential_m,
                        };
                        let (k, i) = (k as u32, i as u32);
                        if uniform.is_some() {
                            b.push_kinematics(&input, k, i);
                        } else {
                            // no cohesion anywhere, so the pair parameters matter
                            // only when touching
                            b.push(&input, mats.pair(mat_i, mat[j] as usize), k, i);
                        }
                    }
                }
                flush(
                    &mut b,
                    first + count,
                    &mut pending,
                    force_out,
                    torque_out,
                    rolling_out,
                );
            };
            for_each_block(
                force_n,
                torque_nm,
                rolling_moment_nm,
                block,
                reverse_blocks,
                task_body,
            );
        } else {
            let task_body = |(task, ((force_out, torque_out), rolling_out)): BlockTask| {
                let first = task * block;
                for (q, ((f_out, t_out), r_out)) in force_out
                    .iter_mut()
                    .zip(torque_out.iter_mut())
                    .zip(rolling_out.iter_mut())
                    .enumerate()
                {
                    (*f_out, *t_out, *r_out) = scalar_particle(first + q);
                }
            };
            for_each_block(
                force_n,
                torque_nm,
                rolling_moment_nm,
                block,
                reverse_blocks,
                task_body,
            );
        }
        let pos = &self.particles.position_m;
        let vel = &self.particles.velocity_m_per_s;
        let omg = &self.particles.angular_velocity_rad_per_s;
        let rad = &self.particles.radius_m;
        let mass = &self.particles.mass_kg;
        let inv_i = &self.particles.inv_inertia_per_kg_m2;
        let mat = &self.particles.material;
        let mats = &self.materials;
        let walls = &self.walls;
        let wall = |e: &WallEntry,
                    h: &mut StoredHistory,
                    roll: Option<&mut DVec3>,
                    out: &mut ContactForces| {
            let i = e.i as usize;
            let w = &walls[e.wall as usize];
            let params = mats.pair(mat[i] as usize, w.material);
            let ri = rad[i];
            let overlap = ri - w.distance_m(pos[i]);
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
            let n = w.normal;
            let rl = ri - overlap;
            let k = ContactKinematics {
                normal: n,
                overlap_m: overlap,
                effective_radius_m: ri,
                effective_mass_kg: mass[i],
                lever_i_m: ri,
                lever_j_m: 0.0,
                rolling_lever_i_m: rl,
                rolling_lever_j_m: 0.0,
                relative_velocity_m_per_s: vel[i] + omg[i].cross(-ri * n) - w.velocity_m_per_s,
                omega_i_rad_per_s: omg[i],
                omega_j_rad_per_s: DVec3::ZERO,
                rolling_inertia_kg_m2: if epsd {
                    1.0 / inv_i[i] + mass[i] * rl * rl
                } else {
                    0.0
                },
            };
            let old = h.with_rolling(roll.as_ref().map_or(DVec3::ZERO, |r| **r));
            let (f, nh) = contact::evaluate(params, &models, &k, &old, dt);
            *out = f;
            *h = StoredHistory::from(&nh);
            if let Some(r) = roll {
                *r = nh.rolling_nm;
            }
        };
        if epsd {
            list.walls
                .par_iter()
                .zip(list.wall_history.par_iter_mut())
                .zip(list.wall_rolling.par_iter_mut())
                .zip(self.wall_forces.par_iter_mut())
                .with_min_len(2048)
                .for_each(|(((e, h), r), out)| wall(e, h, Some(r), out));
        } else {
            list.walls
                .par_iter()
                .zip(list.wall_history.par_iter_mut())
                .zip(self.wall_forces.par_iter_mut())
                .with_min_len(2048)
                .for_each(|((e, h), out)| wall(e, h, None, out));
        }
    }

    /// Finish each particle's sums in adjacency order (the contact stage left
    /// weight + its body-i share in `force_n`/`torque_nm`/`rolling_moment_nm`):
    /// pairs as body j, walls, tools; then EDEM's rolling torque per body,
    /// implicit in ω (`rolling::constant_torque_implicit`; a clump member hands
    /// its moment to its clump instead) and (if `kick`) the second half-step;
    /// stops with the first unstable particle.
    ///
    /// With `drift` it also does the next step's first half (kick with these
    /// forces, drift, displacement since the last rebuild) and leaves the
    /// largest squared displacement in `drifted`.
    fn gather(&mut self, kick: bool, drift: bool) -> Result<()> {
        let dt = self.dt_s;
        let reference = &self.reference_position_m;
        let p = &mut self.particles;
        let adj = &self.adjacency;
        let pjs = &self.pair_j_side;
        let sums = Disjoint::new(&mut self.direct_j.sums);
        let wf = &self.wall_forces;
        let half = if kick { 0.5 * self.dt_s } else { 0.0 };
        // time until the next force evaluation sees the spin (EDEM rolling torque)
        let horizon = half + 0.5 * self.dt_s;
        let vmax2 = self.config.max_speed_m_per_s * self.config.max_speed_m_per_s;
        let bad = AtomicBool::new(false);
        let tools = !self.tools.is_empty();
        let (tf, tt, tr) = (
            &self.tool_force_n,
            &self.tool_torque_nm,
            &self.tool_rolling_nm,
        );
        // (the reference positions are only read with `drift`; a rebuild has
        // made them by then)
        assert!(!drift || reference.len() == p.len());
        let max_disp2 = p
            .force_n
            .par_iter_mut()
            .zip(p.torque_nm.par_iter_mut())
            .zip(p.velocity_m_per_s.par_iter_mut())
            .zip(p.angular_velocity_rad_per_s.par_iter_mut())
            .zip(p.mass_kg.par_iter())
            .zip(p.inv_inertia_per_kg_m2.par_iter())
            .zip(p.clump.par_iter())
            .zip(p.rolling_moment_nm.par_iter_mut())
            .zip(p.position_m.par_iter_mut())
            .zip(p.inv_mass_per_kg.par_iter())
            .enumerate()
            .with_min_len(1024)
            .map(
                |(k, (((((((((f, t), v), w), m), ii), c), moment), x), im))| {
                    // fixed order: weight + pairs as body i (summed by the contact
                    // stage), pairs as body j, walls, tools
                    // body j's shares, each part summed in the visiting order: pairs
                    // inside its contact block, then pairs from the block before
                    // (both by the contact stage), then on from those the buffered
                    // pairs (`neighbor::j_share_route`)
                    // SAFETY: elements 2k and 2k + 1 are particle k's only, and one
                    // task handles it
                    let inside = std::mem::take(unsafe { sums.get_mut(2 * k) });
                    let mut across = std::mem::take(unsafe { sums.get_mut(2 * k + 1) });
                    // an apart pair's side was not written
                    let (s0, s1) = (adj.j_start[k] as usize, adj.j_start[k + 1] as usize);
                    for (c, &on) in pjs[s0..s1].iter().zip(&adj.j_live[s0..s1]) {
                        if on != 0 {
                            across.add(c);
                        }
                    }
                    let mut force = *f + (inside.force_n + across.force_n);
                    let mut torque = *t + (inside.torque_nm + across.torque_nm);
                    let mut rolling = *moment + (inside.rolling_nm + across.rolling_nm);
                    let [a, n] = adj.wall_run[k];
                    for c in &wf[a as usize..(a + n) as usize] {
                        force += c.force_i_n;
                        torque += c.torque_i_nm;
                        rolling += c.rolling_i_nm;
                    }
                    if tools {
                        force += tf[k];
                        torque += tt[k];
                        rolling += tr[k];
                    }
                    if *c == NO_CLUMP {
                        torque += contact::rolling::constant_torque_implicit(
                            *w, torque, *ii, rolling, horizon,
                        );
                    }
                    // a clump member hands its rolling moment to its clump
                    *moment = rolling;
                    *f = force;
                    *t = torque;
                    // (checked from registers: reading v back straight after the
                    // store stalled on store forwarding)
                    let new_v = *v + force * (half / *m);
                    let new_w = *w + torque * (half * *ii);
                    let (v_out, w_out) = (v, w);
                    (*v_out, *w_out) = (new_v, new_w);
                    // written so that NaN counts as too fast
                    let ok = new_v.length_squared() <= vmax2 && new_w.is_finite();
                    if !ok {
                        bad.store(true, Ordering::Relaxed);
                    }
                    if drift {
                        // the next step's first half, as `step_fused` does it
                        first_half(x, v_out, w_out, force, torque, *im, *ii, reference[k], dt)
                    } else {
                        0.0
                    }
                },
            )
            .reduce(|| 0.0, f64::max);
        if drift {
            self.drifted = Some(max_disp2);
        }
        if bad.load(Ordering::Relaxed) {
            let k = (0..p.len())
                .find(|&k| {
                    let ok = p.velocity_m_per_s[k].length_squared() <= vmax2;
                    !ok || !p.angular_velocity_rad_per_s[k].is_finite()
                })
                .unwrap_or(0);
            return Err(DemError::Unstable {
                step: self.step,
                particle_id: p.id[k],
                message: format!(
                    "has velocity {} m/s, angular velocity {} rad/s (bound {} m/s)",
                    p.velocity_m_per_s[k],
                    p.angular_velocity_rad_per_s[k],
                    self.config.max_speed_m_per_s
                ),
            });
        }
        Ok(())
    }

    fn wall_reactions(&mut self) {
        for f in &mut self.wall_force_n {
            *f = DVec3::ZERO;
        }
        for (e, c) in self.contacts.walls.iter().zip(&self.wall_forces) {
            self.wall_force_n[e.wall as usize] -= c.force_i_n;
        }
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
    pub fn elastic_energy_j(&self) -> f64 {
        let p = &self.particles;
        let mut e = 0.0;
        for c in &self.contacts.pairs {
            let (i, j) = (c.i as usize, c.j as usize);
            let d = p.radius_m[i] + p.radius_m[j] - (p.position_m[i] - p.position_m[j]).length();
            if d > 0.0 {
                let pp = self
                    .materials
                    .pair(p.material[i] as usize, p.material[j] as usize);
                let r = p.radius_m[i] * p.radius_m[j] / (p.radius_m[i] + p.radius_m[j]);
                e += 8.0 / 15.0 * pp.effective_modulus_pa * r.sqrt() * d.powf(2.5);
            }
        }
        for c in &self.contacts.walls {
            let i = c.i as usize;
            let w = &self.walls[c.wall as usize];
            let d = p.radius_m[i] - w.distance_m(p.position_m[i]);
            if d > 0.0 {
                let pp = self.materials.pair(p.material[i] as usize, w.material);
                e += 8.0 / 15.0 * pp.effective_modulus_pa * p.radius_m[i].sqrt() * d.powf(2.5);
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
            + (0..c.len())
                .map(|k| -c.mass_kg[k] * g.dot(c.position_m[k]))
                .sum::<f64>()
    }

    /// Kinetic energy of all bodies (free spheres and clumps), J.
    pub fn kinetic_energy_j(&self) -> f64 {
        self.particles.kinetic_energy_j() + self.clumps.kinetic_energy_j()
    }

    /// Total linear momentum of all bodies, kg·m/s (fixed summation order).
    pub fn momentum_kg_m_per_s(&self) -> DVec3 {
        let p = &self.particles;
        let mut total = DVec3::ZERO;
        for k in 0..p.len() {
            if p.clump[k] == NO_CLUMP {
                total += p.mass_kg[k] * p.velocity_m_per_s[k];
            }
        }
        for c in 0..self.clumps.len() {
            total += self.clumps.mass_kg[c] * self.clumps.velocity_m_per_s[c];
        }
        total
    }

    /// Total mass of all bodies, kg.
    pub fn total_mass_kg(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .filter(|&k| p.clump[k] == NO_CLUMP)
            .map(|k| p.mass_kg[k])
            .sum::<f64>()
            + self.clumps.mass_kg.iter().sum::<f64>()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Interaction, Material, MaterialTable};
    use glam::DQuat;

    /// One frictional, non-cohesive grain material of shear modulus `g_pa`.
    fn grain_table(g_pa: f64) -> MaterialTable {
        MaterialTable::new(
            vec![Material::new("grain", 2500.0, g_pa, 0.3)],
            Interaction {
                restitution: 0.5,
                friction: 0.5,
                rolling_friction: 0.1,
                surface_energy_j_per_m2: 0.0,
            },
        )
    }

    /// Two pressed spheres sheared against each other, plus a third far away.
    fn sheared_pair() -> Simulation {
        let table = grain_table(1e8);
        let r = 0.01;
        let spheres = [
            SphereSpec {
                // approaching (the contact lasts ~27 steps) and shearing
                velocity_m_per_s: DVec3::new(0.05, 0.01, 0.0),
                ..SphereSpec::at(DVec3::new(0.3, 0.0, 0.0), r, 0)
            },
            SphereSpec::at(DVec3::new(0.3 + 2.0 * r - 1e-6, 0.0, 0.0), r, 0),
            SphereSpec::at(DVec3::new(0.0, 0.0, 0.0), r, 0),
        ];
        let cfg = SimConfig {
            gravity_m_per_s2: DVec3::ZERO,
            ..SimConfig::default()
        };
        Simulation::new(cfg, table, &spheres, vec![]).unwrap()
    }

    fn history_of(sim: &Simulation, a: u32, b: u32) -> DVec3 {
        let ids = &sim.particles.id;
        for (k, e) in sim.contacts.pairs.iter().enumerate() {
            let (x, y) = (ids[e.i as usize], ids[e.j as usize]);
            if (x, y) == (a, b) {
                return sim.contacts.pair_history[k].tangential_m;
            }
            if (x, y) == (b, a) {
                return -sim.contacts.pair_history[k].tangential_m;
            }
        }
        panic!("pair {a}-{b} not in the contact list");
    }

    #[test]
    fn tangential_history_survives_rebuild_and_resort() {
        let mut sim = sheared_pair();
        sim.run(8).unwrap();
        let before = history_of(&sim, 0, 1);
        assert!(
            before.length() > 0.0,
            "the shear must have loaded the spring"
        );
        // a rebuild with a re-sort changes the index order of the store here
        sim.rebuild_neighbors(true);
        assert_eq!(history_of(&sim, 0, 1), before);
        // and the contact continues exactly as without the rebuild
        let mut reference = sheared_pair();
        reference.run(8).unwrap();
        sim.run(5).unwrap();
        reference.run(5).unwrap();
        for id in 0..3 {
            let (a, b) = (sim.index_of(id), reference.index_of(id));
            assert_eq!(
                sim.particles.position_m[a],
                reference.particles.position_m[b]
            );
            assert_eq!(
                sim.particles.angular_velocity_rad_per_s[a],
                reference.particles.angular_velocity_rad_per_s[b]
            );
        }
        assert_eq!(history_of(&sim, 0, 1), history_of(&reference, 0, 1));
    }

    /// A jittered column of spheres dropping into a box: contacts, walls and
    /// several neighbour rebuilds within a few hundred steps.
    fn falling_column() -> Simulation {
        falling_column_of(grain_table(1e6), |_| 0)
    }

    /// [`falling_column`] with its materials: sphere k is of `material(k)`.
    fn falling_column_of(table: MaterialTable, material: impl Fn(u32) -> usize) -> Simulation {
        let mut spheres = Vec::new();
        for k in 0..160u32 {
            let (a, b, c) = (k % 4, (k / 4) % 4, k / 16);
            // a fixed, irregular jitter and size spread (no RNG needed)
            let jitter = 1e-3 * ((k * 7919 % 13) as f64 / 13.0 - 0.5);
            let r = 0.009 + 0.0004 * (k % 5) as f64;
            spheres.push(SphereSpec::at(
                DVec3::new(
                    0.015 + 0.0235 * a as f64 + jitter,
                    0.015 + 0.0235 * b as f64 - jitter,
                    0.012 + 0.0235 * c as f64,
                ),
                r,
                material(k),
            ));
        }
        let walls = crate::wall::box_walls(DVec3::ZERO, DVec3::new(0.105, 0.105, 0.5), 0, true);
        Simulation::new(SimConfig::default(), table, &spheres, walls).unwrap()
    }

    /// With one particle material the batch takes the pair parameters once per
    /// batch; with two (here identical) materials it takes them per contact.
    /// Both must give the same bits.
    #[test]
    fn one_material_shortcut_gives_the_bits_of_per_contact_parameters() {
        let one = grain_table(1e6);
        let grain = one.materials[0].clone();
        let mut twin = grain.clone();
        twin.name = "grain twin".into();
        let two = MaterialTable::new(vec![grain, twin], one.interactions[0]);
        let mut a = falling_column();
        let mut b = falling_column_of(two, |k| (k % 3 == 0) as usize);
        a.run(600).unwrap();
        b.run(600).unwrap();
        assert!(a.pair_contacts_touching() > 100);
        let bits = |s: &Simulation| {
            let p = &s.particles;
            let v: Vec<[u64; 3]> = p
                .position_m
                .iter()
                .chain(&p.velocity_m_per_s)
                .chain(&p.angular_velocity_rad_per_s)
                .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
                .collect();
            v
        };
        assert_eq!(bits(&a), bits(&b));
    }

    /// `make()` run for `steps` by `run` and by single steps; both must have
    /// rebuilt and touched (at least `touching` pairs at the end).
    fn run_and_single_steps(
        make: impl Fn() -> Simulation,
        steps: u64,
        touching: usize,
    ) -> (Simulation, Simulation) {
        let (mut fused, mut single) = (make(), make());
        fused.run(steps).unwrap();
        for _ in 0..steps {
            single.step_once().unwrap();
        }
        assert!(
            fused.rebuilds > 3,
            "the case must rebuild ({} rebuilds)",
            fused.rebuilds
        );
        let n = fused.pair_contacts_touching();
        assert!(n > touching, "{n} pair contacts");
        (fused, single)
    }

    #[test]
    fn fused_run_gives_the_bits_of_single_steps() {
        let (fused, single) = run_and_single_steps(falling_column, 1000, 100);
        assert!(fused.drifted.is_none());
        assert_eq!(fused.state_bytes(), single.state_bytes());
        assert_eq!(fused.kinetic_energy_j(), single.kinetic_energy_j());
    }

    /// Spheres in a scattered store order that is never re-sorted, so many
    /// pairs cross contact blocks by every route (`neighbor::j_share_route`):
    /// one, two and three threads must give the same bits. The order is a
    /// hashed shuffle, so a particle's neighbours lie in any blocks and many
    /// particles get three or more shares by one route (with two, the order of
    /// the additions could not show). Blocks of 256 particles are done so fast
    /// that a second thread seldom takes one before the first thread has done
    /// the blocks before it, so the test also runs the blocks last to first.
    #[test]
    fn unsorted_store_gives_the_same_bits_on_any_thread_count() {
        let make = || {
            let mut spheres = Vec::new();
            let n = 12 * 12 * 14;
            for m in 0..n {
                let (a, b, c) = (m % 12, (m / 12) % 12, m / 144);
                let jitter = 1e-3 * ((m * 7919 % 13) as f64 / 13.0 - 0.5);
                spheres.push(SphereSpec::at(
                    DVec3::new(
                        0.012 + 0.0205 * a as f64 + jitter,
                        0.012 + 0.0205 * b as f64 - jitter,
                        0.012 + 0.0205 * c as f64,
                    ),
                    0.009 + 0.0003 * (m % 5) as f64,
                    0,
                ));
            }
            let walls = crate::wall::box_walls(DVec3::ZERO, DVec3::new(0.25, 0.25, 0.5), 0, true);
            let config = SimConfig {
                sort_every_rebuilds: 0,
                ..SimConfig::default()
            };
            let mut sim = Simulation::new(config, grain_table(1e6), &spheres, walls).unwrap();
            // scramble the store (set-up sorts it by cell): sorted by a hash of k
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.sort_by_key(|&k| {
                (k as u64 + 1)
                    .wrapping_mul(0x9e37_79b9_7f4a_7c15)
                    .rotate_left(29)
            });
            sim.particles
                .permute(&order, &mut crate::particles::PermuteScratch::default());
            sim.rebuild_neighbors(false);
            sim
        };
        let run = |threads: usize, reverse_blocks: bool| {
            crate::with_threads(Some(threads), || {
                let mut sim = make();
                sim.reverse_blocks = reverse_blocks;
                sim.run(600).unwrap();
                // the j side as the last contact stage used it
                let slotted = sim.adjacency.j_live.len();
                (sim.state_bytes(), sim.pair_contacts_touching(), slotted)
            })
            .unwrap()
        };
        let (one, touching, _) = run(1, false);
        let (two, _, slotted) = run(2, false);
        let (three, _, _) = run(3, false);
        // a schedule that threads rarely take on so small a system
        let (backwards, _, _) = run(1, true);
        assert!(touching > 1000, "{touching} touching pairs");
        assert!(slotted > 50, "{slotted} buffered pairs with j-side slots");
        assert!(
            one == two && one == three,
            "the bits depend on the thread count"
        );
        assert!(
            one == backwards,
            "the bits depend on the order of the blocks"
        );
    }

    /// Two- and three-sphere clumps and free spheres falling into a box, spun
    /// at the start (rotation, contacts between clumps, rebuilds with re-sorts).
    fn falling_clumps() -> Simulation {
        let pair = ClumpTemplate::new(&[
            (DVec3::new(-0.004, 0.0, 0.0), 0.006),
            (DVec3::new(0.004, 0.0, 0.0), 0.005),
        ])
        .unwrap();
        let triple = ClumpTemplate::new(&[
            (DVec3::new(-0.005, 0.0, 0.0), 0.005),
            (DVec3::new(0.0, 0.004, 0.0), 0.005),
            (DVec3::new(0.005, 0.0, 0.001), 0.004),
        ])
        .unwrap();
        let mut clumps = Vec::new();
        let mut spheres = Vec::new();
        for k in 0..72u32 {
            let (a, b, c) = (k % 3, (k / 3) % 3, k / 9);
            let x = DVec3::new(
                0.02 + 0.026 * a as f64 + 1e-3 * (k % 5) as f64,
                0.02 + 0.026 * b as f64,
                0.02 + 0.026 * c as f64,
            );
            if k % 6 == 5 {
                spheres.push(SphereSpec::at(x, 0.007, 0));
                continue;
            }
            let q = DQuat::from_euler(glam::EulerRot::XYZ, 0.3 * k as f64, 0.7, -0.2 * k as f64);
            clumps.push(ClumpSpec {
                angular_velocity_rad_per_s: DVec3::new(3.0, -2.0, 1.0 + (k % 4) as f64),
                ..ClumpSpec::at((k % 2) as usize, x, q, 0)
            });
        }
        let walls = crate::wall::box_walls(DVec3::ZERO, DVec3::new(0.1, 0.1, 0.5), 0, true);
        let config = SimConfig {
            sort_every_rebuilds: 2,
            ..SimConfig::default()
        };
        Simulation::from_scene(
            config,
            grain_table(1e6),
            Scene {
                spheres,
                clump_templates: vec![pair, triple],
                clumps,
                walls,
                ..Scene::default()
            },
        )
        .unwrap()
    }

    /// `run` leaves the members' velocities to the next step's first half
    /// (and the spheres' first half leaves members alone): the same bits as
    /// single steps, members included.
    #[test]
    fn fused_run_gives_the_bits_of_single_steps_with_clumps() {
        let (fused, single) = run_and_single_steps(falling_clumps, 1500, 50);
        assert_eq!(fused.state_bytes(), single.state_bytes());
        assert_eq!(
            fused.particles.velocity_m_per_s,
            single.particles.velocity_m_per_s
        );
        assert_eq!(
            fused.particles.angular_velocity_rad_per_s,
            single.particles.angular_velocity_rad_per_s
        );
        // after a run, every member moves with its body: v = v_c + ω × r
        let (p, c) = (&fused.particles, &fused.clumps);
        let mut members = 0;
        for k in 0..p.len() {
            let b = p.clump[k];
            if b == NO_CLUMP {
                continue;
            }
            let b = b as usize;
            let omega = c.angular_velocity_rad_per_s[b];
            let rigid = c.velocity_m_per_s[b] + omega.cross(p.position_m[k] - c.position_m[b]);
            let v = p.velocity_m_per_s[k];
            assert!(
                (v - rigid).length() <= 1e-9 * (1e-3 + rigid.length()),
                "member {k}: v {v}, body {rigid}"
            );
            assert_eq!(p.angular_velocity_rad_per_s[k], omega, "member {k}");
            members += 1;
        }
        assert!(members > 100, "{members} members");
    }
}
