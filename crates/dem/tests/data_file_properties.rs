//! The particle data-file reader on random and damaged input: it never panics,
//! allocates nothing from a declared count, and every error names the file and a
//! line inside it on one line.

use dem::data_file::parse;
use proptest::prelude::*;

const GOOD: &str = "lattice 1x1x3\n\n3 atoms\n1 atom types\n\n0.0 0.021 xlo xhi\n0.0 0.021 ylo yhi\n0.0 0.342 zlo zhi\n\nAtoms # granular\n\n1 1 0.02 2050 0.0105 0.0105 0.0105\n2 1 0.02 2050 0.0105 0.0105 0.0315\n3 1 0.02 2050 0.0105 0.0105 0.0525\n";

/// Parse; on error check the message's form: `name:line: message`, one line, the
/// line number inside the text (or 1 for an empty one).
fn check(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = parse(text, "case.data") {
        let msg = e.to_string();
        prop_assert!(!msg.contains('\n'), "{}", msg);
        let rest = msg.strip_prefix("case.data:");
        prop_assert!(rest.is_some(), "{}", msg);
        let line: usize = rest
            .unwrap()
            .split(':')
            .next()
            .unwrap()
            .parse()
            .map_err(|_| TestCaseError::fail(format!("no line number: {msg}")))?;
        prop_assert!(line >= 1 && line <= text.lines().count().max(1), "{}", msg);
    }
    Ok(())
}

#[test]
fn the_good_file_parses() {
    let d = parse(GOOD, "good.data").unwrap();
    assert_eq!(d.atoms.len(), 3);
    assert_eq!(d.atoms[2].position_m.z, 0.0525);
}

#[test]
fn a_huge_declared_count_allocates_nothing() {
    let text = GOOD.replace("3 atoms", "1000000000000 atoms");
    let e = parse(&text, "huge.data").unwrap_err().to_string();
    assert!(
        e.contains("header says 1000000000000 atoms, found 3"),
        "{e}"
    );
    let e = parse(
        &GOOD.replace("3 atoms", "99999999999999999999999 atoms"),
        "big.data",
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("big.data:3: atom count"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn byte_flips_truncations_and_insertions_never_panic(
        at in 0usize..GOOD.len(), byte in any::<u8>(), kind in 0u8..3,
    ) {
        let mut b = GOOD.as_bytes().to_vec();
        match kind {
            0 => b[at] = byte,
            1 => b.truncate(at),
            _ => b.insert(at, byte),
        }
        check(&String::from_utf8_lossy(&b))?;
    }

    #[test]
    fn random_text_never_panics(text in "[0-9a-zA-Z .#eE+\\-\n]{0,300}") {
        check(&text)?;
    }

    #[test]
    fn random_lines_in_the_atoms_section_never_panic(
        lines in proptest::collection::vec("[0-9a-z.eE+\\- ]{0,40}", 0..8),
    ) {
        let text = format!("{}{}\n", GOOD, lines.join("\n"));
        check(&text)?;
    }
}
