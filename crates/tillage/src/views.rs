//! Orthographic drawings of a mesh (side, front and plan views), PNG and SVG
//! from the same drawing code, drawn from the triangles themselves: every
//! triangle facing the viewer is filled with a flat shade, far to near, and
//! the edges where the surface folds (feature edges) are stroked, so what
//! the picture shows is the collider the DEM sees.
//!
//! The font and PNG + SVG writing are the `figures` crate's.

use std::path::{Path, PathBuf};

use figures::{t, Figure, FAMILY};
use glam::DVec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

use geometry::TriangleMesh;

/// A drawing that could not be written. Names the file.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct ViewError {
    pub path: String,
    pub message: String,
}

/// Where the viewer stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// From the right-hand side (−y): travel to the right, up is up.
    Side,
    /// From ahead (+x): the tine's left on the picture's right, up is up.
    Front,
    /// From above: travel up the page, the right-hand side on the right.
    Plan,
}

impl View {
    pub const ALL: [View; 3] = [View::Side, View::Front, View::Plan];

    pub fn name(self) -> &'static str {
        match self {
            View::Side => "side",
            View::Front => "front",
            View::Plan => "plan",
        }
    }

    /// Picture's horizontal and vertical directions and the direction
    /// towards the viewer, world frame.
    fn axes(self) -> (DVec3, DVec3, DVec3) {
        match self {
            View::Side => (DVec3::X, DVec3::Z, -DVec3::Y),
            View::Front => (DVec3::Y, DVec3::Z, DVec3::X),
            View::Plan => (-DVec3::Y, DVec3::X, DVec3::Z),
        }
    }

    fn labels(self) -> (&'static str, &'static str) {
        match self {
            View::Side => ("x, forward (cm)", "z, up (cm)"),
            View::Front => ("y, to the left (cm)", "z, up (cm)"),
            View::Plan => ("−y, to the right (cm)", "x, forward (cm)"),
        }
    }
}

/// Folds sharper than this are drawn as lines (the fillet's facets are not).
const FEATURE_ANGLE_DEG: f64 = 20.0;

/// One filled triangle of the picture (cm), its shade and its feature edges.
struct Facet {
    depth: f64,
    corners: [(f64, f64); 3],
    shade: u8,
    edges: Vec<[(f64, f64); 2]>,
}

fn facets(mesh: &TriangleMesh, view: View) -> Vec<Facet> {
    let (h, v, toward) = view.axes();
    let light = (toward + 0.5 * v - 0.3 * h).normalize();
    let normals = mesh.normals();
    let cos_feature = FEATURE_ANGLE_DEG.to_radians().cos();
    let project = |p: DVec3| (100.0 * p.dot(h), 100.0 * p.dot(v));
    let mut out = Vec::new();
    for t in 0..mesh.triangle_count() as u32 {
        let n = normals[t as usize];
        if n.dot(toward) <= 1e-9 {
            continue;
        }
        let p = mesh.triangle_vertices(t);
        let mut edges = Vec::new();
        for k in 0..3u8 {
            let e = mesh.triangle_edge(t, k);
            let users = mesh.edge_triangles(e);
            let sharp = users.len() != 2
                || normals[users[0] as usize].dot(normals[users[1] as usize]) < cos_feature
                || mesh.part_of(users[0]) != mesh.part_of(users[1]);
            if sharp {
                let [a, b] = mesh.edge_vertices(e);
                let va = mesh.vertices()[a as usize];
                let vb = mesh.vertices()[b as usize];
                edges.push([project(va), project(vb)]);
            }
        }
        let lit = n.dot(light).max(0.0);
        out.push(Facet {
            depth: (p[0] + p[1] + p[2]).dot(toward) / 3.0,
            corners: p.map(project),
            shade: (150.0 + 95.0 * lit).round() as u8,
            edges,
        });
    }
    out.sort_by(|a, b| a.depth.total_cmp(&b.depth));
    out
}

/// Margins round the plot area, px.
const LEFT_PX: u32 = 80;
const BOTTOM_PX: u32 = 60;
const TOP_PX: u32 = 50;
const RIGHT_PX: u32 = 30;

/// Picture size for the mesh's extent so that 1 cm is the same length on both axes.
fn layout(mesh: &TriangleMesh, view: View) -> ((f64, f64), (f64, f64), (u32, u32)) {
    let (h, v, _) = view.axes();
    let (mut h0, mut h1, mut v0, mut v1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in mesh.vertices() {
        let (a, b) = (100.0 * p.dot(h), 100.0 * p.dot(v));
        h0 = h0.min(a);
        h1 = h1.max(a);
        v0 = v0.min(b);
        v1 = v1.max(b);
    }
    let pad = 0.06 * (h1 - h0).max(v1 - v0);
    let (h0, h1, v0, v1) = (h0 - pad, h1 + pad, v0 - pad, v1 + pad);
    let px_per_cm = 760.0 / (h1 - h0).max(v1 - v0);
    let w = ((h1 - h0) * px_per_cm).round().max(420.0) as u32;
    let hh = ((v1 - v0) * px_per_cm).round().max(160.0) as u32;
    // keep the scale equal when a side was widened to its minimum
    let (h0, h1) = widen(h0, h1, w as f64 / px_per_cm);
    let (v0, v1) = widen(v0, v1, hh as f64 / px_per_cm);
    (
        (h0, h1),
        (v0, v1),
        (w + LEFT_PX + RIGHT_PX, hh + TOP_PX + BOTTOM_PX),
    )
}

fn widen(lo: f64, hi: f64, span: f64) -> (f64, f64) {
    let mid = 0.5 * (lo + hi);
    (mid - 0.5 * span, mid + 0.5 * span)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    mesh: &TriangleMesh,
    view: View,
    title: &str,
) -> Result<(), String> {
    let ((h0, h1), (v0, v1), _) = layout(mesh, view);
    let (h_label, v_label) = view.labels();
    t!(root.fill(&WHITE));
    let mut chart = t!(ChartBuilder::on(root)
        .caption(title, (FAMILY, 20))
        .margin_top(10)
        .margin_right(RIGHT_PX)
        .x_label_area_size(BOTTOM_PX)
        .y_label_area_size(LEFT_PX)
        .build_cartesian_2d(h0..h1, v0..v1));
    t!(chart
        .configure_mesh()
        .x_desc(h_label)
        .y_desc(v_label)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .light_line_style(RGBColor(240, 240, 240))
        .draw());
    let edge = RGBColor(30, 30, 60).stroke_width(1);
    for f in facets(mesh, view) {
        let fill = RGBColor(f.shade, f.shade, (f.shade as f64 * 1.04).min(255.0) as u8);
        t!(chart.draw_series(std::iter::once(Polygon::new(
            f.corners.to_vec(),
            fill.filled()
        ))));
        t!(chart.draw_series(f.edges.iter().map(|e| PathElement::new(e.to_vec(), edge))));
    }
    Ok(())
}

/// Draws `mesh` from `view` to `dir/stem.png` and `dir/stem.svg`.
pub fn save_view(
    mesh: &TriangleMesh,
    view: View,
    title: &str,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, ViewError> {
    let (_, _, size) = layout(mesh, view);
    let fig = ViewFigure {
        mesh,
        view,
        title,
        size,
    };
    figures::save(&fig, dir, stem).map_err(|e| ViewError {
        path: e.path.display().to_string(),
        message: e.message,
    })
}

struct ViewFigure<'a> {
    mesh: &'a TriangleMesh,
    view: View,
    title: &'a str,
    size: (u32, u32),
}

impl Figure for ViewFigure<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw(root, self.mesh, self.view, self.title)
    }
}

/// What [`export`] wrote and what it measured on the meshes it wrote.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ExportReport {
    pub files: Vec<PathBuf>,
    pub broken_line: crate::tine_mesh::measure::BrokenLineMeasures,
    pub broken_line_closedness: crate::tine_mesh::measure::Closedness,
    pub auxiliary: crate::tine_mesh::measure::AuxiliaryMeasures,
    pub auxiliary_closedness: crate::tine_mesh::measure::Closedness,
    pub implement_closedness: crate::tine_mesh::measure::Closedness,
    /// Each tine's name, tip (x, y) in the arrangement frame and depth, m.
    pub tips_m: Vec<(String, [f64; 3])>,
}

/// An export that failed: the file or the shape.
#[derive(Debug, Error)]
pub enum ExportError {
    #[error(transparent)]
    View(#[from] ViewError),
    #[error(transparent)]
    Implement(#[from] crate::implement_tool::ImplementError),
    #[error(transparent)]
    Shape(#[from] crate::tine_mesh::TineMeshError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

/// Writes into `dir`: `broken_line.stl` and `winged_auxiliary.stl` (each
/// tine in its own frame), `implement_<label>.stl` (the assembled
/// implement, one solid per tine), and side, front and plan views
/// (PNG + SVG) of each.
pub fn export(
    dir: &Path,
    shapes: &crate::tine_mesh::TineShapes,
    arrangement: &implement::Arrangement,
    replacements: &std::collections::BTreeMap<String, TriangleMesh>,
    label: &str,
) -> Result<ExportReport, ExportError> {
    use crate::tine_mesh::{measure, stl};
    use implement::TineKind;
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| ExportError::Io {
            path: path.clone(),
            source,
        }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut files = Vec::new();
    let mut write = |mesh: &TriangleMesh, stem: &str, title: &str| -> Result<(), ExportError> {
        let path = dir.join(format!("{stem}.stl"));
        stl::write_ascii_stl(mesh, &path).map_err(io(&path))?;
        files.push(path);
        for view in View::ALL {
            files.extend(save_view(
                mesh,
                view,
                &format!("{title}, {} view", view.name()),
                dir,
                &format!("{stem}_{}", view.name()),
            )?);
        }
        Ok(())
    };
    let broken = shapes.mesh(TineKind::BrokenLine, TineKind::BrokenLine.as_str())?;
    let aux = shapes.mesh(
        TineKind::WingedAuxiliary,
        TineKind::WingedAuxiliary.as_str(),
    )?;
    write(&broken, "broken_line", "Broken-line tine (Table 1)")?;
    write(&aux, "winged_auxiliary", "Winged auxiliary tine (Table 1)")?;
    let imp = crate::implement_tool::assemble(arrangement, shapes, replacements)?;
    write(
        &imp.mesh,
        &format!("implement_{label}"),
        &format!("Implement {label}"),
    )?;
    Ok(ExportReport {
        files,
        broken_line: measure::broken_line(&broken),
        broken_line_closedness: measure::closedness(&broken),
        auxiliary: measure::winged_auxiliary(&aux),
        auxiliary_closedness: measure::closedness(&aux),
        implement_closedness: measure::closedness(&imp.mesh),
        tips_m: imp
            .tines
            .iter()
            .map(|t| {
                (
                    t.name.clone(),
                    [t.tip_local_m.x, t.tip_local_m.y, -t.tip_local_m.z],
                )
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tine_mesh::TineShapes;
    use implement::TineKind;

    #[test]
    fn only_faces_towards_the_viewer_are_drawn_and_the_outline_is_stroked() {
        let mesh = TineShapes::default()
            .mesh(TineKind::BrokenLine, "b")
            .unwrap();
        let side = facets(&mesh, View::Side);
        // an extrusion seen side on: exactly the triangles of its right face
        let right_face = mesh.normals().iter().filter(|n| n.y < -0.99).count();
        assert_eq!(side.len(), right_face);
        // the outline's edges are stroked once each on that face
        let strokes: usize = side.iter().map(|f| f.edges.len()).sum();
        let outline = TineShapes::default()
            .broken_line
            .profile()
            .unwrap()
            .outline();
        assert_eq!(strokes, outline.len());
    }

    #[test]
    fn views_are_written_as_png_and_svg() {
        let mesh = TineShapes::default()
            .mesh(TineKind::WingedAuxiliary, "a")
            .unwrap();
        let dir = std::env::temp_dir().join(format!("tillage-views-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = save_view(&mesh, View::Front, "auxiliary tine, front", &dir, "aux").unwrap();
        for f in &files {
            let len = std::fs::metadata(f).unwrap().len();
            assert!(len > 1000, "{}: {len} bytes", f.display());
        }
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains("polygon") || svg.contains("path"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
