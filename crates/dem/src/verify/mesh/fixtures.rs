//! Materials, plates, configurations and the plane-vs-mesh comparison that
//! the mesh check files share. A leaf of `verify::mesh`: the check files
//! import it, it imports none of them.

use glam::DVec3;

use geometry::TriangleMesh;

use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{Scene, SimConfig, Simulation};
use crate::tool::{MotionSegment, Pose, ToolSpec};
use crate::wall::Wall;

/// Sphere material 0, plate/tool material 1 (finite steel: the same pair for plane and mesh).
pub(super) fn sphere_and_steel(e: f64, mu: f64) -> MaterialTable {
    let inter = Interaction {
        restitution: e,
        friction: mu,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    };
    MaterialTable::new(
        vec![
            Material::new("soil_like", 2500.0, 1e8, 0.3),
            Material::new("steel", 7850.0, 2e11, 0.3),
        ],
        inter,
    )
}

/// Square plate in z = 0, [−half, half]², `cells` × `cells` cells of two triangles.
pub(super) fn plate(half_m: f64, cells: u32) -> TriangleMesh {
    TriangleMesh::rectangular_plate(
        DVec3::new(-half_m, -half_m, 0.0),
        DVec3::new(2.0 * half_m, 0.0, 0.0),
        DVec3::new(0.0, 2.0 * half_m, 0.0),
        cells,
        cells,
    )
    .expect("valid plate")
}

pub(super) fn plate_tool(mesh: TriangleMesh, segments: Vec<MotionSegment>) -> ToolSpec {
    ToolSpec {
        name: "plate".into(),
        mesh,
        material: 1,
        pose: Pose::at(DVec3::ZERO),
        reference_point_local_m: DVec3::ZERO,
        segments,
    }
}

pub(super) fn config(dt_s: Option<f64>, gravity: DVec3, skin_m: f64) -> SimConfig {
    SimConfig {
        dt_s,
        gravity_m_per_s2: gravity,
        skin_m,
        max_speed_m_per_s: 1e3,
        ..SimConfig::default()
    }
}

pub(super) fn floor_wall() -> Wall {
    Wall::plane("floor", DVec3::ZERO, DVec3::Z, 1)
}

/// The same sphere on an analytic plane and on a mesh plate lying in that
/// plane (the plate's local z = 0 placed by `pose`; the wall is its image).
pub(super) fn plane_and_mesh(
    cfg: &SimConfig,
    table: &MaterialTable,
    sphere: SphereSpec,
    mesh: TriangleMesh,
    pose: Pose,
    wall: Wall,
    segments: Vec<MotionSegment>,
) -> (Simulation, Simulation) {
    let plane = Simulation::from_scene(
        cfg.clone(),
        table.clone(),
        Scene {
            spheres: vec![sphere],
            walls: vec![wall],
            ..Scene::default()
        },
    )
    .expect("valid plane scene");
    let mesh = Simulation::from_scene(
        cfg.clone(),
        table.clone(),
        Scene {
            spheres: vec![sphere],
            tools: vec![ToolSpec {
                pose,
                ..plate_tool(mesh, segments)
            }],
            ..Scene::default()
        },
    )
    .expect("valid mesh scene");
    (plane, mesh)
}

/// Per-step record of a plane run and a mesh run side by side.
#[derive(Default)]
pub(super) struct Comparison {
    /// max |ΔF_n|, max |F_n,plane|
    pub(super) normal_diff_n: f64,
    pub(super) normal_peak_n: f64,
    /// max |ΔF_t| (vector), max |F_t,plane|
    pub(super) tangential_diff_n: f64,
    pub(super) tangential_peak_n: f64,
    /// most tool contacts in one step, steps with at least one tool contact
    pub(super) max_contacts: u32,
    pub(super) steps_in_contact: usize,
}

impl Comparison {
    /// `n`: the surface normal (world).
    pub(super) fn sample(&mut self, plane: &Simulation, mesh: &Simulation, n: DVec3) {
        let fp = plane.wall_force_n[0];
        let load = mesh.tools[0].load;
        let fm = load.force_n;
        let (np, nm) = (fp.dot(n), fm.dot(n));
        self.normal_diff_n = self.normal_diff_n.max((nm - np).abs());
        self.normal_peak_n = self.normal_peak_n.max(np.abs());
        let (tp, tm) = (fp - np * n, fm - nm * n);
        self.tangential_diff_n = self.tangential_diff_n.max((tm - tp).length());
        self.tangential_peak_n = self.tangential_peak_n.max(tp.length());
        self.max_contacts = self.max_contacts.max(load.contacts);
        self.steps_in_contact += (load.contacts > 0) as usize;
    }
}

pub(super) fn sphere_mass(rho: f64, r: f64) -> f64 {
    rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// Hertz overlap that carries `load_n` (4/3 E* √R δ^{3/2} = load).
pub(super) fn equilibrium_overlap(e_star: f64, r: f64, load_n: f64) -> f64 {
    (3.0 * load_n / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0)
}
