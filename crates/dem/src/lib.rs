//! soilbin's discrete element engine. Knows particles, materials, contacts,
//! walls, meshes, clumps and time — not soil or subsoilers.
//!
//! SI units throughout. The pieces, in pipeline order, are described in
//! [`sim`]; contact laws are pure functions in [`contact`]; the verification
//! suite that `soilbin verify` and the tests both run is [`verify`].

mod awake;
pub mod checkpoint;
pub mod clump;
pub mod contact;
pub mod data_file;
mod error;
pub mod insert;
pub mod lattice;
pub mod material;
pub mod neighbor;
pub mod output;
pub mod particles;
mod rotor4;
pub mod sim;
pub mod timestep;
pub mod timing;
pub mod tool;
pub mod verify;
pub mod wall;

pub use awake::with_workers_awake;
pub use contact::ContactModels;
pub use error::{DemError, Result};
pub use material::{CohesionModel, Interaction, Material, MaterialTable, RollingModel};
pub use particles::SphereSpec;
pub use sim::{SimConfig, Simulation};
pub use wall::{box_walls, Wall};
pub mod interrupt;

/// Run `f` on a rayon pool of `threads` threads (`None` = rayon's default).
/// Results do not depend on the count (see [`sim`]); only the speed does.
pub fn with_threads<R: Send>(threads: Option<usize>, f: impl FnOnce() -> R + Send) -> Result<R> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err(DemError::invalid("threads", "0 (must be at least 1)"));
        }
        b = b.num_threads(t);
    }
    let pool = b
        .build()
        .map_err(|e| DemError::invalid("threads", e.to_string()))?;
    Ok(pool.install(f))
}

/// Threads of the rayon pool the caller runs in.
pub fn current_threads() -> usize {
    rayon::current_num_threads()
}
