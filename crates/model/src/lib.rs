//! Analytic tillage models, pure functions of tool geometry and soil parameters.
//!
//! - [`paper`]: the micro-element prediction model of Liu et al. (2025), with the
//!   reading of each garbled equation stated in `docs/model.md` (draft per tine,
//!   disturbance profile, furrow width, looseness).
//! - [`classic`]: established narrow-tine models used as cross-checks.

pub mod classic;
pub mod paper;
