//! The verification suite: closed-form benchmarks run through the real engine
//! (Chung & Ooi 2011 tests 1–8, restitution sweeps, JKR curve, incline, rolling
//! resistance, energy, statics, determinism, triangle-mesh tools, clumps).
//! `soilbin verify` prints these rows and the tests assert them, so both run
//! the same code.
//!
//! Every check file imports the row type from `check` and any scene it shares
//! with another check from `scenes`; this file only lists the groups.

mod bulk;
mod check;
mod clump;
mod impact;
mod jkr;
mod mesh;
mod motion;
mod rolling;
mod scenes;

pub use check::Check;

/// A named group of checks.
struct Group {
    name: &'static str,
    run: fn() -> Vec<Check>,
}

/// Every group, in report order.
const GROUPS: &[Group] = &[
    Group {
        name: "chung_ooi_1",
        run: impact::chung_ooi_1,
    },
    Group {
        name: "chung_ooi_2",
        run: impact::chung_ooi_2,
    },
    Group {
        name: "chung_ooi_3",
        run: impact::chung_ooi_3,
    },
    Group {
        name: "chung_ooi_4",
        run: impact::chung_ooi_4,
    },
    Group {
        name: "chung_ooi_5",
        run: impact::chung_ooi_5,
    },
    Group {
        name: "chung_ooi_6",
        run: impact::chung_ooi_6,
    },
    Group {
        name: "chung_ooi_7",
        run: impact::chung_ooi_7,
    },
    Group {
        name: "chung_ooi_8",
        run: impact::chung_ooi_8,
    },
    Group {
        name: "restitution_sphere_sphere",
        run: impact::restitution_sphere_sphere,
    },
    Group {
        name: "restitution_sphere_wall",
        run: impact::restitution_sphere_wall,
    },
    Group {
        name: "jkr_pull_off",
        run: jkr::pull_off,
    },
    Group {
        name: "jkr_approach",
        run: jkr::approach,
    },
    Group {
        name: "incline",
        run: motion::incline,
    },
    Group {
        name: "rolling_resistance",
        run: motion::rolling_resistance,
    },
    Group {
        name: "energy_gas",
        run: bulk::energy_gas,
    },
    Group {
        name: "statics_pile",
        run: bulk::statics_pile,
    },
    Group {
        name: "rolling_friction_incline",
        run: rolling::rolling_friction_incline,
    },
    Group {
        name: "statics_pile_rolling",
        run: bulk::statics_pile_rolling,
    },
    Group {
        name: "determinism_threads",
        run: bulk::determinism_threads,
    },
    Group {
        name: "determinism_restart",
        run: bulk::determinism_restart,
    },
    Group {
        name: "mesh_plane_bounce",
        run: mesh::mesh_plane_bounce,
    },
    Group {
        name: "mesh_shared_edges",
        run: mesh::mesh_shared_edges,
    },
    Group {
        name: "mesh_moving_plate",
        run: mesh::mesh_moving_plate,
    },
    Group {
        name: "mesh_rolling_friction",
        run: mesh::mesh_rolling_friction,
    },
    Group {
        name: "mesh_part_loads",
        run: mesh::mesh_part_loads,
    },
    Group {
        name: "momentum_tools",
        run: mesh::momentum_tools,
    },
    Group {
        name: "clump_torque_free",
        run: clump::clump_torque_free,
    },
    Group {
        name: "clump_precession",
        run: clump::clump_precession,
    },
    Group {
        name: "clump_inertia",
        run: clump::clump_inertia,
    },
    Group {
        name: "clump_drop",
        run: clump::clump_drop,
    },
    Group {
        name: "clump_mesh_vs_wall",
        run: clump::clump_mesh_vs_wall,
    },
    Group {
        name: "determinism_clumps_tools",
        run: clump::determinism_clumps_tools,
    },
];

/// Run the groups whose name (or one of whose check names) starts with `only`
/// (all if `None`). Unknown names give an error listing the groups.
pub fn run(only: Option<&str>) -> Result<Vec<Check>, String> {
    let mut out = Vec::new();
    let mut matched = false;
    for g in GROUPS {
        match only {
            None => out.extend((g.run)()),
            Some(name) if g.name.starts_with(name) || name.starts_with(g.name) => {
                matched = true;
                let rows = (g.run)();
                if name.len() > g.name.len() {
                    out.extend(rows.into_iter().filter(|c| c.name.starts_with(name)));
                } else {
                    out.extend(rows);
                }
            }
            _ => {}
        }
    }
    if let Some(name) = only {
        if !matched || out.is_empty() {
            let names: Vec<&str> = GROUPS.iter().map(|g| g.name).collect();
            return Err(format!(
                "no verification check named '{name}' (groups: {})",
                names.join(", ")
            ));
        }
    }
    Ok(out)
}

/// Assert every row of a group passes (for the tests).
pub fn assert_group(name: &str) {
    let rows = run(Some(name)).expect("group exists");
    let failed: Vec<String> = rows
        .iter()
        .filter(|c| !c.pass)
        .map(|c| {
            format!(
                "{}: expected {} measured {} ({} error {:.3e} > {:.1e})",
                c.name,
                c.expected,
                c.measured,
                c.tolerance_kind,
                if c.tolerance_kind == "rel" {
                    c.rel_error
                } else {
                    c.abs_error
                },
                c.tolerance
            )
        })
        .collect();
    assert!(failed.is_empty(), "failed checks:\n{}", failed.join("\n"));
}
