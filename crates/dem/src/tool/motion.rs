//! A tool's prescribed motion: poses, motion segments and the schedule they
//! make, walked step by step (segment ends fall inside a step exactly).

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::contact::geometry::rigid_point_velocity_m_per_s;
use crate::error::{DemError, Result};

use super::Tool;

/// World axis of a [`SegmentEnd::Reach`] target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.index()]
    }
}

/// When a motion segment ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum SegmentEnd {
    /// After this much time, s.
    Duration { seconds: f64 },
    /// When the reference point's world coordinate on `axis` reaches `coordinate_m`.
    Reach { axis: Axis, coordinate_m: f64 },
}

/// Constant linear velocity of the reference point and angular velocity about
/// it (world frame) until `end`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionSegment {
    pub linear_velocity_m_per_s: DVec3,
    pub angular_velocity_rad_per_s: DVec3,
    pub end: SegmentEnd,
}

impl MotionSegment {
    /// Translate at `velocity` until the reference point's `axis` coordinate is `coordinate_m`.
    pub fn translate_until(velocity_m_per_s: DVec3, axis: Axis, coordinate_m: f64) -> Self {
        MotionSegment {
            linear_velocity_m_per_s: velocity_m_per_s,
            angular_velocity_rad_per_s: DVec3::ZERO,
            end: SegmentEnd::Reach { axis, coordinate_m },
        }
    }

    /// Translate at `velocity` for `seconds`.
    pub fn translate_for(velocity_m_per_s: DVec3, seconds: f64) -> Self {
        MotionSegment {
            linear_velocity_m_per_s: velocity_m_per_s,
            angular_velocity_rad_per_s: DVec3::ZERO,
            end: SegmentEnd::Duration { seconds },
        }
    }
}

/// A tool's pose: local → world is `x_world = position_m + orientation · x_local`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position_m: DVec3,
    pub orientation: DQuat,
}

impl Pose {
    pub fn at(position_m: DVec3) -> Self {
        Pose {
            position_m,
            orientation: DQuat::IDENTITY,
        }
    }

    #[inline]
    pub fn to_world(&self, x_local: DVec3) -> DVec3 {
        self.position_m + self.orientation * x_local
    }

    #[inline]
    pub fn to_local(&self, x_world: DVec3) -> DVec3 {
        self.orientation.inverse() * (x_world - self.position_m)
    }
}

/// Where the schedule stands.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub(crate) struct ScheduleProgress {
    /// Index of the running segment (= segment count when finished).
    pub segment: usize,
    /// Time spent in the running segment, s.
    pub elapsed_s: f64,
}

impl Tool {
    /// Time left in segment `k` from the current pose (`None` = never ends).
    fn remaining_s(&self, k: usize, elapsed_s: f64, pose: &Pose) -> Option<f64> {
        let s = &self.segments[k];
        match s.end {
            SegmentEnd::Duration { seconds } => Some((seconds - elapsed_s).max(0.0)),
            SegmentEnd::Reach { axis, coordinate_m } => {
                let a = axis.index();
                let v = s.linear_velocity_m_per_s.to_array()[a];
                let here = pose.to_world(self.reference_point_local_m).to_array()[a];
                let gap = coordinate_m - here;
                if gap == 0.0 {
                    Some(0.0)
                } else if v == 0.0 || gap.signum() != v.signum() {
                    None
                } else {
                    Some(gap / v)
                }
            }
        }
    }
    /// Walk the schedule once from the start pose: every segment must end.
    pub(super) fn validate_schedule(&self) -> Result<()> {
        let mut pose = self.pose;
        for (k, s) in self.segments.iter().enumerate() {
            let field = format!("tool '{}' motion segment {}", self.name, k + 1);
            if !(s.linear_velocity_m_per_s.is_finite() && s.angular_velocity_rad_per_s.is_finite())
            {
                return Err(DemError::invalid(field, "velocity not finite"));
            }
            match s.end {
                SegmentEnd::Duration { seconds } => {
                    if !(seconds >= 0.0 && seconds.is_finite()) {
                        return Err(DemError::invalid(
                            field,
                            format!("duration {seconds} s (must be finite and ≥ 0)"),
                        ));
                    }
                }
                SegmentEnd::Reach { axis, coordinate_m } => {
                    if !coordinate_m.is_finite() {
                        return Err(DemError::invalid(field, "target coordinate not finite"));
                    }
                    if s.angular_velocity_rad_per_s != DVec3::ZERO {
                        return Err(DemError::invalid(
                            field,
                            "a segment that ends at a position must not rotate (give a duration)",
                        ));
                    }
                    if self.remaining_s(k, 0.0, &pose).is_none() {
                        let here =
                            pose.to_world(self.reference_point_local_m).to_array()[axis.index()];
                        return Err(DemError::invalid(
                            field,
                            format!(
                                "never ends: the reference point is at {} = {here:.6} m and moves at {:.6} m/s along {} towards {coordinate_m} m",
                                axis.name(),
                                s.linear_velocity_m_per_s.to_array()[axis.index()],
                                axis.name()
                            ),
                        ));
                    }
                }
            }
            let t = self.remaining_s(k, 0.0, &pose).unwrap_or(0.0);
            pose = self.moved(&pose, s, t);
        }
        Ok(())
    }
    /// The rest of the schedule from the current pose and progress: per
    /// segment left, its remaining time (s) and the pose at its end.
    fn rest_of_schedule(&self) -> impl Iterator<Item = (f64, Pose)> + '_ {
        (self.progress.segment..self.segments.len()).scan(self.pose, |pose, k| {
            let elapsed = if k == self.progress.segment {
                self.progress.elapsed_s
            } else {
                0.0
            };
            let t = self.remaining_s(k, elapsed, pose).unwrap_or(0.0);
            *pose = self.moved(pose, &self.segments[k], t);
            Some((t, *pose))
        })
    }
    /// The end pose of every segment (and the start pose), for domain checks.
    pub(crate) fn waypoints(&self) -> Vec<Pose> {
        std::iter::once(self.pose)
            .chain(self.rest_of_schedule().map(|(_, pose)| pose))
            .collect()
    }
    /// Time until the schedule runs out from the current pose and progress, s
    /// (0 when finished; every segment ends, as the set-up checked).
    pub fn time_left_s(&self) -> f64 {
        self.rest_of_schedule().map(|(t, _)| t).sum()
    }
    /// Pose after moving with segment `s` for `t` seconds from `pose`.
    fn moved(&self, pose: &Pose, s: &MotionSegment, t: f64) -> Pose {
        let reference = pose.to_world(self.reference_point_local_m) + s.linear_velocity_m_per_s * t;
        let turn = s.angular_velocity_rad_per_s * t;
        let orientation = if turn == DVec3::ZERO {
            pose.orientation
        } else {
            (DQuat::from_scaled_axis(turn) * pose.orientation).normalize()
        };
        Pose {
            position_m: reference - orientation * self.reference_point_local_m,
            orientation,
        }
    }
    pub(super) fn refresh_velocity(&mut self) {
        // skip zero-length segments so the velocity is the one actually in force
        while self.progress.segment < self.segments.len()
            && self.remaining_s(self.progress.segment, self.progress.elapsed_s, &self.pose)
                == Some(0.0)
        {
            self.progress.segment += 1;
            self.progress.elapsed_s = 0.0;
        }
        if let Some(s) = self.segments.get(self.progress.segment) {
            self.linear_velocity_m_per_s = s.linear_velocity_m_per_s;
            self.angular_velocity_rad_per_s = s.angular_velocity_rad_per_s;
        } else {
            self.linear_velocity_m_per_s = DVec3::ZERO;
            self.angular_velocity_rad_per_s = DVec3::ZERO;
        }
    }
    /// Advance the pose by `dt_s` along the schedule (segment ends fall inside the step exactly).
    pub fn advance(&mut self, dt_s: f64) {
        let mut left = dt_s;
        while left > 0.0 && self.progress.segment < self.segments.len() {
            let k = self.progress.segment;
            let remaining = self
                .remaining_s(k, self.progress.elapsed_s, &self.pose)
                .unwrap_or(f64::INFINITY);
            let t = remaining.min(left);
            self.pose = self.moved(&self.pose, &self.segments[k], t);
            left -= t;
            if t >= remaining {
                self.progress.segment += 1;
                self.progress.elapsed_s = 0.0;
            } else {
                self.progress.elapsed_s += t;
            }
        }
        self.refresh_velocity();
    }
    /// Velocity of the tool's material point at world position `x`, m/s.
    #[inline]
    pub fn velocity_at(&self, x_world: DVec3) -> DVec3 {
        rigid_point_velocity_m_per_s(
            self.linear_velocity_m_per_s,
            self.angular_velocity_rad_per_s,
            self.reference_point_m(),
            x_world,
        )
    }
}
