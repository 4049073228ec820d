//! Closed triangle meshes of the paper's two tines (Table 1), in each tine's
//! own frame: x forward (travel), y to the left, z up, the tip at the origin
//! (the tine's lowest and foremost point), SI units.
//!
//! Table 1 gives the main dimensions only; the shapes it leaves open (tip
//! face and sole of the broken-line tine, share thickness, wing sweep and
//! chord, the shanks' heights) are named fields of [`BrokenLineShape`] and
//! [`WingedAuxiliaryShape`] with documented defaults (docs/tillage.md).
//! [`measure`] reads the dimensions back from a mesh.

mod broken_line;
pub mod measure;
mod solid;
pub mod stl;
mod winged;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use geometry::TriangleMesh;
use implement::TineKind;

pub use broken_line::{BrokenLineProfile, BrokenLineShape};
pub use winged::{WingedAuxiliaryShape, WingedLayout};

/// A shape that cannot be built. One line, naming the tine and field.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TineMeshError {
    #[error("{tine} tine: {field} = {value} {why}")]
    Invalid {
        tine: &'static str,
        field: &'static str,
        value: f64,
        why: String,
    },
    #[error("{0}")]
    Construction(String),
}

impl TineMeshError {
    fn invalid(tine: &'static str, field: &'static str, value: f64, why: &str) -> Self {
        TineMeshError::Invalid {
            tine,
            field,
            value,
            why: why.to_string(),
        }
    }
}

/// The shapes of both tine kinds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TineShapes {
    pub broken_line: BrokenLineShape,
    pub auxiliary: WingedAuxiliaryShape,
}

impl TineShapes {
    /// The defaults with `segments` flat segments along the broken-line fillet.
    pub fn with_fillet_segments(segments: u32) -> Self {
        let mut s = TineShapes::default();
        s.broken_line.fillet_segments = segments;
        s
    }

    /// The mesh of one tine kind, as one part named `part`.
    pub fn mesh(&self, kind: TineKind, part: &str) -> Result<TriangleMesh, TineMeshError> {
        match kind {
            TineKind::BrokenLine => self.broken_line.mesh(part),
            TineKind::WingedAuxiliary => self.auxiliary.mesh(part),
        }
    }
}

/// Whether any two non-adjacent edges of a closed polygon cross or touch.
pub(crate) fn segments_cross(p: &[[f64; 2]]) -> bool {
    let n = p.len();
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let on = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        c[0] >= a[0].min(b[0])
            && c[0] <= a[0].max(b[0])
            && c[1] >= a[1].min(b[1])
            && c[1] <= a[1].max(b[1])
    };
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        for j in i + 1..n {
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            let (c, d) = (p[j], p[(j + 1) % n]);
            let (o1, o2, o3, o4) = (
                orient(a, b, c),
                orient(a, b, d),
                orient(c, d, a),
                orient(c, d, b),
            );
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                return true;
            }
            if (o1 == 0.0 && on(a, b, c))
                || (o2 == 0.0 && on(a, b, d))
                || (o3 == 0.0 && on(c, d, a))
                || (o4 == 0.0 && on(c, d, b))
            {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests;
