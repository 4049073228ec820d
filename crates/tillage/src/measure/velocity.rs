//! Velocity-field slices (the Fig. 15 analog): the particles in a thin slab
//! around a plane — the x–z side view at one y, or the y–z cross-section at
//! one x — binned into square cells of the plane, each cell holding the mean
//! velocity of the particle centres in it. Written as VTK ImageData (`.vti`,
//! one cell layer as thick as the slab) for ParaView, and drawn by
//! [`super::plot`].

use std::io::Write;

use glam::DVec3;

use super::{invalid, MeasureError};

/// The plane of a slice. In-plane axes are (u, v): (x, z) for the side view,
/// (y, z) for the cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SlicePlane {
    /// x–z plane at lateral position `y_m`.
    Side { y_m: f64 },
    /// y–z plane at travel station `x_m`.
    Cross { x_m: f64 },
}

impl SlicePlane {
    fn offset(&self, p: DVec3) -> f64 {
        match *self {
            SlicePlane::Side { y_m } => p.y - y_m,
            SlicePlane::Cross { x_m } => p.x - x_m,
        }
    }
    fn uv(&self, p: DVec3) -> (f64, f64) {
        match self {
            SlicePlane::Side { .. } => (p.x, p.z),
            SlicePlane::Cross { .. } => (p.y, p.z),
        }
    }
    /// Names of the in-plane axes, for plots.
    pub fn axis_names(&self) -> (&'static str, &'static str) {
        match self {
            SlicePlane::Side { .. } => ("x", "z"),
            SlicePlane::Cross { .. } => ("y", "z"),
        }
    }
}

/// What to slice and how finely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceSpec {
    pub plane: SlicePlane,
    /// Particles whose centres lie within this distance of the plane count, m.
    pub half_thickness_m: f64,
    /// In-plane window [u_min, u_max] × [v_min, v_max], m.
    pub u_range_m: (f64, f64),
    pub v_range_m: (f64, f64),
    /// Side of the square cells, m.
    pub cell_m: f64,
}

/// Mean velocity per cell; cell (iu, iv) is at index iu + nu · iv.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocitySlice {
    pub spec: SliceSpec,
    pub nu: usize,
    pub nv: usize,
    /// Mean velocity, m/s (zero where `count` is 0).
    pub mean_velocity_m_per_s: Vec<DVec3>,
    pub count: Vec<usize>,
}

impl VelocitySlice {
    /// Centre of cell (iu, iv) in the plane, m.
    pub fn centre_m(&self, iu: usize, iv: usize) -> (f64, f64) {
        let h = self.spec.cell_m;
        (
            self.spec.u_range_m.0 + (iu as f64 + 0.5) * h,
            self.spec.v_range_m.0 + (iv as f64 + 0.5) * h,
        )
    }

    /// The in-plane components (u, v) of a velocity, m/s.
    pub fn in_plane(&self, v: DVec3) -> (f64, f64) {
        self.spec.plane.uv(v)
    }

    /// VTK XML ImageData: one layer of nu × nv cells as thick as the slab,
    /// with cell arrays `velocity_m_per_s` (3), `speed_m_per_s` and
    /// `particle_count`. Numbers in shortest round-trip form.
    pub fn write_vti<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        let s = &self.spec;
        let (h, t) = (s.cell_m, 2.0 * s.half_thickness_m);
        let (origin, spacing, extent) = match s.plane {
            SlicePlane::Side { y_m } => (
                [s.u_range_m.0, y_m - s.half_thickness_m, s.v_range_m.0],
                [h, t, h],
                format!("0 {} 0 1 0 {}", self.nu, self.nv),
            ),
            SlicePlane::Cross { x_m } => (
                [x_m - s.half_thickness_m, s.u_range_m.0, s.v_range_m.0],
                [t, h, h],
                format!("0 1 0 {} 0 {}", self.nu, self.nv),
            ),
        };
        let triple = |a: [f64; 3]| format!("{} {} {}", a[0], a[1], a[2]);
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            w,
            r#"<VTKFile type="ImageData" version="0.1" byte_order="LittleEndian" header_type="UInt64">"#
        )?;
        writeln!(
            w,
            r#"  <ImageData WholeExtent="{extent}" Origin="{}" Spacing="{}">"#,
            triple(origin),
            triple(spacing)
        )?;
        writeln!(w, r#"    <Piece Extent="{extent}">"#)?;
        writeln!(
            w,
            r#"      <CellData Vectors="velocity_m_per_s" Scalars="speed_m_per_s">"#
        )?;
        writeln!(
            w,
            r#"        <DataArray type="Float64" Name="velocity_m_per_s" NumberOfComponents="3" format="ascii">"#
        )?;
        // VTK cell order is x fastest, then y, then z; the slab's one layer makes that u, then v.
        for v in &self.mean_velocity_m_per_s {
            writeln!(w, "          {} {} {}", v.x, v.y, v.z)?;
        }
        writeln!(w, "        </DataArray>")?;
        writeln!(
            w,
            r#"        <DataArray type="Float64" Name="speed_m_per_s" format="ascii">"#
        )?;
        for v in &self.mean_velocity_m_per_s {
            writeln!(w, "          {}", v.length())?;
        }
        writeln!(w, "        </DataArray>")?;
        writeln!(
            w,
            r#"        <DataArray type="Int64" Name="particle_count" format="ascii">"#
        )?;
        for c in &self.count {
            writeln!(w, "          {c}")?;
        }
        writeln!(w, "        </DataArray>")?;
        writeln!(w, "      </CellData>")?;
        writeln!(w, "    </Piece>")?;
        writeln!(w, "  </ImageData>")?;
        writeln!(w, "</VTKFile>")?;
        Ok(())
    }
}

/// Bin the particles of the slab into the slice's cells.
pub fn velocity_slice(
    positions: &[DVec3],
    velocities: &[DVec3],
    spec: &SliceSpec,
) -> Result<VelocitySlice, MeasureError> {
    if positions.len() != velocities.len() {
        return Err(invalid(format!(
            "{} positions for {} velocities",
            positions.len(),
            velocities.len()
        )));
    }
    let s = spec;
    let (u0, u1) = s.u_range_m;
    let (v0, v1) = s.v_range_m;
    if !(s.cell_m > 0.0 && s.half_thickness_m > 0.0 && u1 > u0 && v1 > v0) {
        return Err(invalid(format!(
            "slice {s:?}: needs cell and thickness > 0 and non-empty ranges"
        )));
    }
    let nu = ((u1 - u0) / s.cell_m - 1e-9).ceil().max(1.0) as usize;
    let nv = ((v1 - v0) / s.cell_m - 1e-9).ceil().max(1.0) as usize;
    let mut sum = vec![DVec3::ZERO; nu * nv];
    let mut count = vec![0usize; nu * nv];
    for (&p, &v) in positions.iter().zip(velocities) {
        if s.plane.offset(p).abs() > s.half_thickness_m {
            continue;
        }
        let (u, w) = s.plane.uv(p);
        let (fu, fv) = ((u - u0) / s.cell_m, (w - v0) / s.cell_m);
        if !(fu >= 0.0 && fv >= 0.0 && fu < nu as f64 && fv < nv as f64) {
            continue;
        }
        let i = fu as usize + nu * fv as usize;
        sum[i] += v;
        count[i] += 1;
    }
    let mean = sum
        .iter()
        .zip(&count)
        .map(|(&s, &n)| if n > 0 { s / n as f64 } else { DVec3::ZERO })
        .collect();
    Ok(VelocitySlice {
        spec: *spec,
        nu,
        nv,
        mean_velocity_m_per_s: mean,
        count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::surface::tests::lattice;

    fn side() -> SliceSpec {
        SliceSpec {
            plane: SlicePlane::Side { y_m: 0.15 },
            half_thickness_m: 0.02,
            u_range_m: (0.0, 0.2),
            v_range_m: (0.0, 0.1),
            cell_m: 0.02,
        }
    }

    #[test]
    fn a_rigid_translation_gives_uniform_cells() {
        let p = lattice(20, 30, 10);
        let u = DVec3::new(0.83, -0.1, 0.25);
        let v = vec![u; p.len()];
        for spec in [
            side(),
            SliceSpec {
                plane: SlicePlane::Cross { x_m: 0.1 },
                u_range_m: (0.0, 0.3),
                ..side()
            },
        ] {
            let sl = velocity_slice(&p, &v, &spec).unwrap();
            assert_eq!(sl.nv, 5);
            assert!(
                sl.count.iter().all(|&c| c > 0),
                "every cell holds particles"
            );
            for m in &sl.mean_velocity_m_per_s {
                assert!((*m - u).length() < 1e-12, "{m}");
            }
        }
    }

    #[test]
    fn a_shear_field_lands_in_the_right_cells() {
        // v_x = γ z: the cell mean is γ times the mean z of its particles, which for
        // lattice layers at 0.005 + 0.01 k is the cell's centre height.
        let p = lattice(20, 30, 10);
        let gamma = 8.0;
        let v: Vec<DVec3> = p
            .iter()
            .map(|q| DVec3::new(gamma * q.z, 0.0, 0.0))
            .collect();
        let sl = velocity_slice(&p, &v, &side()).unwrap();
        assert_eq!((sl.nu, sl.nv), (10, 5));
        for iv in 0..sl.nv {
            for iu in 0..sl.nu {
                let (_, zc) = sl.centre_m(iu, iv);
                let m = sl.mean_velocity_m_per_s[iu + sl.nu * iv];
                assert!((m.x - gamma * zc).abs() < 1e-12, "cell ({iu},{iv}): {m}");
                // Slab |y − 0.15| ≤ 0.02 holds 4 lattice columns (0.135..0.165) at 2 per cell in x
                // and 2 layers per cell in z.
                assert_eq!(sl.count[iu + sl.nu * iv], 4 * 2 * 2);
            }
        }
    }

    #[test]
    fn vti_names_its_arrays_and_has_one_value_per_cell() {
        let p = lattice(20, 30, 10);
        let v = vec![DVec3::X; p.len()];
        let sl = velocity_slice(&p, &v, &side()).unwrap();
        let mut buf = Vec::new();
        sl.write_vti(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(text.contains(r#"WholeExtent="0 10 0 1 0 5""#), "{text}");
        assert!(text.contains(r#"Name="velocity_m_per_s" NumberOfComponents="3""#));
        assert!(text.contains(r#"Spacing="0.02 0.04 0.02""#));
        let speeds = text
            .split(r#"Name="speed_m_per_s" format="ascii">"#)
            .nth(1)
            .unwrap()
            .split("</DataArray>")
            .next()
            .unwrap()
            .split_whitespace()
            .count();
        assert_eq!(speeds, 50);
    }
}
