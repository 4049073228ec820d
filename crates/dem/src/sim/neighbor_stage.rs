//! The neighbour stage of a step: rebuild the contact list when a particle has
//! moved more than half a skin since the last rebuild (and then warn once of a
//! deep overlap), and rescan the mesh tools' candidates.

use rayon::prelude::*;

use crate::neighbor;
use crate::tool;

use super::{Simulation, OVERLAP_LIMIT_FRACTION};

impl Simulation {
    /// Rebuild on the skin criterion (`max_disp2_m2`: the largest squared
    /// displacement since the last rebuild), then rescan the tools that moved.
    pub(super) fn neighbor_stage(&mut self, max_disp2_m2: f64) {
        let half_skin = 0.5 * self.config.skin_m;
        if max_disp2_m2 > half_skin * half_skin {
            self.rebuild_neighbors();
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
        tool::rescan_moved_tools(
            &mut self.tools,
            &self.particles,
            self.config.skin_m,
            self.extra_m,
        );
    }

    /// Rebuild the contact list, re-sorting the store by cell when the
    /// re-sort interval is due (see [`Simulation::rebuild_neighbors_with`]).
    pub(super) fn rebuild_neighbors(&mut self) {
        let sort = self.config.sort_every_rebuilds > 0
            && self
                .rebuilds
                .is_multiple_of(self.config.sort_every_rebuilds as u64);
        self.rebuild_neighbors_with(sort);
    }

    /// Rebuild the contact list and re-sort the store by cell (set-up does,
    /// so that the first steps run on a sorted store).
    pub(super) fn rebuild_neighbors_and_sort(&mut self) {
        self.rebuild_neighbors_with(true);
    }

    /// Rebuild the contact list (re-sorting the store by cell with `sort`),
    /// the rebuild reference positions, the clumps' member lists and every
    /// tool's candidates.
    fn rebuild_neighbors_with(&mut self, sort: bool) {
        let rolling = self.config.uses_rolling_springs();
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
                .follow_store(&mut self.particles.clump, &self.particles.id);
        }
        tool::rescan_all_tools(
            &mut self.tools,
            &self.particles,
            self.config.skin_m,
            self.extra_m,
        );
        // (the j side is sized by the contact stage, which builds it)
        self.contact_buffers.fit_walls(self.contacts.walls.len());
    }
}
