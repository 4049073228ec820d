//! One row of the verification report and how its error is judged. A leaf:
//! every check file imports it, it imports none of them.

use serde::Serialize;

/// One row of `soilbin verify --json`.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    pub name: String,
    pub quantity: String,
    pub unit: String,
    pub expected: f64,
    pub measured: f64,
    pub rel_error: f64,
    pub abs_error: f64,
    /// Bound on `rel_error` (if `tolerance_kind` = "rel") or `abs_error` ("abs").
    pub tolerance: f64,
    pub tolerance_kind: &'static str,
    pub pass: bool,
}

impl Check {
    pub(crate) fn rel(
        name: &str,
        quantity: &str,
        unit: &str,
        expected: f64,
        measured: f64,
        tolerance: f64,
    ) -> Self {
        Self::make(name, quantity, unit, expected, measured, tolerance, "rel")
    }

    pub(crate) fn abs(
        name: &str,
        quantity: &str,
        unit: &str,
        expected: f64,
        measured: f64,
        tolerance: f64,
    ) -> Self {
        Self::make(name, quantity, unit, expected, measured, tolerance, "abs")
    }

    fn make(
        name: &str,
        quantity: &str,
        unit: &str,
        expected: f64,
        measured: f64,
        tolerance: f64,
        kind: &'static str,
    ) -> Self {
        let abs_error = (measured - expected).abs();
        let rel_error = if expected != 0.0 {
            abs_error / expected.abs()
        } else {
            abs_error
        };
        let err = if kind == "rel" { rel_error } else { abs_error };
        Check {
            name: name.to_string(),
            quantity: quantity.to_string(),
            unit: unit.to_string(),
            expected,
            measured,
            rel_error,
            abs_error,
            tolerance,
            tolerance_kind: kind,
            // NaN never passes
            pass: err <= tolerance,
        }
    }
}
