//! The calibration-targets reader on damaged and random input: it never panics,
//! never sizes a sweep from the file without a bound, and an error is one line
//! starting with the file's name.

use proptest::prelude::*;
use study::calibrate::{Targets, MAX_SWEEP_POINTS};

const SHIPPED: &str = include_str!("../../../data/paper-targets.toml");

fn check(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = Targets::parse(text, "case.toml") {
        let msg = e.to_string();
        prop_assert!(!msg.contains('\n'), "{}", msg);
        prop_assert!(msg.starts_with("case.toml"), "{}", msg);
    }
    Ok(())
}

#[test]
fn the_shipped_targets_parse() {
    assert_eq!(Targets::parse(SHIPPED, "t.toml").unwrap().target.len(), 4);
}

#[test]
fn a_sweep_of_too_many_points_is_refused_before_it_is_built() {
    for (from, to, step) in [
        ("0.0", "1e300", "1e-3"),
        ("30.0", "50.0", "1e-290"),
        ("-inf", "50.0", "1.0"),
        ("nan", "50.0", "1.0"),
    ] {
        let text = SHIPPED
            .replace("from_cm = 30.0", &format!("from_cm = {from}"))
            .replace("to_cm = 50.0", &format!("to_cm = {to}"))
            .replace("step_cm = 1.0", &format!("step_cm = {step}"));
        let e = Targets::parse(&text, "t.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("t.toml: target `R7_draft_minimum_near_X40`")
                && (e.contains(&format!("more than {MAX_SWEEP_POINTS} points"))
                    || e.contains("must be a finite number")),
            "{from} {to} {step}: {e}"
        );
    }
}

#[test]
fn a_syntax_error_names_the_line() {
    let text = SHIPPED.replace("value = 11.77", "value = 11.77.1");
    let e = Targets::parse(&text, "t.toml").unwrap_err().to_string();
    let line = SHIPPED
        .lines()
        .position(|l| l.starts_with("value = 11.77"))
        .unwrap()
        + 1;
    assert!(e.starts_with(&format!("t.toml:{line}:")), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn byte_flips_truncations_and_insertions_never_panic(
        at in 0usize..SHIPPED.len(), byte in any::<u8>(), kind in 0u8..3,
    ) {
        let mut b = SHIPPED.as_bytes().to_vec();
        match kind {
            0 => b[at] = byte,
            1 => b.truncate(at),
            _ => b.insert(at, byte),
        }
        check(&String::from_utf8_lossy(&b))?;
    }

    #[test]
    fn random_numbers_in_a_sweep_target_never_panic(
        v in proptest::collection::vec(
            "(-?[0-9]{1,4}(\\.[0-9]{1,3})?(e-?[0-9]{1,3})?|nan|inf|-inf)", 6,
        ),
    ) {
        let text = format!(
            "[[target]]\nkind = \"draft_argmin_x\"\nname = \"r\"\npattern = \"W\"\nfrom_cm = {}\nto_cm = {}\nstep_cm = {}\ny_cm = {}\nz_cm = 30.0\nwindow_cm = [{}, {}]\nmin_relative_gap = 0.0001\nscale = 0.0001\n",
            v[0], v[1], v[2], v[3], v[4], v[5]
        );
        check(&text)?;
    }

    #[test]
    fn random_toml_like_text_never_panics(
        text in "(\\[\\[target\\]\\]|kind|name|value|draft_order|draft_argmin_x|[a-z_]{1,10}|=|\"[A-Za-z_]{0,6}\"|-?[0-9.eE+]{1,6}|nan|\\[|\\]|,|[ \n]){0,80}",
    ) {
        check(&text)?;
    }
}
