//! Running an inserted bed to rest under a kinetic-energy criterion.

use serde::{Deserialize, Serialize};

use crate::error::{DemError, Result};
use crate::sim::Simulation;

/// When [`settle_to_rest`] stops.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettleCriterion {
    /// Done when the kinetic energy per body (free sphere or clump) is below this, J.
    pub kinetic_energy_per_particle_j: f64,
    /// Check every this many steps.
    pub check_every_steps: u64,
    /// Do not check before this many steps: a bed inserted at rest has zero
    /// kinetic energy at step 0. Cover at least the free-fall time of the
    /// region, sqrt(2 h / g) / dt.
    pub min_steps: u64,
    /// Give up (error) after this many steps.
    pub max_steps: u64,
}

/// What [`settle_to_rest`] did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettleReport {
    /// Steps run by this call.
    pub steps: u64,
    /// Kinetic energy at the end, J.
    pub kinetic_energy_j: f64,
    pub kinetic_energy_per_particle_j: f64,
    /// Free spheres + clumps.
    pub bodies: usize,
    /// Simulated time of this call, s.
    pub settle_time_s: f64,
    /// Simulation time at the end, s.
    pub time_s: f64,
}

/// Free spheres + clumps of a simulation.
pub fn body_count(sim: &Simulation) -> usize {
    let free = sim
        .particles
        .clump
        .iter()
        .filter(|&&c| c == crate::clump::NO_CLUMP)
        .count();
    free + sim.clumps.len()
}

/// Run `sim` until its kinetic energy per body falls below the criterion
/// (checked every `check_every_steps` once `min_steps` have run). Errors
/// (naming `max_steps`, with the energy reached) when the step limit comes first;
/// the simulation is left in its last state either way.
pub fn settle_to_rest(sim: &mut Simulation, criterion: &SettleCriterion) -> Result<SettleReport> {
    let c = criterion;
    if !(c.kinetic_energy_per_particle_j > 0.0 && c.kinetic_energy_per_particle_j.is_finite()) {
        return Err(DemError::invalid(
            "kinetic_energy_per_particle_j",
            format!("{} (must be positive)", c.kinetic_energy_per_particle_j),
        ));
    }
    if c.check_every_steps == 0 {
        return Err(DemError::invalid(
            "check_every_steps",
            "0 (must be at least 1)",
        ));
    }
    if c.max_steps < c.min_steps {
        return Err(DemError::invalid(
            "max_steps",
            format!("{} is below min_steps {}", c.max_steps, c.min_steps),
        ));
    }
    let bodies = body_count(sim).max(1);
    let start_time_s = sim.time_s;
    let mut steps = 0u64;
    let report = |sim: &Simulation, steps: u64| {
        let ke = sim.kinetic_energy_j();
        SettleReport {
            steps,
            kinetic_energy_j: ke,
            kinetic_energy_per_particle_j: ke / bodies as f64,
            bodies,
            settle_time_s: sim.time_s - start_time_s,
            time_s: sim.time_s,
        }
    };
    if c.min_steps > 0 {
        sim.run(c.min_steps)?;
        steps = c.min_steps;
    }
    loop {
        let r = report(sim, steps);
        if r.kinetic_energy_per_particle_j < c.kinetic_energy_per_particle_j {
            return Ok(r);
        }
        if steps >= c.max_steps {
            return Err(DemError::invalid(
                "max_steps",
                format!(
                    "{} steps ({:.4} s) did not settle the bed: kinetic energy per particle {:.3e} J is above the criterion {:.3e} J ({} bodies)",
                    steps, r.settle_time_s, r.kinetic_energy_per_particle_j,
                    c.kinetic_energy_per_particle_j, bodies
                ),
            ));
        }
        let chunk = c.check_every_steps.min(c.max_steps - steps);
        sim.run(chunk)?;
        steps += chunk;
    }
}
