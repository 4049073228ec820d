//! The winged auxiliary tine of Table 1 as a closed mesh: an inclined share
//! (the 5 × 6 cm tip and the wings behind it, one flat slab at the
//! penetration angle θ_A) and a vertical shank plate standing on the share
//! from the wing root backwards.
//!
//! Local frame: x forward, y to the left, z up; the origin is the middle of
//! the share's leading edge, the tine's lowest and foremost line. In the
//! share's own coordinates u runs back and up along the slab, v = y, and w is
//! the slab's normal (thickness) direction.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use geometry::TriangleMesh;
use implement::{AuxiliaryTineGeometry, TineGeometry};

use super::solid::Solid;
use super::TineMeshError;

/// The winged auxiliary tine: Table 1 plus the readings Table 1 leaves open.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WingedAuxiliaryShape {
    /// θ_A, W_A (thickness), t_A (shank width), tip length and width, wing
    /// width I_A (the span of both wings together) of Table 1.
    pub table: AuxiliaryTineGeometry,
    /// Thickness of the share (tip and wings) normal to its faces, m.
    pub share_thickness_m: f64,
    /// Length of the bevel that sharpens the leading edge, along the share, m.
    pub bevel_length_m: f64,
    /// Sweep of each wing's leading edge back from the lateral direction, degrees.
    pub wing_sweep_deg: f64,
    /// Chord of the wing at its outer end, along the share, m.
    pub wing_chord_m: f64,
    /// Height of the shank's top above the tip, m.
    pub shank_height_m: f64,
}

impl Default for WingedAuxiliaryShape {
    fn default() -> Self {
        WingedAuxiliaryShape {
            table: TineGeometry::TABLE_1.auxiliary,
            share_thickness_m: 0.012,
            bevel_length_m: 0.02,
            wing_sweep_deg: 45.0,
            wing_chord_m: 0.06,
            shank_height_m: 0.60,
        }
    }
}

/// Where the share's outline corners lie, in share coordinates (u along the
/// share from the leading edge, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WingedLayout {
    /// The wing root (end of the tip, front of the shank), m.
    pub wing_root_u_m: f64,
    /// The wings' outer leading corners, m.
    pub wing_tip_u_m: f64,
    /// The share's trailing edge, m.
    pub trailing_u_m: f64,
    /// The shank's back edge where it meets the share's plane, m.
    pub shank_back_u_m: f64,
}

impl WingedAuxiliaryShape {
    fn check(&self) -> Result<WingedLayout, TineMeshError> {
        let t = &self.table;
        let positive = [
            ("thickness_m", t.thickness_m),
            ("shank_width_m", t.shank_width_m),
            ("tip_length_m", t.tip_length_m),
            ("tip_width_m", t.tip_width_m),
            ("wing_width_m", t.wing_width_m),
            ("share_thickness_m", self.share_thickness_m),
            ("wing_chord_m", self.wing_chord_m),
            ("shank_height_m", self.shank_height_m),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(TineMeshError::invalid("auxiliary", name, v, "must be > 0"));
            }
        }
        let theta = t.penetration_angle_deg;
        if !(theta > 0.0 && theta < 90.0) {
            return Err(TineMeshError::invalid(
                "auxiliary",
                "penetration_angle_deg",
                theta,
                "must lie inside (0, 90)",
            ));
        }
        if !(self.wing_sweep_deg >= 0.0 && self.wing_sweep_deg < 80.0) {
            return Err(TineMeshError::invalid(
                "auxiliary",
                "wing_sweep_deg",
                self.wing_sweep_deg,
                "must lie inside [0, 80)",
            ));
        }
        let theta = theta.to_radians();
        // the bevel's top edge must not lead the leading edge, and the top face must reach the tip's end
        let min_bevel = self.share_thickness_m * theta.tan();
        if !(self.bevel_length_m >= min_bevel && self.bevel_length_m < t.tip_length_m) {
            return Err(TineMeshError::invalid(
                "auxiliary",
                "bevel_length_m",
                self.bevel_length_m,
                &format!(
                    "must lie inside [{min_bevel:.4}, {}) m (share thickness · tan θ_A, tip length)",
                    t.tip_length_m
                ),
            ));
        }
        if !(t.thickness_m < t.tip_width_m && t.tip_width_m < t.wing_width_m) {
            return Err(TineMeshError::Construction(format!(
                "auxiliary: need thickness < tip width < wing width, got {} < {} < {} m",
                t.thickness_m, t.tip_width_m, t.wing_width_m
            )));
        }
        let root = t.tip_length_m;
        let wing_tip =
            root + 0.5 * (t.wing_width_m - t.tip_width_m) * self.wing_sweep_deg.to_radians().tan();
        let trailing = wing_tip + self.wing_chord_m;
        let shank_back = root + t.shank_width_m / theta.cos();
        if shank_back <= trailing {
            return Err(TineMeshError::Construction(format!(
                "auxiliary: the shank (width {} m) must reach behind the share's trailing edge ({:.4} m along the share)",
                t.shank_width_m, trailing
            )));
        }
        let top_of_share_at_back = shank_back * theta.sin() + self.share_thickness_m * theta.cos();
        if self.shank_height_m <= top_of_share_at_back {
            return Err(TineMeshError::invalid(
                "auxiliary",
                "shank_height_m",
                self.shank_height_m,
                &format!(
                    "must exceed {top_of_share_at_back:.4} m (the share's top behind the shank)"
                ),
            ));
        }
        Ok(WingedLayout {
            wing_root_u_m: root,
            wing_tip_u_m: wing_tip,
            trailing_u_m: trailing,
            shank_back_u_m: shank_back,
        })
    }

    /// The share's corners along the slab (validates the shape).
    pub fn layout(&self) -> Result<WingedLayout, TineMeshError> {
        self.check()
    }

    /// The closed mesh (one part, `part`).
    pub fn mesh(&self, part: &str) -> Result<TriangleMesh, TineMeshError> {
        let l = self.check()?;
        let t = &self.table;
        let theta = t.penetration_angle_deg.to_radians();
        let e_u = DVec3::new(-theta.cos(), 0.0, theta.sin());
        let e_w = DVec3::new(theta.sin(), 0.0, theta.cos());
        let ts = self.share_thickness_m;
        let at = |u: f64, v: f64, w: f64| u * e_u + v * DVec3::Y + w * e_w;
        let (hj, hi, hw) = (
            0.5 * t.tip_width_m,
            0.5 * t.wing_width_m,
            0.5 * t.thickness_m,
        );
        let (ub, ur, uw, ue, us) = (
            self.bevel_length_m,
            l.wing_root_u_m,
            l.wing_tip_u_m,
            l.trailing_u_m,
            l.shank_back_u_m,
        );
        let x_front = at(ur, 0.0, ts).x;
        let x_back = x_front - t.shank_width_m;
        let z_top = self.shank_height_m;

        let mut s = Solid::default();
        let mut both = |f: &dyn Fn(f64) -> DVec3| [s.vertex(f(-1.0)), s.vertex(f(1.0))];
        // [right (−y), left (+y)] of each corner
        let b0 = both(&|sg| at(0.0, sg * hj, 0.0));
        let b_root = both(&|sg| at(ur, sg * hj, 0.0));
        let b_wing = both(&|sg| at(uw, sg * hi, 0.0));
        let b_end = both(&|sg| at(ue, sg * hi, 0.0));
        let t_bevel = both(&|sg| at(ub, sg * hj, ts));
        let t_root = both(&|sg| at(ur, sg * hj, ts));
        let t_wing = both(&|sg| at(uw, sg * hi, ts));
        let t_end = both(&|sg| at(ue, sg * hi, ts));
        let n_end = both(&|sg| at(ue, sg * hw, ts));
        let n_front = both(&|sg| at(ur, sg * hw, ts));
        let s_back = both(&|sg| at(us, sg * hw, ts));
        let top_front = both(&|sg| DVec3::new(x_front, sg * hw, z_top));
        let top_back = both(&|sg| DVec3::new(x_back, sg * hw, z_top));
        let (r, lf) = (0, 1);

        // share
        s.face(
            &[
                b0[r], b_root[r], b_wing[r], b_end[r], b_end[lf], b_wing[lf], b_root[lf], b0[lf],
            ],
            -e_w,
        );
        s.face(
            &[
                t_bevel[r],
                t_root[r],
                t_wing[r],
                t_end[r],
                n_end[r],
                n_front[r],
                n_front[lf],
                n_end[lf],
                t_end[lf],
                t_wing[lf],
                t_root[lf],
                t_bevel[lf],
            ],
            e_w,
        );
        s.face(
            &[b0[r], b0[lf], t_bevel[lf], t_bevel[r]],
            ub * e_w - ts * e_u,
        );
        let sweep_rise = uw - ur;
        let step = hi - hj;
        for (k, sg) in [(r, -1.0), (lf, 1.0)] {
            let side = sg * DVec3::Y;
            s.face(&[b0[k], b_root[k], t_root[k], t_bevel[k]], side);
            s.face(
                &[b_root[k], b_wing[k], t_wing[k], t_root[k]],
                -step * e_u + sg * sweep_rise * DVec3::Y,
            );
            s.face(&[b_wing[k], b_end[k], t_end[k], t_wing[k]], side);
        }
        s.face(
            &[
                b_end[r], b_end[lf], t_end[lf], n_end[lf], n_end[r], t_end[r],
            ],
            e_u,
        );
        // shank
        s.face(
            &[n_front[r], n_front[lf], top_front[lf], top_front[r]],
            DVec3::X,
        );
        s.face(
            &[s_back[r], s_back[lf], top_back[lf], top_back[r]],
            -DVec3::X,
        );
        for (k, sg) in [(r, -1.0), (lf, 1.0)] {
            s.face(
                &[n_front[k], n_end[k], s_back[k], top_back[k], top_front[k]],
                sg * DVec3::Y,
            );
        }
        s.face(
            &[top_front[r], top_front[lf], top_back[lf], top_back[r]],
            DVec3::Z,
        );
        s.face(&[n_end[r], s_back[r], s_back[lf], n_end[lf]], -e_w);
        s.into_mesh(part)
    }
}
