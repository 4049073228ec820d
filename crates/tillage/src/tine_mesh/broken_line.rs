//! The broken-line tine of Table 1 as a closed mesh: a side profile (x
//! forward, z up, tip at the origin) extruded over the tine's thickness.
//!
//! The profile's leading edge, from the tip up, is a straight tip face at the
//! penetration angle θ_B to the horizontal, the fillet of radius R that turns
//! it to vertical, and the vertical straight section h_B, continued by
//! `top_extension_m` up to the shank's top. The shank is t_B wide fore and aft
//! along the straight section; below it the trailing edge curves round the
//! fillet's centre and meets a flat sole at the tip's depth, so that the tip
//! is the tine's lowest and foremost point (see docs/tillage.md for why each
//! open dimension was read this way).

use std::f64::consts::FRAC_PI_2;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use geometry::TriangleMesh;
use implement::{BrokenLineTineGeometry, TineGeometry};

use super::solid::Solid;
use super::{segments_cross, TineMeshError};

/// The broken-line tine: Table 1 plus the readings Table 1 leaves open.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrokenLineShape {
    /// θ_B, R, h_B, W_B (thickness), t_B (shank width) of Table 1.
    pub table: BrokenLineTineGeometry,
    /// Length of the straight tip face at θ_B below the fillet, m.
    pub tip_face_length_m: f64,
    /// Length of the flat sole behind the tip, at the tip's depth, m.
    pub sole_length_m: f64,
    /// Vertical shank above the straight section, up to the shank's top, m.
    pub top_extension_m: f64,
    /// Flat segments along the fillet (and along the trailing curve).
    pub fillet_segments: u32,
}

impl Default for BrokenLineShape {
    fn default() -> Self {
        BrokenLineShape {
            table: TineGeometry::TABLE_1.broken_line,
            tip_face_length_m: 0.08,
            sole_length_m: 0.10,
            top_extension_m: 0.10,
            fillet_segments: 12,
        }
    }
}

/// The side profile, x forward and z up from the tip, counter-clockwise
/// (material on the left of travel), with the two edges the side faces are
/// strips between.
#[derive(Debug, Clone)]
pub struct BrokenLineProfile {
    /// Leading edge from the fillet's top (index 0) to the tip face's top
    /// (last), one point per fillet vertex, m.
    pub leading_m: Vec<[f64; 2]>,
    /// Trailing edge from the straight section's bottom (index 0) to the
    /// sole's back end (last), paired with `leading_m`, m.
    pub trailing_m: Vec<[f64; 2]>,
    /// Straight section (and extension) of the leading and trailing edges,
    /// from the fillet's top upwards (index 0 is `leading_m[0]` /
    /// `trailing_m[0]`), m.
    pub leading_straight_m: Vec<[f64; 2]>,
    pub trailing_straight_m: Vec<[f64; 2]>,
    /// Centre of the fillet, m.
    pub fillet_centre_m: [f64; 2],
}

impl BrokenLineProfile {
    /// The closed outline, counter-clockwise in (x, z), starting at the tip.
    pub fn outline(&self) -> Vec<[f64; 2]> {
        let mut o = vec![[0.0, 0.0]];
        o.extend(self.leading_m.iter().rev());
        o.extend(self.leading_straight_m.iter().skip(1));
        o.extend(self.trailing_straight_m.iter().skip(1).rev());
        o.extend(self.trailing_m.iter());
        o
    }
}

impl BrokenLineShape {
    fn check(&self) -> Result<(), TineMeshError> {
        let t = &self.table;
        let positive = [
            ("fillet_radius_m", t.fillet_radius_m),
            ("straight_length_m", t.straight_length_m),
            ("thickness_m", t.thickness_m),
            ("shank_width_m", t.shank_width_m),
            ("tip_face_length_m", self.tip_face_length_m),
            ("sole_length_m", self.sole_length_m),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(TineMeshError::invalid(
                    "broken-line",
                    name,
                    v,
                    "must be > 0",
                ));
            }
        }
        if !(self.top_extension_m.is_finite() && self.top_extension_m >= 0.0) {
            return Err(TineMeshError::invalid(
                "broken-line",
                "top_extension_m",
                self.top_extension_m,
                "must be ≥ 0",
            ));
        }
        if !(t.penetration_angle_deg > 0.0 && t.penetration_angle_deg < 90.0) {
            return Err(TineMeshError::invalid(
                "broken-line",
                "penetration_angle_deg",
                t.penetration_angle_deg,
                "must lie inside (0, 90)",
            ));
        }
        if self.fillet_segments < 2 {
            return Err(TineMeshError::invalid(
                "broken-line",
                "fillet_segments",
                self.fillet_segments as f64,
                "must be ≥ 2",
            ));
        }
        Ok(())
    }

    /// The side profile.
    pub fn profile(&self) -> Result<BrokenLineProfile, TineMeshError> {
        self.check()?;
        let t = &self.table;
        let theta = t.penetration_angle_deg.to_radians();
        let r = t.fillet_radius_m;
        let n = self.fillet_segments as usize;
        // top of the tip face; the fillet is tangent to it there
        let p1 = [
            -self.tip_face_length_m * theta.cos(),
            self.tip_face_length_m * theta.sin(),
        ];
        let c = [p1[0] + r * theta.sin(), p1[1] + r * theta.cos()];
        let phi_end = FRAC_PI_2 - theta;
        let on_circle =
            |phi: f64, radius: f64| [c[0] - radius * phi.cos(), c[1] - radius * phi.sin()];
        let leading: Vec<[f64; 2]> = (0..=n)
            .map(|k| on_circle(phi_end * k as f64 / n as f64, r))
            .collect();
        // trailing curve: radius about the fillet centre from R + t_B (the
        // straight section's width) down to the sole's back end, meeting the
        // sole tangentially so the sole stays the lowest line
        let s = [-self.sole_length_m, 0.0];
        let phi_s = (c[1] - s[1]).atan2(c[0] - s[0]);
        let r_s = ((c[0] - s[0]).powi(2) + (c[1] - s[1]).powi(2)).sqrt();
        if r_s <= r {
            return Err(TineMeshError::invalid(
                "broken-line",
                "sole_length_m",
                self.sole_length_m,
                "puts the sole's end inside the fillet circle (lengthen the sole or the tip face)",
            ));
        }
        if phi_s >= phi_end {
            return Err(TineMeshError::invalid(
                "broken-line",
                "sole_length_m",
                self.sole_length_m,
                "is shorter than the tip face's reach (lengthen the sole)",
            ));
        }
        let r0 = r + t.shank_width_m;
        let slope_s = -r_s * phi_s.cos() / phi_s.sin();
        let b = (r0 - r_s + slope_s * phi_s) / (phi_s * phi_s);
        let a = slope_s - 2.0 * b * phi_s;
        let radius = |phi: f64| r0 + a * phi + b * phi * phi;
        let trailing: Vec<[f64; 2]> = (0..=n)
            .map(|k| {
                let phi = phi_s * k as f64 / n as f64;
                if k == n {
                    s
                } else {
                    on_circle(phi, radius(phi))
                }
            })
            .collect();
        if (0..=8 * n).any(|k| radius(phi_s * k as f64 / (8 * n) as f64) <= r) {
            return Err(TineMeshError::Construction(
                "broken-line: the trailing curve crosses the fillet (shank width too small for this tip)".into(),
            ));
        }
        let x_front = c[0] - r;
        let x_back = x_front - t.shank_width_m;
        let z_f = c[1];
        let mut heights = vec![z_f, z_f + t.straight_length_m];
        if self.top_extension_m > 0.0 {
            heights.push(z_f + t.straight_length_m + self.top_extension_m);
        }
        let profile = BrokenLineProfile {
            leading_m: leading,
            trailing_m: trailing,
            leading_straight_m: heights.iter().map(|&z| [x_front, z]).collect(),
            trailing_straight_m: heights.iter().map(|&z| [x_back, z]).collect(),
            fillet_centre_m: c,
        };
        if segments_cross(&profile.outline()) {
            return Err(TineMeshError::Construction(
                "broken-line: the side profile crosses itself".into(),
            ));
        }
        Ok(profile)
    }

    /// The closed mesh (one part, `part`), tip at the origin, thickness
    /// centred on y = 0.
    pub fn mesh(&self, part: &str) -> Result<TriangleMesh, TineMeshError> {
        let p = self.profile()?;
        let half = 0.5 * self.table.thickness_m;
        let outline = p.outline();
        let mut solid = Solid::default();
        // vertex pair (y = −w/2, y = +w/2) of every outline point
        let pairs: Vec<[u32; 2]> = outline
            .iter()
            .map(|q| {
                [
                    solid.vertex(DVec3::new(q[0], -half, q[1])),
                    solid.vertex(DVec3::new(q[0], half, q[1])),
                ]
            })
            .collect();
        let m = outline.len();
        let n = p.leading_m.len() - 1;
        let ns = p.leading_straight_m.len();
        // outline indices: tip 0; leading[k] at 1 + n − k; straight leading
        // above leading[0] from n + 2; trailing straight reversed; trailing[k]
        let lead = |k: usize| 1 + n - k;
        let lead_straight = |j: usize| if j == 0 { lead(0) } else { n + 1 + j };
        let trail_straight = |j: usize| {
            if j == 0 {
                m - 1 - n
            } else {
                n + 1 + (ns - 1) + (ns - j)
            }
        };
        let trail = |k: usize| m - 1 - n + k;
        let mut cells: Vec<Vec<usize>> = Vec::new();
        for k in 0..n {
            cells.push(vec![lead(k), lead(k + 1), trail(k + 1), trail(k)]);
        }
        cells.push(vec![lead(n), 0, trail(n)]);
        for j in 0..ns - 1 {
            cells.push(vec![
                lead_straight(j),
                lead_straight(j + 1),
                trail_straight(j + 1),
                trail_straight(j),
            ]);
        }
        for cell in &cells {
            for (side, outward) in [(0, -DVec3::Y), (1, DVec3::Y)] {
                let lp: Vec<u32> = cell.iter().map(|&i| pairs[i][side]).collect();
                solid.face(&lp, outward);
            }
        }
        for i in 0..m {
            let j = (i + 1) % m;
            let (a, b) = (outline[i], outline[j]);
            // material on the left of a → b: outwards is to the right
            let outward = DVec3::new(b[1] - a[1], 0.0, -(b[0] - a[0]));
            solid.face(
                &[pairs[i][0], pairs[j][0], pairs[j][1], pairs[i][1]],
                outward,
            );
        }
        solid.into_mesh(part)
    }
}
