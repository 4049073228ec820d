//! Set-up of a simulation: the checks of the input and the buffers every
//! constructor needs, shared by a new scene and a checkpoint restore.

use glam::DVec3;

use crate::clump::{clump_members, ClumpBodies};
use crate::contact::geometry::{cohesive_gap_bound_m, widest_cohesive_reach_m};
use crate::error::{DemError, Result};
use crate::material::MaterialTable;
use crate::neighbor::{self, Adjacency, ContactList, NeighborScratch};
use crate::particles::ParticleStore;
use crate::timestep;
use crate::timing::StageTimers;
use crate::tool::{check_tool_in_domain, Tool, ToolBuffers};
use crate::wall::Wall;

use super::contact_stage::ContactBuffers;
use super::{Scene, SimConfig, Simulation};

/// A checkpointed state: what [`Simulation::restore`] continues from
/// (the particles carry their last forces).
#[derive(Debug)]
pub(crate) struct Restored {
    pub config: SimConfig,
    pub materials: MaterialTable,
    pub particles: ParticleStore,
    pub walls: Vec<Wall>,
    pub clumps: ClumpBodies,
    pub tools: Vec<Tool>,
    pub contacts: ContactList,
    pub reference_position_m: Vec<DVec3>,
    pub dt_s: f64,
    pub rayleigh_time_s: f64,
    pub step: u64,
    pub time_s: f64,
    pub rebuilds: u64,
    pub wall_force_n: Vec<DVec3>,
    pub overlap_warned: bool,
}

/// Check the run settings.
fn check_config(config: &SimConfig) -> Result<()> {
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
    Ok(())
}

/// Check the walls' materials and geometry.
fn check_walls(walls: &[Wall], materials: &MaterialTable) -> Result<()> {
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
    Ok(())
}

/// Refuse a sphere that starts outside a wall or overlaps one by more than
/// `start_limit` of its radius.
fn check_spheres_in_walls(
    particles: &ParticleStore,
    walls: &[Wall],
    start_limit: f64,
) -> Result<()> {
    for k in 0..particles.len() {
        let (x, r) = (particles.position_m[k], particles.radius_m[k]);
        for w in walls {
            let d = w.distance_m(x);
            if d < 0.0 {
                return Err(DemError::invalid(
                    format!("particle {k} position_m"),
                    format!("{x} starts outside wall '{}'", w.name),
                ));
            }
            if r - d > start_limit * r {
                return Err(DemError::invalid(
                    format!("particle {k} position_m"),
                    format!(
                        "overlaps wall '{}' by {:.3} % of its radius (limit {} %, start_overlap_limit_fraction)",
                        w.name,
                        100.0 * (r - d) / r,
                        100.0 * start_limit
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Neighbour reach beyond touching: the skin plus the widest cohesive reach.
fn extra_reach_m(config: &SimConfig, particles: &ParticleStore, materials: &MaterialTable) -> f64 {
    let r_max = particles.radius_m.iter().cloned().fold(0.0, f64::max);
    config.skin_m + widest_cohesive_reach_m(materials, r_max)
}

/// A simulation of `parts` with empty stage buffers (each stage sizes its own).
fn assemble(saved: Restored, warnings: Vec<String>) -> Simulation {
    let extra_m = extra_reach_m(&saved.config, &saved.particles, &saved.materials);
    let tool_buffers = ToolBuffers::for_particles(if saved.tools.is_empty() {
        0
    } else {
        saved.particles.len()
    });
    Simulation {
        extra_m,
        cohesive_gap_bound_m: cohesive_gap_bound_m(&saved.materials),
        config: saved.config,
        materials: saved.materials,
        particles: saved.particles,
        walls: saved.walls,
        clumps: saved.clumps,
        tools: saved.tools,
        contacts: saved.contacts,
        dt_s: saved.dt_s,
        rayleigh_time_s: saved.rayleigh_time_s,
        step: saved.step,
        time_s: saved.time_s,
        rebuilds: saved.rebuilds,
        wall_force_n: saved.wall_force_n,
        warnings,
        timers: StageTimers::default(),
        reference_position_m: saved.reference_position_m,
        overlap_warned: saved.overlap_warned,
        adjacency: Adjacency::default(),
        scratch: NeighborScratch::default(),
        contact_buffers: ContactBuffers::default(),
        tool_buffers,
        reverse_blocks: false,
    }
}

/// Validate a scene, choose and check the time step and build the contact
/// list (the forces are still to be computed).
pub(super) fn build(
    config: SimConfig,
    materials: MaterialTable,
    scene: Scene,
) -> Result<Simulation> {
    let Scene {
        spheres: free_spheres,
        clump_templates,
        clumps: clump_specs,
        walls,
        tools: tool_specs,
    } = scene;
    check_config(&config)?;
    check_walls(&walls, &materials)?;
    let start_limit = config.start_overlap_limit_fraction;
    let (spheres, clumps, members) =
        clump_members(&free_spheres, &clump_templates, &clump_specs, &materials)?;
    let particle_materials: Vec<usize> = spheres.iter().map(|s| s.material).collect();
    // walls and tools may be rigid (E = ∞); particles may not
    let rigid_ok: Vec<usize> = walls
        .iter()
        .map(|w| w.material)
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
    let mut warnings = Vec::new();
    for spec in tool_specs {
        let t = Tool::new(spec, &materials)?;
        check_tool_in_domain(&t, &walls)?;
        for w in t.mesh().warnings() {
            warnings.push(format!("tool '{}': {w}", t.name));
        }
        tools.push(t);
    }
    check_spheres_in_walls(&particles, &walls, start_limit)?;
    let rayleigh = timestep::rayleigh_time_s(&particles, &materials);
    let dt = config.dt_s.unwrap_or(config.rayleigh_fraction * rayleigh);
    timestep::check(dt, rayleigh, &mut warnings)?;
    let n = particles.len();
    let mut sim = assemble(
        Restored {
            config,
            materials,
            particles,
            wall_force_n: vec![DVec3::ZERO; walls.len()],
            walls,
            clumps,
            tools,
            contacts: ContactList::default(),
            reference_position_m: Vec::with_capacity(n),
            dt_s: dt,
            rayleigh_time_s: rayleigh,
            step: 0,
            time_s: 0.0,
            rebuilds: 0,
            overlap_warned: false,
        },
        warnings,
    );
    // room for a dense packing (about 3.5 candidates per sphere in a half list)
    neighbor::reserve(&mut sim.contacts, &mut sim.scratch, 5 * n + 1024, n + 64);
    sim.adjacency.reserve(n, 5 * n + 1024);
    sim.rebuild_neighbors_and_sort();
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
    Ok(sim)
}

/// Continue from a checkpointed state: its contact list as saved, the
/// adjacency and the stage buffers rebuilt for it.
pub(super) fn restore(saved: Restored) -> Simulation {
    let mut sim = assemble(saved, Vec::new());
    sim.clumps
        .refresh_members(&sim.particles.clump, &sim.particles.id);
    sim.adjacency.build(sim.particles.len(), &sim.contacts);
    sim.contact_buffers.fit_walls(sim.contacts.walls.len());
    sim
}
