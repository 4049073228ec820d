//! Checkpoint/restart of the whole state: particles (incl. the last forces,
//! which the next half-step needs), clump bodies, mesh tools (pose, schedule
//! progress, candidates, contact history), contact list with history (its order fixes
//! every later force sum), neighbour reference positions, counters. The engine
//! draws no random numbers, so there is no RNG state to save.
//!
//! Format (all integers little-endian): 16-byte magic `SOILBIN-DEM-CKPT`, u32
//! format version, u64 payload length in bytes, u32 CRC-32 (IEEE) of the payload,
//! then the payload: the postcard encoding of [`State`]. Written to a temp file and
//! renamed, so a crash never leaves a half-written checkpoint.
//!
//! The framing is checked before anything is decoded: magic, then version (so an
//! old file says which version it is), then the payload length against the file's
//! (a truncated or padded file), then the checksum. A file that fails any of these
//! is refused whole; the postcard decoder only ever sees bytes that were written by
//! [`to_bytes`], and its allocations are bounded by the payload's length anyway.
//! CRC-32 (the `crc32fast` crate, the checksum flate2 and png already use, so no new
//! dependency in the build) detects every error burst of up to 32 bits, so every
//! single flipped byte is caught; it guards against disk and copy damage, not
//! against deliberate tampering.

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
/// 3: payload length and CRC-32 of the payload in the header.
pub const VERSION: u32 = 3;
/// Bytes before the payload: magic, version, payload length, checksum.
pub const HEADER_LEN: usize = 16 + 4 + 8 + 4;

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
    let payload = postcard::to_allocvec(&state).expect("postcard encoding of the state");
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// The payload of a checkpoint whose framing (magic, version, length, checksum)
/// is intact; the message says what is wrong otherwise.
pub fn payload(bytes: &[u8]) -> std::result::Result<&[u8], String> {
    let magic_len = MAGIC.len().min(bytes.len());
    if bytes[..magic_len] != MAGIC[..magic_len] {
        return Err("not a soilbin DEM checkpoint (bad magic)".into());
    }
    if bytes.len() < 20 {
        return Err(format!(
            "corrupt or truncated: {} bytes, shorter than the {HEADER_LEN}-byte header",
            bytes.len()
        ));
    }
    let version = u32::from_le_bytes(bytes[16..20].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(format!(
            "format version {version}, this build reads {VERSION}"
        ));
    }
    if bytes.len() < HEADER_LEN {
        return Err(format!(
            "corrupt or truncated: {} bytes, shorter than the {HEADER_LEN}-byte header",
            bytes.len()
        ));
    }
    let declared = u64::from_le_bytes(bytes[20..28].try_into().expect("8 bytes"));
    let stored_crc = u32::from_le_bytes(bytes[28..32].try_into().expect("4 bytes"));
    let payload = &bytes[HEADER_LEN..];
    if declared != payload.len() as u64 {
        return Err(format!(
            "corrupt or truncated: header says {declared} payload bytes, file has {}",
            payload.len()
        ));
    }
    let crc = crc32fast::hash(payload);
    if crc != stored_crc {
        return Err(format!(
            "corrupt payload: CRC-32 {crc:08x}, header says {stored_crc:08x}"
        ));
    }
    Ok(payload)
}

/// Array lengths that [`Simulation::from_parts`] relies on, checked so that a
/// payload that decodes but does not describe one state is refused, not run.
fn check_lengths(state: &State) -> std::result::Result<(), String> {
    let p = &state.particles;
    let n = p.len();
    let per_particle = [
        ("body", p.body.len()),
        ("material", p.material.len()),
        ("radius_m", p.radius_m.len()),
        ("mass_kg", p.mass_kg.len()),
        ("inv_mass_per_kg", p.inv_mass_per_kg.len()),
        ("inv_inertia_per_kg_m2", p.inv_inertia_per_kg_m2.len()),
        ("position_m", p.position_m.len()),
        ("velocity_m_per_s", p.velocity_m_per_s.len()),
        (
            "angular_velocity_rad_per_s",
            p.angular_velocity_rad_per_s.len(),
        ),
        ("clump", p.clump.len()),
        ("body_offset_m", p.body_offset_m.len()),
        ("rolling_moment_nm", p.rolling_moment_nm.len()),
        ("force_n", state.force_n.len()),
        ("torque_nm", state.torque_nm.len()),
    ];
    for (name, len) in per_particle {
        if len != n {
            return Err(format!(
                "inconsistent payload: {len} entries of {name} for {n} particles"
            ));
        }
    }
    Ok(())
}

/// Decode a checkpoint; `path` is only used in messages.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Simulation> {
    let err = |m: String| DemError::Checkpoint {
        path: path.to_string(),
        message: m,
    };
    let payload = payload(bytes).map_err(err)?;
    // Past the checksum only bytes that `to_bytes` wrote (or a file whose checksum
    // was recomputed on purpose) arrive here. The state's cross-references (mesh
    // indices, contact and clump member indices) are trusted by the engine, which
    // rebuilds its derived structures from them; rather than re-validate every one,
    // a payload that violates them is refused by catching the panic it causes.
    let decoded = std::panic::catch_unwind(|| -> std::result::Result<Simulation, String> {
        let mut state: State =
            postcard::from_bytes(payload).map_err(|e| format!("corrupt payload: {e}"))?;
        check_lengths(&state)?;
        state.particles.force_n = std::mem::take(&mut state.force_n);
        state.particles.torque_nm = std::mem::take(&mut state.torque_nm);
        Ok(Simulation::restore(Restored {
            config: state.config,
            materials: state.materials,
            particles: state.particles,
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
    });
    match decoded {
        Ok(sim) => sim.map_err(err),
        Err(_) => Err(err(
            "inconsistent payload: its checksum matches but it does not describe a valid state"
                .into(),
        )),
    }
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

/// Read and check a checkpoint; a bad file is refused with one line naming it.
pub fn load(path: &Path) -> Result<Simulation> {
    let bytes = std::fs::read(path).map_err(|e| DemError::io(path, e))?;
    from_bytes(&bytes, &path.display().to_string())
}
