//! The implement's motion through the bin, after the paper's §2.3: it starts
//! above the surface, penetrates at 0.15 m/s while advancing at 0.83 m/s,
//! stops descending when the tines are at their design depths, and advances
//! at 0.83 m/s until the foremost tine tip reaches the end of the bin.
//!
//! The tines are rigid on one frame, so "the auxiliary tines reach Z" and
//! "the broken-line tines reach H" happen at the same instant: the descent
//! ends when the implement is at its working height. The schedule is two
//! [`MotionSegment`]s of the tool's reference point (see
//! [`crate::implement_tool`]), each ending at a position, so the engine ends
//! them on the step the position is reached.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use dem::tool::{Axis, MotionSegment, Pose};

use crate::implement_tool::{BinFrame, ImplementMesh};

/// The schedule's settings. Speeds are of the implement's frame, m/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Kinematics {
    /// Downward speed while penetrating, m/s (paper: 0.15).
    pub penetration_speed_m_per_s: f64,
    /// Forward speed at working depth, m/s (paper: 0.83).
    pub forward_speed_m_per_s: f64,
    /// Forward speed while penetrating, m/s (paper: the same 0.83; 0 for a
    /// vertical plunge).
    pub forward_speed_while_penetrating_m_per_s: f64,
    /// Height of the implement's lowest point above the surface at the start, m.
    pub start_clearance_m: f64,
    /// Distance of the implement's rearmost point from the start wall at the start, m.
    pub start_margin_m: f64,
    /// Distance from the end wall at which the foremost tine tip stops, m.
    pub end_margin_m: f64,
    /// Where the implement starts, i.e. how far it descends.
    pub start: StartReading,
}

/// Where the implement starts, which fixes how far it descends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartReading {
    /// The shallowest tips (the auxiliaries) `start_clearance_m` above the
    /// surface, the deeper tines already in the bed (as a particle factory
    /// fills the bin around the geometry): the implement descends the
    /// shallowest depth plus the clearance, Z = 28 cm in 1.9 s for the
    /// paper's optimum, the paper's "ceased descending upon reaching the
    /// auxiliary subsoiler penetration depth" and its 2-s stable state.
    #[default]
    InBed,
    /// The implement's lowest point `start_clearance_m` above the surface:
    /// it descends the deepest tine's whole depth (62 cm at H = 60 cm).
    AboveSurface,
}

impl Default for Kinematics {
    fn default() -> Self {
        Kinematics {
            penetration_speed_m_per_s: 0.15,
            forward_speed_m_per_s: 0.83,
            forward_speed_while_penetrating_m_per_s: 0.83,
            start_clearance_m: 0.02,
            start_margin_m: 0.0,
            end_margin_m: 0.0,
            start: StartReading::InBed,
        }
    }
}

/// A schedule that cannot be run in this bin. One line, naming the setting.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KinematicsError {
    #[error("{field} = {value} {why}")]
    Invalid {
        field: &'static str,
        value: f64,
        why: String,
    },
    #[error("the bin is too short: the implement is at {reached_m:.3} m (foremost tip) when it reaches its working depth, past the end at {end_m:.3} m; lengthen the bin, lower the start clearance or the forward speed while penetrating")]
    BinTooShort { reached_m: f64, end_m: f64 },
    #[error("the bin is {bin_m} m {what} but the implement needs {need_m:.3} m")]
    DoesNotFit {
        what: &'static str,
        bin_m: f64,
        need_m: f64,
    },
}

/// The implement's start pose and motion, with the times and targets.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    pub start_pose: Pose,
    /// Penetration (until the working height), then the advance (until the end).
    pub segments: Vec<MotionSegment>,
    pub penetration_s: f64,
    pub advance_s: f64,
    /// Reference point at the start, at the end of the penetration, at the end, world, m.
    pub reference_start_m: DVec3,
    pub reference_working_m: DVec3,
    pub reference_end_m: DVec3,
}

impl Schedule {
    pub fn total_s(&self) -> f64 {
        self.penetration_s + self.advance_s
    }

    /// The reference point at time `t_s` after the start (held at the end
    /// after the schedule has run out), world, m.
    pub fn reference_at_m(&self, t_s: f64) -> DVec3 {
        let t = t_s.max(0.0);
        if t <= self.penetration_s {
            self.reference_start_m
                + (self.reference_working_m - self.reference_start_m) * (t / self.penetration_s)
        } else if t < self.total_s() {
            self.reference_working_m
                + (self.reference_end_m - self.reference_working_m)
                    * ((t - self.penetration_s) / self.advance_s)
        } else {
            self.reference_end_m
        }
    }

    /// The tool's pose at time `t_s` (translation only).
    pub fn pose_at(&self, t_s: f64) -> Pose {
        Pose::at(self.start_pose.position_m + (self.reference_at_m(t_s) - self.reference_start_m))
    }
}

fn check(field: &'static str, value: f64, positive: bool) -> Result<(), KinematicsError> {
    let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        Err(KinematicsError::Invalid {
            field,
            value,
            why: if positive {
                "must be > 0"
            } else {
                "must be ≥ 0"
            }
            .into(),
        })
    }
}

/// Plans the run of `implement` through `bin`.
pub fn plan(
    implement: &ImplementMesh,
    bin: &BinFrame,
    k: &Kinematics,
) -> Result<Schedule, KinematicsError> {
    check(
        "penetration_speed_m_per_s",
        k.penetration_speed_m_per_s,
        true,
    )?;
    check("forward_speed_m_per_s", k.forward_speed_m_per_s, true)?;
    check(
        "forward_speed_while_penetrating_m_per_s",
        k.forward_speed_while_penetrating_m_per_s,
        false,
    )?;
    check("start_clearance_m", k.start_clearance_m, false)?;
    check("start_margin_m", k.start_margin_m, false)?;
    check("end_margin_m", k.end_margin_m, false)?;
    let (lo, hi) = implement.mesh.bounds();
    let deepest = implement.deepest_depth_m();
    if deepest >= bin.depth_m {
        return Err(KinematicsError::DoesNotFit {
            what: "deep",
            bin_m: bin.depth_m,
            need_m: deepest,
        });
    }
    if hi.y - lo.y > bin.width_m {
        return Err(KinematicsError::DoesNotFit {
            what: "wide",
            bin_m: bin.width_m,
            need_m: hi.y - lo.y,
        });
    }
    let r = implement.reference_point_local_m;
    let foremost_tip_x = implement
        .tines
        .iter()
        .map(|t| t.tip_local_m.x)
        .fold(f64::NEG_INFINITY, f64::max);
    // start: rearmost point at the start margin, lowest point at the clearance
    let working = implement.working_pose(bin, k.start_margin_m - lo.x);
    let lift = k.start_clearance_m
        + match k.start {
            StartReading::AboveSurface => -lo.z,
            StartReading::InBed => implement.shallowest_depth_m(),
        };
    let start_pose = Pose::at(working.position_m + DVec3::Z * lift);
    let penetration_s = lift / k.penetration_speed_m_per_s;
    let reference_start_m = start_pose.to_world(r);
    let reference_working_m = reference_start_m
        + DVec3::new(
            k.forward_speed_while_penetrating_m_per_s * penetration_s,
            0.0,
            -lift,
        );
    let end_x = bin.length_m - k.end_margin_m - (foremost_tip_x - r.x);
    let reached = reference_working_m.x + (foremost_tip_x - r.x);
    if reference_working_m.x >= end_x {
        return Err(KinematicsError::BinTooShort {
            reached_m: reached,
            end_m: bin.length_m - k.end_margin_m,
        });
    }
    let reference_end_m = DVec3::new(end_x, reference_working_m.y, reference_working_m.z);
    let advance_s = (end_x - reference_working_m.x) / k.forward_speed_m_per_s;
    let segments = vec![
        MotionSegment::translate_until(
            DVec3::new(
                k.forward_speed_while_penetrating_m_per_s,
                0.0,
                -k.penetration_speed_m_per_s,
            ),
            Axis::Z,
            reference_working_m.z,
        ),
        MotionSegment::translate_until(
            DVec3::new(k.forward_speed_m_per_s, 0.0, 0.0),
            Axis::X,
            end_x,
        ),
    ];
    Ok(Schedule {
        start_pose,
        segments,
        penetration_s,
        advance_s,
        reference_start_m,
        reference_working_m,
        reference_end_m,
    })
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::implement_tool::assemble;
    use crate::tine_mesh::TineShapes;
    use dem::tool::Tool;
    use dem::{Interaction, Material, MaterialTable};
    use implement::{Arrangement, Pattern};

    fn optimum() -> ImplementMesh {
        let arr = Arrangement::preset(Pattern::W, 0.43, 0.40, 0.28, 0.60).unwrap();
        assemble(&arr, &TineShapes::default(), &BTreeMap::new()).unwrap()
    }

    /// A bin long enough for the paper's oblique penetration to 60 cm.
    fn full_descent() -> Kinematics {
        Kinematics {
            start: StartReading::AboveSurface,
            ..Kinematics::default()
        }
    }

    const LONG_BIN: BinFrame = BinFrame {
        length_m: 6.0,
        width_m: 2.7,
        depth_m: 0.8,
    };

    #[test]
    fn every_tine_reaches_its_design_depth_and_the_run_ends_at_the_wall() {
        let imp = optimum();
        let k = full_descent();
        let s = plan(&imp, &LONG_BIN, &k).unwrap();
        let (lo, _) = imp.mesh.bounds();
        // start: lowest point 2 cm above the surface, rearmost at the start wall
        let (slo, _) = dem::tool::bounds_at(&imp.mesh, &s.start_pose);
        assert!((slo.z - (LONG_BIN.depth_m + 0.02)).abs() < 1e-12);
        assert!(slo.x.abs() < 1e-12);
        // descent: 2 cm + the broken-line depth, at 0.15 m/s
        let lift = 0.02 - lo.z;
        assert!((lift - (0.02 + 0.60)).abs() < 1e-12);
        assert!((s.penetration_s - lift / 0.15).abs() < 1e-12);
        let working = s.pose_at(s.penetration_s);
        for (name, tip) in imp.tips_world_m(&working) {
            let depth = LONG_BIN.depth_m - tip.z;
            let want = if name.ends_with("broken_line") {
                0.60
            } else {
                0.28
            };
            assert!((depth - want).abs() < 1e-12, "{name}: {depth}");
        }
        // the forward travel during the descent is 0.83 m/s × the descent time
        let dx = s.reference_working_m.x - s.reference_start_m.x;
        assert!((dx - 0.83 * s.penetration_s).abs() < 1e-12);
        // end: the foremost tip (the auxiliaries, 43 cm ahead) at the end wall
        let end = s.pose_at(s.total_s() + 1.0);
        let foremost = imp
            .tips_world_m(&end)
            .into_iter()
            .map(|(_, p)| p.x)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((foremost - LONG_BIN.length_m).abs() < 1e-12);
        assert_eq!(end.position_m.z, working.position_m.z);
        // half-way through the advance
        let mid = s.reference_at_m(s.penetration_s + 0.5 * s.advance_s);
        assert!((mid - 0.5 * (s.reference_working_m + s.reference_end_m)).length() < 1e-12);
    }

    #[test]
    fn the_engine_runs_the_schedule_to_the_same_positions() {
        let imp = optimum();
        let s = plan(&imp, &LONG_BIN, &full_descent()).unwrap();
        let materials = MaterialTable::new(
            vec![Material::new("steel", 7865.0, 2.0e11, 0.3)],
            Interaction::default(),
        );
        let spec = imp.tool_spec("implement", 0, s.start_pose, s.segments.clone());
        assert_eq!(spec.mesh.part_names().len(), 5);
        let mut tool = Tool::new(spec, &materials).unwrap();
        assert!((tool.time_left_s() - s.total_s()).abs() < 1e-9);
        let dt = 1e-3;
        let mut t = 0.0;
        for step in 1..=20_000 {
            tool.advance(dt);
            t += dt;
            if step % 500 == 0 || tool.finished() {
                let want = s.reference_at_m(t);
                let got = tool.reference_point_m();
                // the engine splits a step at a segment's end, so the
                // positions agree to rounding
                assert!((got - want).length() < 1e-9, "t = {t}: {got} vs {want}");
            }
            if tool.finished() {
                break;
            }
        }
        assert!(tool.finished());
        assert!((tool.reference_point_m() - s.reference_end_m).length() < 1e-9);
    }

    #[test]
    fn the_paper_bin_is_too_short_for_an_oblique_descent_to_60_cm() {
        let imp = optimum();
        let e = plan(&imp, &BinFrame::PAPER, &full_descent()).unwrap_err();
        assert!(matches!(e, KinematicsError::BinTooShort { .. }), "{e}");
        // a vertical plunge fits
        let plunge = Kinematics {
            forward_speed_while_penetrating_m_per_s: 0.0,
            ..full_descent()
        };
        let s = plan(&imp, &BinFrame::PAPER, &plunge).unwrap();
        assert_eq!(s.reference_working_m.x, s.reference_start_m.x);
        let e = plan(
            &imp,
            &BinFrame {
                depth_m: 0.5,
                ..BinFrame::PAPER
            },
            &plunge,
        )
        .unwrap_err();
        assert!(e.to_string().contains("deep"), "{e}");
        let e = plan(
            &imp,
            &LONG_BIN,
            &Kinematics {
                penetration_speed_m_per_s: 0.0,
                ..full_descent()
            },
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("penetration_speed_m_per_s"),
            "{e}"
        );
    }

    #[test]
    fn in_bed_start_descends_the_auxiliary_depth_and_fits_the_paper_bin() {
        let imp = optimum();
        let k = Kinematics::default();
        assert_eq!(k.start, StartReading::InBed);
        let s = plan(&imp, &BinFrame::PAPER, &k).unwrap();
        // 28 cm + 2 cm clearance at 0.15 m/s: the paper's 2-s descent
        assert!((s.penetration_s - 0.30 / 0.15).abs() < 1e-12);
        let depth = |pose: &Pose, name: &str| {
            let (_, tip) = imp
                .tips_world_m(pose)
                .into_iter()
                .find(|(n, _)| n == name)
                .unwrap();
            BinFrame::PAPER.depth_m - tip.z
        };
        assert!((depth(&s.start_pose, "middle_auxiliary") + 0.02).abs() < 1e-12);
        assert!((depth(&s.start_pose, "right_broken_line") - 0.30).abs() < 1e-12);
        let working = s.pose_at(s.penetration_s);
        assert!((depth(&working, "middle_auxiliary") - 0.28).abs() < 1e-12);
        assert!((depth(&working, "left_broken_line") - 0.60).abs() < 1e-12);
        assert!(s.advance_s > 0.0);
    }
}
