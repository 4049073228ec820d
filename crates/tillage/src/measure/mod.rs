//! The field's measurements taken from the particles: draft per tine over
//! time and its steady window, the surface profile before and after on
//! cross-sections (heave area, furrow width, looseness), the disturbed region
//! projected on the y–z plane, velocity-field slices, and the run summary.
//!
//! Every function here is a pure function over plain arrays (positions,
//! velocities, radii, force samples) and small structs, so it can be checked
//! on synthetic beds and does not care how the simulation was run. SI inside;
//! cm appear only in [`summary`], whose names match `soilbin predict --json`.
//! The definitions, thresholds and their reasons are in `docs/tillage.md`
//! ("Measurements").

pub mod bulk;
pub mod disturbance;
pub mod force;
pub mod looseness;
pub mod plot;
pub mod summary;
pub mod surface;
pub mod velocity;

use thiserror::Error;

pub use bulk::{solid_fraction, solid_volume_in_box, ControlBox};
pub use disturbance::{
    disturbed_mask, disturbed_region, DisturbanceGrid, DisturbedRegion, Threshold,
};
pub use force::{ForceSample, ForceSeries, PartStats, Stats, SteadyForces, SteadyRule};
pub use looseness::{looseness_from_bulk_pct, looseness_pct, SectionMeasure, Sections};
pub use plot::{plot_forces, plot_section, plot_velocity};
pub use summary::{ModelFrame, RunInfo, SteadyWindow, Summary, TineSummary};
pub use surface::{
    at_rest, furrow_width_m, heave_area_m2, max_heave_m, sink_area_m2, surface_profile, Section,
    SurfaceProfile,
};
pub use velocity::{velocity_slice, SlicePlane, SliceSpec, VelocitySlice};

/// Why a measurement could not be taken.
#[derive(Debug, Error)]
pub enum MeasureError {
    /// The input is inconsistent or outside what the rule accepts.
    #[error("{0}")]
    Invalid(String),
    /// The steady window is shorter than the rule allows.
    #[error("steady window [{start_s:.4}, {end_s:.4}] s holds {samples} samples over {duration_s:.4} s; the rule needs at least {min_duration_s:.4} s and {min_samples} samples")]
    WindowTooShort {
        start_s: f64,
        end_s: f64,
        duration_s: f64,
        samples: usize,
        min_duration_s: f64,
        min_samples: usize,
    },
    /// The total draft still drifts inside the window.
    #[error("total draft has not settled: the window's second half differs from its first half by {drift_fraction:.3} of the mean (limit {limit:.3})")]
    NotSettled { drift_fraction: f64, limit: f64 },
    /// Writing a file failed.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

impl MeasureError {
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        MeasureError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

fn invalid(msg: impl Into<String>) -> MeasureError {
    MeasureError::Invalid(msg.into())
}
