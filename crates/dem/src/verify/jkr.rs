//! JKR through the engine: two very heavy spheres moved apart (or together) at a
//! slow constant speed, so the overlap is prescribed by kinematics while the
//! whole pipeline (neighbour reach across the gap, contact kernel, gather)
//! produces the force. The closed form is evaluated independently here by
//! bisection on the printed δ(a), not with the engine's root solver.

use glam::DVec3;

use super::check::Check;
use crate::contact::jkr;
use crate::material::{CohesionModel, Interaction, Material, MaterialTable};
use crate::particles::SphereSpec;
use crate::sim::{SimConfig, Simulation};

const R: f64 = 0.005;
const GAMMA: f64 = 3.7;
const E_MOD: f64 = 1e7;
const NU: f64 = 0.3;

fn e_star() -> f64 {
    E_MOD / (2.0 * (1.0 - NU * NU))
}

fn r_star() -> f64 {
    R / 2.0
}

/// Stable-branch closed form F(δ) by bisection on the printed δ(a).
fn closed_form(delta: f64) -> f64 {
    let (e, r, g) = (e_star(), r_star(), GAMMA);
    // turning point of δ(a): a³ = πγR*²/(4E*)
    let a_turn = (std::f64::consts::PI * g * r * r / (4.0 * e)).cbrt();
    let mut lo = a_turn;
    let mut hi = a_turn * 10.0;
    while jkr::overlap_of_contact_radius(e, r, g, hi) < delta {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if jkr::overlap_of_contact_radius(e, r, g, mid) < delta {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    jkr::force_of_contact_radius(e, r, g, 0.5 * (lo + hi))
}

/// Samples (δ, engine normal force) while the overlap moves from `d0` to `d1`.
fn sweep(d0: f64, d1: f64, samples: usize, model: CohesionModel) -> Vec<(f64, f64)> {
    let mat = Material::new("heavy", 1e13, E_MOD, NU);
    let inter = Interaction {
        restitution: 1.0,
        friction: 0.5,
        rolling_friction: 0.0,
        surface_energy_j_per_m2: GAMMA,
    };
    let table = MaterialTable::new(vec![mat], inter);
    let speed = 1e-4; // relative, m/s
    let dt = (d1 - d0).abs() / samples as f64 / speed;
    let sign = if d1 > d0 { 1.0 } else { -1.0 }; // +1: approaching
    let x0 = R - 0.5 * d0;
    let spheres = [
        SphereSpec {
            position_m: DVec3::new(-x0, 0.0, 0.0),
            velocity_m_per_s: DVec3::X * (0.5 * speed * sign),
            ..SphereSpec::at(DVec3::ZERO, R, 0)
        },
        SphereSpec {
            position_m: DVec3::new(x0, 0.0, 0.0),
            velocity_m_per_s: -DVec3::X * (0.5 * speed * sign),
            ..SphereSpec::at(DVec3::ZERO, R, 0)
        },
    ];
    let cfg = SimConfig {
        dt_s: Some(dt),
        gravity_m_per_s2: DVec3::ZERO,
        skin_m: 1e-4,
        models: crate::contact::ContactModels {
            cohesion: model,
            ..Default::default()
        },
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(cfg, table, &spheres, vec![]).expect("valid JKR set-up");
    let mut out = Vec::with_capacity(samples + 1);
    for _ in 0..samples {
        sim.step_once().expect("stable");
        let (a, b) = (sim.index_of(0), sim.index_of(1));
        let p = &sim.particles;
        let delta = 2.0 * R - (p.position_m[b] - p.position_m[a]).length();
        // n points from 1 to 0 (−x): the repulsive force on 0 is along −x
        out.push((delta, -p.force_n[a].x));
    }
    out
}

/// Parabola through three samples: the refined minimum value.
fn parabola_min(s: &[(f64, f64)]) -> f64 {
    let k = (1..s.len() - 1)
        .min_by(|&a, &b| s[a].1.total_cmp(&s[b].1))
        .unwrap_or(1);
    let ((x0, y0), (x1, y1), (x2, y2)) = (s[k - 1], s[k], s[k + 1]);
    let d = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / d;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / d;
    let c = (x1 * x2 * (x1 - x2) * y0 + x2 * x0 * (x2 - x0) * y1 + x0 * x1 * (x0 - x1) * y2) / d;
    c - b * b / (4.0 * a)
}

fn curve_error(samples: &[(f64, f64)], dc: f64) -> f64 {
    let scale = 3.0 * std::f64::consts::PI * GAMMA * r_star();
    samples
        .iter()
        .filter(|(d, _)| *d >= dc)
        .map(|&(d, f)| (f - closed_form(d)).abs() / scale)
        .fold(0.0, f64::max)
}

pub fn pull_off() -> Vec<Check> {
    let pi = std::f64::consts::PI;
    let (e, r, g) = (e_star(), r_star(), GAMMA);
    let dc = jkr::cutoff_overlap_m(e, r, g);
    let d_start = -0.8 * dc; // positive overlap
    let d_end = 1.2 * dc;
    let s = sweep(d_start, d_end, 60_000, CohesionModel::Jkr);
    let mut rows = vec![Check::abs(
        "jkr_pull_off_curve",
        "max |F_engine - F_closed| / (3 pi gamma R*) along the curve",
        "1",
        0.0,
        curve_error(&s, dc),
        1e-6,
    )];
    let inside: Vec<(f64, f64)> = s.iter().copied().filter(|(d, _)| *d >= dc).collect();
    rows.push(Check::rel(
        "jkr_pull_off_min_force",
        "most tensile force (parabolic refinement of the samples)",
        "N",
        -3.0 * pi * g * r,
        parabola_min(&inside),
        1e-6,
    ));
    let &(d_last, f_last) = inside.last().expect("samples inside the cut-off");
    rows.push(Check::rel(
        "jkr_pull_off_force_before_cutoff",
        "force at the last sample before delta_c (stable branch, about -1.833 pi gamma R*)",
        "N",
        closed_form(d_last),
        f_last,
        1e-6,
    ));
    let first_out = s
        .iter()
        .find(|(d, _)| *d < dc)
        .map(|x| x.0)
        .unwrap_or(f64::NAN);
    rows.push(Check::abs(
        "jkr_pull_off_cutoff_overlap",
        "overlap where the force vanishes vs EDEM's delta_c (tolerance = sample spacing)",
        "m",
        dc,
        0.5 * (d_last + first_out),
        (d_last - first_out).abs(),
    ));
    rows.push(Check::abs(
        "jkr_pull_off_zero_beyond_cutoff",
        "max |F| for delta < delta_c",
        "N",
        0.0,
        s.iter()
            .filter(|(d, _)| *d < dc)
            .map(|x| x.1.abs())
            .fold(0.0, f64::max),
        0.0,
    ));
    rows.push(Check::rel(
        "jkr_law_force_at_cutoff_radius",
        "printed F(a_c) at EDEM's cut-off contact radius (law function)",
        "N",
        -1.5 * pi * g * r,
        jkr::force_of_contact_radius(e, r, g, jkr::cutoff_contact_radius_m(e, r, g)),
        1e-6,
    ));
    rows
}

pub fn approach() -> Vec<Check> {
    let pi = std::f64::consts::PI;
    let (e, r, g) = (e_star(), r_star(), GAMMA);
    let dc = jkr::cutoff_overlap_m(e, r, g);
    let s = sweep(1.5 * dc, -0.8 * dc, 50_000, CohesionModel::Jkr);
    let &(d_first, f_first) = s
        .iter()
        .find(|(d, _)| *d >= dc)
        .expect("reaches the cut-off");
    let mut rows =
        vec![
        Check::abs(
            "jkr_approach_zero_beyond_cutoff",
            "max |F| on approach while delta < delta_c",
            "N",
            0.0,
            s.iter().filter(|(d, _)| *d < dc).map(|x| x.1.abs()).fold(0.0, f64::max),
            0.0,
        ),
        Check::rel(
            "jkr_approach_attraction_default",
            "force at the first sample inside delta_c on approach (default: attraction in the gap)",
            "N",
            closed_form(d_first),
            f_first,
            1e-6,
        ),
        Check::rel(
            "jkr_approach_min_force",
            "most tensile force on approach",
            "N",
            -3.0 * pi * g * r,
            parabola_min(&s.iter().copied().filter(|(d, _)| *d >= dc).collect::<Vec<_>>()),
            1e-6,
        ),
        Check::abs(
            "jkr_approach_curve",
            "max |F_engine - F_closed| / (3 pi gamma R*) on approach",
            "1",
            0.0,
            curve_error(&s, dc),
            1e-6,
        ),
    ];
    let h = sweep(1.5 * dc, -0.8 * dc, 50_000, CohesionModel::JkrHysteretic);
    rows.push(Check::abs(
        "jkr_approach_hysteretic_gap_force",
        "max |F| on approach while delta < 0 (hysteretic: no attraction before touching)",
        "N",
        0.0,
        h.iter()
            .filter(|(d, _)| *d < 0.0)
            .map(|x| x.1.abs())
            .fold(0.0, f64::max),
        0.0,
    ));
    let &(d_touch, f_touch) = h.iter().find(|(d, _)| *d >= 0.0).expect("touches");
    rows.push(Check::rel(
        "jkr_approach_hysteretic_after_touch",
        "force at the first sample after touching (on the curve)",
        "N",
        closed_form(d_touch),
        f_touch,
        1e-6,
    ));
    rows
}
