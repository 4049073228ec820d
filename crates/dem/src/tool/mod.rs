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

mod contact_pass;
mod motion;
#[cfg(test)]
mod tests;

use std::sync::Arc;

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use geometry::{MeshCollider, TriangleMesh};

use crate::contact::StoredHistory;
use crate::error::{DemError, Result};
use crate::material::MaterialTable;
use crate::particles::ParticleStore;
use crate::wall::Wall;

use contact_pass::CandidateSlot;
pub(crate) use contact_pass::{clear_tool_buffers, tool_contacts, ToolBuffers};
pub(crate) use motion::ScheduleProgress;
pub use motion::{Axis, MotionSegment, Pose, SegmentEnd};

/// Most contacts one sphere can have with one tool in a step (a sphere in a
/// concave corner of three faces has three; more means a degenerate mesh).
pub(crate) const MAX_CONTACTS_PER_SPHERE: usize = 8;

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
pub(crate) struct ToolHistory {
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
    pub(crate) progress: ScheduleProgress,
    /// Velocity of the reference point and angular velocity now, world frame.
    pub linear_velocity_m_per_s: DVec3,
    pub angular_velocity_rad_per_s: DVec3,
    /// Load on the whole tool and on each part (mesh part order).
    pub load: ToolLoad,
    pub part_loads: Vec<ToolLoad>,
    /// History of the contacts of the last step, sorted by (particle id, key).
    pub(crate) history: Vec<ToolHistory>,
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
    pub(crate) fn collider(&self) -> &MeshCollider {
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
    pub(crate) fn part_names(&self) -> &[String] {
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

/// Rescan the candidates of every tool that moved more than a skin since its
/// last scan. `extra_m` is the neighbour reach beyond touching (skin + widest
/// cohesive reach).
pub(crate) fn rescan_moved_tools(
    tools: &mut [Tool],
    particles: &ParticleStore,
    skin_m: f64,
    extra_m: f64,
) {
    for t in tools {
        if t.needs_rescan(skin_m) {
            t.scan(particles, scan_margin_m(skin_m, extra_m));
        }
    }
}

/// Rescan the candidates of every tool (after a neighbour rebuild, which may
/// have re-sorted the store).
pub(crate) fn rescan_all_tools(
    tools: &mut [Tool],
    particles: &ParticleStore,
    skin_m: f64,
    extra_m: f64,
) {
    for t in tools {
        t.scan(particles, scan_margin_m(skin_m, extra_m));
    }
}

/// How far beyond a sphere's radius a candidate may lie from a tool's box:
/// the neighbour reach plus one more skin for the particles' own motion
/// between scans (see the module doc).
fn scan_margin_m(skin_m: f64, extra_m: f64) -> f64 {
    extra_m + skin_m
}
