//! The disturbed region (the Fig. 13 analog): particles that moved more than
//! a threshold between the bed before the pass and the bed after it, placed
//! at their *original* positions and projected on the y–z plane, where a grid
//! of square cells gives the disturbed area and the lower envelope of the
//! disturbed cells gives the boundary, closed along the original surface as
//! the model's `disturbance_boundary` is.
//!
//! The original positions are used because the model's disturbance indicator
//! D(y, z) lives in the undeformed soil (every point lies below the original
//! surface); the heave above it is measured by the surface profile instead.

use std::collections::BTreeMap;

use glam::DVec3;

use super::{invalid, MeasureError};

/// When a particle counts as disturbed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Threshold {
    /// Displacement larger than this many of the particle's own radii.
    Radii(f64),
    /// Displacement larger than this distance, m.
    Metres(f64),
}

/// Particles whose displacement |after − before| exceeds `threshold`.
pub fn disturbed_mask(
    before: &[DVec3],
    after: &[DVec3],
    radii: &[f64],
    threshold: Threshold,
) -> Result<Vec<bool>, MeasureError> {
    if before.len() != after.len() || before.len() != radii.len() {
        return Err(invalid(format!(
            "{} before, {} after positions and {} radii",
            before.len(),
            after.len(),
            radii.len()
        )));
    }
    let ok = match threshold {
        Threshold::Radii(f) | Threshold::Metres(f) => f > 0.0 && f.is_finite(),
    };
    if !ok {
        return Err(invalid(format!("threshold {threshold:?} must be > 0")));
    }
    Ok(before
        .iter()
        .zip(after)
        .zip(radii)
        .map(|((b, a), &r)| {
            let limit = match threshold {
                Threshold::Radii(f) => f * r,
                Threshold::Metres(d) => d,
            };
            (*a - *b).length() > limit
        })
        .collect())
}

/// The projection grid and the steady part of the bed that is projected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceGrid {
    /// Only particles whose original x lies in [x_min_m, x_max_m] count
    /// (the stretch the tines crossed at full depth, away from entry and exit).
    pub x_min_m: f64,
    pub x_max_m: f64,
    /// Side of the square y–z cells, m; cell (j, k) covers
    /// [j h, (j + 1) h] × [k h, (k + 1) h].
    pub cell_m: f64,
    /// A cell is disturbed when at least this fraction of its particles is.
    pub min_fraction: f64,
    /// Height of the original surface in the same frame, m (closes the boundary).
    pub surface_z_m: f64,
}

/// The projected disturbed region.
#[derive(Debug, Clone, PartialEq)]
pub struct DisturbedRegion {
    pub cell_m: f64,
    /// Disturbed cells (j, k), sorted.
    pub cells: Vec<(i64, i64)>,
    pub area_m2: f64,
    /// Lower envelope from −y to +y, (y, z) m: for each lateral column with a
    /// disturbed cell, its centre y and the bottom of its lowest disturbed
    /// cell; closed by the first and last y at the original surface.
    pub boundary_m: Vec<[f64; 2]>,
    /// Lateral extent of the columns whose topmost occupied cell is disturbed, m
    /// (the disturbed surface seen from the particles, a check on D_A).
    pub surface_width_m: f64,
    /// Particles projected, and disturbed among them.
    pub particles: usize,
    pub disturbed_particles: usize,
}

/// Project the disturbed particles (by their original positions `before`).
pub fn disturbed_region(
    before: &[DVec3],
    disturbed: &[bool],
    grid: &DisturbanceGrid,
) -> Result<DisturbedRegion, MeasureError> {
    if before.len() != disturbed.len() {
        return Err(invalid(format!(
            "{} positions for {} disturbance flags",
            before.len(),
            disturbed.len()
        )));
    }
    let g = grid;
    if !(g.cell_m > 0.0
        && g.x_max_m > g.x_min_m
        && g.min_fraction > 0.0
        && g.min_fraction <= 1.0
        && g.surface_z_m.is_finite())
    {
        return Err(invalid(format!(
            "disturbance grid {g:?}: needs cell > 0, x_max > x_min, 0 < min_fraction ≤ 1"
        )));
    }
    // (total, disturbed) particles per cell.
    let mut counts: BTreeMap<(i64, i64), (usize, usize)> = BTreeMap::new();
    let (mut particles, mut hit) = (0, 0);
    for (p, &d) in before.iter().zip(disturbed) {
        if !(p.x >= g.x_min_m && p.x <= g.x_max_m) {
            continue;
        }
        let key = (
            (p.y / g.cell_m).floor() as i64,
            (p.z / g.cell_m).floor() as i64,
        );
        let c = counts.entry(key).or_default();
        c.0 += 1;
        particles += 1;
        if d {
            c.1 += 1;
            hit += 1;
        }
    }
    let is_disturbed = |&(n, d): &(usize, usize)| d > 0 && d as f64 >= g.min_fraction * n as f64;
    let cells: Vec<(i64, i64)> = counts
        .iter()
        .filter(|(_, c)| is_disturbed(c))
        .map(|(&k, _)| k)
        .collect();
    let h = g.cell_m;
    // Keys are sorted by (j, k): the first disturbed cell of each column is its lowest.
    let mut lower: Vec<[f64; 2]> = Vec::new();
    let mut last_j = None;
    for &(j, k) in &cells {
        if last_j != Some(j) {
            lower.push([(j as f64 + 0.5) * h, k as f64 * h]);
            last_j = Some(j);
        }
    }
    let mut boundary_m = Vec::with_capacity(lower.len() + 2);
    if let (Some(first), Some(last)) = (lower.first(), lower.last()) {
        boundary_m.push([first[0], g.surface_z_m]);
        boundary_m.extend(lower.iter().copied());
        boundary_m.push([last[0], g.surface_z_m]);
    }
    // Topmost occupied cell of each column, and whether it is disturbed.
    let mut top: BTreeMap<i64, (i64, bool)> = BTreeMap::new();
    for (&(j, k), c) in &counts {
        let e = top.entry(j).or_insert((k, false));
        if k >= e.0 {
            *e = (k, is_disturbed(c));
        }
    }
    let surf: Vec<i64> = top.iter().filter(|(_, t)| t.1).map(|(&j, _)| j).collect();
    let surface_width_m = match (surf.first(), surf.last()) {
        (Some(a), Some(b)) => (b - a + 1) as f64 * h,
        _ => 0.0,
    };
    Ok(DisturbedRegion {
        cell_m: h,
        area_m2: cells.len() as f64 * h * h,
        cells,
        boundary_m,
        surface_width_m,
        particles,
        disturbed_particles: hit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::surface::tests::{lattice, R};

    /// Lattice 20 × 30 × 10 (top at 20R = 0.1 m); particles with y in
    /// [0.06, 0.2] and z above 0.04 m move 2.97R forward and up, the rest creep 0.4R.
    fn rectangle_field() -> (Vec<DVec3>, Vec<DVec3>) {
        let before = lattice(20, 30, 10);
        let after = before
            .iter()
            .map(|&p| {
                if p.y > 0.06 && p.y < 0.2 && p.z > 0.04 {
                    p + DVec3::new(2.0 * R, 0.0, 2.2 * R)
                } else {
                    p + DVec3::new(0.0, 0.4 * R, 0.0)
                }
            })
            .collect();
        (before, after)
    }

    fn grid() -> DisturbanceGrid {
        DisturbanceGrid {
            x_min_m: 0.0,
            x_max_m: 0.2,
            cell_m: 2.0 * R,
            min_fraction: 0.5,
            surface_z_m: 20.0 * R,
        }
    }

    #[test]
    fn a_rectangle_of_moved_particles_has_its_area_and_floor() {
        let (before, after) = rectangle_field();
        let radii = vec![R; before.len()];
        let d = disturbed_mask(&before, &after, &radii, Threshold::Radii(1.0)).unwrap();
        let reg = disturbed_region(&before, &d, &grid()).unwrap();
        // 14 columns (y 0.06..0.2) × 6 layers (z 0.04..0.1) of 1 cm cells.
        assert_eq!(reg.cells.len(), 14 * 6);
        assert!((reg.area_m2 - 0.14 * 0.06).abs() < 1e-12, "{}", reg.area_m2);
        assert_eq!(reg.boundary_m.len(), 14 + 2);
        let near =
            |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12;
        assert!(
            near(reg.boundary_m[0], [0.065, 0.1]),
            "{:?}",
            reg.boundary_m[0]
        );
        assert!(
            near(reg.boundary_m[15], [0.195, 0.1]),
            "{:?}",
            reg.boundary_m[15]
        );
        for p in &reg.boundary_m[1..15] {
            assert!((p[1] - 0.04).abs() < 1e-12, "{p:?}");
        }
        assert!((reg.surface_width_m - 0.14).abs() < 1e-12);
        assert_eq!(reg.disturbed_particles, 20 * 14 * 6);
        // Moves below the threshold are not disturbance: a 2R threshold still sees the 2.97R move,
        // a 4R one sees nothing.
        let d4 = disturbed_mask(&before, &after, &radii, Threshold::Radii(4.0)).unwrap();
        assert!(d4.iter().all(|&x| !x));
        let dm = disturbed_mask(&before, &after, &radii, Threshold::Metres(0.01)).unwrap();
        assert_eq!(dm, d);
    }

    #[test]
    fn a_v_shaped_region_has_its_area_to_a_cell() {
        // Disturbed where the depth below the surface is less than 0.06 − |y − 0.152|: a
        // triangle of half-width 0.06 m and depth 0.06 m, area 0.0036 m² (apex off the cell
        // centres, so no particle sits exactly on an edge).
        let before = lattice(10, 30, 10);
        let top = 20.0 * R;
        let disturbed: Vec<bool> = before
            .iter()
            .map(|p| top - p.z < 0.06 - (p.y - 0.152).abs())
            .collect();
        let reg = disturbed_region(&before, &disturbed, &grid()).unwrap();
        // Cell-centre sampling of the sloping edges: within a tenth of the area on 1 cm cells.
        assert!(
            (reg.area_m2 - 0.0036).abs() < 0.1 * 0.0036,
            "{}",
            reg.area_m2
        );
        // The envelope's deepest point lies under the apex, within a cell of 0.04 m.
        let deepest = reg
            .boundary_m
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (0.04 - 1e-12..=0.05 + 1e-12).contains(&deepest),
            "{deepest}"
        );
        let apex = reg
            .boundary_m
            .iter()
            .find(|p| (p[1] - deepest).abs() < 1e-12)
            .unwrap();
        assert!((apex[0] - 0.152).abs() < 0.011, "{apex:?}");
        // Closed along the original surface on both sides.
        let (first, last) = (reg.boundary_m[0], *reg.boundary_m.last().unwrap());
        assert_eq!((first[1], last[1]), (top, top));
        // The triangle meets the surface at y = 0.092 and 0.212 m; the outermost columns whose top
        // cell is inside it are centred at 0.105 and 0.205 m.
        assert!(
            (first[0] - 0.105).abs() < 1e-9 && (last[0] - 0.205).abs() < 1e-9,
            "{first:?} {last:?}"
        );
    }

    #[test]
    fn isolated_knocks_do_not_make_a_region_unless_asked() {
        // One particle in ten along x moved in each cell of a strip: a rearrangement, not tillage.
        let before = lattice(10, 30, 10);
        let disturbed: Vec<bool> = before.iter().map(|p| p.x < 2.0 * R && p.z > 0.08).collect();
        let reg = disturbed_region(&before, &disturbed, &grid()).unwrap();
        assert_eq!(reg.area_m2, 0.0);
        assert!(reg.boundary_m.is_empty());
        let any = DisturbanceGrid {
            min_fraction: 0.05,
            ..grid()
        };
        let reg = disturbed_region(&before, &disturbed, &any).unwrap();
        assert_eq!(reg.cells.len(), 30 * 2);
        // Particles outside the x range are not projected at all.
        let far = DisturbanceGrid {
            x_min_m: 0.05,
            ..any
        };
        assert_eq!(
            disturbed_region(&before, &disturbed, &far).unwrap().area_m2,
            0.0
        );
    }
}
