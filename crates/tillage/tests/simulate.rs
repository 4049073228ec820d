//! The whole tillage run on a small real case: the paper's W (X = 30,
//! Y = 25, Z = 12 cm, broken-line tines at 24 cm) in a 2.9 × 1.5 × 0.32 m
//! bin of coarse clumps (radii × 4, about 3000 spheres), so that the file
//! runs in seconds in release. The bin leaves 25 cm, three grains, between
//! the side wings and the side walls: in a narrower gap grains jam against
//! one wall and push the W sideways for reasons that are not the tines'.
//! What is checked: particles are neither lost nor gained, the draft behaves
//! as a tillage draft does (positive, rising during penetration, steady
//! after), the symmetric W has no net side force, and a run interrupted and
//! resumed gives the bits of an uninterrupted one.

use std::path::PathBuf;
use std::sync::OnceLock;

use tillage::run::{self, Outcome, Progress, RunOptions, RunReport};
use tillage::scenario::Scenario;

fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("simulate")
        .join(name)
}

fn scenario() -> Scenario {
    let text = format!(
        r#"
name = "test: coarse W in a small bin"
seed = 7

[arrangement]
pattern = "W"
x_cm = 30.0
y_cm = 25.0
z_cm = 12.0
broken_line_depth_cm = 24.0

[bin]
length_mm = 2900.0
width_mm = 1500.0
depth_mm = 320.0

[scale]
particle_scale = 4.0
stiffness_scale = 0.01

[schedule]
end_clearance_mm = 100.0

[outputs]
interval_s = 0.01
checkpoint_interval_s = 0.2
frame_interval_s = 0.0
bed_cache_dir = "{}"
"#,
        tmp("beds").display()
    );
    Scenario::parse(&text, "test scenario").unwrap()
}

fn options(dir: &str, resume: bool, stop_at_step: Option<u64>) -> RunOptions {
    RunOptions {
        out_dir: tmp(dir),
        resume,
        progress: Progress::Hidden,
        stop_at_step,
        scenario_name: "test scenario".into(),
    }
}

fn finished(o: Outcome) -> Box<RunReport> {
    match o {
        Outcome::Finished(r) => r,
        Outcome::Interrupted { step, .. } => panic!("interrupted at step {step}"),
    }
}

/// The bed is built once (the first caller builds, the others load it), so
/// the tests share one run.
fn whole_run() -> &'static RunReport {
    static RUN: OnceLock<Box<RunReport>> = OnceLock::new();
    RUN.get_or_init(|| {
        let s = scenario();
        finished(
            dem::with_threads(Some(2), || {
                run::simulate(&s, &options("whole", false, None))
            })
            .unwrap()
            .unwrap(),
        )
    })
}

#[test]
fn no_particle_is_lost_or_gained() {
    let r = whole_run();
    let f = &r.facts;
    assert!(r.same_particles, "the set of particle ids changed");
    assert_eq!(f.spheres_at_start, f.spheres_at_end);
    assert_eq!(r.sim.particles.len(), f.spheres_at_start);
    // the bed's spheres are the run's plus those removed at the start
    let spec = scenario().bed_spec();
    let bed = dem::checkpoint::load(&tmp("beds").join(spec.file_name())).unwrap();
    assert_eq!(bed.particles.len(), f.spheres_at_start + f.removed_spheres);
    // the broken-line tines start 12 cm deep in the bed: some bodies were in the way
    assert!(f.removed_bodies > 0);
    // Spheres pushed out of the box (through the end wall under the soil
    // the implement banks against it, say) stay in the run and are counted:
    // recount them from the final state.
    let bin = scenario().bin_frame();
    let outside = r
        .sim
        .particles
        .position_m
        .iter()
        .filter(|&&p| !run::in_bin(&bin, p))
        .count();
    assert_eq!(f.spheres_left_bin, outside);
    assert!(
        outside * 100 < f.spheres_at_end,
        "{outside} of {} spheres outside the bin",
        f.spheres_at_end
    );
    assert_eq!(r.summary.particles, f.spheres_at_start);
}

#[test]
fn draft_rises_during_penetration_and_is_steady_after() {
    let r = whole_run();
    let total = r.series.draft_n(None);
    let t = r.series.time_s();
    let pen = r.facts.penetration_s;
    let mean_where = |lo: f64, hi: f64| {
        let v: Vec<f64> = t
            .iter()
            .zip(&total)
            .filter(|(&t, _)| t >= lo && t < hi)
            .map(|(_, &d)| d)
            .collect();
        assert!(v.len() >= 5, "{lo}–{hi} s holds {} samples", v.len());
        v.iter().sum::<f64>() / v.len() as f64
    };
    let early = mean_where(0.0, pen / 3.0);
    let late = mean_where(2.0 * pen / 3.0, pen);
    let steady = r.steady.total.draft.mean;
    assert!(steady > 0.0, "steady draft {steady} N");
    assert!(late > early, "draft does not rise: {early} N then {late} N");
    assert!(
        steady > early,
        "steady {steady} N vs early penetration {early} N"
    );
    for tine in &r.summary.tines {
        assert!(tine.draft_n > 0.0, "{}: {} N", tine.name, tine.draft_n);
    }
    // The two halves of the window. With 8-cm clumps a tine meets a few tens
    // of grains; the draft's sample spread is 20–30 % of its mean and its
    // correlation time about a grain's travel (0.1 s), so a 0.6-s window has
    // about three independent samples per half and the half means differ by
    // about 25 % at one sigma. 0.5 is two sigma: a settled signal passes, one
    // still climbing (as during penetration, where it doubles) does not.
    assert!(
        r.steady.drift_fraction < 0.5,
        "halves of the window differ by {:.3} of the mean",
        r.steady.drift_fraction
    );
}

#[test]
fn the_w_has_no_net_side_force() {
    let r = whole_run();
    let draft = r.steady.total.draft.mean;
    let lateral = r.steady.total.lateral.mean;
    assert!(
        lateral.abs() < 0.05 * draft,
        "lateral {lateral} N against draft {draft} N"
    );
}

#[test]
fn a_resumed_run_gives_the_bits_of_an_uninterrupted_one() {
    let whole = whole_run();
    let s = scenario();
    let stop = 700;
    let first = dem::with_threads(Some(2), || {
        run::simulate(&s, &options("resumed", false, Some(stop)))
    })
    .unwrap()
    .unwrap();
    match first {
        Outcome::Interrupted {
            step, checkpoint, ..
        } => {
            assert_eq!(step, stop);
            assert!(checkpoint.exists());
        }
        Outcome::Finished(_) => panic!("the run did not stop at step {stop}"),
    }
    // on a different thread count: the engine's bits do not depend on it
    let resumed = finished(
        dem::with_threads(Some(1), || {
            run::simulate(&s, &options("resumed", true, None))
        })
        .unwrap()
        .unwrap(),
    );
    assert_eq!(resumed.sim.step, whole.sim.step);
    assert!(
        resumed.sim.state_bytes() == whole.sim.state_bytes(),
        "states differ"
    );
    assert_eq!(resumed.series, whole.series);
    assert_eq!(
        resumed.summary.draft_n.to_bits(),
        whole.summary.draft_n.to_bits()
    );
    assert_eq!(
        resumed.summary.disturbance_area_cm2.to_bits(),
        whole.summary.disturbance_area_cm2.to_bits()
    );
}

#[test]
fn the_outputs_are_written() {
    let r = whole_run();
    let dir = tmp("whole");
    for f in [
        "forces.csv",
        "forces.png",
        "forces.svg",
        "section.png",
        "section.svg",
        "velocity_side.vti",
        "velocity_side.png",
        "velocity_cross.svg",
        "summary.json",
        "run.json",
        "particles.pvd",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("forces.csv")).unwrap();
    assert!(csv.starts_with("# soilbin ") && csv.contains("seed 7"));
    assert_eq!(csv.lines().count(), r.series.len() + 2);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["seed"], 7);
    assert_eq!(json["tines"].as_array().unwrap().len(), 5);
    assert!(json["draft_n"].as_f64().unwrap() > 0.0);
}
