//! `soilbin tools export`: the Table-1 tine meshes and an assembled
//! implement as STL files, with side, front and plan views (PNG + SVG).
//! Thin: the meshes, the assembly and the drawings are `tillage`'s.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{anyhow, Context};
use clap::Subcommand;

use implement::{Arrangement, Pattern};
use tillage::tine_mesh::TineShapes;

/// Options of `soilbin tools`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: ToolsCommand,
}

#[derive(Subcommand, Debug)]
enum ToolsCommand {
    /// Write the tine STLs (each tine and the assembled implement) and their views.
    Export(ExportArgs),
}

#[derive(clap::Args, Debug)]
struct ExportArgs {
    /// Output folder.
    #[arg(long, default_value = "out/tools")]
    out: PathBuf,
    /// Flat segments along the broken-line tine's fillet.
    #[arg(long, default_value_t = 12)]
    resolution: u32,
    /// Arrangement pattern of the implement: W, V or A (∧).
    #[arg(long, default_value = "W")]
    pattern: String,
    /// Longitudinal spacing X, cm.
    #[arg(long, default_value_t = 43.0)]
    x: f64,
    /// Lateral spacing Y, cm.
    #[arg(long, default_value_t = 40.0)]
    y: f64,
    /// Auxiliary depth Z, cm.
    #[arg(long, default_value_t = 28.0)]
    z: f64,
    /// Broken-line depth H, cm.
    #[arg(long, default_value_t = 60.0)]
    depth: f64,
    /// Replace a tine by an STL file in the tine frame (tip at the origin, x
    /// forward, y left, z up, metres): NAME=PATH, repeatable.
    #[arg(long = "tine-stl", value_name = "NAME=PATH")]
    tine_stl: Vec<String>,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        ToolsCommand::Export(a) => export(a),
    }
}

fn export(a: ExportArgs) -> anyhow::Result<()> {
    let pattern: Pattern = a.pattern.parse()?;
    let arrangement = Arrangement::preset(
        pattern,
        a.x / 100.0,
        a.y / 100.0,
        a.z / 100.0,
        a.depth / 100.0,
    )?;
    let mut replacements = BTreeMap::new();
    for spec in &a.tine_stl {
        let (name, path) = spec
            .split_once('=')
            .ok_or_else(|| anyhow!("--tine-stl {spec}: expected NAME=PATH"))?;
        let mesh = tillage::implement_tool::read_tine_stl(path.as_ref())
            .with_context(|| format!("--tine-stl {name}"))?;
        replacements.insert(name.to_string(), mesh);
    }
    let shapes = TineShapes::with_fillet_segments(a.resolution);
    let label = format!("{}_x{}_y{}_z{}", pattern.as_str(), a.x, a.y, a.z);
    let r = tillage::views::export(&a.out, &shapes, &arrangement, &replacements, &label)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    let b = &r.broken_line;
    let x = &r.auxiliary;
    let cm = |m: f64| m * 100.0;
    println!("measured from the meshes (Table 1 in brackets):");
    println!(
        "  broken-line: thickness {:.3} cm [3], shank width {:.3} cm [18.5], vertical run {:.3} cm [30 + top extension], fillet radius {:.4} cm [41] from {} vertices, penetration angle {:.4}° [11], height {:.2} cm, {} triangles",
        cm(b.thickness_m),
        cm(b.shank_width_m),
        cm(b.vertical_run_m),
        cm(b.fillet_radius_m),
        b.fillet_vertices,
        b.penetration_angle_deg,
        cm(b.height_m),
        r.broken_line_closedness.triangles
    );
    println!(
        "  auxiliary:   thickness {:.3} cm [1.8], shank width {:.3} cm [16], tip {:.3} × {:.3} cm [5 × 6], wing span {:.3} cm [12], penetration angle {:.4}° [30], height {:.2} cm, {} triangles",
        cm(x.thickness_m),
        cm(x.shank_width_m),
        cm(x.tip_length_m),
        cm(x.tip_width_m),
        cm(x.wing_span_m),
        x.penetration_angle_deg,
        cm(x.height_m),
        r.auxiliary_closedness.triangles
    );
    for (what, c) in [
        ("broken-line", &r.broken_line_closedness),
        ("auxiliary", &r.auxiliary_closedness),
        ("implement", &r.implement_closedness),
    ] {
        println!(
            "  {what}: {} triangles, {} edges, {} open, {} non-manifold, {} misoriented, volume {:.4e} m³ ({})",
            c.triangles,
            c.edges,
            c.boundary_edges,
            c.non_manifold_edges,
            c.inconsistent_edges,
            c.volume_m3,
            if c.is_watertight() { "watertight" } else { "NOT watertight" }
        );
    }
    println!("tips (x, y, depth), cm:");
    for (name, p) in &r.tips_m {
        println!(
            "  {name:<22} {:>7.2} {:>7.2} {:>7.2}",
            cm(p[0]),
            cm(p[1]),
            cm(p[2])
        );
    }
    for f in &r.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
