//! Clump checks through the engine: a torque-free asymmetric clump conserves
//! angular momentum and kinetic energy, a symmetric one precesses at Euler's
//! rates; clump inertia against an independent column integration; a two-sphere
//! clump dropped axis-vertical on a wall and on a mesh plate rebounds with the
//! input restitution and does not spin; a thrown clump (friction, rolling
//! friction, several members touching) moves the same on a mesh plate as on the
//! plane; checkpoint/restart and thread-count determinism of a scene with
//! clumps and a tool moving mid-schedule.

use glam::{DMat3, DQuat, DVec3};

use geometry::{ClumpTemplate, TriangleMesh};

use super::check::Check;
use crate::checkpoint;
use crate::clump::ClumpSpec;
use crate::material::{Interaction, Material, MaterialTable};
use crate::sim::{Scene, SimConfig, Simulation};
use crate::tool::{Pose, ToolSpec};
use crate::wall::Wall;

/// Four overlapping spheres with no symmetry (all principal moments differ), m.
fn asymmetric_spheres() -> Vec<(DVec3, f64)> {
    vec![
        (DVec3::ZERO, 5e-3),
        (DVec3::new(6e-3, 0.0, 0.0), 4e-3),
        (DVec3::new(0.0, 5e-3, 0.0), 3e-3),
        (DVec3::new(2e-3, 2e-3, 4e-3), 3.5e-3),
    ]
}

fn one_material(e: f64, mu: f64) -> MaterialTable {
    MaterialTable::new(
        vec![
            Material::new("soil_like", 2500.0, 1e8, 0.3),
            Material::new("steel", 7850.0, 2e11, 0.3),
        ],
        Interaction {
            restitution: e,
            friction: mu,
            rolling_friction: 0.0,
            surface_energy_j_per_m2: 0.0,
        },
    )
}

/// One free clump, zero gravity, no walls, dt = 1e-4 s (soft material E = 1e6 Pa,
/// so that is 0.12 of the Rayleigh step of the smallest member: a free body long
/// enough in 10 000 steps to tumble).
fn lone_clump(template: ClumpTemplate, q: DQuat, omega_world: DVec3) -> Simulation {
    let cfg = SimConfig {
        dt_s: Some(1e-4),
        gravity_m_per_s2: DVec3::ZERO,
        ..SimConfig::default()
    };
    let soft = MaterialTable::new(
        vec![Material::new("soft", 2500.0, 1e6, 0.3)],
        Interaction::default(),
    );
    Simulation::from_scene(
        cfg,
        soft,
        Scene {
            clump_templates: vec![template],
            clumps: vec![ClumpSpec {
                angular_velocity_rad_per_s: omega_world,
                ..ClumpSpec::at(0, DVec3::ZERO, q, 0)
            }],
            ..Scene::default()
        },
    )
    .expect("valid lone clump")
}

/// World inertia tensor of clump 0 (from its orientation and principal moments).
fn world_inertia(sim: &Simulation) -> DMat3 {
    let r = DMat3::from_quat(sim.clumps.orientation[0]);
    r * DMat3::from_diagonal(sim.clumps.principal_inertia_kg_m2[0]) * r.transpose()
}

/// Asymmetric clump spun near its intermediate axis (it tumbles: the body-frame
/// spin about that axis reverses) for 10 000 steps with no torque; L and the
/// kinetic energy are recomputed here from the orientation and ω the engine reports.
pub fn clump_torque_free() -> Vec<Check> {
    let tpl = ClumpTemplate::new(&asymmetric_spheres()).expect("valid template");
    let q0 = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.2, 0.7);
    let w_body = DVec3::new(8.0, 30.0, 4.0);
    let mut sim = lone_clump(tpl, q0, q0 * w_body);
    let l_of = |sim: &Simulation| world_inertia(sim) * sim.clumps.angular_velocity_rad_per_s[0];
    let l0 = l_of(&sim);
    let e0 = sim.kinetic_energy_j();
    let e_check0 = 0.5 * sim.clumps.angular_velocity_rad_per_s[0].dot(l0);
    let (mut dl, mut de, mut de_check) = (0.0f64, 0.0f64, 0.0f64);
    let mut flipped = false;
    for _ in 0..10_000 {
        sim.step_once().expect("stable free clump");
        let l = l_of(&sim);
        dl = dl.max((l - l0).length() / l0.length());
        de = de.max((sim.kinetic_energy_j() - e0).abs() / e0);
        let w = sim.clumps.angular_velocity_rad_per_s[0];
        de_check = de_check.max((0.5 * w.dot(l) - e_check0).abs() / e_check0);
        let wb = sim.clumps.orientation[0].inverse() * w;
        flipped |= wb.y < 0.0;
    }
    let m = sim.clumps.principal_inertia_kg_m2[0];
    vec![
        Check::abs(
            "clump_torque_free_angular_momentum",
            "max |L(t) − L0|/|L0|, L = R diag(I) Rᵀ ω from the reported pose, 10 000 steps",
            "1",
            0.0,
            dl,
            1e-6,
        ),
        Check::abs(
            "clump_torque_free_kinetic_energy",
            "max |E(t) − E0|/E0 (engine kinetic_energy_j), 10 000 steps",
            "1",
            0.0,
            de,
            1e-6,
        ),
        Check::abs(
            "clump_torque_free_kinetic_energy_from_pose",
            "max |½ω·Iω − E0|/E0 recomputed from pose and ω, 10 000 steps",
            "1",
            0.0,
            de_check,
            1e-6,
        ),
        Check::abs(
            "clump_torque_free_asymmetric_tumbles",
            "1 if the moments differ by > 10 % and the intermediate-axis spin reverses (non-trivial motion)",
            "1",
            1.0,
            (m.y > 1.1 * m.x && m.z > 1.1 * m.y && flipped) as u8 as f64,
            0.0,
        ),
    ]
}

/// Unwrap an angle sequence into a continuous one.
fn unwrap(prev: f64, a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    prev + (a - prev + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
}

/// Symmetric (two equal spheres) clump, symmetry axis = body x with moment I_a,
/// transverse I_t. Euler: the body-frame ω_⊥ turns about x at
/// Ω_b = (I_a − I_t)/I_t · ω_x; in space the axis turns about L at |L|/I_t.
pub fn clump_precession() -> Vec<Check> {
    let tpl = ClumpTemplate::new(&[
        (DVec3::new(-4e-3, 0.0, 0.0), 5e-3),
        (DVec3::new(4e-3, 0.0, 0.0), 5e-3),
    ])
    .expect("valid dumbbell");
    let q0 = DQuat::from_euler(glam::EulerRot::XYZ, 0.4, 0.1, -0.3);
    let w_body = DVec3::new(40.0, 6.0, 0.0);
    let mut sim = lone_clump(tpl, q0, q0 * w_body);
    let m = sim.clumps.principal_inertia_kg_m2[0];
    let (ia, it) = (m.x, 0.5 * (m.y + m.z));
    let l = world_inertia(&sim) * sim.clumps.angular_velocity_rad_per_s[0];
    let lhat = l.normalize();
    // a fixed frame (u, v) normal to L for the axis angle
    let u = lhat.any_orthonormal_vector();
    let v = lhat.cross(u);
    let body_angle = |sim: &Simulation| {
        let wb = sim.clumps.orientation[0].inverse() * sim.clumps.angular_velocity_rad_per_s[0];
        wb.z.atan2(wb.y)
    };
    let axis_angle = |sim: &Simulation| {
        let a = sim.clumps.orientation[0] * DVec3::X;
        a.dot(v).atan2(a.dot(u))
    };
    let (mut phi_b, mut phi_w) = (body_angle(&sim), axis_angle(&sim));
    let (b0, a0) = (phi_b, phi_w);
    let wx0 = w_body.x;
    let t0 = sim.time_s;
    for _ in 0..10_000 {
        sim.step_once().expect("stable free clump");
        phi_b = unwrap(phi_b, body_angle(&sim));
        phi_w = unwrap(phi_w, axis_angle(&sim));
    }
    let t = sim.time_s - t0;
    vec![
        Check::rel(
            "clump_precession_body_rate",
            "body-frame precession rate of ω about the symmetry axis = (I_a − I_t)/I_t ω_a (Euler)",
            "rad/s",
            (ia - it) / it * wx0,
            (phi_b - b0) / t,
            1e-5,
        ),
        Check::rel(
            "clump_precession_space_rate",
            "precession rate of the symmetry axis about L = |L|/I_t",
            "rad/s",
            l.length() / it,
            (phi_w - a0) / t,
            1e-5,
        ),
    ]
}

/// Mass properties of a union of spheres by column integration: on an N × N
/// grid of (x, y) cell centres the union's z-intervals along the vertical
/// line are exact (merged sphere chords), and ∫1, ∫z, ∫z² over them are exact
/// polynomials; only the (x, y) quadrature (midpoint rule) is approximate.
/// Independent of geometry's z-slicing with Green's theorem. Returns
/// (volume, centre of mass, inertia tensor about the centre of mass), unit density.
fn column_integration(spheres: &[(DVec3, f64)], n: usize) -> (f64, DVec3, DMat3) {
    let lo = spheres
        .iter()
        .map(|&(c, r)| c - DVec3::splat(r))
        .fold(DVec3::splat(f64::INFINITY), DVec3::min);
    let hi = spheres
        .iter()
        .map(|&(c, r)| c + DVec3::splat(r))
        .fold(DVec3::splat(f64::NEG_INFINITY), DVec3::max);
    let (hx, hy) = ((hi.x - lo.x) / n as f64, (hi.y - lo.y) / n as f64);
    let area = hx * hy;
    // moments: 1, x, y, z, xx, yy, zz, xy, xz, yz
    let mut total = [0.0f64; 10];
    let mut chords: Vec<(f64, f64)> = Vec::with_capacity(spheres.len());
    for j in 0..n {
        let y = lo.y + (j as f64 + 0.5) * hy;
        let mut row = [0.0f64; 10];
        for i in 0..n {
            let x = lo.x + (i as f64 + 0.5) * hx;
            chords.clear();
            for &(c, r) in spheres {
                let rho2 = (x - c.x).powi(2) + (y - c.y).powi(2);
                if rho2 < r * r {
                    let h = (r * r - rho2).sqrt();
                    chords.push((c.z - h, c.z + h));
                }
            }
            if chords.is_empty() {
                continue;
            }
            chords.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (mut l0, mut l1, mut l2) = (0.0, 0.0, 0.0);
            let mut cur = chords[0];
            let mut add = |(a, b): (f64, f64)| {
                l0 += b - a;
                l1 += 0.5 * (b * b - a * a);
                l2 += (b * b * b - a * a * a) / 3.0;
            };
            for &c in &chords[1..] {
                if c.0 <= cur.1 {
                    cur.1 = cur.1.max(c.1);
                } else {
                    add(cur);
                    cur = c;
                }
            }
            add(cur);
            row[0] += l0;
            row[1] += x * l0;
            row[2] += y * l0;
            row[3] += l1;
            row[4] += x * x * l0;
            row[5] += y * y * l0;
            row[6] += l2;
            row[7] += x * y * l0;
            row[8] += x * l1;
            row[9] += y * l1;
        }
        for k in 0..10 {
            total[k] += row[k];
        }
    }
    let t = total.map(|v| v * area);
    let vol = t[0];
    let com = DVec3::new(t[1], t[2], t[3]) / vol;
    // second moments about the centre of mass
    let (xx, yy, zz) = (
        t[4] - vol * com.x * com.x,
        t[5] - vol * com.y * com.y,
        t[6] - vol * com.z * com.z,
    );
    let (xy, xz, yz) = (
        t[7] - vol * com.x * com.y,
        t[8] - vol * com.x * com.z,
        t[9] - vol * com.y * com.z,
    );
    let inertia = DMat3::from_cols(
        DVec3::new(yy + zz, -xy, -xz),
        DVec3::new(-xy, xx + zz, -yz),
        DVec3::new(-xz, -yz, xx + yy),
    );
    (vol, com, inertia)
}

/// Clump mass properties the engine uses (geometry's exact slicing via
/// `ClumpTemplate`, times the density in `Simulation`) against the column
/// integration above (1600 × 1600 columns; its own error, measured against
/// 3200 × 3200, is below 1e-5) for a four-sphere and a three-sphere clump.
pub fn clump_inertia() -> Vec<Check> {
    let mut rows = Vec::new();
    let three = vec![
        (DVec3::new(0.0, 0.0, 0.0), 4e-3),
        (DVec3::new(5e-3, 1e-3, 0.0), 4e-3),
        (DVec3::new(2e-3, 4e-3, 1e-3), 3e-3),
    ];
    for (label, spheres) in [("four", asymmetric_spheres()), ("three", three)] {
        let tpl = ClumpTemplate::new(&spheres).expect("valid template");
        let rho = 2500.0;
        let sim = lone_clump(tpl.clone(), DQuat::IDENTITY, DVec3::ZERO);
        let (vol, com, inertia) = column_integration(&spheres, 1600);
        // into the template's principal (body) frame: I_body = Rᵀ I R
        let r = DMat3::from_quat(tpl.body_to_input);
        let ib = r.transpose() * inertia * r;
        let n = format!("clump_inertia_{label}");
        rows.push(Check::rel(
            &format!("{n}_mass"),
            "clump mass in the engine vs density × column-integrated volume",
            "kg",
            rho * vol,
            sim.clumps.mass_kg[0],
            1e-3,
        ));
        rows.push(Check::abs(
            &format!("{n}_centre_of_mass"),
            "|COM(geometry) − COM(columns)| / bounding radius",
            "1",
            0.0,
            (tpl.centre_of_mass_input - com).length() / tpl.bounding_radius_m,
            1e-3,
        ));
        let engine = sim.clumps.principal_inertia_kg_m2[0];
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            rows.push(Check::rel(
                &format!("{n}_principal_{axis}"),
                "principal moment in the engine vs density × column integration in the body frame",
                "kg m2",
                rho * ib.col(k)[k],
                engine[k],
                1e-3,
            ));
        }
        let trace = ib.col(0).x + ib.col(1).y + ib.col(2).z;
        let off = ib
            .col(0)
            .y
            .abs()
            .max(ib.col(0).z.abs())
            .max(ib.col(1).z.abs());
        rows.push(Check::abs(
            &format!("{n}_principal_axes"),
            "largest off-diagonal of the column inertia in the engine's body frame / trace",
            "1",
            0.0,
            off / trace,
            1e-3,
        ));
    }
    rows
}

/// Two-sphere clump (radius 5 mm, centres 6 mm apart) falling axis-vertical at
/// 1 m/s (zero gravity, so the rebound speed is the restitution alone) on a
/// plane wall and on a static mesh plate; e = 0.5, 1000 steps per contact.
pub fn clump_drop() -> Vec<Check> {
    let (e, r, v) = (0.5, 5e-3, 1.0);
    let tpl = ClumpTemplate::new(&[
        (DVec3::new(0.0, 0.0, -3e-3), r),
        (DVec3::new(0.0, 0.0, 3e-3), r),
    ])
    .expect("valid dumbbell");
    let axis_body = (tpl.spheres_body[1].0 - tpl.spheres_body[0].0).normalize();
    let q = DQuat::from_rotation_arc(axis_body, DVec3::Z);
    let table = one_material(e, 0.5);
    let mass = 2500.0 * tpl.volume_m3;
    let (_, _, tc) = super::scenes::hertz_impact(table.pair(0, 1).effective_modulus_pa, r, mass, v);
    let dt = tc / 1000.0;
    // first touch inside a step (see verify::mesh::mesh_plane_bounce)
    let gap = 3.37 * v * dt;
    let com_z = 3e-3 + r + gap;
    let steps = ((gap / v + 1.5 * tc) / dt).ceil() as u64;
    let bounding = tpl.bounding_radius_m;
    let mut rows = Vec::new();
    for surface in ["wall", "mesh"] {
        let (walls, tools) = if surface == "wall" {
            (vec![Wall::plane("floor", DVec3::ZERO, DVec3::Z, 1)], vec![])
        } else {
            let plate = TriangleMesh::rectangular_plate(
                DVec3::new(-0.05, -0.05, 0.0),
                DVec3::new(0.1, 0.0, 0.0),
                DVec3::new(0.0, 0.1, 0.0),
                8,
                8,
            )
            .expect("valid plate");
            (
                vec![],
                vec![ToolSpec {
                    name: "plate".into(),
                    mesh: plate,
                    material: 1,
                    pose: Pose::at(DVec3::ZERO),
                    reference_point_local_m: DVec3::ZERO,
                    segments: vec![],
                }],
            )
        };
        let cfg = SimConfig {
            dt_s: Some(dt),
            gravity_m_per_s2: DVec3::ZERO,
            skin_m: 0.1 * r,
            ..SimConfig::default()
        };
        let mut sim = Simulation::from_scene(
            cfg,
            table.clone(),
            Scene {
                clump_templates: vec![tpl.clone()],
                clumps: vec![ClumpSpec {
                    velocity_m_per_s: -DVec3::Z * v,
                    // off the plate's vertices, over a face
                    ..ClumpSpec::at(0, DVec3::new(0.0031, 0.0017, com_z), q, 0)
                }],
                walls,
                tools,
                ..Scene::default()
            },
        )
        .expect("valid clump drop");
        for _ in 0..steps {
            sim.step_once().expect("stable clump drop");
        }
        let n = format!("clump_drop_{surface}");
        rows.push(Check::abs(
            &format!("{n}_restitution"),
            "rebound restitution of a two-sphere clump dropped axis-vertical (input e = 0.5)",
            "1",
            e,
            sim.clumps.velocity_m_per_s[0].z / v,
            1e-3,
        ));
        rows.push(Check::abs(
            &format!("{n}_no_rotation"),
            "|ω| × bounding radius / impact speed after the rebound",
            "1",
            0.0,
            sim.clumps.angular_velocity_rad_per_s[0].length() * bounding / v,
            1e-6,
        ));
    }
    rows
}

fn differing_bytes(a: &[u8], b: &[u8]) -> f64 {
    (a.iter().zip(b).filter(|(x, y)| x != y).count() + a.len().abs_diff(b.len())) as f64
}

/// The ploughing scene of `verify::mesh` with a descend-then-advance schedule:
/// checkpoint at step 250 (the tool is in its second segment, in contact),
/// resume to 400, against 400 straight; and 1 vs 2 threads.
pub fn determinism_clumps_tools() -> Vec<Check> {
    let build = || {
        super::scenes::ploughing_scene(super::scenes::descend_then_advance(), 0.007, DVec3::ZERO)
    };
    let (total, at) = (400u64, 250u64);
    let straight = crate::with_threads(Some(1), || {
        let mut s = build();
        s.run(total).expect("stable");
        (s.state_bytes(), checkpoint::to_bytes(&s))
    })
    .expect("pool");
    let (resumed, guards) = crate::with_threads(Some(1), || {
        let mut s = build();
        s.run(at).expect("stable");
        let t = &s.tools[0];
        let mid = t.progress.segment == 1 && t.progress.elapsed_s > 0.0;
        let touching = t.load.contacts > 0 && !t.history.is_empty();
        let clumps_loaded = (0..s.clumps.len()).any(|c| {
            let free = s.clumps.mass_kg[c] * s.config.gravity_m_per_s2;
            (s.clumps.force_n[c] - free).length() > 0.0
        });
        let bytes = checkpoint::to_bytes(&s);
        drop(s);
        let mut r = checkpoint::from_bytes(&bytes, "in-memory checkpoint").expect("readable");
        r.run(total - at).expect("stable");
        (
            (r.state_bytes(), checkpoint::to_bytes(&r)),
            [mid, touching, clumps_loaded],
        )
    })
    .expect("pool");
    let two = crate::with_threads(Some(2), || {
        let mut s = build();
        s.run(total).expect("stable");
        s.state_bytes()
    })
    .expect("pool");
    vec![
        Check::abs(
            "determinism_clumps_tools_restart_state",
            "state bytes that differ: checkpoint at 250 + resume to 400 vs 400 straight (clumps + moving tool)",
            "bytes",
            0.0,
            differing_bytes(&straight.0, &resumed.0),
            0.0,
        ),
        Check::abs(
            "determinism_clumps_tools_restart_checkpoint",
            "checkpoint bytes that differ at step 400, resumed vs straight",
            "bytes",
            0.0,
            differing_bytes(&straight.1, &resumed.1),
            0.0,
        ),
        Check::abs(
            "determinism_clumps_tools_checkpoint_mid_schedule",
            "1 if at step 250 the tool is inside its second motion segment",
            "1",
            1.0,
            guards[0] as u8 as f64,
            0.0,
        ),
        Check::abs(
            "determinism_clumps_tools_checkpoint_tool_contacts",
            "1 if at step 250 the tool touches particles and carries tangential history",
            "1",
            1.0,
            guards[1] as u8 as f64,
            0.0,
        ),
        Check::abs(
            "determinism_clumps_tools_checkpoint_clump_contacts",
            "1 if at step 250 some clump carries contact forces",
            "1",
            1.0,
            guards[2] as u8 as f64,
            0.0,
        ),
        Check::abs(
            "determinism_clumps_tools_threads_1_vs_2",
            "state bytes that differ after 400 steps, 1 vs 2 threads",
            "bytes",
            0.0,
            differing_bytes(&straight.0, &two),
            0.0,
        ),
    ]
}

/// Every contact law with a clump on a mesh: an asymmetric three-sphere clump
/// thrown (v = (0.3, 0.1, −0.5) m/s, ω = (5, −3, 8) rad/s, gravity, e = 0.5,
/// μ = 0.5, μ_r = 0.05) onto a 40 × 40-cell plate and onto the plane; it
/// bounces, slides and rolls on several members for 0.3 s. Forces on the
/// surface each step and the body's final state must agree.
pub fn clump_mesh_vs_wall() -> Vec<Check> {
    let spheres = [
        (DVec3::ZERO, 5e-3),
        (DVec3::new(6e-3, 0.0, 0.0), 4e-3),
        (DVec3::new(1e-3, 5e-3, 2e-3), 3.5e-3),
    ];
    let tpl = ClumpTemplate::new(&spheres).expect("valid template");
    let inter = Interaction {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: 0.05,
        surface_energy_j_per_m2: 0.0,
    };
    let table = MaterialTable::new(
        vec![
            Material::new("soil_like", 2500.0, 1e8, 0.3),
            Material::new("steel", 7850.0, 2e11, 0.3),
        ],
        inter,
    );
    let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, 0.4, -1.1);
    let clump = ClumpSpec {
        velocity_m_per_s: DVec3::new(0.3, 0.1, -0.5),
        angular_velocity_rad_per_s: DVec3::new(5.0, -3.0, 8.0),
        ..ClumpSpec::at(
            0,
            DVec3::new(0.0031, -0.0017, tpl.bounding_radius_m + 1e-3),
            q,
            0,
        )
    };
    let plate = TriangleMesh::rectangular_plate(
        DVec3::new(-0.05, -0.05, 0.0),
        DVec3::new(0.1, 0.0, 0.0),
        DVec3::new(0.0, 0.1, 0.0),
        40,
        40,
    )
    .expect("valid plate");
    let build = |walls: Vec<Wall>, tools: Vec<ToolSpec>| {
        Simulation::from_scene(
            SimConfig {
                skin_m: 5e-4,
                ..SimConfig::default()
            },
            table.clone(),
            Scene {
                clump_templates: vec![tpl.clone()],
                clumps: vec![clump],
                walls,
                tools,
                ..Scene::default()
            },
        )
        .expect("valid clump throw")
    };
    let mut wall = build(vec![Wall::plane("floor", DVec3::ZERO, DVec3::Z, 1)], vec![]);
    let mut mesh = build(
        vec![],
        vec![ToolSpec {
            name: "plate".into(),
            mesh: plate,
            material: 1,
            pose: Pose::at(DVec3::ZERO),
            reference_point_local_m: DVec3::ZERO,
            segments: vec![],
        }],
    );
    let steps = (0.3 / wall.dt_s).ceil() as u64;
    let (mut diff, mut peak) = (0.0f64, 0.0f64);
    let mut contacts = 0u32;
    for _ in 0..steps {
        wall.step_once().expect("stable clump on wall");
        mesh.step_once().expect("stable clump on mesh");
        let (fw, fm) = (wall.wall_force_n[0], mesh.tools[0].load.force_n);
        diff = diff.max((fw - fm).length());
        peak = peak.max(fw.length());
        contacts = contacts.max(mesh.tools[0].load.contacts);
    }
    let (a, b) = (&wall.clumps, &mesh.clumps);
    let l0 = a.angular_momentum_nms[0].length().max(1e-300);
    vec![
        Check::abs(
            "clump_mesh_vs_wall_force_history",
            "max_k |F_mesh − F_wall| / max_k |F_wall| (vector force on the surface), 0.3 s",
            "1",
            0.0,
            diff / peak,
            1e-6,
        ),
        Check::abs(
            "clump_mesh_vs_wall_position",
            "|X_mesh − X_wall| / bounding radius at 0.3 s",
            "1",
            0.0,
            (a.position_m[0] - b.position_m[0]).length() / tpl.bounding_radius_m,
            1e-6,
        ),
        Check::abs(
            "clump_mesh_vs_wall_orientation",
            "max over the body axes e of |q_mesh e − q_wall e| at 0.3 s",
            "1",
            0.0,
            [DVec3::X, DVec3::Y, DVec3::Z]
                .iter()
                .map(|&e| (a.orientation[0] * e - b.orientation[0] * e).length())
                .fold(0.0, f64::max),
            1e-6,
        ),
        Check::abs(
            "clump_mesh_vs_wall_angular_momentum",
            "|L_mesh − L_wall| / |L_wall| at 0.3 s",
            "1",
            0.0,
            (a.angular_momentum_nms[0] - b.angular_momentum_nms[0]).length() / l0,
            1e-6,
        ),
        Check::abs(
            "clump_mesh_vs_wall_member_contacts",
            &format!("1 if at some step two or three members touched the plate at once and never more than the 3 members (most here: {contacts})"),
            "1",
            1.0,
            ((2..=3).contains(&contacts)) as u8 as f64,
            0.0,
        ),
    ]
}
