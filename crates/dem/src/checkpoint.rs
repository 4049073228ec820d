//! Checkpoint/restart of the whole state: particles (incl. the last forces,
//! which the next half-step needs), clump bodies, mesh tools (pose, schedule
//! progress, candidates, contact history), contact list with history (its order fixes
//! every later force sum), neighbour reference positions, counters. The engine
//! draws no random numbers, so there is no RNG state to save.
//!
//! Format: 16-byte magic `SOILBIN-DEM-CKPT`, u32 little-endian format version,
//! then the postcard encoding of [`State`]. Written to a temp file and renamed,
//! so a crash never leaves a half-written checkpoint.

use std::io::Write;
use std::path::Path;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::clump::ClumpBodies;
use crate::error::{DemError, Result};
use crate::material::MaterialTable;
use crate::neighbor::ContactList;
use crate::particles::ParticleStore;
use crate::sim::{Restored, SimConfig, Simulation};
use crate::tool::Tool;
use crate::wall::Wall;

pub const MAGIC: &[u8; 16] = b"SOILBIN-DEM-CKPT";
/// 2: clumps, mesh tools (pose, schedule progress, contact history).
pub const VERSION: u32 = 2;

/// Everything needed to continue bit-identically.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State {
    pub config: SimConfig,
    pub materials: MaterialTable,
    pub particles: ParticleStore,
    pub force_n: Vec<DVec3>,
    pub torque_nm: Vec<DVec3>,
    pub walls: Vec<Wall>,
    pub clumps: ClumpBodies,
    pub tools: Vec<Tool>,
    pub contacts: ContactList,
    pub reference_position_m: Vec<DVec3>,
    pub dt_s: f64,
    pub rayleigh_time_s: f64,
    pub step: u64,
    pub time_s: f64,
    pub rebuilds: u64,
    pub wall_force_n: Vec<DVec3>,
    pub overlap_warned: bool,
}

/// Encode the state (header + payload).
pub fn to_bytes(sim: &Simulation) -> Vec<u8> {
    let state = State {
        config: sim.config.clone(),
        materials: sim.materials.clone(),
        particles: sim.particles.clone(),
        force_n: sim.particles.force_n.clone(),
        torque_nm: sim.particles.torque_nm.clone(),
        walls: sim.walls.clone(),
        clumps: sim.clumps.clone(),
        tools: sim.tools.clone(),
        contacts: sim.contacts.clone(),
        reference_position_m: sim.reference_positions().to_vec(),
        dt_s: sim.dt_s,
        rayleigh_time_s: sim.rayleigh_time_s,
        step: sim.step,
        time_s: sim.time_s,
        rebuilds: sim.rebuilds,
        wall_force_n: sim.wall_force_n.clone(),
        overlap_warned: sim.overlap_warned,
    };
    let mut out = Vec::with_capacity(1 << 20);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend(postcard::to_allocvec(&state).expect("postcard encoding of the state"));
    out
}

/// Decode a checkpoint; `path` is only used in messages.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Simulation> {
    let err = |m: String| DemError::Checkpoint {
        path: path.to_string(),
        message: m,
    };
    if bytes.len() < 20 || &bytes[..16] != MAGIC {
        return Err(err("not a soilbin DEM checkpoint (bad magic)".into()));
    }
    let version = u32::from_le_bytes(bytes[16..20].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(err(format!(
            "format version {version}, this build reads {VERSION}"
        )));
    }
    let state: State =
        postcard::from_bytes(&bytes[20..]).map_err(|e| err(format!("corrupt payload: {e}")))?;
    let mut particles = state.particles;
    particles.force_n = state.force_n;
    particles.torque_nm = state.torque_nm;
    Ok(Simulation::restore(Restored {
        config: state.config,
        materials: state.materials,
        particles,
        walls: state.walls,
        clumps: state.clumps,
        tools: state.tools,
        contacts: state.contacts,
        reference_position_m: state.reference_position_m,
        dt_s: state.dt_s,
        rayleigh_time_s: state.rayleigh_time_s,
        step: state.step,
        time_s: state.time_s,
        rebuilds: state.rebuilds,
        wall_force_n: state.wall_force_n,
        overlap_warned: state.overlap_warned,
    }))
}

/// Write atomically: `path.tmp` then rename.
pub fn save(sim: &Simulation, path: &Path) -> Result<()> {
    let bytes = to_bytes(sim);
    let tmp = path.with_extension("tmp");
    {
        let mut f = std::fs::File::create(&tmp).map_err(|e| DemError::io(&tmp, e))?;
        f.write_all(&bytes).map_err(|e| DemError::io(&tmp, e))?;
        f.sync_all().map_err(|e| DemError::io(&tmp, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| DemError::io(path, e))
}

pub fn load(path: &Path) -> Result<Simulation> {
    let bytes = std::fs::read(path).map_err(|e| DemError::io(path, e))?;
    from_bytes(&bytes, &path.display().to_string())
}
