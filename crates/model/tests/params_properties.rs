//! The parameter-file reader on damaged and random input: it never panics, and an
//! error is one line starting with the file's name (with `:line:column` where the
//! TOML parser or a field points at a place).

use model::paper::{ParameterFile, DEFAULT_PARAMS_TOML};
use proptest::prelude::*;

const KEYS: [&str; 14] = [
    "wedge_angle_deg",
    "broken_line_wedge_length_m",
    "auxiliary_wedge_length_m",
    "cohesion_pa",
    "allowable_stress_pa",
    "loosened_density_kg_per_m3",
    "friction_coefficient",
    "soil_density_kg_per_m3",
    "gravity_m_per_s2",
    "speed_m_per_s",
    "mode",
    "congestion_bulking",
    "clip_scope",
    "grid_cm",
];

fn check(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = ParameterFile::parse(text, "case.toml") {
        let msg = e.to_string();
        prop_assert!(!msg.contains('\n'), "{}", msg);
        prop_assert!(msg.starts_with("case.toml"), "{}", msg);
        // `case.toml:LINE:COL: ...` where a place is known, `case.toml: ...` otherwise
        let place = msg
            .strip_prefix("case.toml:")
            .and_then(|r| r.split(':').next());
        if let Some(line) = place.and_then(|l| l.parse::<usize>().ok()) {
            prop_assert!(line >= 1 && line <= text.lines().count() + 1, "{}", msg);
        } else {
            prop_assert!(msg.starts_with("case.toml: "), "{}", msg);
        }
    }
    Ok(())
}

#[test]
fn the_shipped_file_parses_and_a_bad_value_names_its_line() {
    ParameterFile::parse(DEFAULT_PARAMS_TOML, "p.toml").unwrap();
    let bad = DEFAULT_PARAMS_TOML.replace("cohesion_pa = 2", "cohesion_pa = -2");
    let e = ParameterFile::parse(&bad, "p.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("p.toml:9:"), "{e}");
    let dir = std::env::temp_dir().join(format!("soilbin-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("latin1.toml");
    std::fs::write(&path, b"[parameters]\nwedge_angle_deg = 4\xe9\n").unwrap();
    let e = ParameterFile::read(&path).unwrap_err().to_string();
    assert!(
        e.starts_with("cannot read parameter file") && e.contains("latin1.toml"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn byte_flips_truncations_and_insertions_never_panic(
        at in 0usize..DEFAULT_PARAMS_TOML.len(), byte in any::<u8>(), kind in 0u8..3,
    ) {
        let mut b = DEFAULT_PARAMS_TOML.as_bytes().to_vec();
        match kind {
            0 => b[at] = byte,
            1 => b.truncate(at),
            _ => b.insert(at, byte),
        }
        check(&String::from_utf8_lossy(&b))?;
    }

    #[test]
    fn random_toml_like_text_never_panics(
        text in "(\\[parameters\\]|\\[reading\\]|\\[calibration\\]|[a-z_]{1,12}|=|\"[a-z_]{0,8}\"|-?[0-9.eE+]{1,8}|nan|inf|true|\\[|\\]|,|#|é|[ \n]){0,80}",
    ) {
        check(&text)?;
    }

    #[test]
    fn random_values_for_real_keys_never_panic(
        values in proptest::collection::vec(
            (0..KEYS.len(), "(-?[0-9]{1,4}(\\.[0-9]{1,3})?(e-?[0-9]{1,3})?|nan|-inf|\"[a-z_]{0,10}\"|true|\\[1, 2\\])"),
            0..16,
        ),
        table in 0u8..3,
    ) {
        let head = ["[parameters]", "[reading]", "[calibration]"][table as usize];
        let body: Vec<String> = values.iter().map(|(k, v)| format!("{} = {v}", KEYS[*k])).collect();
        check(&format!("{head}\n{}\n", body.join("\n")))?;
        // the same lines replacing the shipped file's [reading] table
        let shipped = DEFAULT_PARAMS_TOML.split("[reading]").next().unwrap();
        check(&format!("{shipped}[reading]\n{}\n", body.join("\n")))?;
    }
}
