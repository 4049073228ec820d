//! The implement as one DEM tool: the tines of an [`Arrangement`] placed
//! exactly where the prediction model places them, merged into one mesh with
//! one named force part per tine, and the frame that puts the arrangement
//! into the soil bin.
//!
//! Frames. A tine mesh has its tip at its own origin (x forward, y left,
//! z up; see [`crate::tine_mesh`]). The implement's local frame is the
//! arrangement's: origin at the tip of the right broken-line tine in plan,
//! x forward, y to the left, and z the height above the original soil
//! surface when the implement is at its working position, so a tine at
//! `depth_m` has its tip at z = −depth_m. The bin's world frame has its floor
//! at z = 0, the original surface at z = bin depth, the start wall at x = 0,
//! the end wall at x = length and the side walls at y = 0 and y = width. A
//! tool pose with identity orientation and position (x₀, y₀, bin depth)
//! therefore puts every tip at its design depth; the motion only changes x₀
//! and the height.

use std::collections::BTreeMap;
use std::path::Path;

use glam::DVec3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use dem::tool::{MotionSegment, Pose, ToolSpec};
use geometry::TriangleMesh;
use implement::{Arrangement, TineKind};

use crate::tine_mesh::{TineMeshError, TineShapes};

/// Errors in assembling an implement. One line each, naming the tine or file.
#[derive(Debug, Error)]
pub enum ImplementError {
    #[error(transparent)]
    Shape(#[from] TineMeshError),
    #[error("tine `{0}` is not in the arrangement (tines: {1})")]
    UnknownTine(String, String),
    #[error("{0}")]
    Mesh(String),
}

/// The soil bin's size; the world frame is described in the module doc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BinFrame {
    pub length_m: f64,
    pub width_m: f64,
    /// Height of the original surface above the floor, m.
    pub depth_m: f64,
}

impl BinFrame {
    /// The paper's simulation bin, 2880 × 2700 × 800 mm (§2.3).
    pub const PAPER: BinFrame = BinFrame {
        length_m: 2.88,
        width_m: 2.70,
        depth_m: 0.80,
    };
}

/// One tine of the assembled implement.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedTine {
    pub name: String,
    pub kind: TineKind,
    /// Tip in the implement's local frame, m.
    pub tip_local_m: DVec3,
    /// Whether the mesh came from a file instead of Table 1.
    pub replaced: bool,
}

/// The implement's mesh and where its tines are.
#[derive(Debug, Clone)]
pub struct ImplementMesh {
    /// All tines, part `i` = `tines[i]` (named after the tine), local frame.
    pub mesh: TriangleMesh,
    pub tines: Vec<PlacedTine>,
    /// The point the motion and the reported torque refer to: the
    /// arrangement's origin at the deepest tip's depth (for the paper's
    /// presets, the tip of the right broken-line tine), local frame, m.
    pub reference_point_local_m: DVec3,
}

/// Reads a tine from an STL file. The file must be in the tine frame (tip at
/// the origin, x forward, y left, z up, metres).
pub fn read_tine_stl(path: &Path) -> Result<TriangleMesh, ImplementError> {
    geometry::read_stl(path).map_err(|e| ImplementError::Mesh(e.to_string()))
}

/// Assembles the implement: each tine's mesh (Table 1 from `shapes`, or the
/// mesh in `replacements` under the tine's name) translated to its tip
/// position (x_m, y_m, −depth_m).
pub fn assemble(
    arrangement: &Arrangement,
    shapes: &TineShapes,
    replacements: &BTreeMap<String, TriangleMesh>,
) -> Result<ImplementMesh, ImplementError> {
    for name in replacements.keys() {
        if arrangement.tine(name).is_none() {
            let names: Vec<&str> = arrangement.tines.iter().map(|t| t.name.as_str()).collect();
            return Err(ImplementError::UnknownTine(name.clone(), names.join(", ")));
        }
    }
    let mut meshes = Vec::with_capacity(arrangement.tines.len());
    let mut tines = Vec::with_capacity(arrangement.tines.len());
    for t in &arrangement.tines {
        let tip = DVec3::new(t.x_m, t.y_m, -t.depth_m);
        let own = match replacements.get(&t.name) {
            Some(m) => m.clone(),
            None => shapes.mesh(t.kind, &t.name)?,
        };
        meshes.push(own.transformed(tip, glam::DQuat::IDENTITY));
        tines.push(PlacedTine {
            name: t.name.clone(),
            kind: t.kind,
            tip_local_m: tip,
            replaced: replacements.contains_key(&t.name),
        });
    }
    let parts: Vec<(&str, &TriangleMesh)> = tines
        .iter()
        .zip(&meshes)
        .map(|(t, m)| (t.name.as_str(), m))
        .collect();
    let mesh =
        TriangleMesh::merge_parts(&parts).map_err(|e| ImplementError::Mesh(e.to_string()))?;
    let deepest = arrangement
        .tines
        .iter()
        .map(|t| t.depth_m)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(ImplementMesh {
        mesh,
        tines,
        reference_point_local_m: DVec3::new(0.0, 0.0, -deepest),
    })
}

impl ImplementMesh {
    /// Depth of the deepest tip below the surface at the working position, m.
    pub fn deepest_depth_m(&self) -> f64 {
        -self.reference_point_local_m.z
    }

    /// How far ahead of the foremost tip the tines' failure wedges reach at
    /// the working position, m: max over tines of (tip x + tip depth) minus
    /// the foremost tip's x. A tine's wedge reaches about its own depth ahead
    /// of it (McKyes–Ali's rupture distance d(cot α + cot β) is 0.9–1.6 d for
    /// rake angles of 45–80°), so a deep tine behind a shallow one can still
    /// reach furthest.
    pub fn wedge_reach_ahead_m(&self) -> f64 {
        let fore = self
            .tines
            .iter()
            .map(|t| t.tip_local_m.x)
            .fold(f64::NEG_INFINITY, f64::max);
        let front = self
            .tines
            .iter()
            .map(|t| t.tip_local_m.x - t.tip_local_m.z)
            .fold(f64::NEG_INFINITY, f64::max);
        front - fore
    }

    /// Depth of the shallowest tine tip at the working position, m.
    pub fn shallowest_depth_m(&self) -> f64 {
        self.tines
            .iter()
            .map(|t| -t.tip_local_m.z)
            .fold(f64::INFINITY, f64::min)
    }

    /// The pose that centres the implement across the bin with the
    /// arrangement's origin at world x = `origin_x_m` and every tine at its
    /// design depth.
    pub fn working_pose(&self, bin: &BinFrame, origin_x_m: f64) -> Pose {
        let (lo, hi) = self.mesh.bounds();
        Pose::at(DVec3::new(
            origin_x_m,
            0.5 * bin.width_m - 0.5 * (lo.y + hi.y),
            bin.depth_m,
        ))
    }

    /// World position of every tine tip at `pose`, in tine order.
    pub fn tips_world_m(&self, pose: &Pose) -> Vec<(String, DVec3)> {
        self.tines
            .iter()
            .map(|t| (t.name.clone(), pose.to_world(t.tip_local_m)))
            .collect()
    }

    /// The DEM tool: this mesh (one force part per tine), `material` (index
    /// into the simulation's material table), start pose and schedule.
    pub fn tool_spec(
        &self,
        name: &str,
        material: usize,
        pose: Pose,
        segments: Vec<MotionSegment>,
    ) -> ToolSpec {
        ToolSpec {
            name: name.to_string(),
            mesh: self.mesh.clone(),
            material,
            pose,
            reference_point_local_m: self.reference_point_local_m,
            segments,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tine_mesh::measure::closedness;
    use implement::Pattern;
    use model::paper::{predict_draft, Options, Parameters};

    /// The foremost, then lowest vertex of one part, world frame.
    fn mesh_tip(mesh: &TriangleMesh, part: usize, pose: &Pose) -> DVec3 {
        let mut best: Option<DVec3> = None;
        for t in 0..mesh.triangle_count() as u32 {
            if mesh.part_of(t) as usize != part {
                continue;
            }
            for v in mesh.triangle_vertices(t) {
                let better = best.is_none_or(|b| (v.x, -v.z) > (b.x, -b.z));
                if better {
                    best = Some(v);
                }
            }
        }
        pose.to_world(best.unwrap())
    }

    #[test]
    fn tips_in_the_bin_are_where_the_model_puts_them() {
        let bin = BinFrame::PAPER;
        let params = Parameters::calibrated_default();
        let options = Options::default();
        for pattern in Pattern::ALL {
            for (x, y, z) in [(0.35, 0.35, 0.30), (0.43, 0.40, 0.28)] {
                let arr = Arrangement::preset(pattern, x, y, z, 0.60).unwrap();
                let imp = assemble(&arr, &TineShapes::default(), &BTreeMap::new()).unwrap();
                assert!(closedness(&imp.mesh).is_watertight());
                let names: Vec<&str> = imp.tines.iter().map(|t| t.name.as_str()).collect();
                assert_eq!(imp.mesh.part_names(), names.as_slice());
                let pose = imp.working_pose(&bin, 1.0);
                let origin = pose.position_m;
                let (_, model_tines) = predict_draft(&arr, &params, &options).unwrap();
                for (k, ((name, tip), m)) in
                    imp.tips_world_m(&pose).iter().zip(&model_tines).enumerate()
                {
                    assert_eq!(name, &m.name);
                    let preset = arr.tine(name).unwrap();
                    let depth = bin.depth_m - tip.z;
                    for (got, want, what) in [
                        (tip.x - origin.x, m.x_m, "x"),
                        (tip.y - origin.y, m.y_m, "y"),
                        (depth, m.depth_m, "depth"),
                        (tip.x - origin.x, preset.x_m, "x (preset)"),
                        (tip.y - origin.y, preset.y_m, "y (preset)"),
                        (depth, preset.depth_m, "depth (preset)"),
                    ] {
                        assert!(
                            (got - want).abs() < 1e-12,
                            "{pattern} {name} {what}: {got} vs {want}"
                        );
                    }
                    // and the mesh itself: the part's foremost-lowest vertex is the tip
                    let v = mesh_tip(&imp.mesh, k, &pose);
                    assert!((v.x - tip.x).abs() < 1e-12 && (v.z - tip.z).abs() < 1e-12);
                    assert!((v.y - tip.y).abs() <= 0.5 * 0.06 + 1e-12);
                }
                // the paper's layout: broken-line tips 2Y apart at H, auxiliaries at Z
                let rb = arr.tine("right_broken_line").unwrap();
                assert_eq!(rb.x_m, 0.0);
                assert_eq!(rb.depth_m, 0.60);
                assert_eq!(arr.tine("middle_auxiliary").unwrap().depth_m, z);
                assert!((imp.reference_point_local_m.z + 0.60).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn the_implement_is_centred_across_the_bin() {
        let arr = Arrangement::preset(Pattern::W, 0.35, 0.35, 0.30, 0.60).unwrap();
        let imp = assemble(&arr, &TineShapes::default(), &BTreeMap::new()).unwrap();
        let bin = BinFrame::PAPER;
        let pose = imp.working_pose(&bin, 0.5);
        let (lo, hi) = dem::tool::bounds_at(&imp.mesh, &pose);
        assert!((0.5 * (lo.y + hi.y) - 0.5 * bin.width_m).abs() < 1e-12);
        // outer tines at ±2Y from the middle auxiliary, plus half a wing
        assert!((hi.y - lo.y - (4.0 * 0.35 + 0.12)).abs() < 1e-12);
    }

    #[test]
    fn a_tine_can_be_replaced_by_a_mesh_from_a_file() {
        let arr = Arrangement::preset(Pattern::V, 0.35, 0.35, 0.30, 0.60).unwrap();
        let block = TriangleMesh::axis_aligned_box(
            DVec3::new(-0.1, -0.01, 0.0),
            DVec3::new(0.0, 0.01, 0.5),
        )
        .unwrap();
        let dir = std::env::temp_dir().join(format!("tillage-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("block.stl");
        crate::tine_mesh::stl::write_ascii_stl(&block, &path).unwrap();
        let read = read_tine_stl(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        let mut repl = BTreeMap::new();
        repl.insert("middle_auxiliary".to_string(), read);
        let imp = assemble(&arr, &TineShapes::default(), &repl).unwrap();
        let k = imp
            .tines
            .iter()
            .position(|t| t.name == "middle_auxiliary")
            .unwrap();
        assert!(imp.tines[k].replaced);
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for t in 0..imp.mesh.triangle_count() as u32 {
            if imp.mesh.part_of(t) as usize == k {
                for v in imp.mesh.triangle_vertices(t) {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        let tip = DVec3::new(-0.35, 0.35, -0.30);
        assert!((lo - (tip + DVec3::new(-0.1, -0.01, 0.0))).length() < 1e-12);
        assert!((hi - (tip + DVec3::new(0.0, 0.01, 0.5))).length() < 1e-12);
        let mut bad = BTreeMap::new();
        bad.insert("no_such_tine".to_string(), block);
        let e = assemble(&arr, &TineShapes::default(), &bad)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no_such_tine") && e.contains("middle_auxiliary"),
            "{e}"
        );
    }

    #[test]
    fn the_wedge_reach_is_the_shallow_tines_depth_unless_a_deep_tine_is_close_behind() {
        let reach = |x: f64| {
            let arr = Arrangement::preset(Pattern::W, x, 0.40, 0.28, 0.60).unwrap();
            assemble(&arr, &TineShapes::default(), &BTreeMap::new())
                .unwrap()
                .wedge_reach_ahead_m()
        };
        // W: the auxiliaries lead by X = 43 cm, more than H - Z = 32 cm, so
        // their own 28 cm reach furthest
        assert!((reach(0.43) - 0.28).abs() < 1e-9, "{}", reach(0.43));
        // at X = 20 cm the broken-line wedges (60 cm) pass the auxiliaries'
        let r = reach(0.20);
        assert!(r > 0.28 + 0.05 && r < 0.60, "{r}");
    }
}
