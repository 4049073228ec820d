//! Triangle-mesh tool checks through the engine (dem-reference.md §5.2 items
//! 5–6): a sphere bouncing on a flat mesh plate against the same bounce on an
//! analytic plane (face, edge and vertex impacts), a sphere rolling across
//! shared edges and vertices of a coplanar mesh (no double contact, force and
//! tangential history identical to the plane), a sphere accelerated by
//! friction on a translating plate (slip acceleration μg, stick time
//! 2V/(7μg), rolling speed 2V/7; same forces as a plane "belt" wall), EDEM's
//! rolling torque through a mesh, loads per named part and torque about the
//! reference point, and the momentum balance of a bed of spheres and clumps
//! ploughed (or stirred) by a moving tool.
//!
//! The mesh-vs-plane comparisons run the two scenes step by step and compare
//! the force ON the surface each step (`wall_force_n[0]` for the plane,
//! `tools[0].load.force_n` for the mesh): max |F_mesh − F_plane| over the run
//! divided by the peak |F_plane|. A lost tangential history, a double contact
//! or a wrong normal shows up as a difference of order one.

use glam::{DQuat, DVec3};
use rand::RngExt;
use rand::SeedableRng;

use geometry::{ClumpTemplate, Feature, MeshContactScratch, TriangleMesh};

use super::Check;
use crate::clump::ClumpSpec;
use crate::material::{Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{Scene, SimConfig, Simulation};
use crate::tool::{Axis, MotionSegment, Pose, ToolSpec};
use crate::wall::{box_walls, Wall};

/// Seed of the random parts of the ploughing scene (lattice jitter, clump orientations).
pub const SEED: u64 = 20261213;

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

/// A sphere bouncing (zero gravity, normal impact at 1 m/s, e = 0.5) on a
/// static plate of 4 × 4 cells at a face interior, an edge and two vertices
/// (valence 4 and 8), against the plane.
pub fn mesh_plane_bounce() -> Vec<Check> {
    let (e, r, v) = (0.5, 0.01, 1.0);
    let table = sphere_and_steel(e, 0.3);
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let (_, _, tc) = super::impact::hertz_impact(pp.effective_modulus_pa, r, m, v);
    let dt = tc / 1000.0;
    // first touch inside a step, not at a step boundary: with gap = 3 v dt the
    // overlap after three steps is ±1e-18 m by rounding, and the Hertz dashpot
    // (∝ δ^{1/4} δ̇) turns that into a force of 2e-4 of the peak in one run and
    // none in the other (seen with the tilted pose)
    let gap = 3.37 * v * dt;
    let steps = ((gap / v + 1.5 * tc) / dt).ceil() as u64;
    let cfg = config(Some(dt), DVec3::ZERO, 0.1 * r);
    // plate [−0.05, 0.05]², cell 25 mm: vertex (0, 0) and (0.025, 0); the last
    // case places the plate by a rotated and translated pose (plane normal q·z)
    let tilted = Pose {
        position_m: DVec3::new(0.01, -0.02, 0.03),
        orientation: DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.5),
    };
    let mut rows = Vec::new();
    for (label, x, y, pose) in [
        ("face", 0.0123, 0.0071, Pose::at(DVec3::ZERO)),
        ("edge", 0.0125, 0.0, Pose::at(DVec3::ZERO)),
        ("vertex_a", 0.0, 0.0, Pose::at(DVec3::ZERO)),
        ("vertex_b", 0.025, 0.0, Pose::at(DVec3::ZERO)),
        ("tilted_pose_face", 0.0123, 0.0071, tilted),
        ("tilted_pose_vertex", 0.025, 0.0, tilted),
    ] {
        let normal = pose.orientation * DVec3::Z;
        let s = SphereSpec {
            velocity_m_per_s: -normal * v,
            ..SphereSpec::at(pose.to_world(DVec3::new(x, y, r + gap)), r, 0)
        };
        let wall = Wall::plane("floor", pose.position_m, normal, 1);
        let (mut plane, mut mesh) =
            plane_and_mesh(&cfg, &table, s, plate(0.05, 4), pose, wall, vec![]);
        let mut cmp = Comparison::default();
        cmp.sample(&plane, &mesh, normal);
        for _ in 0..steps {
            plane.step_once().expect("stable plane bounce");
            mesh.step_once().expect("stable mesh bounce");
            cmp.sample(&plane, &mesh, normal);
        }
        let e_plane = plane.particles.velocity_m_per_s[0].dot(normal) / v;
        let e_mesh = mesh.particles.velocity_m_per_s[0].dot(normal) / v;
        let n = format!("mesh_plane_bounce_{label}");
        rows.push(Check::abs(
            &format!("{n}_force_history"),
            "max_k |F_n,mesh − F_n,plane| / max_k F_n,plane over the bounce (4×4-cell plate)",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ));
        rows.push(Check::rel(
            &format!("{n}_restitution_vs_plane"),
            "rebound ratio on the mesh / rebound ratio on the plane",
            "1",
            e_plane,
            e_mesh,
            1e-6,
        ));
        rows.push(Check::abs(
            &format!("{n}_restitution"),
            "rebound restitution on the mesh (input e = 0.5)",
            "1",
            e,
            e_mesh,
            1e-3,
        ));
        rows.push(Check::abs(
            &format!("{n}_max_contacts"),
            "most sphere–tool contacts in one step (1: no double count)",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ));
    }
    rows
}

/// Where along the run the mesh contact sat: distinct owning triangles, and
/// samples whose closest point is on an edge or on a vertex.
#[derive(Default)]
struct FeatureTally {
    triangles: Vec<u32>,
    edge_samples: usize,
    vertex_samples: usize,
}

impl FeatureTally {
    fn sample(&mut self, mesh: &Simulation, scratch: &mut MeshContactScratch) {
        let t = &mesh.tools[0];
        let x = t.pose.to_local(mesh.particles.position_m[0]);
        let mut found = Vec::new();
        t.collider()
            .sphere_contacts(x, mesh.particles.radius_m[0], 0.0, scratch, &mut found);
        for c in &found {
            if !self.triangles.contains(&c.triangle) {
                self.triangles.push(c.triangle);
            }
            match c.feature {
                Feature::Face => {}
                Feature::Edge(_) => self.edge_samples += 1,
                Feature::Vertex(_) => self.vertex_samples += 1,
            }
        }
    }
}

/// A sphere in contact throughout on a plate of 40 × 40 cells (2.5 mm, the
/// sphere radius is 10 mm), against the plane: rolling from rest under a
/// gravity tilted 20° along the path (the static tangential spring then
/// carries 2/7 m g sin θ across every edge and vertex), on a path through
/// vertices at slope 1/2 and along the shared diagonals; and sliding into
/// rolling (horizontal plate, v₀ = 0.3 m/s, no spin).
pub fn mesh_shared_edges() -> Vec<Check> {
    let (e, mu, r, g) = (0.5, 0.5, 0.01, 9.81);
    let table = sphere_and_steel(e, mu);
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let h = 0.1 / 40.0;
    let theta = 20.0f64.to_radians();
    let mut rows = Vec::new();
    let cases: [(&str, DVec3, DVec3, bool); 3] = [
        (
            "rolling_oblique",
            DVec3::new(-16.0 * h, -18.0 * h, 0.0),
            DVec3::new(2.0, 1.0, 0.0).normalize(),
            true,
        ),
        (
            "rolling_diagonal",
            DVec3::new(-16.0 * h, -16.0 * h, 0.0),
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            true,
        ),
        (
            "sliding_oblique",
            DVec3::new(-16.0 * h, -18.0 * h, 0.0),
            DVec3::new(2.0, 1.0, 0.0).normalize(),
            false,
        ),
    ];
    for (label, start, dir, tilted) in cases {
        let (gravity, normal_load, v0) = if tilted {
            (
                (dir * theta.sin() - DVec3::Z * theta.cos()) * g,
                m * g * theta.cos(),
                DVec3::ZERO,
            )
        } else {
            (-DVec3::Z * g, m * g, dir * 0.3)
        };
        let delta = equilibrium_overlap(pp.effective_modulus_pa, r, normal_load);
        let s = SphereSpec {
            velocity_m_per_s: v0,
            ..SphereSpec::at(start + DVec3::Z * (r - delta), r, 0)
        };
        let cfg = config(None, gravity, 0.05 * r);
        let (mut plane, mut mesh) = plane_and_mesh(
            &cfg,
            &table,
            s,
            plate(0.05, 40),
            Pose::at(DVec3::ZERO),
            floor_wall(),
            vec![],
        );
        let dt = plane.dt_s;
        let duration = if tilted { 0.12 } else { 0.08 };
        let steps = (duration / dt).ceil() as u64;
        let mut cmp = Comparison::default();
        let mut tally = FeatureTally::default();
        let mut scratch = MeshContactScratch::default();
        cmp.sample(&plane, &mesh, DVec3::Z);
        tally.sample(&mesh, &mut scratch);
        // rolling acceleration along the path over the second half (stick reached)
        let mut mid: Option<(f64, f64)> = None;
        for k in 0..steps {
            plane.step_once().expect("stable plane roll");
            mesh.step_once().expect("stable mesh roll");
            cmp.sample(&plane, &mesh, DVec3::Z);
            tally.sample(&mesh, &mut scratch);
            if k == steps / 2 {
                mid = Some((mesh.time_s, mesh.particles.velocity_m_per_s[0].dot(dir)));
            }
        }
        let n = format!("mesh_shared_edges_{label}");
        let total = steps as f64 + 1.0;
        rows.push(Check::abs(
            &format!("{n}_max_contacts"),
            "most sphere–tool contacts in one step (1: shared edges/vertices never double-counted)",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ));
        rows.push(Check::abs(
            &format!("{n}_steps_in_contact"),
            "fraction of steps with a sphere–tool contact (the sphere never loses the mesh)",
            "1",
            1.0,
            cmp.steps_in_contact as f64 / total,
            0.0,
        ));
        rows.push(Check::abs(
            &format!("{n}_normal_force"),
            "max_k |F_n,mesh − F_n,plane| / max_k F_n,plane (no force jump at edges/vertices)",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ));
        rows.push(Check::abs(
            &format!("{n}_friction_force"),
            "max_k |F_t,mesh − F_t,plane| / max_k |F_t,plane| (tangential history survives the crossings)",
            "1",
            0.0,
            cmp.tangential_diff_n / cmp.tangential_peak_n,
            1e-6,
        ));
        // the path really crossed shared features: several triangles, edge and vertex samples
        rows.push(Check::abs(
            &format!("{n}_crossings_present"),
            &format!(
                "1 if the contact crossed into ≥ 6 triangles and sat on a shared edge or vertex at some step (here {} triangles, {} edge and {} vertex samples)",
                tally.triangles.len(),
                tally.edge_samples,
                tally.vertex_samples
            ),
            "1",
            1.0,
            (tally.triangles.len() >= 6 && tally.edge_samples + tally.vertex_samples > 0) as u8
                as f64,
            0.0,
        ));
        if tilted {
            let (t1, v1) = mid.expect("mid-run sample");
            let a = (mesh.particles.velocity_m_per_s[0].dot(dir) - v1) / (mesh.time_s - t1);
            rows.push(Check::rel(
                &format!("{n}_rolling_acceleration"),
                "acceleration along the path on the mesh, second half = 5/7 g sin θ (rolling, tan θ < 3.5 μ)",
                "m/s2",
                5.0 / 7.0 * g * theta.sin(),
                a,
                0.01,
            ));
        } else {
            let v = mesh.particles.velocity_m_per_s[0].dot(dir);
            rows.push(Check::rel(
                &format!("{n}_rolling_speed"),
                "speed after sliding into rolling on the mesh = 5/7 v0",
                "m/s",
                5.0 / 7.0 * 0.3,
                v,
                0.01,
            ));
        }
    }
    rows
}

/// A sphere at rest on a plate that translates at V = 0.5 m/s along x from
/// t = 0 (μ = 0.3, gravity −z). Slip: friction μ m g on the sphere, so
/// v(t) = μ g t and, from the angular impulse R·μ m g t = (2/5) m R² ω,
/// ω(t) = (5/2) μ g t/R; the contact point moves at v + Rω = (7/2) μ g t and
/// reaches the plate speed at t* = 2V/(7 μ g), when the centre moves at 2V/7
/// and the sphere rolls on the plate without slip (no force afterwards).
pub fn mesh_moving_plate() -> Vec<Check> {
    let (e, mu, r, g, speed) = (0.5, 0.3, 0.01, 9.81, 0.5);
    let table = sphere_and_steel(e, mu);
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let delta = equilibrium_overlap(pp.effective_modulus_pa, r, m * g);
    let s = SphereSpec::at(DVec3::new(0.0, 0.0, r - delta), r, 0);
    let cfg = config(None, -DVec3::Z * g, 0.05 * r);
    let t_stick = 2.0 * speed / (7.0 * mu * g);
    // plate [−0.2, 0.05] × [−0.05, 0.05] moving +x: the sphere stays on it
    let mesh = TriangleMesh::rectangular_plate(
        DVec3::new(-0.2, -0.05, 0.0),
        DVec3::new(0.25, 0.0, 0.0),
        DVec3::new(0.0, 0.1, 0.0),
        50,
        20,
    )
    .expect("valid plate");
    // the same on a plane wall whose surface moves at V (a belt): same forces
    let belt = Wall {
        velocity_m_per_s: DVec3::X * speed,
        ..floor_wall()
    };
    let (mut plane, mut sim) = plane_and_mesh(
        &cfg,
        &table,
        s,
        mesh,
        Pose::at(DVec3::ZERO),
        belt,
        vec![MotionSegment::translate_for(DVec3::X * speed, 1.0)],
    );
    let mut cmp = Comparison::default();
    cmp.sample(&plane, &sim, DVec3::Z);
    let slip = |sim: &Simulation| {
        let p = &sim.particles;
        let vcp = p.velocity_m_per_s[0] + p.angular_velocity_rad_per_s[0].cross(-r * DVec3::Z);
        speed - vcp.x
    };
    let (t1, t2) = (0.2 * t_stick, 0.8 * t_stick);
    let (mut v1, mut v2) = (None, None);
    let mut stick: Option<f64> = None;
    let mut prev = (sim.time_s, slip(&sim));
    let end = 3.0 * t_stick;
    while sim.time_s < end {
        sim.step_once().expect("stable moving plate");
        plane.step_once().expect("stable belt");
        cmp.sample(&plane, &sim, DVec3::Z);
        let now = (sim.time_s, slip(&sim));
        if v1.is_none() && now.0 >= t1 {
            v1 = Some((now.0, sim.particles.velocity_m_per_s[0].x));
        }
        if v2.is_none() && now.0 >= t2 {
            v2 = Some((now.0, sim.particles.velocity_m_per_s[0].x));
        }
        if stick.is_none() && now.1 <= 0.0 {
            stick = Some(prev.0 + (now.0 - prev.0) * prev.1 / (prev.1 - now.1));
        }
        prev = now;
    }
    let ((ta, va), (tb, vb)) = (v1.expect("sample 1"), v2.expect("sample 2"));
    vec![
        Check::rel(
            "mesh_moving_plate_slip_acceleration",
            "sphere acceleration while slipping on the translating plate = mu g",
            "m/s2",
            mu * g,
            (vb - va) / (tb - ta),
            0.01,
        ),
        Check::rel(
            "mesh_moving_plate_stick_time",
            "time until the contact point moves with the plate = 2V/(7 mu g)",
            "s",
            t_stick,
            stick.unwrap_or(f64::NAN),
            0.01,
        ),
        Check::abs(
            "mesh_moving_plate_final_slip",
            "|V − v_contact| / V at 3 t* (rolling on the plate, no slip)",
            "1",
            0.0,
            slip(&sim).abs() / speed,
            1e-3,
        ),
        Check::rel(
            "mesh_moving_plate_final_speed",
            "centre speed at 3 t* = 2V/7 (rolling without slip on the plate)",
            "m/s",
            2.0 / 7.0 * speed,
            sim.particles.velocity_m_per_s[0].x,
            0.01,
        ),
        Check::abs(
            "mesh_moving_plate_normal_force_vs_belt",
            "max_k |F_n,plate − F_n,belt| / max_k F_n,belt (plane wall with surface velocity V)",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ),
        Check::abs(
            "mesh_moving_plate_friction_force_vs_belt",
            "max_k |F_t,plate − F_t,belt| / max_k |F_t,belt|",
            "1",
            0.0,
            cmp.tangential_diff_n / cmp.tangential_peak_n,
            1e-6,
        ),
        Check::abs(
            "mesh_moving_plate_max_contacts",
            "most sphere–tool contacts in one step while the plate moves under the sphere",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ),
    ]
}

/// A bed for the tool checks: a jittered lattice of 5-mm spheres on the floor
/// of an open box (0.24 × 0.10 m), a layer of two- and three-sphere clumps
/// above it, and a box tool (0.02 × 0.08 × 0.06 m) moving with `segments`
/// from its start at x = 0.0155..0.0355 (no particle starts within 2 mm of it). Soil-like
/// particles (E = 1e7 Pa), steel walls and tool, e = 0.5, μ = 0.5.
pub(crate) fn ploughing_scene(
    segments: Vec<MotionSegment>,
    tool_z_m: f64,
    reference_point_local_m: DVec3,
) -> Simulation {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(SEED);
    let r = 0.005;
    let inter = Interaction {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: 0.0,
    };
    let table = MaterialTable::new(
        vec![
            Material::new("soil_like", 2500.0, 1e7, 0.3),
            Material::new("steel", 7850.0, 2e11, 0.3),
        ],
        inter,
    );
    let (lo, hi) = (DVec3::ZERO, DVec3::new(0.24, 0.10, 0.20));
    // front face 7.5 mm before the centres of the lattice column at x = 43 mm:
    // that column is kept and touched within a few mm of travel
    let tool_lo = DVec3::new(0.0155, 0.01, tool_z_m);
    let tool_size = DVec3::new(0.02, 0.08, 0.06);
    let clear = |x: DVec3, reach: f64| {
        let d = (tool_lo - x)
            .max(x - (tool_lo + tool_size))
            .max(DVec3::ZERO);
        d.length() > reach + 0.002
    };
    let mut spheres = Vec::new();
    for k in 0..3 {
        for j in 0..7 {
            for i in 0..19 {
                let jitter = DVec3::new(
                    rng.random_range(-0.5e-3..0.5e-3),
                    rng.random_range(-0.5e-3..0.5e-3),
                    rng.random_range(0.0..0.4e-3),
                );
                let x = DVec3::new(
                    0.007 + 0.012 * i as f64,
                    0.008 + 0.012 * j as f64,
                    0.0055 + 0.012 * k as f64,
                ) + jitter;
                if clear(x, r) {
                    spheres.push(SphereSpec::at(x, r, 0));
                }
            }
        }
    }
    let templates = vec![
        ClumpTemplate::new(&[
            (DVec3::new(-3.5e-3, 0.0, 0.0), r),
            (DVec3::new(3.5e-3, 0.0, 0.0), r),
        ])
        .expect("valid two-sphere template"),
        ClumpTemplate::new(&[
            (DVec3::ZERO, r),
            (DVec3::new(5e-3, 0.0, 0.0), 0.8 * r),
            (DVec3::new(0.0, 4e-3, 2e-3), 0.7 * r),
        ])
        .expect("valid three-sphere template"),
    ];
    let mut clumps = Vec::new();
    for j in 0..3 {
        for i in 0..9 {
            let x = DVec3::new(0.012 + 0.025 * i as f64, 0.02 + 0.03 * j as f64, 0.047);
            let t = (i + j) % 2;
            if !clear(x, templates[t].bounding_radius_m) {
                continue;
            }
            let q = DQuat::from_euler(
                glam::EulerRot::ZYX,
                rng.random_range(0.0..std::f64::consts::TAU),
                rng.random_range(-1.5..1.5),
                rng.random_range(0.0..std::f64::consts::TAU),
            );
            clumps.push(ClumpSpec {
                velocity_m_per_s: DVec3::new(0.0, 0.0, -0.5),
                ..ClumpSpec::at(t, x, q, 0)
            });
        }
    }
    let tool = ToolSpec {
        name: "blade".into(),
        mesh: TriangleMesh::axis_aligned_box(DVec3::ZERO, tool_size).expect("valid box"),
        material: 1,
        pose: Pose::at(tool_lo),
        reference_point_local_m,
        segments,
    };
    let cfg = SimConfig {
        skin_m: 0.2 * r,
        ..SimConfig::default()
    };
    Simulation::from_scene(
        cfg,
        table,
        Scene {
            spheres,
            clump_templates: templates,
            clumps,
            walls: box_walls(lo, hi, 1, true),
            tools: vec![tool],
        },
    )
    .expect("valid ploughing scene")
}

/// Momentum balance with a tool ploughing a bed of spheres and clumps:
/// velocity Verlet gives p_{n+1} = p_n + dt/2 (F_n + F_{n+1}) exactly (up to
/// rounding) for the external force F = M g + Σ walls − Σ tools, so over any
/// interval Δp = trapezoidal impulse. Error scale: |J_gravity| + |J_walls| + |J_tools|.
/// Two motions: ploughing (translation at 0.5 m/s) and turning in place about
/// the tool's centre at 3 rad/s about z (rows `momentum_tools_rotating_*`; it
/// sweeps 0.3 rad, as far as it can without running into the x_min wall, and
/// touches no clump).
pub fn momentum_tools() -> Vec<Check> {
    let centre = DVec3::new(0.01, 0.04, 0.03);
    let mut rows = momentum_rows(
        "momentum_tools",
        ploughing_scene(
            vec![MotionSegment::translate_until(DVec3::X * 0.5, Axis::X, 0.2)],
            0.004,
            DVec3::ZERO,
        ),
        true,
    );
    rows.extend(momentum_rows(
        "momentum_tools_rotating",
        ploughing_scene(
            vec![MotionSegment {
                linear_velocity_m_per_s: DVec3::ZERO,
                angular_velocity_rad_per_s: DVec3::Z * 3.0,
                end: crate::tool::SegmentEnd::Duration { seconds: 1.0 },
            }],
            0.004,
            centre,
        ),
        false,
    ));
    rows
}

/// Balance rows of one run of 1200 steps (0.1 s) of a ploughing scene.
fn momentum_rows(prefix: &str, mut sim: Simulation, need_clump: bool) -> Vec<Check> {
    let dt = sim.dt_s;
    let steps = 1200usize;
    let mut p = vec![sim.momentum_kg_m_per_s()];
    let mut parts = vec![(
        sim.total_mass_kg() * sim.config.gravity_m_per_s2,
        -sim.wall_force_n.iter().copied().sum::<DVec3>(),
        -sim.tools[0].load.force_n,
    )];
    let mut tool_contact_steps = 0usize;
    let mut clump_tool_contact = false;
    for _ in 0..steps {
        sim.step_once().expect("stable ploughing");
        p.push(sim.momentum_kg_m_per_s());
        parts.push((
            sim.total_mass_kg() * sim.config.gravity_m_per_s2,
            -sim.wall_force_n.iter().copied().sum::<DVec3>(),
            -sim.tools[0].load.force_n,
        ));
        tool_contact_steps += (sim.tools[0].load.contacts > 0) as usize;
        // a clump member touching the tool: its candidate entry is a member sphere in contact
        if !clump_tool_contact {
            let tool = &sim.tools[0];
            clump_tool_contact = tool.history.iter().any(|h| {
                let k = sim.index_of(h.particle_id);
                sim.particles.clump[k] != crate::clump::NO_CLUMP
            });
        }
    }
    let mut rows = Vec::new();
    for (label, a, b) in [("whole", 0usize, steps), ("window", 300, 900)] {
        let (mut jg, mut jw, mut jt) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
        for n in a..b {
            jg += 0.5 * dt * (parts[n].0 + parts[n + 1].0);
            jw += 0.5 * dt * (parts[n].1 + parts[n + 1].1);
            jt += 0.5 * dt * (parts[n].2 + parts[n + 1].2);
        }
        let dp = p[b] - p[a];
        let scale = jg.length() + jw.length() + jt.length();
        rows.push(Check::abs(
            &format!("{prefix}_{label}"),
            &format!(
                "|Δp − (J_gravity + J_walls − J_tools)| / (|J_g|+|J_w|+|J_t|), steps {a}..{b}"
            ),
            "1",
            0.0,
            (dp - (jg + jw + jt)).length() / scale,
            1e-9,
        ));
        if label == "window" {
            rows.push(Check::abs(
                &format!("{prefix}_tool_impulse_significant"),
                &format!(
                    "1 if |J_tools| > 1e-6 of the error scale in the window, 1000 × the tolerance, so a lost tool impulse fails the balance (here {:.2e})",
                    jt.length() / scale
                ),
                "1",
                1.0,
                (jt.length() > 1e-6 * scale) as u8 as f64,
                0.0,
            ));
        }
    }
    rows.push(Check::abs(
        &format!("{prefix}_contacts_present"),
        &format!(
            "1 if the tool touched particles in ≥ 10 % of the steps (here {tool_contact_steps} of {steps}){} (here {clump_tool_contact})",
            if need_clump { " and a clump member among them" } else { "; clump members touched" }
        ),
        "1",
        1.0,
        (tool_contact_steps * 10 >= steps && (clump_tool_contact || !need_clump)) as u8 as f64,
        0.0,
    ));
    rows
}

/// Descend 3 mm at 0.3 m/s (from z = 7 mm), then advance at 0.5 m/s until x = 0.15 m (the
/// schedule of the determinism checks, see `verify::clump`).
pub(crate) fn descend_then_advance() -> Vec<MotionSegment> {
    vec![
        MotionSegment::translate_until(DVec3::new(0.0, 0.0, -0.3), Axis::Z, 0.004),
        MotionSegment::translate_until(DVec3::new(0.5, 0.0, 0.0), Axis::X, 0.15),
    ]
}

/// EDEM's constant rolling torque through a mesh: a sphere rolling without
/// slip (v0 = 0.3 m/s, ω = ẑ × v0/R) on the 40 × 40-cell plate and on the
/// plane (μ_r = 0.05). The torque μ_r F_n (R − δ) against ω gives
/// I dω/dt = −R f − M and m dv/dt = f with v = Rω, so the centre decelerates
/// at μ_r g (1 − δ/R)/1.4; velocity and spin must follow the plane run.
pub fn mesh_rolling_friction() -> Vec<Check> {
    let (e, mu, mu_r, r, g, v0) = (0.5, 0.5, 0.05, 0.01, 9.81, 0.3);
    let mut table = sphere_and_steel(e, mu);
    table.set_interaction(
        0,
        1,
        Interaction {
            restitution: e,
            friction: mu,
            rolling_friction: mu_r,
            surface_energy_j_per_m2: 0.0,
        },
    );
    let pp = *table.pair(0, 1);
    let m = sphere_mass(2500.0, r);
    let delta = equilibrium_overlap(pp.effective_modulus_pa, r, m * g);
    let h = 0.1 / 40.0;
    let dir = DVec3::new(2.0, 1.0, 0.0).normalize();
    let v = dir * v0;
    let s = SphereSpec {
        velocity_m_per_s: v,
        angular_velocity_rad_per_s: DVec3::Z.cross(v) / r,
        ..SphereSpec::at(DVec3::new(-16.0 * h, -18.0 * h, r - delta), r, 0)
    };
    let cfg = config(None, -DVec3::Z * g, 0.05 * r);
    let (mut plane, mut mesh) = plane_and_mesh(
        &cfg,
        &table,
        s,
        plate(0.05, 40),
        Pose::at(DVec3::ZERO),
        floor_wall(),
        vec![],
    );
    let steps = (0.1 / plane.dt_s).ceil() as u64;
    let mut cmp = Comparison::default();
    let (mut dv, mut dw) = (0.0f64, 0.0f64);
    let mut first: Option<(f64, f64)> = None;
    for k in 0..steps {
        plane.step_once().expect("stable plane rolling");
        mesh.step_once().expect("stable mesh rolling");
        cmp.sample(&plane, &mesh, DVec3::Z);
        let (a, b) = (&plane.particles, &mesh.particles);
        dv = dv.max((a.velocity_m_per_s[0] - b.velocity_m_per_s[0]).length() / v0);
        dw = dw.max(
            (a.angular_velocity_rad_per_s[0] - b.angular_velocity_rad_per_s[0]).length() * r / v0,
        );
        if k == steps / 5 {
            first = Some((mesh.time_s, b.velocity_m_per_s[0].dot(dir)));
        }
    }
    let (t1, v1) = first.expect("early sample");
    let decel = (v1 - mesh.particles.velocity_m_per_s[0].dot(dir)) / (mesh.time_s - t1);
    vec![
        Check::rel(
            "mesh_rolling_friction_deceleration",
            "rolling deceleration on the mesh (EDEM constant torque) = mu_r g (1 − δ/R)/1.4",
            "m/s2",
            mu_r * g * (1.0 - delta / r) / 1.4,
            decel,
            0.01,
        ),
        Check::abs(
            "mesh_rolling_friction_velocity_vs_plane",
            "max_k |v_mesh − v_plane| / v0 over 0.1 s",
            "1",
            0.0,
            dv,
            1e-6,
        ),
        Check::abs(
            "mesh_rolling_friction_spin_vs_plane",
            "max_k |ω_mesh − ω_plane| R / v0 over 0.1 s",
            "1",
            0.0,
            dw,
            1e-6,
        ),
        Check::abs(
            "mesh_rolling_friction_normal_force",
            "max_k |F_n,mesh − F_n,plane| / max_k F_n,plane",
            "1",
            0.0,
            cmp.normal_diff_n / cmp.normal_peak_n,
            1e-6,
        ),
        Check::abs(
            "mesh_rolling_friction_max_contacts",
            "most sphere–tool contacts in one step",
            "1",
            1.0,
            cmp.max_contacts as f64,
            0.0,
        ),
    ]
}

/// Loads per tool part and torque about the reference point: a plate made of
/// two named parts (left x < 0, right x > 0, 4 × 8 cells each) with the
/// reference point at (0.01, 0.02, 0.03); one sphere rests at its Hertz
/// equilibrium on each part (radii 10 and 7 mm). Each part must carry the
/// weight of its own sphere, the parts must sum to the tool load, and the
/// torque must be Σ (contact point − reference) × (−m g ẑ) (gravity −z, 200 steps).
pub fn mesh_part_loads() -> Vec<Check> {
    let (e, mu, g) = (0.5, 0.5, 9.81);
    let table = sphere_and_steel(e, mu);
    let pp = *table.pair(0, 1);
    let half = |x0: f64| {
        TriangleMesh::rectangular_plate(
            DVec3::new(x0, -0.05, 0.0),
            DVec3::new(0.05, 0.0, 0.0),
            DVec3::new(0.0, 0.1, 0.0),
            4,
            8,
        )
        .expect("valid half plate")
    };
    let (left, right) = (half(-0.05), half(0.0));
    let mesh = TriangleMesh::merge_parts(&[("left", &left), ("right", &right)])
        .expect("valid two-part plate");
    let reference = DVec3::new(0.01, 0.02, 0.03);
    let spheres: Vec<SphereSpec> = [(-0.0213, 0.0117, 0.010), (0.0171, -0.0282, 0.007)]
        .iter()
        .map(|&(x, y, r)| {
            let w = sphere_mass(2500.0, r) * g;
            let d = equilibrium_overlap(pp.effective_modulus_pa, r, w);
            SphereSpec::at(DVec3::new(x, y, r - d), r, 0)
        })
        .collect();
    let mut sim = Simulation::from_scene(
        config(None, -DVec3::Z * g, 5e-4),
        table,
        Scene {
            spheres: spheres.clone(),
            tools: vec![ToolSpec {
                reference_point_local_m: reference,
                ..plate_tool(mesh, vec![])
            }],
            ..Scene::default()
        },
    )
    .expect("valid part-load scene");
    sim.run(200).expect("stable resting spheres");
    let t = &sim.tools[0];
    let weight = |k: usize| sphere_mass(2500.0, spheres[k].radius_m) * g;
    let mut expected_torque = DVec3::ZERO;
    for k in 0..spheres.len() {
        let x = sim.particles.position_m[sim.index_of(k as u32)];
        expected_torque += (DVec3::new(x.x, x.y, 0.0) - reference).cross(-DVec3::Z * weight(k));
    }
    let sum: DVec3 = t.part_loads.iter().map(|l| l.force_n).sum();
    let sum_torque: DVec3 = t.part_loads.iter().map(|l| l.torque_nm).sum();
    vec![
        Check::rel(
            "mesh_part_loads_left",
            "downward force on part 'left' = weight of the sphere resting on it",
            "N",
            weight(0),
            -t.part_loads[0].force_n.z,
            1e-6,
        ),
        Check::rel(
            "mesh_part_loads_right",
            "downward force on part 'right' = weight of the sphere resting on it",
            "N",
            weight(1),
            -t.part_loads[1].force_n.z,
            1e-6,
        ),
        Check::abs(
            "mesh_part_loads_sum",
            "|Σ part forces − tool force| + |Σ part torques − tool torque| (relative to the tool's)",
            "1",
            0.0,
            (sum - t.load.force_n).length() / t.load.force_n.length()
                + (sum_torque - t.load.torque_nm).length() / t.load.torque_nm.length(),
            1e-12,
        ),
        Check::abs(
            "mesh_part_loads_torque",
            "|tool torque − Σ (contact point − reference) × (−W ẑ)| / |expected|",
            "1",
            0.0,
            (t.load.torque_nm - expected_torque).length() / expected_torque.length(),
            1e-6,
        ),
        Check::abs(
            "mesh_part_loads_contacts",
            "contacts on (left, right) = (1, 1), encoded 10·left + right",
            "1",
            11.0,
            (10 * t.part_loads[0].contacts + t.part_loads[1].contacts) as f64,
            0.0,
        ),
    ]
}
