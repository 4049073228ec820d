//! Every measurement of `tillage::measure` on a synthetic run, written to a
//! folder so the files can be looked at: the force CSV and plot, a
//! cross-section plot, a velocity slice (PNG, SVG, VTI) and `summary.json`.
//!
//! The "run" is made up: tine forces ramp up over the penetration and level
//! off with noise; the bed is a lattice whose soil over a W-shaped floor under
//! the five tines is stretched upward (loosened) by 15 %; the velocity field is
//! an oblique upward flow ahead of one tine. Nothing here is a DEM result.
//!
//! `cargo run --release -p tillage --example measure_synthetic -- OUT_DIR`

use std::path::PathBuf;

use glam::DVec3;
use implement::{Arrangement, Pattern};
use tillage::measure::*;

const R: f64 = 0.01;
const SURFACE_Z: f64 = 0.8;
const BROKEN_LINE_DEPTH: f64 = 0.6;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "measure-synthetic".into()),
    );
    std::fs::create_dir_all(&out)?;
    let arr = Arrangement::preset_cm(Pattern::W, 43.0, 40.0, 28.0)?;

    // Forces: 1 s of penetration, then 3 s at full depth, sampled every 5 ms.
    let names: Vec<String> = arr.tines.iter().map(|t| t.name.clone()).collect();
    let mut series = ForceSeries::new(names.clone())?;
    let mut seed = 0x1234_5678_9abc_def1u64;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..800 {
        let t = k as f64 * 0.005;
        let depth = (t / 1.0).min(1.0);
        let forces: Vec<DVec3> = arr
            .tines
            .iter()
            .map(|tine| {
                let plateau = match tine.kind {
                    implement::TineKind::BrokenLine => 6000.0,
                    implement::TineKind::WingedAuxiliary => 2500.0,
                };
                let draft = plateau * depth * depth + 0.15 * plateau * noise();
                // Soil on a tool moving along +x pushes it back (−x) and down.
                DVec3::new(-draft, 0.05 * plateau * noise(), -0.2 * draft)
            })
            .collect();
        series.push_forces_on_tool(t, &forces, DVec3::X)?;
    }
    series.write_csv(&out.join("forces.csv"))?;
    let steady = series.steady(&SteadyRule {
        penetration_end_s: 1.0,
        lag_s: 0.5,
        end_margin_s: 0.2,
        min_duration_s: 1.0,
        min_samples: 100,
        max_drift_fraction: Some(0.1),
    })?;
    plot_forces(
        &series,
        Some(&steady),
        "Draft per tine (synthetic)",
        &out,
        "forces",
    )?;

    // Bed: lattice over y ∈ [−1.0, 2.2] m, x ∈ [0, 0.4] m, 0.8 m deep; the model's origin
    // (right broken-line tip) at y = 0, z = 0.2 m.
    let (nx, ny, nz) = (20usize, 160usize, 40usize);
    let mut before = Vec::with_capacity(nx * ny * nz);
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                before.push(DVec3::new(
                    R + 2.0 * R * i as f64,
                    -1.0 + R + 2.0 * R * j as f64,
                    R + 2.0 * R * k as f64,
                ));
            }
        }
    }
    let radii = vec![R; before.len()];
    // Disturbed floor: a V under each tine down to its tip, sides at 45°.
    let floor = |y: f64| {
        arr.tines
            .iter()
            .map(|t| {
                let tip_z = SURFACE_Z - t.depth_m;
                tip_z + (y - t.y_m).abs()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let stretch = 1.15;
    let after: Vec<DVec3> = before
        .iter()
        .map(|&p| {
            let f = floor(p.y);
            if p.z > f {
                DVec3::new(p.x, p.y, f + stretch * (p.z - f))
            } else {
                p
            }
        })
        .collect();
    let moved = disturbed_mask(&before, &after, &radii, Threshold::Radii(1.0))?;
    let region = disturbed_region(
        &before,
        &moved,
        &DisturbanceGrid {
            x_min_m: 0.0,
            x_max_m: 0.4,
            cell_m: 2.0 * R,
            min_fraction: 0.5,
            surface_z_m: SURFACE_Z,
        },
    )?;
    let mut stations = Vec::new();
    let mut first = None;
    for x in [0.1, 0.2, 0.3] {
        let sec = Section {
            x_m: x,
            half_thickness_m: 0.03,
            y_min_m: -1.0,
            y_max_m: 2.2,
            bin_width_m: 2.0 * R,
        };
        let b = surface_profile(&before, &radii, &sec)?;
        let a = surface_profile(&after, &radii, &sec)?;
        stations.push(SectionMeasure::from_profiles(
            x,
            &b,
            &a,
            R,
            BROKEN_LINE_DEPTH,
        )?);
        first.get_or_insert((b, a));
    }
    let (b, a) = first.expect("three stations");
    plot_section(
        &b,
        &a,
        Some(&region),
        "Cross-section at x = 10 cm (synthetic)",
        &out,
        "section",
    )?;
    let sections = Sections::new(stations)?;
    // The bulk cross-check's control box: the disturbed span, from H_t below the surface to it.
    let bx = ControlBox {
        min_m: DVec3::new(
            0.0,
            region.boundary_m[0][0] - R,
            SURFACE_Z - BROKEN_LINE_DEPTH,
        ),
        max_m: DVec3::new(0.4, region.boundary_m.last().unwrap()[0] + R, SURFACE_Z),
    };
    let bulk = looseness_from_bulk_pct(
        solid_fraction(&before, &radii, &bx)?,
        solid_fraction(&after, &radii, &bx)?,
    )?;

    // Velocity: oblique upward flow ahead of the right broken-line tine's tip at x = 0.25 m.
    let tip = DVec3::new(0.25, 0.0, SURFACE_Z - BROKEN_LINE_DEPTH);
    let vel: Vec<DVec3> = before
        .iter()
        .map(|&p| {
            let d = p - tip;
            if d.x < 0.0 || d.z < -0.05 {
                return DVec3::ZERO;
            }
            let w = (-(d.x * d.x + d.z * d.z) / 0.1).exp();
            0.83 * w * DVec3::new(0.6, 0.0, 0.8)
        })
        .collect();
    let slice = velocity_slice(
        &before,
        &vel,
        &SliceSpec {
            plane: SlicePlane::Side { y_m: 0.0 },
            half_thickness_m: 0.03,
            u_range_m: (0.0, 0.4),
            v_range_m: (0.0, 0.8),
            cell_m: 0.04,
        },
    )?;
    slice.write_vti(std::io::BufWriter::new(std::fs::File::create(
        out.join("velocity_side.vti"),
    )?))?;
    plot_velocity(
        &slice,
        "Velocity, side view at y = 0 (synthetic)",
        &out,
        "velocity_side",
    )?;

    let kinds: Vec<(String, implement::TineKind)> =
        arr.tines.iter().map(|t| (t.name.clone(), t.kind)).collect();
    let summary = Summary::new(
        RunInfo {
            soilbin_version: env!("CARGO_PKG_VERSION").into(),
            seed: 0,
            scenario: "synthetic".into(),
            pattern: Some("W".into()),
            x_cm: Some(43.0),
            y_cm: Some(40.0),
            z_cm: Some(28.0),
            particles: before.len(),
            dt_s: 0.005,
            steps: series.len() as u64,
            wall_s: 0.0,
        },
        &steady,
        &kinds,
        &sections,
        Some(bulk),
        &region,
        ModelFrame {
            origin_y_m: 0.0,
            origin_z_m: SURFACE_Z - BROKEN_LINE_DEPTH,
        },
    )?;
    summary.write_json(&out.join("summary.json"))?;
    println!(
        "draft {:.0} ± {:.0} N, looseness {:.2} % (bulk {:.2} %), furrow {:.1} cm, disturbed {:.0} cm²; files in {}",
        summary.draft_n,
        summary.draft_sd_n,
        summary.looseness_pct.unwrap_or(f64::NAN),
        bulk,
        summary.furrow_width_cm,
        summary.disturbance_area_cm2,
        out.display()
    );
    Ok(())
}
