//! Stage timers of the step pipeline (`--timings` prints them, as LAMMPS does
//! at the end of a run).

use std::time::{Duration, Instant};

/// The stages of one step, in pipeline order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// First half kick + drift (+ skin check).
    FirstHalf,
    /// Grid rebuild, cell sort, candidate list, history carry-over, adjacency.
    Neighbor,
    /// Per-contact forces into the contact-indexed buffer.
    ContactForce,
    /// Sphere–triangle contacts of the mesh tools.
    Tools,
    /// Fixed-order gather per particle + body forces + second half kick.
    GatherIntegrate,
    /// Clump bodies: kicks, free-rotation drift, member placement, force sums.
    Clumps,
    /// Wall reactions and diagnostics.
    Walls,
    /// Output and checkpoints (timed by the caller).
    Output,
}

pub const STAGES: [Stage; 8] = [
    Stage::FirstHalf,
    Stage::Neighbor,
    Stage::ContactForce,
    Stage::Tools,
    Stage::GatherIntegrate,
    Stage::Clumps,
    Stage::Walls,
    Stage::Output,
];

impl Stage {
    pub fn name(self) -> &'static str {
        match self {
            Stage::FirstHalf => "first_half_step",
            Stage::Neighbor => "neighbor_rebuild",
            Stage::ContactForce => "contact_forces",
            Stage::Tools => "tool_contacts",
            Stage::GatherIntegrate => "gather_second_half",
            Stage::Clumps => "clump_bodies",
            Stage::Walls => "wall_reactions",
            Stage::Output => "output",
        }
    }
}

/// Accumulated wall time per stage.
#[derive(Clone, Debug, Default)]
pub struct StageTimers {
    pub totals: [Duration; 8],
}

impl StageTimers {
    #[inline]
    pub fn add(&mut self, stage: Stage, since: Instant) {
        self.totals[stage as usize] += since.elapsed();
    }

    pub fn seconds(&self, stage: Stage) -> f64 {
        self.totals[stage as usize].as_secs_f64()
    }

    pub fn total_s(&self) -> f64 {
        self.totals.iter().map(|d| d.as_secs_f64()).sum()
    }

    /// A LAMMPS-like table: stage, seconds, percent.
    pub fn table(&self) -> String {
        let total = self.total_s().max(1e-300);
        let mut s = String::from("stage                 time_s     %\n");
        for st in STAGES {
            let t = self.seconds(st);
            s.push_str(&format!(
                "{:<20} {:>8.3} {:>6.1}\n",
                st.name(),
                t,
                100.0 * t / total
            ));
        }
        s.push_str(&format!("{:<20} {:>8.3}\n", "total", total));
        s
    }
}
