//! Static charts (PNG and SVG from the same drawing code) for sweeps, pattern
//! comparisons and Pareto fronts, in the style of the paper's Figs. 10 and 12.
//!
//! The font, palette and PNG + SVG writing are the `figures` crate's.

use std::path::{Path, PathBuf};

use figures::{colour, padded_range, t, Figure, FAMILY};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::sweep::{quantity_value, StudyError, SweepResult};

/// Render a figure to `dir/stem.png` and `dir/stem.svg`; returns both paths.
pub fn save<F: Figure>(fig: &F, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, StudyError> {
    figures::save(fig, dir, stem).map_err(|e| StudyError::io(&e.path, e.message))
}

/// One curve of a line panel.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub y: Vec<f64>,
}

/// One panel (own y-axis) of a line figure.
#[derive(Debug, Clone)]
pub struct LinePanel {
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Panels stacked vertically over a shared x quantity (the Fig. 12 layout).
#[derive(Debug, Clone)]
pub struct LineFigure {
    pub title: String,
    pub x_label: String,
    pub x: Vec<f64>,
    pub panels: Vec<LinePanel>,
}

impl Figure for LineFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 380 * self.panels.len().max(1) as u32 + 60)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(root.fill(&WHITE));
        let root = t!(root.titled(&self.title, (FAMILY, 26)));
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        let (x0, x1) = padded_range(self.x.iter().copied());
        for (panel, area) in self.panels.iter().zip(&areas) {
            let (y0, y1) = padded_range(panel.series.iter().flat_map(|s| s.y.iter().copied()));
            let mut chart = t!(ChartBuilder::on(area)
                .margin(12)
                .margin_right(30)
                .x_label_area_size(50)
                .y_label_area_size(85)
                .build_cartesian_2d(x0..x1, y0..y1));
            t!(chart
                .configure_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style((FAMILY, 16))
                .axis_desc_style((FAMILY, 18))
                .light_line_style(RGBColor(235, 235, 235))
                .draw());
            for (i, s) in panel.series.iter().enumerate() {
                let c = colour(i);
                let pts: Vec<(f64, f64)> = self
                    .x
                    .iter()
                    .copied()
                    .zip(s.y.iter().copied())
                    .filter(|(_, y)| y.is_finite())
                    .collect();
                t!(chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2))))
                    .label(s.name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                    });
                t!(chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled()))));
            }
            if panel.series.len() > 1 || panel.series.iter().any(|s| !s.name.is_empty()) {
                t!(chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .label_font((FAMILY, 15))
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(160, 160, 160))
                    .draw());
            }
        }
        Ok(())
    }
}

/// A colour map from blue (low) through green to yellow (high), viridis-like.
fn heat_colour(t: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.25, (59.0, 82.0, 139.0)),
        (0.5, (33.0, 145.0, 140.0)),
        (0.75, (94.0, 201.0, 98.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let (t0, c0) = STOPS[k - 1];
    let (t1, c1) = STOPS[k];
    let f = (t - t0) / (t1 - t0);
    let mix = |a: f64, b: f64| (a + f * (b - a)).round() as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

/// One map panel: values `z[i][j]` at `(xs[i], ys[j])`.
#[derive(Debug, Clone)]
pub struct MapPanel {
    pub label: String,
    pub z: Vec<Vec<f64>>,
    /// Mark the grid minimum (true) or maximum (false).
    pub mark_min: bool,
}

/// Heat maps with iso-lines side by side over the same two quantities.
#[derive(Debug, Clone)]
pub struct MapFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub panels: Vec<MapPanel>,
}

/// Marching-squares segments of the level set `z = level` on a node grid.
pub fn contour_segments(
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
    level: f64,
) -> Vec<[(f64, f64); 2]> {
    let mut segs = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ys.len().saturating_sub(1) {
            let corners = [
                (xs[i], ys[j], z[i][j]),
                (xs[i + 1], ys[j], z[i + 1][j]),
                (xs[i + 1], ys[j + 1], z[i + 1][j + 1]),
                (xs[i], ys[j + 1], z[i][j + 1]),
            ];
            if corners.iter().any(|c| !c.2.is_finite()) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (corners[e], corners[(e + 1) % 4]);
                let (da, db) = (a.2 - level, b.2 - level);
                // Half-open test so a corner exactly on the level is counted once.
                if (da < 0.0) != (db < 0.0) {
                    let f = da / (da - db);
                    pts.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
                }
            }
            match pts.len() {
                2 => segs.push([pts[0], pts[1]]),
                4 => {
                    // Saddle: pair by the cell-centre value.
                    let centre = corners.iter().map(|c| c.2).sum::<f64>() / 4.0;
                    if (centre < level) == (corners[0].2 < level) {
                        segs.push([pts[0], pts[3]]);
                        segs.push([pts[1], pts[2]]);
                    } else {
                        segs.push([pts[0], pts[1]]);
                        segs.push([pts[2], pts[3]]);
                    }
                }
                _ => {}
            }
        }
    }
    segs
}

fn cell_edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    let n = v.len();
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

impl Figure for MapFigure {
    fn size(&self) -> (u32, u32) {
        (700 * self.panels.len().max(1) as u32, 640)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(root.fill(&WHITE));
        let root = t!(root.titled(&self.title, (FAMILY, 24)));
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        let xe = cell_edges(&self.xs);
        let ye = cell_edges(&self.ys);
        for (panel, area) in self.panels.iter().zip(&areas) {
            let (map_area, bar_area) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 110);
            let (zlo, zhi) = panel
                .z
                .iter()
                .flatten()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let span = if zhi > zlo { zhi - zlo } else { 1.0 };
            let mut chart = t!(ChartBuilder::on(&map_area)
                .caption(panel.label.as_str(), (FAMILY, 19))
                .margin(10)
                .x_label_area_size(50)
                .y_label_area_size(65)
                .build_cartesian_2d(xe[0]..*xe.last().unwrap(), ye[0]..*ye.last().unwrap()));
            t!(chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .label_style((FAMILY, 15))
                .axis_desc_style((FAMILY, 17))
                .draw());
            let mut cells = Vec::new();
            for (i, row) in panel.z.iter().enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    let c = if v.is_finite() {
                        heat_colour((v - zlo) / span)
                    } else {
                        RGBColor(255, 255, 255)
                    };
                    cells.push(Rectangle::new(
                        [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                        c.filled(),
                    ));
                }
            }
            t!(chart.draw_series(cells));
            if zhi > zlo && self.xs.len() > 1 && self.ys.len() > 1 {
                for k in 1..8 {
                    let level = zlo + span * k as f64 / 8.0;
                    let segs = contour_segments(&self.xs, &self.ys, &panel.z, level);
                    t!(chart.draw_series(segs.into_iter().map(|s| PathElement::new(
                        vec![s[0], s[1]],
                        WHITE.mix(0.8).stroke_width(1)
                    ))));
                }
            }
            // Mark the extreme grid point.
            let mut best: Option<(f64, f64, f64)> = None;
            for (i, row) in panel.z.iter().enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    let better = match best {
                        None => v.is_finite(),
                        Some((_, _, b)) => {
                            v.is_finite() && if panel.mark_min { v < b } else { v > b }
                        }
                    };
                    if better {
                        best = Some((self.xs[i], self.ys[j], v));
                    }
                }
            }
            if let Some((bx, by, _)) = best {
                t!(chart.draw_series(std::iter::once(Cross::new(
                    (bx, by),
                    9,
                    RED.stroke_width(3)
                ))));
            }
            // Colour bar.
            let mut bar = t!(ChartBuilder::on(&bar_area)
                .margin_top(45)
                .margin_bottom(60)
                .margin_right(10)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..1.0, zlo..zlo + span));
            t!(bar
                .configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .label_style((FAMILY, 13))
                .draw());
            let n = 64;
            t!(bar.draw_series((0..n).map(|k| {
                let a = zlo + span * k as f64 / n as f64;
                let b = zlo + span * (k + 1) as f64 / n as f64;
                Rectangle::new(
                    [(0.0, a), (1.0, b)],
                    heat_colour((k as f64 + 0.5) / n as f64).filled(),
                )
            })));
        }
        Ok(())
    }
}

/// Grouped bars: one group per category, one panel per quantity (the Fig. 10 layout).
#[derive(Debug, Clone)]
pub struct BarFigure {
    pub title: String,
    pub categories: Vec<String>,
    /// (y label, one value per category).
    pub panels: Vec<(String, Vec<f64>)>,
}

impl Figure for BarFigure {
    fn size(&self) -> (u32, u32) {
        (500 * self.panels.len().max(1) as u32, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(root.fill(&WHITE));
        let root = t!(root.titled(&self.title, (FAMILY, 24)));
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        let n = self.categories.len();
        for (k, ((label, values), area)) in self.panels.iter().zip(&areas).enumerate() {
            let hi = values
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            let lo = values
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(0.0, f64::min);
            let top = if hi > 0.0 { hi * 1.15 } else { 1.0 };
            let cats = self.categories.clone();
            let mut chart = t!(ChartBuilder::on(area)
                .margin(14)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..n as f64, lo.min(0.0)..top));
            t!(chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(n * 2 + 1)
                .x_label_formatter(&move |v: &f64| {
                    let i = v.floor() as usize;
                    if (v - i as f64 - 0.5).abs() < 1e-6 && i < cats.len() {
                        cats[i].clone()
                    } else {
                        String::new()
                    }
                })
                .y_desc(label.as_str())
                .label_style((FAMILY, 17))
                .axis_desc_style((FAMILY, 18))
                .draw());
            let c = colour(k);
            t!(chart.draw_series(values.iter().enumerate().map(|(i, &v)| {
                Rectangle::new([(i as f64 + 0.2, 0.0), (i as f64 + 0.8, v)], c.filled())
            })));
            t!(chart.draw_series(values.iter().enumerate().map(|(i, &v)| {
                Text::new(
                    format!("{v:.3}"),
                    (i as f64 + 0.28, v + 0.04 * top),
                    (FAMILY, 16),
                )
            })));
        }
        Ok(())
    }
}

/// Draft–looseness scatter: scanned designs, the Pareto front and marked points.
#[derive(Debug, Clone)]
pub struct FrontFigure {
    pub title: String,
    /// (draft kN, looseness %) of all scanned designs.
    pub cloud: Vec<(f64, f64)>,
    /// The front, sorted by draft.
    pub front: Vec<(f64, f64)>,
    /// Marked points: (label, draft kN, looseness %).
    pub marks: Vec<(String, f64, f64)>,
}

impl Figure for FrontFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 720)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(root.fill(&WHITE));
        let all = || {
            self.cloud
                .iter()
                .chain(&self.front)
                .copied()
                .chain(self.marks.iter().map(|m| (m.1, m.2)))
        };
        let (x0, x1) = padded_range(all().map(|p| p.0));
        let (y0, y1) = padded_range(all().map(|p| p.1));
        let mut chart = t!(ChartBuilder::on(root)
            .caption(self.title.as_str(), (FAMILY, 24))
            .margin(15)
            .margin_right(30)
            .x_label_area_size(55)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1));
        t!(chart
            .configure_mesh()
            .x_desc("total draft F (kN)")
            .y_desc("soil looseness P (%)")
            .label_style((FAMILY, 16))
            .axis_desc_style((FAMILY, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw());
        let grey = RGBColor(170, 170, 170);
        t!(chart.draw_series(self.cloud.iter().map(|&p| Circle::new(p, 2, grey.filled()))))
            .label("scanned designs")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, grey.filled()));
        let blue = colour(0);
        t!(chart.draw_series(LineSeries::new(self.front.clone(), blue.stroke_width(2))))
            .label("Pareto front (min draft, max looseness)")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], blue.stroke_width(2))
            });
        t!(chart.draw_series(self.front.iter().map(|&p| Circle::new(p, 4, blue.filled()))));
        for (i, (label, x, y)) in self.marks.iter().enumerate() {
            let c = [RED, RGBColor(0, 158, 115), RGBColor(230, 159, 0), BLACK][i % 4];
            t!(chart.draw_series(std::iter::once(Cross::new((*x, *y), 10, c.stroke_width(3)))))
                .label(label.as_str())
                .legend(move |(x, y)| Cross::new((x + 10, y), 6, c.stroke_width(3)));
        }
        t!(chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font((FAMILY, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw());
        Ok(())
    }
}

/// One panel of curves with their own x values.
#[derive(Debug, Clone)]
pub struct XyPanel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<XySeries>,
}

/// A curve of an [`XyPanel`].
#[derive(Debug, Clone)]
pub struct XySeries {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Drawn thin, in the colour of the previous full curve, without a legend entry.
    pub companion: bool,
}

/// Panels side by side (the Fig. 13 layout of disturbance profiles).
#[derive(Debug, Clone)]
pub struct XyFigure {
    pub title: String,
    pub panels: Vec<XyPanel>,
}

impl Figure for XyFigure {
    fn size(&self) -> (u32, u32) {
        (700 * self.panels.len().max(1) as u32, 620)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(root.fill(&WHITE));
        let root = t!(root.titled(&self.title, (FAMILY, 24)));
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let (x0, x1) = padded_range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0)),
            );
            let (y0, y1) = padded_range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1)),
            );
            let mut chart = t!(ChartBuilder::on(area)
                .caption(panel.title.as_str(), (FAMILY, 19))
                .margin(12)
                .x_label_area_size(50)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1));
            t!(chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style((FAMILY, 15))
                .axis_desc_style((FAMILY, 17))
                .light_line_style(RGBColor(235, 235, 235))
                .draw());
            let mut k = 0;
            for XySeries {
                name,
                points: pts,
                companion: dashed,
            } in &panel.series
            {
                let c = colour(k);
                if !*dashed {
                    k += 1;
                }
                if *dashed {
                    // Thin line, no legend entry: it belongs to the previous solid curve.
                    t!(chart.draw_series(LineSeries::new(
                        pts.clone(),
                        colour(k.saturating_sub(1)).stroke_width(1)
                    )));
                    continue;
                }
                t!(chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2))))
                    .label(name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                    });
            }
            t!(chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font((FAMILY, 15))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .draw());
        }
        Ok(())
    }
}

/// Evenly spaced subset of at most `k` indices out of `n` (always including both ends).
fn pick_indices(n: usize, k: usize) -> Vec<usize> {
    if n <= k {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..k)
        .map(|i| ((i as f64) * (n - 1) as f64 / (k - 1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

/// Plots of a sweep: the Fig. 12-style draft/looseness panels over the first axis
/// (one curve per value of the second axis), and for 2-D and 3-D sweeps a map over
/// the first two axes (3-D: at the middle value of the third).
pub fn sweep_plots(r: &SweepResult, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, StudyError> {
    let axes = &r.spec.axes;
    let vals: Vec<Vec<f64>> = axes.iter().map(|a| a.values()).collect();
    let lens: Vec<usize> = vals.iter().map(Vec::len).collect();
    let flat = |idx: &[usize]| idx.iter().zip(&lens).fold(0, |acc, (i, n)| acc * n + i);
    let mid3 = if axes.len() == 3 { lens[2] / 2 } else { 0 };
    let fixed_note = {
        let mut parts = Vec::new();
        let p0 = &r.points[0];
        for (q, name) in [
            (crate::sweep::Quantity::X, "X"),
            (crate::sweep::Quantity::Y, "Y"),
            (crate::sweep::Quantity::Z, "Z"),
        ] {
            if !axes.iter().any(|a| a.quantity == q) {
                parts.push(format!(
                    "{name} = {} cm",
                    quantity_value(p0, &q).unwrap_or(f64::NAN)
                ));
            }
        }
        if axes.len() == 3 {
            parts.push(format!("{} = {}", axes[2].quantity.short(), vals[2][mid3]));
        }
        parts.join(", ")
    };
    let pattern = r.spec.pattern;
    let series_idx: Vec<usize> = if axes.len() >= 2 {
        pick_indices(lens[1], 6)
    } else {
        vec![0]
    };
    let mut draft_series = Vec::new();
    let mut loose_series = Vec::new();
    for &j in &series_idx {
        let rows: Vec<usize> = (0..lens[0])
            .map(|i| {
                let mut idx = vec![i];
                if axes.len() >= 2 {
                    idx.push(j);
                }
                if axes.len() == 3 {
                    idx.push(mid3);
                }
                flat(&idx)
            })
            .collect();
        let name = if axes.len() >= 2 {
            format!("{} = {}", axes[1].quantity.short(), vals[1][j])
        } else {
            String::new()
        };
        draft_series.push(Series {
            name: name.clone(),
            y: rows
                .iter()
                .map(|&k| r.evaluations[k].draft_n / 1000.0)
                .collect(),
        });
        loose_series.push(Series {
            name,
            y: rows
                .iter()
                .map(|&k| r.evaluations[k].looseness_pct)
                .collect(),
        });
    }
    let fig = LineFigure {
        title: format!(
            "Pattern {pattern}: draft and looseness vs {} ({fixed_note})",
            axes[0].quantity.short()
        ),
        x_label: axes[0].quantity.label(),
        x: vals[0].clone(),
        panels: vec![
            LinePanel {
                y_label: "total draft F (kN)".into(),
                series: draft_series,
            },
            LinePanel {
                y_label: "soil looseness P (%)".into(),
                series: loose_series,
            },
        ],
    };
    let mut files = save(&fig, dir, stem)?;
    if axes.len() >= 2 {
        let grid = |f: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
            (0..lens[0])
                .map(|i| {
                    (0..lens[1])
                        .map(|j| {
                            let mut idx = vec![i, j];
                            if axes.len() == 3 {
                                idx.push(mid3);
                            }
                            f(flat(&idx))
                        })
                        .collect()
                })
                .collect()
        };
        let map = MapFigure {
            title: format!(
                "Pattern {pattern}: maps over {} × {}{}{fixed_note}",
                axes[0].quantity.short(),
                axes[1].quantity.short(),
                if fixed_note.is_empty() { "" } else { " — " }
            ),
            x_label: axes[0].quantity.label(),
            y_label: axes[1].quantity.label(),
            xs: vals[0].clone(),
            ys: vals[1].clone(),
            panels: vec![
                MapPanel {
                    label: "total draft F (kN); × = minimum".into(),
                    z: grid(&|k| r.evaluations[k].draft_n / 1000.0),
                    mark_min: true,
                },
                MapPanel {
                    label: "soil looseness P (%); × = maximum".into(),
                    z: grid(&|k| r.evaluations[k].looseness_pct),
                    mark_min: false,
                },
            ],
        };
        files.extend(save(&map, dir, &format!("{stem}_map"))?);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contour_of_a_plane_is_a_straight_line() {
        // z = x: the level 0.5 crosses every cell row at x = 0.5.
        let xs = [0.0, 1.0];
        let ys = [0.0, 1.0, 2.0];
        let z = vec![vec![0.0, 0.0, 0.0], vec![1.0, 1.0, 1.0]];
        let segs = contour_segments(&xs, &ys, &z, 0.5);
        assert_eq!(segs.len(), 2);
        for s in segs {
            assert!((s[0].0 - 0.5).abs() < 1e-12 && (s[1].0 - 0.5).abs() < 1e-12);
        }
        assert!(contour_segments(&xs, &ys, &z, 2.0).is_empty());
    }

    #[test]
    fn figures_render_valid_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("soilbin-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fig = BarFigure {
            title: "bars".into(),
            categories: vec!["W".into(), "V".into(), "A".into()],
            panels: vec![("draft (kN)".into(), vec![30.0, 33.0, 31.0])],
        };
        let files = save(&fig, &dir, "bars").unwrap();
        let png = std::fs::read(&files[0]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(
            svg.contains("\nW\n") && svg.contains("draft (kN)"),
            "labels missing in SVG"
        );
        // Text is actually rasterised (the bundled font is in use): the PNG of a
        // labelled chart is much larger than that of a blank canvas.
        assert!(png.len() > 5_000, "png only {} bytes", png.len());
        std::fs::remove_dir_all(&dir).ok();
    }
}
