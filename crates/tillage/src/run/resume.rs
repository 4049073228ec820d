//! The run's checkpoint: the engine's state (`dem::checkpoint`) and, beside
//! it, the force series so far with every f64 stored as its bits, so a
//! resumed run continues the same series bit for bit.
//!
//! Order of writing: the series first, then the state, each to a temporary
//! file renamed into place. A kill between the two leaves a series newer than
//! the state; the series is append-only, so loading keeps its samples up to
//! the state's time and nothing is lost or doubled.

use std::path::{Path, PathBuf};

use dem::Simulation;
use serde::{Deserialize, Serialize};

use super::{err, RunError};
use crate::measure::{ForceSample, ForceSeries};

#[derive(Serialize, Deserialize)]
struct SeriesFile {
    /// `Scenario::run_key` of the run that wrote it.
    scenario_key: String,
    parts: Vec<String>,
    /// Bits of each sample time, s.
    time_bits: Vec<u64>,
    /// Bits of (draft, lateral, vertical), N, instant-major, part-minor.
    value_bits: Vec<[u64; 3]>,
}

/// Where the series of checkpoint `ckpt` is kept.
pub fn series_path(ckpt: &Path) -> PathBuf {
    ckpt.with_extension("forces.json")
}

/// Write the series, then the state.
pub fn save(
    sim: &Simulation,
    series: &ForceSeries,
    scenario_key: &str,
    ckpt: &Path,
) -> Result<(), RunError> {
    let n = series.parts().len();
    let file = SeriesFile {
        scenario_key: scenario_key.to_string(),
        parts: series.parts().to_vec(),
        time_bits: series.time_s().iter().map(|t| t.to_bits()).collect(),
        value_bits: (0..series.len())
            .flat_map(|k| (0..n).map(move |p| (k, p)))
            .map(|(k, p)| {
                let s = series.sample(k, p);
                [
                    s.draft_n.to_bits(),
                    s.lateral_n.to_bits(),
                    s.vertical_n.to_bits(),
                ]
            })
            .collect(),
    };
    let path = series_path(ckpt);
    let tmp = path.with_extension("tmp");
    let text = serde_json::to_string(&file).map_err(err)?;
    std::fs::write(&tmp, text).map_err(|e| err(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, &path).map_err(|e| err(format!("{}: {e}", path.display())))?;
    dem::checkpoint::save(sim, ckpt).map_err(err)
}

/// The series saved beside a checkpoint, cut to the samples at or before
/// `up_to_s` (the state's time).
pub fn load_series(
    path: &Path,
    scenario_key: &str,
    parts: &[String],
    up_to_s: f64,
) -> Result<ForceSeries, RunError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        err(format!(
            "{}: {e} (the force series of the checkpoint)",
            path.display()
        ))
    })?;
    let file: SeriesFile =
        serde_json::from_str(&text).map_err(|e| err(format!("{}: {e}", path.display())))?;
    if file.scenario_key != scenario_key {
        return Err(err(format!(
            "{}: the checkpoint is of another scenario (key {}, this one {scenario_key}); run without --resume, or with another --out",
            path.display(),
            file.scenario_key
        )));
    }
    if file.parts != parts {
        return Err(err(format!(
            "{}: the series is of tines {:?}, the scenario has {:?}",
            path.display(),
            file.parts,
            parts
        )));
    }
    let n = parts.len();
    if file.value_bits.len() != file.time_bits.len() * n {
        return Err(err(format!("{}: truncated series", path.display())));
    }
    let mut series = ForceSeries::new(parts.to_vec()).map_err(err)?;
    for (k, &t) in file.time_bits.iter().enumerate() {
        let t = f64::from_bits(t);
        if t > up_to_s {
            break;
        }
        let samples: Vec<ForceSample> = file.value_bits[k * n..(k + 1) * n]
            .iter()
            .map(|b| ForceSample {
                draft_n: f64::from_bits(b[0]),
                lateral_n: f64::from_bits(b[1]),
                vertical_n: f64::from_bits(b[2]),
            })
            .collect();
        series.push(t, &samples).map_err(err)?;
    }
    Ok(series)
}
