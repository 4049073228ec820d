//! Force on each tine and on the whole implement over time (the Fig. 11 draft
//! curve), its CSV file, and the steady window whose mean and spread are the
//! draft a field test reports.
//!
//! Components are in the travel frame, not the bed frame, so a tool moving
//! towards −x reads the same as one moving towards +x:
//! - draft = −F·t̂, with t̂ the horizontal travel direction: positive when the
//!   soil pushes the tool backward, i.e. resists travel;
//! - lateral = F·(ẑ × t̂): positive towards the left of travel (+y for travel
//!   along +x, the model's y);
//! - vertical = F·ẑ: positive when the soil pushes the tool up.
//!
//! F is the force of the soil on the tool.

use std::io::Write;
use std::path::Path;

use glam::DVec3;

use super::{invalid, MeasureError};

/// One part's force at one instant, in the travel frame, N.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceSample {
    pub draft_n: f64,
    pub lateral_n: f64,
    pub vertical_n: f64,
}

impl ForceSample {
    /// The travel-frame components of the force the soil exerts on a tool
    /// moving along `travel` (only its horizontal part counts).
    pub fn from_force_on_tool(force_n: DVec3, travel: DVec3) -> Result<Self, MeasureError> {
        let t = DVec3::new(travel.x, travel.y, 0.0);
        if !(t.length() > 0.0 && t.is_finite()) {
            return Err(invalid(format!(
                "travel direction {travel} has no horizontal component"
            )));
        }
        let t = t.normalize();
        let left = DVec3::Z.cross(t);
        Ok(ForceSample {
            draft_n: -force_n.dot(t),
            lateral_n: force_n.dot(left),
            vertical_n: force_n.z,
        })
    }

    fn add(self, o: ForceSample) -> ForceSample {
        ForceSample {
            draft_n: self.draft_n + o.draft_n,
            lateral_n: self.lateral_n + o.lateral_n,
            vertical_n: self.vertical_n + o.vertical_n,
        }
    }
}

/// Forces of several parts (tines) sampled at common instants. The implement's
/// total is the sum of the parts at each instant.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceSeries {
    parts: Vec<String>,
    time_s: Vec<f64>,
    /// Instant-major: `values[k * parts.len() + p]`.
    values: Vec<ForceSample>,
}

impl ForceSeries {
    /// An empty series for the named parts (in the order their forces will be pushed).
    pub fn new(parts: Vec<String>) -> Result<Self, MeasureError> {
        if parts.is_empty() {
            return Err(invalid("a force series needs at least one part"));
        }
        if parts.iter().any(|p| p.is_empty() || p == "total") {
            return Err(invalid("part names must be non-empty and not `total`"));
        }
        Ok(ForceSeries {
            parts,
            time_s: Vec::new(),
            values: Vec::new(),
        })
    }

    pub fn parts(&self) -> &[String] {
        &self.parts
    }

    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Append one instant; times must increase strictly.
    pub fn push(&mut self, time_s: f64, samples: &[ForceSample]) -> Result<(), MeasureError> {
        if samples.len() != self.parts.len() {
            return Err(invalid(format!(
                "{} samples for {} parts",
                samples.len(),
                self.parts.len()
            )));
        }
        if !time_s.is_finite() || self.time_s.last().is_some_and(|&t| time_s <= t) {
            return Err(invalid(format!(
                "time {time_s} s does not follow {:?} s",
                self.time_s.last()
            )));
        }
        self.time_s.push(time_s);
        self.values.extend_from_slice(samples);
        Ok(())
    }

    /// Append one instant from the bed-frame forces of the soil on each part.
    pub fn push_forces_on_tool(
        &mut self,
        time_s: f64,
        forces_n: &[DVec3],
        travel: DVec3,
    ) -> Result<(), MeasureError> {
        let s = forces_n
            .iter()
            .map(|&f| ForceSample::from_force_on_tool(f, travel))
            .collect::<Result<Vec<_>, _>>()?;
        self.push(time_s, &s)
    }

    /// Part `p` at instant `k`.
    pub fn sample(&self, k: usize, p: usize) -> ForceSample {
        self.values[k * self.parts.len() + p]
    }

    /// The implement's total at instant `k`.
    pub fn total(&self, k: usize) -> ForceSample {
        let n = self.parts.len();
        self.values[k * n..(k + 1) * n]
            .iter()
            .fold(ForceSample::default(), |a, &b| a.add(b))
    }

    /// Draft of part `p` (or the total for `None`) at every instant, N.
    pub fn draft_n(&self, part: Option<usize>) -> Vec<f64> {
        (0..self.len())
            .map(|k| match part {
                Some(p) => self.sample(k, p).draft_n,
                None => self.total(k).draft_n,
            })
            .collect()
    }

    /// CSV with a header naming each column and its unit: `t_s`, then
    /// `<part>_draft_n`, `<part>_lateral_n`, `<part>_vertical_n` for each part,
    /// then the same for `total`. Numbers in shortest round-trip form.
    pub fn write_csv_to<W: Write>(&self, w: W) -> Result<(), MeasureError> {
        let mut out = csv::Writer::from_writer(w);
        let err = |e: csv::Error| invalid(format!("CSV: {e}"));
        let mut header = vec!["t_s".to_string()];
        for name in self.parts.iter().map(String::as_str).chain(["total"]) {
            for c in ["draft_n", "lateral_n", "vertical_n"] {
                header.push(format!("{name}_{c}"));
            }
        }
        out.write_record(&header).map_err(err)?;
        let mut row = Vec::with_capacity(header.len());
        for k in 0..self.len() {
            row.clear();
            row.push(self.time_s[k].to_string());
            let all = (0..self.parts.len())
                .map(|p| self.sample(k, p))
                .chain([self.total(k)]);
            for s in all {
                row.push(s.draft_n.to_string());
                row.push(s.lateral_n.to_string());
                row.push(s.vertical_n.to_string());
            }
            out.write_record(&row).map_err(err)?;
        }
        out.flush().map_err(|e| invalid(format!("CSV: {e}")))?;
        Ok(())
    }

    /// [`write_csv_to`](Self::write_csv_to) into a file.
    pub fn write_csv(&self, path: &Path) -> Result<(), MeasureError> {
        let f = std::fs::File::create(path).map_err(|e| MeasureError::io(path, e))?;
        self.write_csv_to(std::io::BufWriter::new(f))
            .map_err(|e| MeasureError::io(path, e))
    }

    /// Mean and spread of every part and of the total inside the steady window.
    pub fn steady(&self, rule: &SteadyRule) -> Result<SteadyForces, MeasureError> {
        rule.validate()?;
        let last = *self
            .time_s
            .last()
            .ok_or_else(|| invalid("the force series is empty"))?;
        let start_s = rule.penetration_end_s + rule.lag_s;
        let end_s = last - rule.end_margin_s;
        let ks: Vec<usize> = (0..self.len())
            .filter(|&k| self.time_s[k] >= start_s && self.time_s[k] <= end_s)
            .collect();
        let duration_s = end_s - start_s;
        if duration_s < rule.min_duration_s || ks.len() < rule.min_samples {
            return Err(MeasureError::WindowTooShort {
                start_s,
                end_s,
                duration_s,
                samples: ks.len(),
                min_duration_s: rule.min_duration_s,
                min_samples: rule.min_samples,
            });
        }
        let stats_of = |get: &dyn Fn(usize) -> ForceSample, name: &str| PartStats {
            name: name.to_string(),
            draft: Stats::of(ks.iter().map(|&k| get(k).draft_n)),
            lateral: Stats::of(ks.iter().map(|&k| get(k).lateral_n)),
            vertical: Stats::of(ks.iter().map(|&k| get(k).vertical_n)),
        };
        let parts = (0..self.parts.len())
            .map(|p| stats_of(&|k| self.sample(k, p), &self.parts[p]))
            .collect();
        let total = stats_of(&|k| self.total(k), "total");
        let half = ks.len() / 2;
        let first = Stats::of(ks[..half].iter().map(|&k| self.total(k).draft_n));
        let second = Stats::of(ks[ks.len() - half..].iter().map(|&k| self.total(k).draft_n));
        let scale = total.draft.mean.abs().max(f64::MIN_POSITIVE);
        let drift_fraction = (second.mean - first.mean) / scale;
        if let Some(limit) = rule.max_drift_fraction {
            if drift_fraction.abs() > limit {
                return Err(MeasureError::NotSettled {
                    drift_fraction,
                    limit,
                });
            }
        }
        Ok(SteadyForces {
            start_s,
            end_s,
            samples: ks.len(),
            parts,
            total,
            drift_fraction,
        })
    }
}

/// The steady-window rule: the window opens `lag_s` after the implement
/// reaches full depth (`penetration_end_s`, known from the prescribed motion)
/// and closes `end_margin_s` before the last sample, so neither the soil
/// building up ahead of the tines nor the tool leaving the bin enters the
/// mean. A window shorter than `min_duration_s` or with fewer than
/// `min_samples` samples is an error, and so, when `max_drift_fraction` is
/// set, is a total draft whose window halves differ by more than that
/// fraction of the mean (the running mean has not settled).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyRule {
    pub penetration_end_s: f64,
    pub lag_s: f64,
    pub end_margin_s: f64,
    pub min_duration_s: f64,
    pub min_samples: usize,
    pub max_drift_fraction: Option<f64>,
}

impl SteadyRule {
    fn validate(&self) -> Result<(), MeasureError> {
        let finite_nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if !(self.penetration_end_s.is_finite()
            && finite_nonneg(self.lag_s)
            && finite_nonneg(self.end_margin_s)
            && self.min_duration_s.is_finite()
            && self.min_duration_s > 0.0)
        {
            return Err(invalid(format!("steady rule {self:?}: times must be finite, lag and margin ≥ 0, minimum duration > 0")));
        }
        if self.min_samples < 2 {
            return Err(invalid(
                "the steady rule needs min_samples ≥ 2 for a spread",
            ));
        }
        if self
            .max_drift_fraction
            .is_some_and(|d| d.is_nan() || d <= 0.0)
        {
            return Err(invalid("max_drift_fraction must be > 0"));
        }
        Ok(())
    }
}

/// Mean and sample standard deviation (n − 1) of a quantity in the window.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    pub mean: f64,
    pub sd: f64,
}

impl Stats {
    /// Two-pass mean and spread (the second pass keeps the spread of a large
    /// mean with small noise exact to rounding).
    pub fn of(values: impl Iterator<Item = f64> + Clone) -> Stats {
        let (n, sum) = values
            .clone()
            .fold((0usize, 0.0), |(n, s), v| (n + 1, s + v));
        if n == 0 {
            return Stats {
                mean: f64::NAN,
                sd: f64::NAN,
            };
        }
        let mean = sum / n as f64;
        let ss: f64 = values.map(|v| (v - mean) * (v - mean)).sum();
        let sd = if n > 1 {
            (ss / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Stats { mean, sd }
    }
}

/// A part's (or the total's) steady statistics, N.
#[derive(Debug, Clone, PartialEq)]
pub struct PartStats {
    pub name: String,
    pub draft: Stats,
    pub lateral: Stats,
    pub vertical: Stats,
}

/// The steady window and the statistics inside it.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyForces {
    pub start_s: f64,
    pub end_s: f64,
    pub samples: usize,
    pub parts: Vec<PartStats>,
    pub total: PartStats,
    /// (mean of the window's second half − mean of its first half) / mean, total draft.
    pub drift_fraction: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic uniform noise in [−1, 1) (xorshift64*).
    pub(crate) struct Noise(u64);
    impl Noise {
        pub(crate) fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
            r as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Two tines: a ramp over 0.5 s to plateaus of 800 N and 300 N with ±100 N noise.
    fn ramp_plateau() -> ForceSeries {
        let mut s = ForceSeries::new(vec!["left".into(), "right".into()]).unwrap();
        let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
        let dt = 1e-3;
        for k in 0..3000 {
            let t = k as f64 * dt;
            let ramp = (t / 0.5).min(1.0);
            let a = 800.0 * ramp + 100.0 * noise.next();
            let b = 300.0 * ramp + 100.0 * noise.next();
            // Soil on a tool moving along +x pushes it towards −x.
            s.push_forces_on_tool(
                t,
                &[DVec3::new(-a, 20.0, 50.0), DVec3::new(-b, -20.0, -10.0)],
                DVec3::X,
            )
            .unwrap();
        }
        s
    }

    fn rule() -> SteadyRule {
        SteadyRule {
            penetration_end_s: 0.5,
            // Off the 1 ms sample grid, so the window's ends fall between samples.
            lag_s: 0.2002,
            end_margin_s: 0.1002,
            min_duration_s: 0.5,
            min_samples: 50,
            max_drift_fraction: Some(0.05),
        }
    }

    #[test]
    fn plateau_mean_within_the_noise() {
        let s = ramp_plateau();
        let st = s.steady(&rule()).unwrap();
        assert_eq!(st.samples, 2198, "window 0.7002 s to 2.8988 s at 1 ms");
        // Uniform ±100 N noise: σ = 57.7 N; the mean's σ over 2198 samples is 1.2 N.
        let left = &st.parts[0];
        let right = &st.parts[1];
        assert!((left.draft.mean - 800.0).abs() < 5.0, "{left:?}");
        assert!((right.draft.mean - 300.0).abs() < 5.0, "{right:?}");
        assert!((st.total.draft.mean - 1100.0).abs() < 7.0, "{:?}", st.total);
        let sigma = 100.0 / 3f64.sqrt();
        assert!((left.draft.sd - sigma).abs() < 0.1 * sigma, "{left:?}");
        // Independent tines: the total's spread is √2 σ, not 2 σ.
        assert!((st.total.draft.sd - 2f64.sqrt() * sigma).abs() < 0.1 * sigma);
        assert!((left.lateral.mean - 20.0).abs() < 1e-9);
        assert!((right.vertical.mean + 10.0).abs() < 1e-9);
        assert!((st.total.lateral.mean).abs() < 1e-9);
        // Including the ramp would pull the mean far below the plateau.
        let early = s
            .steady(&SteadyRule {
                penetration_end_s: 0.0,
                lag_s: 0.0,
                max_drift_fraction: None,
                ..rule()
            })
            .unwrap();
        assert!(early.total.draft.mean < 1050.0);
    }

    #[test]
    fn draft_is_positive_when_soil_resists_travel() {
        let back = DVec3::new(-1000.0, 0.0, 0.0);
        let s = ForceSample::from_force_on_tool(back, DVec3::X).unwrap();
        assert_eq!(s.draft_n, 1000.0);
        // The same resistance for a tool travelling towards −x pushes it towards +x.
        let s = ForceSample::from_force_on_tool(-back, -DVec3::X).unwrap();
        assert_eq!(s.draft_n, 1000.0);
        // A push forward (the soil helping the tool along) is negative draft.
        let s = ForceSample::from_force_on_tool(-back, DVec3::X).unwrap();
        assert_eq!(s.draft_n, -1000.0);
        // Lateral is towards the left of travel, vertical is up.
        let f = DVec3::new(0.0, 30.0, -40.0);
        let s = ForceSample::from_force_on_tool(f, DVec3::X).unwrap();
        assert_eq!((s.lateral_n, s.vertical_n), (30.0, -40.0));
        let s = ForceSample::from_force_on_tool(f, -DVec3::X).unwrap();
        assert_eq!(s.lateral_n, -30.0);
        // Only the horizontal part of the travel counts (a tool that also descends).
        let s = ForceSample::from_force_on_tool(back, DVec3::new(2.0, 0.0, -1.0)).unwrap();
        assert_eq!(s.draft_n, 1000.0);
        assert!(ForceSample::from_force_on_tool(back, DVec3::Z).is_err());
    }

    #[test]
    fn short_window_is_an_error() {
        let s = ramp_plateau();
        let r = SteadyRule {
            penetration_end_s: 2.5,
            ..rule()
        };
        match s.steady(&r) {
            Err(MeasureError::WindowTooShort { duration_s, .. }) => {
                assert!((duration_s - 0.1986).abs() < 1e-9, "{duration_s}")
            }
            other => panic!("expected a short-window error, got {other:?}"),
        }
        let r = SteadyRule {
            min_samples: 5000,
            ..rule()
        };
        assert!(matches!(
            s.steady(&r),
            Err(MeasureError::WindowTooShort { samples: 2198, .. })
        ));
    }

    #[test]
    fn a_drifting_draft_is_not_steady() {
        let mut s = ForceSeries::new(vec!["tine".into()]).unwrap();
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            s.push(
                t,
                &[ForceSample {
                    draft_n: 100.0 + 400.0 * t,
                    ..Default::default()
                }],
            )
            .unwrap();
        }
        let r = SteadyRule {
            penetration_end_s: 0.0,
            lag_s: 0.1,
            end_margin_s: 0.0,
            min_duration_s: 0.5,
            min_samples: 10,
            max_drift_fraction: Some(0.1),
        };
        assert!(matches!(
            s.steady(&r),
            Err(MeasureError::NotSettled { drift_fraction, .. }) if drift_fraction > 0.1
        ));
    }

    #[test]
    fn csv_has_units_in_the_header_and_round_trips() {
        let s = ramp_plateau();
        let mut buf = Vec::new();
        s.write_csv_to(&mut buf).unwrap();
        let mut r = csv::Reader::from_reader(buf.as_slice());
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header.len(), 1 + 3 * 3);
        assert_eq!(header[0], "t_s");
        assert_eq!(header[1], "left_draft_n");
        assert_eq!(header[6], "right_vertical_n");
        assert_eq!(header[7], "total_draft_n");
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), s.len());
        let k = 1234;
        let back: f64 = rows[k][7].parse().unwrap();
        assert_eq!(back, s.total(k).draft_n);
        let t: f64 = rows[k][0].parse().unwrap();
        assert_eq!(t, s.time_s()[k]);
    }

    #[test]
    fn bad_input_is_rejected() {
        assert!(ForceSeries::new(vec![]).is_err());
        assert!(ForceSeries::new(vec!["total".into()]).is_err());
        let mut s = ForceSeries::new(vec!["a".into()]).unwrap();
        s.push(0.0, &[ForceSample::default()]).unwrap();
        assert!(s.push(0.0, &[ForceSample::default()]).is_err());
        assert!(s.push(1.0, &[]).is_err());
        assert!(s.steady(&rule()).is_err());
    }
}
