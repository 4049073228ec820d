//! STL import (ASCII and binary) streaming into a [`TriangleMesh`] with memory
//! proportional to the triangle count.
//!
//! Our own reader rather than `stl_io` because stl_io rejects `solid` without
//! a name, reports no line numbers, reads ASCII coordinates as f32, keys
//! vertices by bit pattern so `-0.0` and `0.0` become two vertices, and
//! decides ASCII vs binary from the first line only (a binary file whose
//! header starts with "solid " and whose data happen to be valid UTF-8 up to
//! a newline is misread). stl_io stays a dev-dependency as a cross-check.
//! Here a file is binary when its size is exactly `84 + 50·n` for the `n` in
//! its header, otherwise ASCII if it starts with `solid`. Vertices with equal
//! coordinates are merged (exact equality) so adjacency can be built; each
//! ASCII `solid` section becomes a named part.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use glam::DVec3;

use crate::mesh::MeshWarning;
use crate::{MeshError, TriangleMesh};

/// Reads an ASCII or binary STL file. Binary files get one part named after
/// the file stem; ASCII files one part per `solid` section.
pub fn read_stl(path: impl AsRef<Path>) -> Result<TriangleMesh, MeshError> {
    let path = path.as_ref();
    let origin = path.display().to_string();
    let io_err = |source| MeshError::Io {
        path: origin.clone(),
        source,
    };
    let file = File::open(path).map_err(io_err)?;
    let len = file.metadata().map_err(io_err)?.len();
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh".into());
    read_stl_from(BufReader::new(file), len, &origin, &stem)
}

/// Parses STL bytes held in memory; `origin` names them in errors.
pub fn read_stl_bytes(bytes: &[u8], origin: &str) -> Result<TriangleMesh, MeshError> {
    read_stl_from(
        std::io::Cursor::new(bytes),
        bytes.len() as u64,
        origin,
        "mesh",
    )
}

fn read_stl_from<R: BufRead + Seek>(
    mut r: R,
    len: u64,
    origin: &str,
    default_part: &str,
) -> Result<TriangleMesh, MeshError> {
    let io_err = |source| MeshError::Io {
        path: origin.to_string(),
        source,
    };
    if len == 0 {
        return Err(MeshError::EmptyFile {
            origin: origin.into(),
        });
    }
    let mut head = vec![0u8; len.min(84) as usize];
    r.read_exact(&mut head).map_err(io_err)?;
    r.seek(SeekFrom::Start(0)).map_err(io_err)?;
    let starts_solid = {
        let s = head.iter().skip_while(|b| b.is_ascii_whitespace());
        let word: Vec<u8> = s.take(5).copied().collect();
        word.eq_ignore_ascii_case(b"solid")
    };
    let declared =
        (len >= 84).then(|| u32::from_le_bytes([head[80], head[81], head[82], head[83]]));
    let binary_size_matches = declared.is_some_and(|n| 84 + 50 * n as u64 == len);
    let mut acc = Accumulator::default();
    if binary_size_matches {
        read_binary(&mut r, declared.unwrap(), origin, default_part, &mut acc)?;
    } else if starts_solid {
        read_ascii(&mut r, origin, default_part, &mut acc)?;
    } else if let Some(n) = declared {
        return Err(MeshError::BinaryFormat {
            origin: origin.into(),
            message: format!(
                "header declares {n} triangles ({} bytes) but the file has {len} bytes, and it does not start with `solid`",
                84 + 50 * n as u64
            ),
        });
    } else {
        return Err(MeshError::BinaryFormat {
            origin: origin.into(),
            message: format!(
                "file is {len} bytes: too short for a binary STL (84-byte header) and does not start with `solid`"
            ),
        });
    }
    let mut warnings = Vec::new();
    if acc.normal_disagree > 0 {
        warnings.push(MeshWarning::StoredNormalsDisagree {
            triangles: acc.normal_disagree,
        });
    }
    acc.map = HashMap::new();
    TriangleMesh::build(
        acc.vertices,
        acc.triangles,
        acc.parts,
        acc.part_names,
        origin,
        warnings,
    )
}

#[derive(Default)]
struct Accumulator {
    vertices: Vec<DVec3>,
    map: HashMap<[u64; 3], u32>,
    triangles: Vec<[u32; 3]>,
    parts: Vec<u16>,
    part_names: Vec<String>,
    current_part: u16,
    normal_disagree: usize,
}

impl Accumulator {
    fn set_part(&mut self, name: &str, origin: &str) -> Result<(), MeshError> {
        if let Some(i) = self.part_names.iter().position(|n| n == name) {
            self.current_part = i as u16;
            return Ok(());
        }
        if self.part_names.len() > u16::MAX as usize {
            return Err(MeshError::InvalidParts {
                origin: origin.into(),
                message: "more than 65536 solids".into(),
            });
        }
        self.part_names.push(name.to_string());
        self.current_part = (self.part_names.len() - 1) as u16;
        Ok(())
    }

    fn push(&mut self, v: [DVec3; 3], stored_normal: DVec3) {
        let winding = (v[1] - v[0]).cross(v[2] - v[0]);
        if winding.dot(stored_normal) < 0.0 {
            self.normal_disagree += 1;
        }
        let mut tri = [0u32; 3];
        for (slot, p) in tri.iter_mut().zip(v) {
            // `+ 0.0` turns -0.0 into +0.0 so both merge.
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits);
            let next = self.vertices.len() as u32;
            *slot = *self.map.entry(key).or_insert(next);
            if *slot == next {
                self.vertices.push(p);
            }
        }
        self.triangles.push(tri);
        self.parts.push(self.current_part);
    }
}

fn read_binary<R: Read>(
    r: &mut R,
    count: u32,
    origin: &str,
    part: &str,
    acc: &mut Accumulator,
) -> Result<(), MeshError> {
    let mut header = [0u8; 84];
    r.read_exact(&mut header).map_err(|source| MeshError::Io {
        path: origin.into(),
        source,
    })?;
    acc.set_part(part, origin)?;
    let mut rec = [0u8; 50];
    for t in 0..count as usize {
        r.read_exact(&mut rec).map_err(|source| MeshError::Io {
            path: origin.into(),
            source,
        })?;
        let f = |i: usize| {
            let o = 4 * i;
            f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64
        };
        let vals: [f64; 12] = std::array::from_fn(f);
        if let Some(&value) = vals[3..].iter().find(|x| !x.is_finite()) {
            return Err(MeshError::NonFinite {
                origin: origin.into(),
                location: format!("triangle {t}"),
                value,
            });
        }
        let n = DVec3::new(vals[0], vals[1], vals[2]);
        let n = if n.is_finite() { n } else { DVec3::ZERO };
        let p = |i: usize| DVec3::new(vals[3 + 3 * i], vals[4 + 3 * i], vals[5 + 3 * i]);
        acc.push([p(0), p(1), p(2)], n);
    }
    Ok(())
}

/// At most 40 characters of a token, so an error quoting it stays one short line.
fn clip(token: &str) -> String {
    match token.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &token[..i]),
        None => token.to_string(),
    }
}

#[derive(Clone, Copy, PartialEq)]
enum State {
    Outside,
    InSolid,
    ExpectOuterLoop,
    Vertex(usize),
    ExpectEndLoop,
    ExpectEndFacet,
}

fn read_ascii<R: BufRead>(
    r: &mut R,
    origin: &str,
    default_part: &str,
    acc: &mut Accumulator,
) -> Result<(), MeshError> {
    let syntax = |line: usize, message: String| MeshError::AsciiSyntax {
        origin: origin.into(),
        line,
        message,
    };
    let mut state = State::Outside;
    let mut buf = String::new();
    let mut line_no = 0usize;
    let mut normal = DVec3::ZERO;
    let mut verts = [DVec3::ZERO; 3];
    let mut solids = 0usize;
    loop {
        buf.clear();
        let n = r.read_line(&mut buf).map_err(|e| {
            syntax(
                line_no + 1,
                format!("cannot read line ({e}); binary data in an ASCII STL?"),
            )
        })?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let mut tok = buf.split_ascii_whitespace();
        let Some(first) = tok.next() else { continue };
        let is = |a: &str, b: &str| a.eq_ignore_ascii_case(b);
        let numbers = |tok: &mut std::str::SplitAsciiWhitespace, what: &str| {
            let mut x = [0.0f64; 3];
            for xi in &mut x {
                let t = tok
                    .next()
                    .ok_or_else(|| syntax(line_no, format!("{what}: expected 3 numbers")))?;
                *xi = t.parse::<f64>().map_err(|_| {
                    syntax(
                        line_no,
                        format!("{what}: cannot parse `{}` as a number", clip(t)),
                    )
                })?;
            }
            Ok::<DVec3, MeshError>(DVec3::from_array(x))
        };
        state = match state {
            State::Outside if is(first, "solid") => {
                let name: Vec<&str> = tok.collect();
                solids += 1;
                let name = if name.is_empty() {
                    if solids == 1 {
                        default_part.to_string()
                    } else {
                        format!("{default_part}{solids}")
                    }
                } else {
                    name.join(" ")
                };
                acc.set_part(&name, origin)?;
                State::InSolid
            }
            State::InSolid if is(first, "facet") => {
                match tok.next() {
                    Some(w) if is(w, "normal") => {}
                    _ => return Err(syntax(line_no, "expected `facet normal nx ny nz`".into())),
                }
                normal = numbers(&mut tok, "facet normal")?;
                if !normal.is_finite() {
                    normal = DVec3::ZERO;
                }
                State::ExpectOuterLoop
            }
            State::InSolid if is(first, "endsolid") => State::Outside,
            State::ExpectOuterLoop if is(first, "outer") => State::Vertex(0),
            State::Vertex(k) if is(first, "vertex") => {
                let v = numbers(&mut tok, "vertex")?;
                if let Some(value) = v.to_array().into_iter().find(|x| !x.is_finite()) {
                    return Err(MeshError::NonFinite {
                        origin: format!("{origin}:{line_no}"),
                        location: "vertex".into(),
                        value,
                    });
                }
                verts[k] = v;
                if k == 2 {
                    State::ExpectEndLoop
                } else {
                    State::Vertex(k + 1)
                }
            }
            State::ExpectEndLoop if is(first, "endloop") => State::ExpectEndFacet,
            State::ExpectEndFacet if is(first, "endfacet") => {
                acc.push(verts, normal);
                State::InSolid
            }
            s => {
                let expected = match s {
                    State::Outside => "`solid`",
                    State::InSolid => "`facet normal` or `endsolid`",
                    State::ExpectOuterLoop => "`outer loop`",
                    State::Vertex(_) => "`vertex x y z` (a facet needs exactly 3 vertices)",
                    State::ExpectEndLoop => "`endloop` (a facet needs exactly 3 vertices)",
                    State::ExpectEndFacet => "`endfacet`",
                };
                return Err(syntax(
                    line_no,
                    format!("expected {expected}, found `{}`", clip(first)),
                ));
            }
        };
    }
    if state != State::Outside {
        return Err(syntax(
            line_no,
            "unexpected end of file (truncated? missing `endfacet`/`endsolid`)".into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: &str = "solid tet\n\
facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n endloop\nendfacet\n\
facet normal 0 -1 0\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 1\n endloop\nendfacet\n\
facet normal -1 0 0\n outer loop\n  vertex 0 0 0\n  vertex 0 0 1\n  vertex 0 1 0\n endloop\nendfacet\n\
facet normal 1 1 1\n outer loop\n  vertex 1 0 0\n  vertex 0 1 0\n  vertex 0 0 1\n endloop\nendfacet\n\
endsolid tet\n";

    fn binary(tris: &[[[f32; 3]; 3]], header: &[u8]) -> Vec<u8> {
        let mut out = vec![0u8; 80];
        out[..header.len()].copy_from_slice(header);
        out.extend((tris.len() as u32).to_le_bytes());
        for t in tris {
            out.extend([0u8; 12]);
            for v in t {
                for x in v {
                    out.extend(x.to_le_bytes());
                }
            }
            out.extend([0u8; 2]);
        }
        out
    }

    #[test]
    fn ascii_tetrahedron_is_closed_with_volume() {
        let m = read_stl_bytes(TETRA.as_bytes(), "tet.stl").unwrap();
        assert_eq!((m.triangle_count(), m.vertices().len()), (4, 4));
        assert!(m.warnings().is_empty(), "{:?}", m.warnings());
        assert!((m.enclosed_volume() - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(m.part_names(), &["tet".to_string()]);
    }

    #[test]
    fn binary_with_solid_header_is_read_as_binary() {
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        ];
        let bytes = binary(&tris, b"solid exported by a CAD tool");
        let m = read_stl_bytes(&bytes, "b.stl").unwrap();
        assert_eq!((m.triangle_count(), m.vertices().len()), (2, 4));
        assert!((m.total_area() - 1.0).abs() < 1e-15);
        let theirs = stl_io::read_stl(&mut std::io::Cursor::new(&bytes)).unwrap();
        assert_eq!(theirs.faces.len(), 2);
    }

    #[test]
    fn unnamed_solid_is_accepted() {
        let text = TETRA.replacen("solid tet", "solid", 1);
        let m = read_stl_bytes(text.as_bytes(), "u.stl").unwrap();
        assert_eq!(m.triangle_count(), 4);
        assert_eq!(m.part_names(), &["mesh".to_string()]);
        // The independent reader rejects it (it needs `solid ` with a space).
        assert!(stl_io::read_stl(&mut std::io::Cursor::new(text.as_bytes())).is_err());
    }

    #[test]
    fn signed_zero_vertices_merge() {
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-0.0, 1.0, 0.0]],
        ];
        let m = read_stl_bytes(&binary(&tris, b""), "z.stl").unwrap();
        assert_eq!(m.vertices().len(), 4);
        assert_eq!(
            m.warnings(),
            &[MeshWarning::OpenSurface { boundary_edges: 4 }]
        );
    }

    #[test]
    fn multi_solid_ascii_gives_parts_and_flags_bad_normals() {
        let text = TETRA.replace("endsolid tet\n", "endsolid tet\nsolid wing\nfacet normal 0 0 -1\nouter loop\nvertex 5 0 0\nvertex 6 0 0\nvertex 5 1 0\nendloop\nendfacet\nendsolid\n");
        let m = read_stl_bytes(text.as_bytes(), "two.stl").unwrap();
        assert_eq!(m.part_names(), &["tet".to_string(), "wing".to_string()]);
        assert_eq!(m.part_ids(), &[0, 0, 0, 0, 1]);
        assert!(m
            .warnings()
            .contains(&MeshWarning::StoredNormalsDisagree { triangles: 1 }));
    }

    #[test]
    fn bad_files_give_clear_errors() {
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (vec![], "is empty"),
            (b"solid x\nendsolid x\n".to_vec(), "no triangles"),
            (
                TETRA
                    .replace(
                        "vertex 0 1 0\n  vertex 1 0 0",
                        "vertex 0 nan 0\n  vertex 1 0 0",
                    )
                    .into_bytes(),
                "t.stl:5: vertex has a non-finite coordinate (NaN)",
            ),
            (
                TETRA
                    .replace(
                        "vertex 1 0 0\n endloop\nendfacet\nfacet normal 0 -1",
                        "vertex 1 0 0\n vertex 2 2 2\n endloop\nendfacet\nfacet normal 0 -1",
                    )
                    .into_bytes(),
                "t.stl:7: expected `endloop`",
            ),
            (TETRA.as_bytes()[..200].to_vec(), "unexpected end of file"),
            (
                TETRA
                    .replace(
                        "vertex 1 0 0\n  vertex 0 0 1",
                        "vertex 1 0 0\n  vertex 0 0 x1",
                    )
                    .into_bytes(),
                "cannot parse `x1`",
            ),
            (b"hello".to_vec(), "too short for a binary STL"),
            (
                binary(&[[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]], b"")[..120].to_vec(),
                "header declares 1 triangles (134 bytes) but the file has 120 bytes",
            ),
            (
                binary(&[[[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]], b""),
                "total area is zero",
            ),
            (
                binary(
                    &[[[0.0; 3], [f32::INFINITY, 0.0, 0.0], [2.0, 0.0, 0.0]]],
                    b"",
                ),
                "triangle 0 has a non-finite coordinate (inf)",
            ),
        ];
        for (bytes, want) in cases {
            assert_ne!(
                bytes,
                TETRA.as_bytes(),
                "case `{want}` did not modify the input"
            );
            let e = read_stl_bytes(&bytes, "t.stl").unwrap_err().to_string();
            assert!(e.contains(want), "got `{e}`, want `{want}`");
        }
        let e = read_stl("/nonexistent/dir/tool.stl")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("cannot read STL file `/nonexistent/dir/tool.stl`"),
            "{e}"
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
        /// Arbitrary bytes, ASCII-looking bytes and truncated or corrupted
        /// valid files never panic: they load or give an error.
        #[test]
        fn garbage_never_panics(
            bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..300),
            cut in 0usize..600, pos in 0usize..600, byte in proptest::prelude::any::<u8>(),
            mode in 0usize..3,
        ) {
            let input = match mode {
                0 => bytes,
                1 => [b"solid x\n".as_slice(), &bytes].concat(),
                _ => {
                    let mut t = TETRA.as_bytes()[..cut.min(TETRA.len())].to_vec();
                    if !t.is_empty() {
                        let i = pos % t.len();
                        t[i] = byte;
                    }
                    t
                }
            };
            if let Err(e) = read_stl_bytes(&input, "fuzz.stl") {
                let msg = e.to_string();
                proptest::prop_assert!(!msg.is_empty() && !msg.contains('\n'), "{}", msg);
            }
        }
    }

    #[test]
    fn blade_stl_matches_stl_io_and_is_the_peer_box() {
        // Copy of bench/data/blade.stl (the blade of the `blade` peer case).
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/blade.stl");
        let m = read_stl(path).unwrap();
        let reference = stl_io::read_stl(&mut File::open(path).unwrap()).unwrap();
        assert_eq!(m.triangle_count(), reference.faces.len());
        assert_eq!(m.vertices().len(), reference.vertices.len());
        // 0.03 × 0.2 × 0.4 m closed box.
        let (lo, hi) = m.bounds();
        assert!(
            (hi - lo - DVec3::new(0.03, 0.2, 0.4)).length() < 1e-12,
            "{lo} {hi}"
        );
        assert!(m.warnings().is_empty(), "{:?}", m.warnings());
        assert!((m.enclosed_volume() - 0.03 * 0.2 * 0.4).abs() < 1e-15);
    }
}
