//! Particle (solid) volume inside a fixed control box, for the bulk-density
//! cross-check of looseness: the solid fraction of the same box before and
//! after the pass.
//!
//! A sphere wholly inside counts its whole volume, one wholly outside counts
//! nothing; a sphere crossing a face is integrated over 32 × 32 vertical
//! columns, each column's chord cut exactly by the box's z interval and its
//! footprint weighted by the part of it inside the box's x and y intervals,
//! scaled to the exact sphere volume. A face through a layer of grains is then
//! not an all-or-nothing step (error well under 1 % of the crossing sphere).

use glam::DVec3;

use super::{invalid, MeasureError};

/// An axis-aligned box in the bed frame, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlBox {
    pub min_m: DVec3,
    pub max_m: DVec3,
}

impl ControlBox {
    pub fn volume_m3(&self) -> f64 {
        let d = self.max_m - self.min_m;
        d.x * d.y * d.z
    }
}

/// Columns per side of the x–y quadrature over a crossing sphere.
const COLUMNS: usize = 32;

/// Length of [lo, hi] ∩ [a, b].
fn overlap(lo: f64, hi: f64, a: f64, b: f64) -> f64 {
    (hi.min(b) - lo.max(a)).max(0.0)
}

fn sphere_part_in_box(c: DVec3, r: f64, b: &ControlBox) -> f64 {
    let full = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let lo = c - DVec3::splat(r);
    let hi = c + DVec3::splat(r);
    if lo.cmpge(b.min_m).all() && hi.cmple(b.max_m).all() {
        return full;
    }
    if hi.cmplt(b.min_m).any() || lo.cmpgt(b.max_m).any() {
        return 0.0;
    }
    // Vertical columns over the sphere's x–y square: the chord of each column is cut by the
    // box's z interval exactly, and each column is weighted by the part of its footprint inside
    // the box's x and y intervals, so no face is rounded to a column edge.
    let h = 2.0 * r / COLUMNS as f64;
    let (mut whole, mut inside) = (0.0, 0.0);
    for i in 0..COLUMNS {
        let x0 = lo.x + i as f64 * h;
        let fx = overlap(x0, x0 + h, b.min_m.x, b.max_m.x) / h;
        let dx = x0 + 0.5 * h - c.x;
        for j in 0..COLUMNS {
            let y0 = lo.y + j as f64 * h;
            let dy = y0 + 0.5 * h - c.y;
            let s2 = r * r - dx * dx - dy * dy;
            if s2 <= 0.0 {
                continue;
            }
            let s = s2.sqrt();
            whole += 2.0 * s;
            let fy = overlap(y0, y0 + h, b.min_m.y, b.max_m.y) / h;
            if fx > 0.0 && fy > 0.0 {
                inside += fx * fy * overlap(c.z - s, c.z + s, b.min_m.z, b.max_m.z);
            }
        }
    }
    full * inside / whole
}

/// Volume of the particles inside `b`, m³.
pub fn solid_volume_in_box(
    positions: &[DVec3],
    radii: &[f64],
    b: &ControlBox,
) -> Result<f64, MeasureError> {
    if positions.len() != radii.len() {
        return Err(invalid(format!(
            "{} positions for {} radii",
            positions.len(),
            radii.len()
        )));
    }
    if !(b.max_m.cmpgt(b.min_m).all() && b.min_m.is_finite() && b.max_m.is_finite()) {
        return Err(invalid(format!("control box {b:?} is empty or not finite")));
    }
    Ok(positions
        .iter()
        .zip(radii)
        .map(|(&c, &r)| sphere_part_in_box(c, r, b))
        .sum())
}

/// Solid fraction (particle volume / box volume) of `b`.
pub fn solid_fraction(
    positions: &[DVec3],
    radii: &[f64],
    b: &ControlBox,
) -> Result<f64, MeasureError> {
    Ok(solid_volume_in_box(positions, radii, b)? / b.volume_m3())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_cut_sphere_counts_its_cap() {
        let r: f64 = 0.01;
        let c = DVec3::new(0.3, -0.2, 0.1);
        let full = 4.0 / 3.0 * PI * r.powi(3);
        for axis in 0..3 {
            for cut in [-0.93, -0.7, -0.3, 0.0, 0.4, 0.8, 0.97] {
                let mut max = DVec3::splat(1.0);
                max[axis] = c[axis] + cut * r;
                let b = ControlBox {
                    min_m: DVec3::splat(-1.0),
                    max_m: max,
                };
                // Volume of the sphere on the low side of the plane (a spherical cap).
                let hcap = r + cut * r;
                let exact = PI * hcap * hcap * (3.0 * r - hcap) / 3.0;
                let got = solid_volume_in_box(&[c], &[r], &b).unwrap();
                assert!(
                    (got - exact).abs() < 0.003 * full,
                    "axis {axis} cut {cut}: {got} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn whole_lattice_has_the_simple_cubic_fraction() {
        let p = crate::measure::surface::tests::lattice(6, 6, 6);
        let r = crate::measure::surface::tests::R;
        let b = ControlBox {
            min_m: DVec3::ZERO,
            max_m: DVec3::splat(12.0 * r),
        };
        let phi = solid_fraction(&p, &vec![r; p.len()], &b).unwrap();
        assert!((phi - PI / 6.0).abs() < 1e-12, "{phi}");
        assert!(solid_volume_in_box(&p, &[r], &b).is_err());
    }
}
