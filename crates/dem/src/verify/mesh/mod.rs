//! Triangle-mesh tool checks through the engine: a sphere bouncing on a flat
//! mesh plate against the same bounce on an analytic plane (face, edge and
//! vertex impacts), a sphere rolling across shared edges and vertices of a
//! coplanar mesh (no double contact, force and tangential history identical to
//! the plane), a sphere accelerated by friction on a translating plate (slip
//! acceleration μg, stick time 2V/(7μg), rolling speed 2V/7; same forces as a
//! plane "belt" wall), EDEM's rolling torque through a mesh, loads per named
//! part and torque about the reference point, and the momentum balance of a bed
//! of spheres and clumps ploughed (or stirred) by a moving tool.
//!
//! The mesh-vs-plane comparisons run the two scenes step by step and compare
//! the force ON the surface each step (`wall_force_n[0]` for the plane,
//! `tools[0].load.force_n` for the mesh): max |F_mesh − F_plane| over the run
//! divided by the peak |F_plane|. A lost tangential history, a double contact
//! or a wrong normal shows up as a difference of order one.
//!
//! One file per kind of check: `plane` (the mesh against the plane: bounce,
//! shared edges and vertices), `moving_plate`, `rolling` (rolling torque),
//! `part_loads` and `ploughing` (the momentum balance on the ploughing bed,
//! which `verify::scenes` builds).

use glam::DVec3;

use geometry::TriangleMesh;

use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{Scene, SimConfig, Simulation};
use crate::tool::{MotionSegment, Pose, ToolSpec};
use crate::wall::Wall;

mod moving_plate;
mod part_loads;
mod plane;
mod ploughing;
mod rolling;

pub(super) use moving_plate::mesh_moving_plate;
pub(super) use part_loads::mesh_part_loads;
pub(super) use plane::{mesh_plane_bounce, mesh_shared_edges};
pub(super) use ploughing::momentum_tools;
pub(super) use rolling::mesh_rolling_friction;

/// Sphere material 0, plate/tool material 1 (finite steel: the same pair for plane and mesh).
fn sphere_and_steel(e: f64, mu: f64) -> MaterialTable {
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
fn plate(half_m: f64, cells: u32) -> TriangleMesh {
    TriangleMesh::rectangular_plate(
        DVec3::new(-half_m, -half_m, 0.0),
        DVec3::new(2.0 * half_m, 0.0, 0.0),
        DVec3::new(0.0, 2.0 * half_m, 0.0),
        cells,
        cells,
    )
    .expect("valid plate")
}

fn plate_tool(mesh: TriangleMesh, segments: Vec<MotionSegment>) -> ToolSpec {
    ToolSpec {
        name: "plate".into(),
        mesh,
        material: 1,
        pose: Pose::at(DVec3::ZERO),
        reference_point_local_m: DVec3::ZERO,
        segments,
    }
}

fn config(dt_s: Option<f64>, gravity: DVec3, skin_m: f64) -> SimConfig {
    SimConfig {
        dt_s,
        gravity_m_per_s2: gravity,
        skin_m,
        max_speed_m_per_s: 1e3,
        ..SimConfig::default()
    }
}

fn floor_wall() -> Wall {
    Wall::plane("floor", DVec3::ZERO, DVec3::Z, 1)
}

/// The same sphere on an analytic plane and on a mesh plate lying in that
/// plane (the plate's local z = 0 placed by `pose`; the wall is its image).
fn plane_and_mesh(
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
struct Comparison {
    /// max |ΔF_n|, max |F_n,plane|
    normal_diff_n: f64,
    normal_peak_n: f64,
    /// max |ΔF_t| (vector), max |F_t,plane|
    tangential_diff_n: f64,
    tangential_peak_n: f64,
    /// most tool contacts in one step, steps with at least one tool contact
    max_contacts: u32,
    steps_in_contact: usize,
}

impl Comparison {
    /// `n`: the surface normal (world).
    fn sample(&mut self, plane: &Simulation, mesh: &Simulation, n: DVec3) {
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

fn sphere_mass(rho: f64, r: f64) -> f64 {
    rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// Hertz overlap that carries `load_n` (4/3 E* √R δ^{3/2} = load).
fn equilibrium_overlap(e_star: f64, r: f64, load_n: f64) -> f64 {
    (3.0 * load_n / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0)
}
