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

/// Accumulated wall time per stage, and the work each stage did (summed over
/// steps), so that a stage's time reads as nanoseconds per unit of its work.
#[derive(Clone, Debug, Default)]
pub struct StageTimers {
    pub totals: [Duration; 8],
    pub work: StageWork,
}

/// Work summed over the timed steps: each count is added once per step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StageWork {
    pub steps: u64,
    /// Spheres (free and clump members) × steps.
    pub sphere_steps: u64,
    /// Candidate sphere pairs of the contact list × steps: what the contact
    /// stage loops over (touching or not).
    pub pair_candidate_steps: u64,
    /// Candidate sphere–wall contacts × steps.
    pub wall_candidate_steps: u64,
    /// Clump bodies × steps.
    pub clump_steps: u64,
}

impl Stage {
    /// The unit a stage's time is divided by in [`StageTimers::table`], and
    /// its name: a per-contact stage by candidate pairs, the others by bodies.
    pub fn work_unit(self, w: &StageWork) -> (u64, &'static str) {
        match self {
            Stage::ContactForce => (w.pair_candidate_steps, "pair"),
            Stage::Clumps => (w.clump_steps, "clump"),
            Stage::Output => (w.steps, "step"),
            _ => (w.sphere_steps, "sphere"),
        }
    }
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

    /// Nanoseconds of `stage` per unit of its work ([`Stage::work_unit`]),
    /// `None` before any work.
    pub fn ns_per_unit(&self, stage: Stage) -> Option<f64> {
        let (n, _) = stage.work_unit(&self.work);
        (n > 0).then(|| 1e9 * self.seconds(stage) / n as f64)
    }

    /// A LAMMPS-like table: stage, seconds, percent, and nanoseconds per unit
    /// of the stage's work (per candidate pair, per sphere, per clump).
    pub fn table(&self) -> String {
        let total = self.total_s().max(1e-300);
        let mut s = String::from("stage                 time_s     %    ns/unit\n");
        for st in STAGES {
            let t = self.seconds(st);
            let (_, unit) = st.work_unit(&self.work);
            let per = self
                .ns_per_unit(st)
                .map_or("-".to_string(), |v| format!("{v:.1}/{unit}"));
            s.push_str(&format!(
                "{:<20} {:>8.3} {:>6.1} {:>12}\n",
                st.name(),
                t,
                100.0 * t / total,
                per
            ));
        }
        let w = &self.work;
        s.push_str(&format!(
            "{:<20} {:>8.3}   ({} steps; per step {:.0} spheres, {:.0} candidate pairs, {:.0} clumps)\n",
            "total",
            total,
            w.steps,
            w.sphere_steps as f64 / w.steps.max(1) as f64,
            w.pair_candidate_steps as f64 / w.steps.max(1) as f64,
            w.clump_steps as f64 / w.steps.max(1) as f64,
        ));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_stage_is_divided_by_its_own_work() {
        let mut t = StageTimers::default();
        assert_eq!(t.ns_per_unit(Stage::ContactForce), None);
        t.totals[Stage::ContactForce as usize] = Duration::from_millis(3);
        t.totals[Stage::Clumps as usize] = Duration::from_millis(2);
        t.totals[Stage::GatherIntegrate as usize] = Duration::from_millis(1);
        t.work = StageWork {
            steps: 10,
            sphere_steps: 1000,
            pair_candidate_steps: 3000,
            wall_candidate_steps: 50,
            clump_steps: 400,
        };
        assert_eq!(t.ns_per_unit(Stage::ContactForce), Some(1000.0));
        assert_eq!(t.ns_per_unit(Stage::Clumps), Some(5000.0));
        assert_eq!(t.ns_per_unit(Stage::GatherIntegrate), Some(1000.0));
        let table = t.table();
        assert!(table.contains("1000.0/pair") && table.contains("5000.0/clump"));
        assert!(table.contains("per step 100 spheres, 300 candidate pairs, 40 clumps"));
    }
}
