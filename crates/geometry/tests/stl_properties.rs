//! The STL reader on damaged and hostile input, ASCII and binary: it never panics,
//! never allocates from a declared triangle count that the file's size does not
//! back, and every error is one line naming the file.

use geometry::read_stl_bytes;
use proptest::prelude::*;

const ASCII: &str = "solid tet\n\
facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n endloop\nendfacet\n\
facet normal 0 -1 0\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 1\n endloop\nendfacet\n\
facet normal -1 0 0\n outer loop\n  vertex 0 0 0\n  vertex 0 0 1\n  vertex 0 1 0\n endloop\nendfacet\n\
facet normal 1 1 1\n outer loop\n  vertex 1 0 0\n  vertex 0 1 0\n  vertex 0 0 1\n endloop\nendfacet\n\
endsolid tet\n";

/// The same tetrahedron as a binary STL with the given 80-byte header text.
fn binary(header: &[u8]) -> Vec<u8> {
    let tris: [[[f32; 3]; 3]; 4] = [
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ];
    let mut out = vec![b' '; 80];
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

fn check(bytes: &[u8]) -> Result<(), TestCaseError> {
    if let Err(e) = read_stl_bytes(bytes, "case.stl") {
        let msg = e.to_string();
        prop_assert!(!msg.contains('\n'), "{}", msg);
        prop_assert!(msg.contains("case.stl"), "{}", msg);
        prop_assert!(msg.len() < 400, "{}", msg);
    }
    Ok(())
}

#[test]
fn both_forms_of_the_tetrahedron_load() {
    for bytes in [
        ASCII.as_bytes().to_vec(),
        binary(b"tet"),
        binary(b"solid tet"),
    ] {
        assert_eq!(read_stl_bytes(&bytes, "t.stl").unwrap().triangle_count(), 4);
    }
}

#[test]
fn a_header_claiming_four_billion_triangles_is_refused_by_size() {
    for header in [&b"tet"[..], b"solid tet"] {
        let mut b = binary(header);
        b[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
        let e = read_stl_bytes(&b, "huge.stl").unwrap_err().to_string();
        assert!(e.contains("huge.stl"), "{e}");
        if header == b"tet" {
            assert!(
                e.contains("header declares 4000000000 triangles (200000000084 bytes) but the file has 284 bytes"),
                "{e}"
            );
        }
    }
}

#[test]
fn a_huge_token_is_quoted_short() {
    let long = "9".repeat(100_000) + "x";
    let text = ASCII.replacen("vertex 0 1 0", &format!("vertex 0 {long} 0"), 1);
    let e = read_stl_bytes(text.as_bytes(), "long.stl")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("long.stl:5: vertex: cannot parse"), "{e}");
    assert!(e.len() < 200, "{} characters", e.len());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_ascii_never_panics(
        at in 0usize..ASCII.len(), byte in any::<u8>(), kind in 0u8..3,
    ) {
        let mut b = ASCII.as_bytes().to_vec();
        match kind {
            0 => b[at] = byte,
            1 => b.truncate(at),
            _ => b.insert(at, byte),
        }
        check(&b)?;
    }

    #[test]
    fn damaged_binary_never_panics(
        solid in any::<bool>(), at in 0usize..284, byte in any::<u8>(), kind in 0u8..3,
    ) {
        let mut b = binary(if solid { b"solid tet" } else { b"tet" });
        match kind {
            0 => b[at] = byte,
            1 => b.truncate(at),
            _ => b.insert(at, byte),
        }
        check(&b)?;
    }

    #[test]
    fn random_bytes_and_stl_like_text_never_panic(
        bytes in proptest::collection::vec(any::<u8>(), 0..400),
        text in "(solid|facet|normal|outer|loop|vertex|endloop|endfacet|endsolid|[0-9.eE+\\-]{1,6}|nan|inf|[ \n]){0,60}",
    ) {
        check(&bytes)?;
        check(text.as_bytes())?;
        check(format!("solid x\n{text}").as_bytes())?;
    }
}
