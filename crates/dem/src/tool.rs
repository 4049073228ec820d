//! Triangle-mesh tools: a mesh (local frame) + material + pose + prescribed
//! motion schedule, and the sphere–tool contact pass.
//!
//! A tool's motion is prescribed, not integrated: the particles' forces on it
//! are recorded (total and per named part, force and torque about the tool's
//! reference point) but do not move it. A schedule is a list of segments of
//! constant linear and angular velocity, each ending after a duration or when
//! the reference point reaches a coordinate ("descend at 0.15 m/s to depth,
//! then advance at 0.83 m/s until x = end"); after the last segment the tool
//! stands still.
//!
//! Contacts come from [`geometry::MeshCollider::sphere_contacts`], which never
//! reports a shared edge or vertex twice and keys each contact by its smooth
//! patch; tangential history is carried step to step by (particle id, patch
//! key), so it survives a contact sliding from one triangle to the next.
//!
//! Candidates: the particles whose centre lies within R + gap + 2·skin of the
//! tool's world bounding box, rescanned at every neighbour rebuild and when any
//! point of the tool has moved more than one skin since the last scan. A
//! particle moves at most one skin between scans (half a skin from its
//! rebuild reference on both sides), so every contact that can act is found.

use std::cell::RefCell;
use std::sync::Arc;

use glam::{DQuat, DVec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use geometry::{MeshCollider, MeshContact, MeshContactScratch, TriangleMesh};

use crate::contact::geometry::{
    cohesive_reach_m, rigid_point_velocity_m_per_s, sphere_on_surface, SphereState,
};
use crate::contact::{self, ContactForces, ContactModels, StoredHistory};
use crate::error::{DemError, Result};
use crate::material::MaterialTable;
use crate::particles::ParticleStore;
use crate::wall::Wall;

/// Most contacts one sphere can have with one tool in a step (a sphere in a
/// concave corner of three faces has three; more means a degenerate mesh).
pub const MAX_CONTACTS_PER_SPHERE: usize = 8;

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

/// What the user gives for one tool.
#[derive(Clone, Debug)]
pub struct ToolSpec {
    pub name: String,
    pub mesh: TriangleMesh,
    pub material: usize,
    pub pose: Pose,
    /// Point (mesh local frame) the motion and the reported torque refer to, m.
    pub reference_point_local_m: DVec3,
    pub segments: Vec<MotionSegment>,
}

/// Where the schedule stands.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ScheduleProgress {
    /// Index of the running segment (= segment count when finished).
    pub segment: usize,
    /// Time spent in the running segment, s.
    pub elapsed_s: f64,
}

/// Force and torque of the particles on a tool (or one part) in the last step.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ToolLoad {
    pub force_n: DVec3,
    /// About the tool's reference point, N·m.
    pub torque_nm: DVec3,
    /// Sphere contacts with positive overlap (or inside the cohesive reach).
    pub contacts: u32,
}

/// One carried-over contact history entry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToolHistory {
    pub particle_id: u32,
    pub key: u32,
    pub history: StoredHistory,
    pub rolling_nm: DVec3,
}

/// A tool in the simulation: its definition, pose, schedule progress,
/// candidates, carried history and the last step's loads.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tool {
    pub name: String,
    /// The mesh (local frame) with its BVH and smooth patches; a checkpoint
    /// stores the mesh only and rebuilds the rest (the mesh is held once).
    #[serde(with = "collider_as_mesh")]
    collider: Arc<MeshCollider>,
    pub material: usize,
    pub pose: Pose,
    pub reference_point_local_m: DVec3,
    pub segments: Vec<MotionSegment>,
    pub progress: ScheduleProgress,
    /// Velocity of the reference point and angular velocity now, world frame.
    pub linear_velocity_m_per_s: DVec3,
    pub angular_velocity_rad_per_s: DVec3,
    /// Load on the whole tool and on each part (mesh part order).
    pub load: ToolLoad,
    pub part_loads: Vec<ToolLoad>,
    /// History of the contacts of the last step, sorted by (particle id, key).
    pub history: Vec<ToolHistory>,
    /// Pose at the last candidate scan (the rescan criterion).
    pub(crate) scan_pose: Pose,
    /// Candidate particle indices (valid until the next store permutation).
    pub(crate) candidates: Vec<u32>,
    #[serde(skip)]
    slots: Vec<CandidateSlot>,
    #[serde(skip)]
    next_history: Vec<ToolHistory>,
    #[serde(skip)]
    scan_mask: Vec<bool>,
    /// Radius of the mesh about its reference point (rescan bound for rotation), m.
    reach_radius_m: f64,
}

/// One sphere–tool contact evaluated this step.
#[derive(Clone, Copy, Debug, Default)]
struct SlotContact {
    key: u32,
    part: u16,
    forces: ContactForces,
    /// Point on the mesh, world frame.
    point_m: DVec3,
    history: StoredHistory,
    rolling_nm: DVec3,
    active: bool,
}

/// The contacts of one candidate sphere with one tool this step.
#[derive(Clone, Copy, Debug, Default)]
struct CandidateSlot {
    count: u8,
    contacts: [SlotContact; MAX_CONTACTS_PER_SPHERE],
}

thread_local! {
    static SCRATCH: RefCell<(MeshContactScratch, Vec<MeshContact>)> = RefCell::new(Default::default());
}

impl Tool {
    /// Validate and build. `walls` are used to reject schedules that carry the
    /// tool out of the domain; `materials` to check the material index.
    pub fn new(spec: ToolSpec, materials: &MaterialTable) -> Result<Self> {
        let field = |f: &str| format!("tool '{}' {f}", spec.name);
        if spec.material >= materials.len() {
            return Err(DemError::invalid(
                field("material"),
                format!("{} (no such material)", spec.material),
            ));
        }
        let area_m2 = spec.mesh.total_area();
        if spec.mesh.triangle_count() == 0 || area_m2.is_nan() || area_m2 <= 0.0 {
            return Err(DemError::invalid(
                field("mesh"),
                "has zero area (no usable triangles)",
            ));
        }
        if !(spec.pose.position_m.is_finite()
            && spec.pose.orientation.is_finite()
            && spec.reference_point_local_m.is_finite())
        {
            return Err(DemError::invalid(field("pose"), "not finite"));
        }
        if (spec.pose.orientation.length() - 1.0).abs() > 1e-9 {
            return Err(DemError::invalid(
                field("pose orientation"),
                "is not a unit quaternion",
            ));
        }
        let reach_radius_m = spec
            .mesh
            .vertices()
            .iter()
            .map(|v| (*v - spec.reference_point_local_m).length())
            .fold(0.0, f64::max);
        let mut tool = Tool {
            name: spec.name,
            collider: Arc::new(MeshCollider::new(spec.mesh)),
            material: spec.material,
            pose: spec.pose,
            reference_point_local_m: spec.reference_point_local_m,
            segments: spec.segments,
            progress: ScheduleProgress::default(),
            linear_velocity_m_per_s: DVec3::ZERO,
            angular_velocity_rad_per_s: DVec3::ZERO,
            load: ToolLoad::default(),
            part_loads: Vec::new(),
            history: Vec::new(),
            scan_pose: spec.pose,
            candidates: Vec::new(),
            slots: Vec::new(),
            next_history: Vec::new(),
            scan_mask: Vec::new(),
            reach_radius_m,
        };
        tool.part_loads = vec![ToolLoad::default(); tool.mesh().part_names().len().max(1)];
        tool.validate_schedule()?;
        tool.refresh_velocity();
        Ok(tool)
    }

    pub fn collider(&self) -> &MeshCollider {
        &self.collider
    }

    /// The mesh in its local frame.
    pub fn mesh(&self) -> &TriangleMesh {
        self.collider.mesh()
    }

    /// Reference point in the world frame now, m.
    pub fn reference_point_m(&self) -> DVec3 {
        self.pose.to_world(self.reference_point_local_m)
    }

    /// Names of the mesh parts (the order of [`Tool::part_loads`]).
    pub fn part_names(&self) -> &[String] {
        self.mesh().part_names()
    }

    /// Whether the schedule has run out (the tool stands still).
    pub fn finished(&self) -> bool {
        self.progress.segment >= self.segments.len()
    }

    /// World-frame bounding box of the mesh now.
    pub fn world_bounds(&self) -> (DVec3, DVec3) {
        bounds_at(self.mesh(), &self.pose)
    }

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
    fn validate_schedule(&self) -> Result<()> {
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
    pub fn waypoints(&self) -> Vec<Pose> {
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

    fn refresh_velocity(&mut self) {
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

    /// Whether any point of the tool moved more than `limit_m` since the last scan.
    pub(crate) fn needs_rescan(&self, limit_m: f64) -> bool {
        let moved = (self.reference_point_m()
            - self.scan_pose.to_world(self.reference_point_local_m))
        .length()
            + self
                .pose
                .orientation
                .angle_between(self.scan_pose.orientation)
                * self.reach_radius_m;
        moved > limit_m
    }

    /// Candidates: particles within R + `margin_m` of the world bounding box.
    /// A parallel pass marks them, a sequential pass collects them in index
    /// order into the kept buffer (no allocation once it has grown).
    pub(crate) fn scan(&mut self, particles: &ParticleStore, margin_m: f64) {
        let (lo, hi) = self.world_bounds();
        let pos = &particles.position_m;
        let rad = &particles.radius_m;
        self.scan_mask.resize(particles.len(), false);
        self.scan_mask
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, near)| {
                let x = pos[k];
                let d = (lo - x).max(x - hi).max(DVec3::ZERO);
                let r = rad[k] + margin_m;
                *near = d.length_squared() <= r * r;
            });
        self.candidates.clear();
        self.candidates.extend(
            self.scan_mask
                .iter()
                .enumerate()
                .filter(|(_, &near)| near)
                .map(|(k, _)| k as u32),
        );
        self.scan_pose = self.pose;
    }

    /// Evaluate this tool's contacts with its candidates. The forces on the
    /// particles are added (in candidate order) to `applied_force_n`,
    /// `applied_torque_nm` and (EDEM rolling magnitudes) `applied_rolling_nm`,
    /// which the gather adds to the particles; the loads on the tool are summed
    /// in the same order.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn contact_pass(
        &mut self,
        particles: &ParticleStore,
        materials: &MaterialTable,
        models: &ContactModels,
        dt_s: f64,
        applied_force_n: &mut [DVec3],
        applied_torque_nm: &mut [DVec3],
        applied_rolling_nm: &mut [f64],
    ) {
        let collider = self.collider.clone();
        let mut slots = std::mem::take(&mut self.slots);
        slots.resize(self.candidates.len(), CandidateSlot::default());
        let tool_mat = self.material;
        let pose = self.pose;
        let p = particles;
        let history = &self.history;
        // the tool's rigid motion, once per pass (velocity_at's terms)
        let reference = self.reference_point_m();
        let (v_ref, w_tool) = (
            self.linear_velocity_m_per_s,
            self.angular_velocity_rad_per_s,
        );
        let epsd = matches!(
            models.rolling,
            crate::material::RollingModel::ElasticPlastic { .. }
        );
        slots
            .par_iter_mut()
            .zip(self.candidates.par_iter())
            .with_min_len(64)
            .for_each(|(slot, &k)| {
                let i = k as usize;
                let params = materials.pair(p.material[i] as usize, tool_mat);
                let ri = p.radius_m[i];
                let reach = cohesive_reach_m(params, ri);
                let sphere = SphereState::of(p, i);
                slot.count = 0;
                SCRATCH.with(|cell| {
                    let (scratch, found) = &mut *cell.borrow_mut();
                    let centre_local = pose.to_local(p.position_m[i]);
                    collider.sphere_contacts(centre_local, ri, reach, scratch, found);
                    let id = p.id[i];
                    for c in found.iter().take(MAX_CONTACTS_PER_SPHERE) {
                        let n = pose.orientation * c.normal;
                        let point = pose.to_world(c.point);
                        let overlap = c.overlap_m;
                        let old = history
                            .binary_search_by(|h| (h.particle_id, h.key).cmp(&(id, c.key)))
                            .ok()
                            .map(|x| history[x]);
                        let surface_velocity =
                            rigid_point_velocity_m_per_s(v_ref, w_tool, reference, point);
                        let k = sphere_on_surface(
                            &sphere,
                            p.inv_inertia_per_kg_m2[i],
                            n,
                            overlap,
                            surface_velocity,
                            epsd,
                        );
                        let h = old.map_or_else(Default::default, |o| {
                            o.history.with_rolling(o.rolling_nm)
                        });
                        let (f, nh) = contact::evaluate(params, models, &k, &h, dt_s);
                        let s = &mut slot.contacts[slot.count as usize];
                        *s = SlotContact {
                            key: c.key,
                            part: c.part,
                            forces: f,
                            point_m: point,
                            history: StoredHistory::from(&nh),
                            rolling_nm: nh.rolling_nm,
                            active: nh.is_active() || f.force_i_n != DVec3::ZERO,
                        };
                        slot.count += 1;
                    }
                });
            });
        // sequential, in candidate order: loads, applied forces, next history
        let mut load = ToolLoad::default();
        for l in &mut self.part_loads {
            *l = ToolLoad::default();
        }
        self.next_history.clear();
        for (slot, &k) in slots.iter().zip(&self.candidates) {
            let i = k as usize;
            // in the collider's order (by triangle id): fixed for a given state
            for c in &slot.contacts[..slot.count as usize] {
                if !c.active {
                    continue;
                }
                let f = c.forces.force_i_n;
                applied_force_n[i] += f;
                applied_torque_nm[i] += c.forces.torque_i_nm;
                applied_rolling_nm[i] += c.forces.rolling_i_nm;
                let on_tool = -f;
                let torque = (c.point_m - reference).cross(on_tool);
                load.force_n += on_tool;
                load.torque_nm += torque;
                load.contacts += 1;
                if let Some(pl) = self.part_loads.get_mut(c.part as usize) {
                    pl.force_n += on_tool;
                    pl.torque_nm += torque;
                    pl.contacts += 1;
                }
                if c.history.is_active() || c.rolling_nm != DVec3::ZERO {
                    self.next_history.push(ToolHistory {
                        particle_id: p.id[i],
                        key: c.key,
                        history: c.history,
                        rolling_nm: c.rolling_nm,
                    });
                }
            }
        }
        self.next_history
            .sort_unstable_by_key(|h| (h.particle_id, h.key));
        std::mem::swap(&mut self.history, &mut self.next_history);
        self.load = load;
        self.slots = slots;
    }
}

/// Serde for the tool's collider: written as its mesh, rebuilt on reading.
mod collider_as_mesh {
    use std::sync::Arc;

    use geometry::{MeshCollider, TriangleMesh};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(c: &Arc<MeshCollider>, s: S) -> Result<S::Ok, S::Error> {
        c.mesh().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Arc<MeshCollider>, D::Error> {
        Ok(Arc::new(MeshCollider::new(TriangleMesh::deserialize(d)?)))
    }
}

/// World bounding box of `mesh` at `pose`.
pub fn bounds_at(mesh: &TriangleMesh, pose: &Pose) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for v in mesh.vertices() {
        let w = pose.to_world(*v);
        lo = lo.min(w);
        hi = hi.max(w);
    }
    (lo, hi)
}

/// Refuse a tool whose schedule carries it wholly outside a wall at any
/// segment end (it would have left the domain).
pub(crate) fn check_tool_in_domain(tool: &Tool, walls: &[Wall]) -> Result<()> {
    for (k, pose) in tool.waypoints().iter().enumerate() {
        for w in walls {
            let inside = tool
                .mesh()
                .vertices()
                .iter()
                .any(|v| w.distance_m(pose.to_world(*v)) > 0.0);
            if !inside {
                let when = if k == 0 {
                    "at the start".to_string()
                } else {
                    format!("at the end of motion segment {k}")
                };
                return Err(DemError::invalid(
                    format!("tool '{}' motion", tool.name),
                    format!(
                        "{when} the tool lies wholly outside wall '{}' (reference point at {:.4?} m): it leaves the domain",
                        w.name,
                        pose.to_world(tool.reference_point_local_m).to_array()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Force, torque and EDEM rolling moment of the tools on each particle this
/// step (zero off the tools' candidates; the gather adds them). Sized only
/// when there are tools (56 B a particle).
#[derive(Clone, Debug, Default)]
pub(crate) struct ToolBuffers {
    pub force_n: Vec<DVec3>,
    pub torque_nm: Vec<DVec3>,
    pub rolling_nm: Vec<f64>,
}

impl ToolBuffers {
    /// Zeroed buffers for `n` particles.
    pub(crate) fn for_particles(n: usize) -> Self {
        ToolBuffers {
            force_n: vec![DVec3::ZERO; n],
            torque_nm: vec![DVec3::ZERO; n],
            rolling_nm: vec![0.0; n],
        }
    }
}

/// Rescan the candidates of every tool that moved more than a skin since its
/// last scan (`all`: every tool, after a neighbour rebuild). `extra_m` is the
/// neighbour reach beyond touching (skin + widest cohesive reach).
pub(crate) fn scan_tools(
    tools: &mut [Tool],
    particles: &ParticleStore,
    skin_m: f64,
    extra_m: f64,
    all: bool,
) {
    // one more skin for the particles' own motion between scans (see the module doc)
    let margin = extra_m + skin_m;
    for t in tools {
        if all || t.needs_rescan(skin_m) {
            t.scan(particles, margin);
        }
    }
}

/// Contacts of all tools: loads on the tools and forces on the particles
/// (into the per-particle tool buffers).
pub(crate) fn tool_contacts(
    tools: &mut [Tool],
    particles: &ParticleStore,
    materials: &MaterialTable,
    models: &ContactModels,
    dt_s: f64,
    buffers: &mut ToolBuffers,
) {
    for t in tools {
        t.contact_pass(
            particles,
            materials,
            models,
            dt_s,
            &mut buffers.force_n,
            &mut buffers.torque_nm,
            &mut buffers.rolling_nm,
        );
    }
}

/// Zero the per-particle tool buffers after the gather has added them.
pub(crate) fn clear_tool_buffers(tools: &[Tool], buffers: &mut ToolBuffers) {
    for t in tools {
        for &k in &t.candidates {
            let k = k as usize;
            buffers.force_n[k] = DVec3::ZERO;
            buffers.torque_nm[k] = DVec3::ZERO;
            buffers.rolling_nm[k] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Interaction, Material};

    fn table() -> MaterialTable {
        MaterialTable::new(
            vec![
                Material::new("soil", 2500.0, 1e7, 0.3),
                Material::new("steel", 7800.0, 7e10, 0.3),
            ],
            Interaction::default(),
        )
    }

    fn blade(segments: Vec<MotionSegment>) -> Result<Tool> {
        let mesh = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::new(0.03, 0.2, 0.4)).unwrap();
        Tool::new(
            ToolSpec {
                name: "blade".into(),
                mesh,
                material: 1,
                pose: Pose::at(DVec3::new(0.1, 0.2, 0.3)),
                reference_point_local_m: DVec3::ZERO,
                segments,
            },
            &table(),
        )
    }

    #[test]
    fn descend_then_advance_lands_on_the_targets() {
        let mut t = blade(vec![
            MotionSegment::translate_until(DVec3::new(0.0, 0.0, -0.15), Axis::Z, 0.15),
            MotionSegment::translate_until(DVec3::new(0.83, 0.0, 0.0), Axis::X, 0.5),
        ])
        .unwrap();
        let dt = 1e-3;
        // 0.15 m down at 0.15 m/s = 1 s, then 0.4 m at 0.83 m/s = 0.4819 s
        let total = 1.0 + 0.4 / 0.83;
        assert!(
            (t.time_left_s() - total).abs() < 1e-12,
            "{}",
            t.time_left_s()
        );
        let mut steps = 0;
        while !t.finished() {
            t.advance(dt);
            steps += 1;
            assert!(steps < 10_000);
            // the time left falls with the clock, in either segment
            let left = t.time_left_s();
            let expected = (total - steps as f64 * dt).max(0.0);
            assert!(
                (left - expected).abs() < 1e-9,
                "step {steps}: {left} s left"
            );
        }
        assert_eq!(t.time_left_s(), 0.0);
        let r = t.reference_point_m();
        assert!((r - DVec3::new(0.5, 0.2, 0.15)).length() < 1e-12, "{r}");
        assert_eq!(steps, (1.0f64 / dt + 0.4 / 0.83 / dt).ceil() as usize);
        // halfway through the descent the velocity is the descent's
        let mut t2 = blade(vec![MotionSegment::translate_until(
            DVec3::new(0.0, 0.0, -0.15),
            Axis::Z,
            0.15,
        )])
        .unwrap();
        t2.advance(0.5);
        assert_eq!(t2.linear_velocity_m_per_s, DVec3::new(0.0, 0.0, -0.15));
        assert!((t2.reference_point_m().z - 0.225).abs() < 1e-15);
    }

    #[test]
    fn a_schedule_that_never_ends_is_refused() {
        let e = blade(vec![MotionSegment::translate_until(
            DVec3::new(0.0, 0.0, 0.15),
            Axis::Z,
            0.15,
        )])
        .unwrap_err()
        .to_string();
        assert!(e.contains("never ends"), "{e}");
        let e = blade(vec![MotionSegment::translate_for(DVec3::X, f64::INFINITY)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("duration"), "{e}");
    }

    #[test]
    fn rotation_about_the_reference_point_keeps_it_fixed() {
        let mesh = TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::ONE).unwrap();
        let mut t = Tool::new(
            ToolSpec {
                name: "rotor".into(),
                mesh,
                material: 1,
                pose: Pose::at(DVec3::new(1.0, 2.0, 3.0)),
                reference_point_local_m: DVec3::splat(0.5),
                segments: vec![MotionSegment {
                    linear_velocity_m_per_s: DVec3::ZERO,
                    angular_velocity_rad_per_s: DVec3::new(0.0, 0.0, std::f64::consts::PI),
                    end: SegmentEnd::Duration { seconds: 0.5 },
                }],
            },
            &table(),
        )
        .unwrap();
        let r0 = t.reference_point_m();
        for _ in 0..100 {
            t.advance(0.005);
        }
        assert!((t.reference_point_m() - r0).length() < 1e-12);
        // a quarter turn about z: local x now points along world y
        let x = t.pose.orientation * DVec3::X;
        assert!((x - DVec3::Y).length() < 1e-12, "{x}");
        assert!(t.finished());
        assert_eq!(t.angular_velocity_rad_per_s, DVec3::ZERO);
        // material velocity at a point 1 m off the axis during the turn
        let mut t3 = t.clone();
        t3.progress = ScheduleProgress::default();
        t3.refresh_velocity();
        let v = t3.velocity_at(r0 + DVec3::X);
        assert!((v - DVec3::new(0.0, std::f64::consts::PI, 0.0)).length() < 1e-12);
    }
}
