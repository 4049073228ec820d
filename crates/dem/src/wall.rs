//! Analytic walls: infinite planes (and boxes made of them), each with its own
//! material and an optional constant velocity. Triangle-mesh tools are in
//! [`crate::tool`].

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A plane wall; particles live on the side the normal points to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    pub name: String,
    pub point_m: DVec3,
    /// Unit normal pointing into the particle region.
    pub normal: DVec3,
    pub material: usize,
    /// Rigid translation velocity of the wall surface, m/s.
    pub velocity_m_per_s: DVec3,
}

impl Wall {
    pub fn plane(name: &str, point_m: DVec3, normal: DVec3, material: usize) -> Self {
        Wall {
            name: name.to_string(),
            point_m,
            normal: normal.normalize(),
            material,
            velocity_m_per_s: DVec3::ZERO,
        }
    }

    /// Signed distance of a point from the plane (positive on the particle side).
    #[inline]
    pub fn distance_m(&self, x: DVec3) -> f64 {
        (x - self.point_m).dot(self.normal)
    }
}

/// The five or six planes of an axis-aligned box [lo, hi], normals inward.
pub fn box_walls(lo: DVec3, hi: DVec3, material: usize, open_top: bool) -> Vec<Wall> {
    let mut w = vec![
        Wall::plane("x_min", lo, DVec3::X, material),
        Wall::plane("x_max", hi, -DVec3::X, material),
        Wall::plane("y_min", lo, DVec3::Y, material),
        Wall::plane("y_max", hi, -DVec3::Y, material),
        Wall::plane("z_min", lo, DVec3::Z, material),
    ];
    if !open_top {
        w.push(Wall::plane("z_max", hi, -DVec3::Z, material));
    }
    w
}
