//! Figures of the measurements, each written as PNG and SVG from one drawing
//! routine: draft per tine over time with its steady window (the Fig. 11
//! analog), a cross-section with the surfaces before and after and the
//! disturbed region's boundary (the Fig. 13 analog), and a velocity slice as
//! a speed map with in-plane arrows (the Fig. 15 analog).
//!
//! The font, palette and PNG + SVG writing are the `figures` crate's.

use std::path::{Path, PathBuf};

use figures::{padded_range as range, t, Figure, FAMILY, PALETTE};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::disturbance::DisturbedRegion;
use super::force::{ForceSeries, SteadyForces};
use super::surface::SurfaceProfile;
use super::velocity::VelocitySlice;
use super::MeasureError;

/// Black, for the implement's total.
const BLACK_INDEX: usize = 7;

fn save<F: Figure>(fig: &F, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, MeasureError> {
    figures::save(fig, dir, stem).map_err(|e| MeasureError::io(&e.path, e.message))
}

/// One drawn curve: name, values at the series' instants, steady mean.
type Curve = (String, Vec<f64>, Option<f64>);

struct ForceFigure<'a> {
    title: &'a str,
    series: &'a ForceSeries,
    steady: Option<&'a SteadyForces>,
}

impl Figure for ForceFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1100, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(root.fill(&WHITE));
        let root = t!(root.titled(self.title, (FAMILY, 26)));
        let panels = root.split_evenly((2, 1));
        let time = self.series.time_s();
        let (t0, t1) = (
            time.first().copied().unwrap_or(0.0),
            time.last()
                .copied()
                .unwrap_or(1.0)
                .max(time.first().copied().unwrap_or(0.0) + 1e-9),
        );
        let n = self.series.parts().len();
        let curves: [Vec<Curve>; 2] = [
            (0..n)
                .map(|p| {
                    (
                        self.series.parts()[p].clone(),
                        self.series.draft_n(Some(p)),
                        self.steady.map(|s| s.parts[p].draft.mean),
                    )
                })
                .collect(),
            vec![(
                "implement".to_string(),
                self.series.draft_n(None),
                self.steady.map(|s| s.total.draft.mean),
            )],
        ];
        let labels = ["draft per tine (N)", "total draft (N)"];
        for ((area, curves), label) in panels.iter().zip(&curves).zip(labels) {
            let (y0, y1) = range(curves.iter().flat_map(|c| c.1.iter().copied()));
            let mut chart = t!(ChartBuilder::on(area)
                .margin(12)
                .margin_right(30)
                .x_label_area_size(45)
                .y_label_area_size(85)
                .build_cartesian_2d(t0..t1, y0..y1));
            t!(chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(label)
                .label_style((FAMILY, 15))
                .axis_desc_style((FAMILY, 17))
                .light_line_style(RGBColor(235, 235, 235))
                .draw());
            if let Some(s) = self.steady {
                let band = RGBColor(120, 120, 120).mix(0.12).filled();
                t!(chart.draw_series([Rectangle::new([(s.start_s, y0), (s.end_s, y1)], band)]))
                    .label("steady window")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], band));
            }
            for (i, (name, y, _)) in curves.iter().enumerate() {
                let c = if curves.len() == 1 {
                    PALETTE[BLACK_INDEX]
                } else {
                    PALETTE[i % 6]
                };
                let pts = time.iter().copied().zip(y.iter().copied());
                t!(chart.draw_series(LineSeries::new(pts, c.stroke_width(1))))
                    .label(name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                    });
            }
            // The means over the curves, so the noise does not hide them.
            for (i, (_, _, mean)) in curves.iter().enumerate() {
                let c = if curves.len() == 1 {
                    PALETTE[BLACK_INDEX]
                } else {
                    PALETTE[i % 6]
                };
                if let (Some(m), Some(s)) = (mean, self.steady) {
                    t!(chart.draw_series([PathElement::new(
                        vec![(s.start_s, *m), (s.end_s, *m)],
                        WHITE.stroke_width(6),
                    )]));
                    t!(chart.draw_series([PathElement::new(
                        vec![(s.start_s, *m), (s.end_s, *m)],
                        c.stroke_width(3),
                    )]));
                }
            }
            t!(chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font((FAMILY, 14))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .draw());
        }
        Ok(())
    }
}

/// Draft per tine (top) and of the implement (bottom) against time, with the
/// steady window shaded and its means drawn as thick segments.
pub fn plot_forces(
    series: &ForceSeries,
    steady: Option<&SteadyForces>,
    title: &str,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, MeasureError> {
    save(
        &ForceFigure {
            title,
            series,
            steady,
        },
        dir,
        stem,
    )
}

struct SectionFigure<'a> {
    title: &'a str,
    before: &'a SurfaceProfile,
    after: &'a SurfaceProfile,
    region: Option<&'a DisturbedRegion>,
}

impl Figure for SectionFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1100, 650)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(root.fill(&WHITE));
        let root = t!(root.titled(self.title, (FAMILY, 24)));
        let cm = |p: &[f64; 2]| (p[0] * 100.0, p[1] * 100.0);
        let before: Vec<(f64, f64)> = self.before.points_m().iter().map(cm).collect();
        let after: Vec<(f64, f64)> = self.after.points_m().iter().map(cm).collect();
        let boundary: Vec<(f64, f64)> = self
            .region
            .map(|r| r.boundary_m.iter().map(cm).collect())
            .unwrap_or_default();
        let all = || before.iter().chain(&after).chain(&boundary);
        let (y0, y1) = range(all().map(|p| p.0));
        let (z0, z1) = range(all().map(|p| p.1));
        let mut chart = t!(ChartBuilder::on(&root)
            .margin(14)
            .margin_right(30)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(y0..y1, z0..z1));
        t!(chart
            .configure_mesh()
            .x_desc("y (cm)")
            .y_desc("z (cm)")
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw());
        if let Some(r) = self.region {
            let h = r.cell_m * 100.0;
            let fill = PALETTE[4].mix(0.35).filled();
            t!(chart.draw_series(r.cells.iter().map(|&(j, k)| {
                Rectangle::new(
                    [
                        (j as f64 * h, k as f64 * h),
                        ((j + 1) as f64 * h, (k + 1) as f64 * h),
                    ],
                    fill,
                )
            })))
            .label("disturbed cells")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], fill));
            let c = PALETTE[1];
            t!(chart.draw_series(LineSeries::new(boundary.clone(), c.stroke_width(2))))
                .label("disturbance boundary")
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                });
        }
        for (pts, name, c) in [
            (&before, "surface before", RGBColor(120, 120, 120)),
            (&after, "surface after", PALETTE[0]),
        ] {
            t!(chart.draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2))))
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                });
        }
        t!(chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw());
        Ok(())
    }
}

/// A cross-section: the surface before and after, and the disturbed cells
/// with their boundary (all in the frame the measurements were taken in), cm.
pub fn plot_section(
    before: &SurfaceProfile,
    after: &SurfaceProfile,
    region: Option<&DisturbedRegion>,
    title: &str,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, MeasureError> {
    save(
        &SectionFigure {
            title,
            before,
            after,
            region,
        },
        dir,
        stem,
    )
}

/// A perceptually ordered map from dark blue (0) to yellow (1).
fn speed_colour(f: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 5] = [
        [48.0, 18.0, 95.0],
        [49.0, 91.0, 141.0],
        [32.0, 146.0, 140.0],
        [102.0, 199.0, 94.0],
        [250.0, 230.0, 40.0],
    ];
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (f.floor() as usize).min(3);
    let w = f - i as f64;
    let c = |k: usize| (STOPS[i][k] + w * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// Width of the velocity figure's colour-bar strip, px.
const COLOUR_BAR_PX: u32 = 150;

struct VelocityFigure<'a> {
    title: &'a str,
    slice: &'a VelocitySlice,
}

impl VelocityFigure<'_> {
    fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let s = &self.slice.spec;
        let u1 = s.u_range_m.0 + self.slice.nu as f64 * s.cell_m;
        let v1 = s.v_range_m.0 + self.slice.nv as f64 * s.cell_m;
        ((s.u_range_m.0, u1), (s.v_range_m.0, v1))
    }
}

impl Figure for VelocityFigure<'_> {
    fn size(&self) -> (u32, u32) {
        // Near-equal scales on both axes, so the arrows point the way the particles go: the
        // longer side of the plot gets 1000 px, the other its share (at least 300 px), plus
        // room for the title, the axis labels and the colour bar.
        let ((u0, u1), (v0, v1)) = self.extent();
        let (du, dv) = (u1 - u0, v1 - v0);
        let scale = 1000.0 / du.max(dv);
        let (pu, pv) = ((du * scale).max(300.0), (dv * scale).max(300.0));
        ((pu + 95.0) as u32 + COLOUR_BAR_PX, (pv + 110.0) as u32)
    }

    fn draw<DB: DrawingBackend>(&self, whole: &DrawingArea<DB, Shift>) -> Result<(), String> {
        t!(whole.fill(&WHITE));
        let root = t!(whole.titled(self.title, (FAMILY, 24)));
        let (w, _) = root.dim_in_pixel();
        let (main, bar) = root.split_horizontally(w.saturating_sub(COLOUR_BAR_PX));
        let sl = self.slice;
        let ((u0, u1), (v0, v1)) = self.extent();
        let (un, vn) = sl.spec.plane.axis_names();
        let cm = 100.0;
        let mut chart = t!(ChartBuilder::on(&main)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(u0 * cm..u1 * cm, v0 * cm..v1 * cm));
        t!(chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(format!("{un} (cm)"))
            .y_desc(format!("{vn} (cm)"))
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .draw());
        let speed: Vec<f64> = sl
            .mean_velocity_m_per_s
            .iter()
            .map(|v| v.length())
            .collect();
        let vmax = speed
            .iter()
            .zip(&sl.count)
            .filter(|(_, &c)| c > 0)
            .fold(0.0f64, |m, (&s, _)| m.max(s))
            .max(1e-12);
        let h = sl.spec.cell_m * cm;
        let mut cells = Vec::new();
        for iv in 0..sl.nv {
            for iu in 0..sl.nu {
                let i = iu + sl.nu * iv;
                if sl.count[i] == 0 {
                    continue;
                }
                let (x, y) = (u0 * cm + iu as f64 * h, v0 * cm + iv as f64 * h);
                cells.push(Rectangle::new(
                    [(x, y), (x + h, y + h)],
                    speed_colour(speed[i] / vmax).filled(),
                ));
            }
        }
        t!(chart.draw_series(cells));
        // Arrows of the in-plane velocity, drawn in pixels (the longest is 0.9 cell).
        let px = |u: f64, v: f64| chart.backend_coord(&(u, v));
        let cell_px = {
            let (a, b) = (px(u0 * cm, v0 * cm), px(u0 * cm + h, v0 * cm));
            (b.0 - a.0).abs().max(2) as f64
        };
        let mut arrows = Vec::new();
        for iv in 0..sl.nv {
            for iu in 0..sl.nu {
                let i = iu + sl.nu * iv;
                if sl.count[i] == 0 {
                    continue;
                }
                let (du, dv) = sl.in_plane(sl.mean_velocity_m_per_s[i]);
                let len = (du * du + dv * dv).sqrt() / vmax * 0.9 * cell_px;
                if len < 1.0 {
                    continue;
                }
                let (cu, cv) = sl.centre_m(iu, iv);
                let c = px(cu * cm, cv * cm);
                let n = (du * du + dv * dv).sqrt();
                // Screen y grows downward.
                let (ex, ey) = (du / n, -dv / n);
                let tail = (c.0 as f64 - 0.5 * len * ex, c.1 as f64 - 0.5 * len * ey);
                let tip = (c.0 as f64 + 0.5 * len * ex, c.1 as f64 + 0.5 * len * ey);
                let head = 0.35 * len;
                let side = |s: f64| {
                    (
                        (tip.0 - head * (ex * 0.87 - s * ey * 0.5)).round() as i32,
                        (tip.1 - head * (ey * 0.87 + s * ex * 0.5)).round() as i32,
                    )
                };
                let tip_i = (tip.0.round() as i32, tip.1.round() as i32);
                let tail_i = (tail.0.round() as i32, tail.1.round() as i32);
                arrows.push(PathElement::new(vec![tail_i, tip_i], WHITE.stroke_width(1)));
                arrows.push(PathElement::new(
                    vec![side(1.0), tip_i, side(-1.0)],
                    WHITE.stroke_width(1),
                ));
            }
        }
        for a in arrows {
            t!(whole.draw(&a));
        }
        // Colour bar.
        let mut cb = t!(ChartBuilder::on(&bar)
            .margin(12)
            .margin_top(40)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(0.0..1.0, 0.0..vmax));
        t!(cb
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc("speed (m/s)")
            .label_style((FAMILY, 13))
            .axis_desc_style((FAMILY, 15))
            .draw());
        let steps = 64;
        t!(cb.draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, a * vmax), (1.0, b * vmax)],
                speed_colour(0.5 * (a + b)).filled(),
            )
        })));
        Ok(())
    }
}

/// A velocity slice: cells coloured by mean speed, white arrows of the
/// in-plane mean velocity, empty cells left white.
pub fn plot_velocity(
    slice: &VelocitySlice,
    title: &str,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, MeasureError> {
    save(&VelocityFigure { title, slice }, dir, stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_writes_a_png_and_an_svg() {
        use crate::measure::disturbance::{disturbed_region, DisturbanceGrid};
        use crate::measure::force::{ForceSample, SteadyRule};
        use crate::measure::surface::surface_profile;
        use crate::measure::surface::tests::{lattice, section, R};
        use crate::measure::velocity::{velocity_slice, SlicePlane, SliceSpec};
        use glam::DVec3;

        let dir = std::env::temp_dir().join(format!("tillage-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut fs = ForceSeries::new(vec!["a".into(), "b".into()]).unwrap();
        for k in 0..100 {
            let d = ForceSample {
                draft_n: (k as f64).min(50.0),
                ..Default::default()
            };
            fs.push(k as f64 * 0.01, &[d, d]).unwrap();
        }
        let steady = fs
            .steady(&SteadyRule {
                penetration_end_s: 0.505,
                lag_s: 0.1,
                end_margin_s: 0.05,
                min_duration_s: 0.2,
                min_samples: 10,
                max_drift_fraction: None,
            })
            .unwrap();
        let p = lattice(10, 20, 5);
        let r = vec![R; p.len()];
        let prof = surface_profile(&p, &r, &section(20)).unwrap();
        let moved: Vec<bool> = p.iter().map(|q| q.y < 0.05).collect();
        let grid = DisturbanceGrid {
            x_min_m: 0.0,
            x_max_m: 1.0,
            cell_m: 2.0 * R,
            min_fraction: 0.5,
            surface_z_m: 10.0 * R,
        };
        let region = disturbed_region(&p, &moved, &grid).unwrap();
        let v = vec![DVec3::new(0.5, 0.0, 0.2); p.len()];
        let slice = velocity_slice(
            &p,
            &v,
            &SliceSpec {
                plane: SlicePlane::Cross { x_m: 0.05 },
                half_thickness_m: 0.02,
                u_range_m: (0.0, 0.2),
                v_range_m: (0.0, 0.05),
                cell_m: 0.01,
            },
        )
        .unwrap();
        let mut files = plot_forces(&fs, Some(&steady), "forces", &dir, "f").unwrap();
        files.extend(plot_section(&prof, &prof, Some(&region), "section", &dir, "s").unwrap());
        files.extend(plot_velocity(&slice, "velocity", &dir, "v").unwrap());
        assert_eq!(files.len(), 6);
        for f in &files {
            let bytes = std::fs::read(f).unwrap();
            match f.extension().and_then(|e| e.to_str()) {
                Some("png") => assert_eq!(&bytes[..4], b"\x89PNG", "{}", f.display()),
                _ => assert!(
                    String::from_utf8_lossy(&bytes).contains("<svg"),
                    "{}",
                    f.display()
                ),
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn colour_map_runs_dark_to_light() {
        let lum = |c: RGBColor| 0.3 * c.0 as f64 + 0.59 * c.1 as f64 + 0.11 * c.2 as f64;
        let mut last = -1.0;
        for k in 0..=20 {
            let l = lum(speed_colour(k as f64 / 20.0));
            assert!(l > last, "luminance must rise with speed");
            last = l;
        }
        assert_eq!(speed_colour(f64::NAN), speed_colour(0.0));
    }
}
