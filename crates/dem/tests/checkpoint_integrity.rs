//! A damaged checkpoint is refused, never half-read: every flipped payload byte,
//! every truncation and a wrong format version give a one-line error naming the
//! file, checked before the payload is decoded; random and mutated bytes never panic.

use dem::checkpoint::{self, HEADER_LEN, MAGIC, VERSION};
use dem::clump::ClumpSpec;
use dem::sim::Scene;
use dem::tool::{Axis, MotionSegment, Pose, ToolSpec};
use dem::{box_walls, Interaction, Material, MaterialTable, SimConfig, Simulation, SphereSpec};
use geometry::{ClumpTemplate, TriangleMesh};
use glam::{DQuat, DVec3};
use proptest::prelude::*;

/// A few spheres, two clumps and a moving tool, a few steps in, so the payload holds
/// every part of the format (particles, clump bodies, tool pose and schedule, contacts).
fn small_sim() -> Simulation {
    let r = 0.005;
    let materials = MaterialTable::new(
        vec![
            Material::new("soil", 2500.0, 1e7, 0.3),
            Material::new("steel", 7800.0, 1e8, 0.3),
        ],
        Interaction::default(),
    );
    let spheres = (0..4)
        .map(|i| SphereSpec::at(DVec3::new(0.01 + 0.0099 * i as f64, 0.02, 0.0055), r, 0))
        .collect();
    let template = ClumpTemplate::new(&[
        (DVec3::new(-3.5e-3, 0.0, 0.0), r),
        (DVec3::new(3.5e-3, 0.0, 0.0), r),
    ])
    .expect("valid two-sphere template");
    let clumps = vec![
        ClumpSpec::at(0, DVec3::new(0.015, 0.05, 0.006), DQuat::IDENTITY, 0),
        ClumpSpec::at(0, DVec3::new(0.035, 0.05, 0.006), DQuat::IDENTITY, 0),
    ];
    let tool = ToolSpec {
        name: "blade".into(),
        mesh: TriangleMesh::axis_aligned_box(DVec3::ZERO, DVec3::new(0.01, 0.02, 0.03))
            .expect("valid box"),
        material: 1,
        pose: Pose::at(DVec3::new(0.06, 0.01, 0.005)),
        reference_point_local_m: DVec3::ZERO,
        segments: vec![MotionSegment::translate_until(
            DVec3::new(0.1, 0.0, 0.0),
            Axis::X,
            0.08,
        )],
    };
    let mut sim = Simulation::from_scene(
        SimConfig::default(),
        materials,
        Scene {
            spheres,
            clump_templates: vec![template],
            clumps,
            walls: box_walls(DVec3::ZERO, DVec3::new(0.1, 0.1, 0.1), 1, true),
            tools: vec![tool],
        },
    )
    .expect("valid small scene");
    sim.run(20).expect("stable");
    sim
}

fn refused(bytes: &[u8], name: &str) -> String {
    let e = checkpoint::from_bytes(bytes, name)
        .map(|_| ())
        .expect_err("a damaged checkpoint must be refused")
        .to_string();
    assert!(e.contains(name), "error must name the file: {e}");
    assert!(!e.contains('\n'), "error must be one line: {e}");
    e
}

#[test]
fn every_flipped_payload_byte_is_refused() {
    let bytes = checkpoint::to_bytes(&small_sim());
    assert!(bytes.len() > HEADER_LEN + 1000, "payload covers the parts");
    let mut damaged = bytes.clone();
    for k in HEADER_LEN..bytes.len() {
        damaged[k] ^= 0xff;
        let e = refused(&damaged, "flip.ckpt");
        assert!(e.contains("corrupt payload: CRC-32"), "byte {k}: {e}");
        damaged[k] = bytes[k];
    }
    // the same for a single flipped bit, at a spread of positions
    for k in (HEADER_LEN..bytes.len()).step_by(7) {
        damaged[k] ^= 1 << (k % 8);
        refused(&damaged, "bit.ckpt");
        damaged[k] = bytes[k];
    }
    checkpoint::from_bytes(&damaged, "intact.ckpt").expect("the intact bytes load");
}

#[test]
fn damaged_header_fields_are_refused() {
    let bytes = checkpoint::to_bytes(&small_sim());
    for k in 0..HEADER_LEN {
        let mut damaged = bytes.clone();
        damaged[k] ^= 0x5a;
        let e = refused(&damaged, "header.ckpt");
        let expected = match k {
            0..16 => "bad magic",
            16..20 => "format version",
            20..28 => "payload bytes",
            _ => "CRC-32",
        };
        assert!(e.contains(expected), "header byte {k}: {e}");
    }
}

#[test]
fn every_truncation_and_padding_is_refused() {
    let bytes = checkpoint::to_bytes(&small_sim());
    for len in 0..bytes.len() {
        let e = refused(&bytes[..len], "short.ckpt");
        assert!(
            e.contains("truncated") || (len < MAGIC.len() && e.contains("bad magic")),
            "length {len}: {e}"
        );
    }
    let mut padded = bytes.clone();
    padded.push(0);
    let e = refused(&padded, "long.ckpt");
    assert!(e.contains("payload bytes"), "{e}");
}

#[test]
fn a_wrong_version_names_both_versions_before_decoding() {
    let bytes = checkpoint::to_bytes(&small_sim());
    for old in [1, 2, VERSION + 1, u32::MAX] {
        let mut other = bytes.clone();
        other[16..20].copy_from_slice(&old.to_le_bytes());
        // garbage after the version must not matter: the version is read first
        other.truncate(24);
        let e = refused(&other, "other.ckpt");
        assert!(
            e.contains(&format!("format version {old}, this build reads {VERSION}")),
            "{e}"
        );
    }
}

#[test]
fn a_bad_file_on_disk_is_refused_and_left_alone() {
    let dir = std::env::temp_dir().join(format!("soilbin-ckpt-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.ckpt");
    let mut bytes = checkpoint::to_bytes(&small_sim());
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    std::fs::write(&path, &bytes).unwrap();
    let e = checkpoint::load(&path)
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains(&path.display().to_string()) && e.contains("corrupt"),
        "{e}"
    );
    assert_eq!(std::fs::read(&path).unwrap(), bytes, "file untouched");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Frame `payload` as a checkpoint with a correct header, so the decoder itself is exercised.
fn framed(payload: &[u8]) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = checkpoint::from_bytes(&bytes, "random.ckpt");
        // with a valid frame the postcard decoder sees them; it must refuse, not panic
        prop_assert!(checkpoint::from_bytes(&framed(&bytes), "framed.ckpt").is_err());
    }

    #[test]
    fn a_huge_length_prefix_is_refused_without_allocating(
        prefix in proptest::collection::vec(any::<u8>(), 0..64),
    ) {
        // a postcard varint of 2^60 (a sequence length) after a few random bytes
        let mut payload = prefix;
        payload.extend_from_slice(&[0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x10]);
        prop_assert!(checkpoint::from_bytes(&framed(&payload), "huge.ckpt").is_err());
    }
}

/// Mutations of a real checkpoint's payload, re-framed with a valid checksum: the
/// decoder and the length checks refuse or accept, never panic.
#[test]
fn reframed_mutations_never_panic() {
    let bytes = checkpoint::to_bytes(&small_sim());
    let payload = &bytes[HEADER_LEN..];
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let strategy = (0..payload.len(), any::<u8>(), 0..3u8);
    runner
        .run(&strategy, |(at, byte, kind)| {
            let mut p = payload.to_vec();
            match kind {
                0 => p[at] = byte,
                1 => p.truncate(at),
                _ => p.insert(at, byte),
            }
            let _ = checkpoint::from_bytes(&framed(&p), "mutated.ckpt");
            Ok(())
        })
        .unwrap();
}
