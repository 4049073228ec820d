//! The simulation and its step pipeline, one module per stage:
//!
//! 1. first half-step of velocity Verlet ([`integrate`], clumps in
//!    [`crate::clump`]), tools advanced along their schedules;
//! 2. neighbour rebuild on the skin criterion ([`neighbor_stage`]);
//! 3. contact forces ([`contact_stage`]: sphere pairs, batched or scalar, in
//!    parallel per contact block; then the walls), the mesh tools' contacts
//!    ([`crate::tool::tool_contacts`]);
//! 4. the fixed-order gather per particle + body forces + second half-step
//!    ([`integrate`]), the clumps' force sums and kicks;
//! 5. wall reactions.
//!
//! Each stage is timed. Set-up and checkpoint restore share [`setup`]; the
//! energies, momentum and contact counts are in [`diagnostics`].
//!
//! Determinism: every contact is evaluated independently and every particle
//! sums its contacts in the order of the adjacency lists, which depend only on
//! the contact list; reductions are order-independent (max) or sequential. So
//! the bytes of the state do not depend on the number of threads.

mod contact_stage;
mod diagnostics;
mod integrate;
mod neighbor_stage;
mod setup;
#[cfg(test)]
mod tests;

use std::time::Instant;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use geometry::ClumpTemplate;

use crate::clump::{self, ClumpBodies, ClumpSpec};
use crate::contact::ContactModels;
use crate::error::Result;
use crate::material::{MaterialTable, RollingModel};
use crate::neighbor::{Adjacency, ContactList, NeighborScratch};
use crate::particles::{ParticleStore, SphereSpec};
use crate::timing::{Stage, StageTimers};
use crate::tool::{self, Tool, ToolBuffers, ToolSpec};
use crate::wall::Wall;

use contact_stage::ContactBuffers;
pub(crate) use setup::Restored;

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

impl SimConfig {
    /// Whether the contacts carry elastic–plastic rolling springs.
    fn uses_rolling_springs(&self) -> bool {
        matches!(self.models.rolling, RollingModel::ElasticPlastic { .. })
    }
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
    pub(crate) materials: MaterialTable,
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
    /// Neighbour reach beyond touching: skin + widest cohesive reach, m.
    pub(crate) extra_m: f64,
    /// [`crate::contact::geometry::cohesive_gap_bound_m`] of the material table, m.
    cohesive_gap_bound_m: f64,
    adjacency: Adjacency,
    scratch: NeighborScratch,
    contact_buffers: ContactBuffers,
    tool_buffers: ToolBuffers,
    /// A test hook: the contact stage visits its blocks last to first, which
    /// any schedule of the blocks on threads must be free to do without
    /// changing a bit (each of body j's sums has one writer block).
    pub(crate) reverse_blocks: bool,
}

/// Largest overlap allowed at set-up and before a run warns, as a fraction of the radius.
pub(crate) const OVERLAP_LIMIT_FRACTION: f64 = 0.05;

impl Simulation {
    /// The material table in force (particles, walls and tools index into it).
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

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
        let mut sim = setup::build(config, materials, scene)?;
        sim.initial_forces()?;
        Ok(sim)
    }

    /// Rebuild from a checkpointed state (no new contacts are searched, so the
    /// contact order — and every later force sum — is exactly the saved one).
    pub(crate) fn restore(saved: Restored) -> Self {
        setup::restore(saved)
    }

    pub(crate) fn reference_positions(&self) -> &[DVec3] {
        &self.reference_position_m
    }

    /// The step-0 forces, without kicks: a run's first half-step needs them.
    fn initial_forces(&mut self) -> Result<()> {
        self.contact_forces();
        self.tool_contacts();
        integrate::gather_without_kick(&mut self.gather_parts())?;
        tool::clear_tool_buffers(&self.tools, &mut self.tool_buffers);
        let c = self.clump_step();
        clump::sum_clump_forces(&mut self.clumps, &self.particles, &c)?;
        self.wall_reactions();
        Ok(())
    }

    /// Advance one step.
    pub fn step_once(&mut self) -> Result<()> {
        self.step_fused(None, false, false).map(|_| ())
    }

    /// Run `steps` steps: the same bits as `steps` calls of `step_once`, with
    /// each step's first half fused into the previous step's gather (one pass
    /// over the particle arrays fewer per step). The state afterwards is a
    /// whole step's, as after `step_once`.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        let mut drifted = None;
        for k in 0..steps {
            let more = k + 1 < steps;
            drifted = self.step_fused(drifted, more, more)?;
        }
        Ok(())
    }

    /// Run up to `steps` steps, stopping after the first step at whose end
    /// `stop` holds; returns the steps run. The same bits as `step_once` in
    /// a loop that checks `stop`, and the state afterwards is a whole step's.
    /// The clump members' velocities are placed only at the end (as in
    /// [`Simulation::run`]); the spheres' first half is not fused into the
    /// gather, since a stop would have to undo it.
    pub fn run_until(&mut self, steps: u64, mut stop: impl FnMut(&Self) -> bool) -> Result<u64> {
        for k in 0..steps {
            let more = k + 1 < steps;
            self.step_fused(None, false, more)?;
            if stop(self) {
                if more {
                    clump::place_member_velocities(
                        &self.clumps,
                        &mut self.particles,
                        &self.reference_position_m,
                    );
                }
                return Ok(k + 1);
            }
        }
        Ok(steps)
    }

    /// One step. `drifted` is `Some(largest squared displacement)` when the
    /// previous step's gather already did this step's first half for the
    /// spheres. With `drift_next` (and no clumps, whose members the clump
    /// stage moves after the gather) the gather does the next step's first
    /// half too and this returns its largest squared displacement. With
    /// `next_places_members` the clump members' velocities are left for the
    /// next step's first half to place. The arithmetic is the same either
    /// way, so are the bits.
    fn step_fused(
        &mut self,
        drifted: Option<f64>,
        drift_next: bool,
        next_places_members: bool,
    ) -> Result<Option<f64>> {
        let t0 = Instant::now();
        let max_disp2 = match drifted {
            Some(d) => d,
            None => integrate::sphere_first_half(
                &mut self.particles,
                &self.reference_position_m,
                self.dt_s,
            ),
        };
        for t in &mut self.tools {
            t.advance(self.dt_s);
        }
        self.timers.add(Stage::FirstHalf, t0);

        let t0 = Instant::now();
        let max_disp2 = max_disp2.max(clump::clump_first_half(
            &mut self.clumps,
            &mut self.particles,
            &self.reference_position_m,
            self.dt_s,
        ));
        self.timers.add(Stage::Clumps, t0);

        let t0 = Instant::now();
        self.neighbor_stage(max_disp2);
        self.timers.add(Stage::Neighbor, t0);

        let t0 = Instant::now();
        self.contact_forces();
        self.timers.add(Stage::ContactForce, t0);
        let w = &mut self.timers.work;
        w.steps += 1;
        w.sphere_steps += self.particles.len() as u64;
        w.pair_candidate_steps += self.contacts.pairs.len() as u64;
        w.wall_candidate_steps += self.contacts.walls.len() as u64;
        w.clump_steps += self.clumps.len() as u64;

        let t0 = Instant::now();
        self.tool_contacts();
        self.timers.add(Stage::Tools, t0);

        let t0 = Instant::now();
        self.step += 1;
        self.time_s += self.dt_s;
        let fuse = drift_next && self.clumps.is_empty();
        let next = if fuse {
            Some(integrate::gather_kick_and_drift(&mut self.gather_parts())?)
        } else {
            integrate::gather_and_kick(&mut self.gather_parts())?;
            None
        };
        tool::clear_tool_buffers(&self.tools, &mut self.tool_buffers);
        self.timers.add(Stage::GatherIntegrate, t0);

        let t0 = Instant::now();
        let c = self.clump_step();
        if next_places_members {
            // the next step's first half places the members anyway
            clump::clump_forces_and_kick(&mut self.clumps, &self.particles, &c)?;
        } else {
            // the members' velocities for a caller that looks at them
            clump::clump_forces_kick_and_place(
                &mut self.clumps,
                &mut self.particles,
                &self.reference_position_m,
                &c,
            )?;
        }
        self.timers.add(Stage::Clumps, t0);

        let t0 = Instant::now();
        self.wall_reactions();
        self.timers.add(Stage::Walls, t0);
        Ok(next)
    }

    /// What the clump stage needs to know of the step.
    fn clump_step(&self) -> clump::ClumpStep {
        clump::ClumpStep {
            dt_s: self.dt_s,
            gravity_m_per_s2: self.config.gravity_m_per_s2,
            max_speed_m_per_s: self.config.max_speed_m_per_s,
            step: self.step,
        }
    }

    /// The contact stage on this simulation's state.
    fn contact_forces(&mut self) {
        contact_stage::contact_forces(contact_stage::ContactStage {
            particles: &mut self.particles,
            materials: &self.materials,
            walls: &self.walls,
            contacts: &mut self.contacts,
            adjacency: &mut self.adjacency,
            buffers: &mut self.contact_buffers,
            models: self.config.models,
            dt_s: self.dt_s,
            gravity_m_per_s2: self.config.gravity_m_per_s2,
            rolling_springs: self.config.uses_rolling_springs(),
            cohesive_gap_bound_m: self.cohesive_gap_bound_m,
            reverse_blocks: self.reverse_blocks,
        });
    }

    /// What the gather reads and writes, of this simulation.
    fn gather_parts(&mut self) -> integrate::GatherParts<'_> {
        integrate::GatherParts {
            particles: &mut self.particles,
            reference_position_m: &self.reference_position_m,
            adjacency: &self.adjacency,
            contact: &mut self.contact_buffers,
            tools: (!self.tools.is_empty()).then_some(&self.tool_buffers),
            dt_s: self.dt_s,
            max_speed_m_per_s: self.config.max_speed_m_per_s,
            step: self.step,
        }
    }

    /// Force of the particles on each wall this step.
    fn wall_reactions(&mut self) {
        contact_stage::wall_reactions(
            &self.contacts.walls,
            &self.contact_buffers.wall_forces,
            &mut self.wall_force_n,
        );
    }

    /// Contacts of all tools into the per-particle tool buffers.
    fn tool_contacts(&mut self) {
        tool::tool_contacts(
            &mut self.tools,
            &self.particles,
            &self.materials,
            &self.config.models,
            self.dt_s,
            &mut self.tool_buffers,
        );
    }
}
