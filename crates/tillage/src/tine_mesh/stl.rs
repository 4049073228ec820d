//! ASCII STL writing, one `solid` per mesh part so that `geometry::read_stl`
//! reads the parts back under their names. Coordinates are written in Rust's
//! shortest round-trip form, so reading a file back gives the same f64s.

use std::fmt::Write as _;
use std::path::Path;

use geometry::TriangleMesh;

/// The mesh as ASCII STL text, one solid per part (in part order).
pub fn to_ascii_stl(mesh: &TriangleMesh) -> String {
    let mut s = String::new();
    for (p, name) in mesh.part_names().iter().enumerate() {
        let solid_name: String = name
            .chars()
            .map(|c| if c.is_whitespace() { '_' } else { c })
            .collect();
        let _ = writeln!(s, "solid {solid_name}");
        for t in 0..mesh.triangle_count() as u32 {
            if mesh.part_of(t) as usize != p {
                continue;
            }
            let n = mesh.normals()[t as usize];
            let _ = writeln!(s, "  facet normal {} {} {}", n.x, n.y, n.z);
            let _ = writeln!(s, "    outer loop");
            for v in mesh.triangle_vertices(t) {
                let _ = writeln!(s, "      vertex {} {} {}", v.x, v.y, v.z);
            }
            let _ = writeln!(s, "    endloop");
            let _ = writeln!(s, "  endfacet");
        }
        let _ = writeln!(s, "endsolid {solid_name}");
    }
    s
}

/// Writes the mesh to `path` as ASCII STL.
pub fn write_ascii_stl(mesh: &TriangleMesh, path: &Path) -> std::io::Result<()> {
    std::fs::write(path, to_ascii_stl(mesh))
}
