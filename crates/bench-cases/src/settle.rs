//! The peers' `settle` case: monodisperse spheres (R = 10 mm, ρ = 2050 kg/m³,
//! ν = 0.3) dropped from a jittered simple-cubic lattice, 25 layers high, into
//! an open-top box; G = 1e6 Pa (soft, coh) or 1e8 Pa (stiff); e = 0.4,
//! μ = 0.4, μ_r = 0.2; JKR γ = 1.2 J/m² between particles for `coh` (walls
//! non-cohesive); dt = 0.2 T_R, skin 2 mm, 2000 steps. LIGGGHTS and LAMMPS run
//! it from the decks under `bench/`; soilbin runs its own (EDEM) laws on the
//! same data file.

use dem::data_file::DataFile;
use dem::{DemError, Interaction, Material, MaterialTable, Result, SimConfig, Simulation};

use crate::case_files;

pub const RADIUS_M: f64 = 0.01;
pub const DENSITY_KG_PER_M3: f64 = 2050.0;
pub const POISSON: f64 = 0.3;
pub const RESTITUTION: f64 = 0.4;
pub const FRICTION: f64 = 0.4;
pub const ROLLING_FRICTION: f64 = 0.2;
/// JKR surface energy between particles of the `coh` variant (EDEM convention).
pub const SURFACE_ENERGY_J_PER_M2: f64 = 1.2;
/// Lattice spacing: 1 mm gaps between the spheres at the start.
pub const LATTICE_SPACING_M: f64 = 0.021;
/// Half-width of the uniform jitter of each coordinate.
pub const JITTER_M: f64 = 2.0e-4;
/// Free space above the lattice's top inside the box.
pub const TOP_MARGIN_M: f64 = 0.30;
/// Layers of every lattice size, so each column's dynamics is the same for every N.
pub const LAYERS: usize = 25;
pub const DEFAULT_STEPS: u64 = 2000;
/// Time step as a fraction of the Rayleigh time.
pub const RAYLEIGH_FRACTION: f64 = 0.2;
pub const SKIN_M: f64 = 0.002;
pub const GRAVITY_M_PER_S2: f64 = 9.81;

/// The three material variants of the case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Variant {
    /// G = 1e6 Pa.
    Soft,
    /// G = 1e8 Pa.
    Stiff,
    /// G = 1e6 Pa and JKR cohesion between particles.
    Coh,
}

impl Variant {
    pub fn name(self) -> &'static str {
        match self {
            Variant::Soft => "soft",
            Variant::Stiff => "stiff",
            Variant::Coh => "coh",
        }
    }

    pub fn shear_modulus_pa(self) -> f64 {
        match self {
            Variant::Stiff => 1e8,
            Variant::Soft | Variant::Coh => 1e6,
        }
    }

    pub fn cohesive(self) -> bool {
        self == Variant::Coh
    }
}

/// Lattice counts (x, y, z) of the three sizes: 19 600, 102 400 and 409 600
/// spheres, named 20k, 100k and 400k.
pub fn lattice_for_particles(n: usize) -> Result<[usize; 3]> {
    match n {
        19_600 | 20_000 => Ok([28, 28, LAYERS]),
        102_400 | 100_000 => Ok([64, 64, LAYERS]),
        409_600 | 400_000 => Ok([128, 128, LAYERS]),
        other => Err(DemError::invalid(
            "particles",
            format!("{other} (expected 20000, 100000 or 400000: the 28x28, 64x64 and 128x128 lattices of {LAYERS} layers)"),
        )),
    }
}

/// The case's lattice as the data file LIGGGHTS and LAMMPS read (the file
/// of [`case_files::lattice`] parsed back, so soilbin starts from the same
/// decimal positions, not from the unrounded draws).
pub fn lattice(counts: [usize; 3], seed: i64) -> Result<DataFile> {
    let file = case_files::lattice(counts, seed);
    let [nx, ny, nz] = counts;
    dem::data_file::parse(&file.text, &format!("lattice {nx}x{ny}x{nz} seed {seed}"))
}

/// Materials: 0 = particles, 1 = walls (same elastic data, never cohesive).
pub fn materials(variant: Variant) -> MaterialTable {
    let g = variant.shear_modulus_pa();
    let particle = Material::from_shear_modulus("particle", DENSITY_KG_PER_M3, g, POISSON);
    let wall = Material::from_shear_modulus("wall", DENSITY_KG_PER_M3, g, POISSON);
    let base = Interaction {
        restitution: RESTITUTION,
        friction: FRICTION,
        rolling_friction: ROLLING_FRICTION,
        surface_energy_j_per_m2: 0.0,
    };
    let mut t = MaterialTable::new(vec![particle, wall], base);
    if variant.cohesive() {
        t.set_interaction(
            0,
            0,
            Interaction {
                surface_energy_j_per_m2: SURFACE_ENERGY_J_PER_M2,
                ..base
            },
        );
    }
    t
}

/// The error for an atom whose density is not the case's: the materials
/// carry the density, so a file with another one would be run wrongly.
pub fn check_density(data: &DataFile) -> Result<()> {
    match data
        .atoms
        .iter()
        .find(|a| (a.density_kg_per_m3 - DENSITY_KG_PER_M3).abs() > 1e-9)
    {
        Some(a) => Err(DemError::invalid(
            format!("atom {} density", a.id),
            format!(
                "{} (this case expects {DENSITY_KG_PER_M3})",
                a.density_kg_per_m3
            ),
        )),
        None => Ok(()),
    }
}

/// The case's skin, gravity and (unless `config` fixes dt) time step.
pub fn configure(config: &mut SimConfig) {
    config.skin_m = SKIN_M;
    config.gravity_m_per_s2 = [0.0, 0.0, -GRAVITY_M_PER_S2].into();
    if config.dt_s.is_none() {
        config.rayleigh_fraction = RAYLEIGH_FRACTION;
    }
}

/// The simulation of a data file: spheres of material 0, the box's floor and
/// four side walls of material 1, open top.
pub fn build(data: &DataFile, variant: Variant, mut config: SimConfig) -> Result<Simulation> {
    check_density(data)?;
    let spheres: Vec<dem::SphereSpec> = data
        .atoms
        .iter()
        .map(|a| dem::SphereSpec::at(a.position_m, 0.5 * a.diameter_m, 0))
        .collect();
    configure(&mut config);
    let walls = dem::box_walls(data.box_lo_m, data.box_hi_m, 1, true);
    Simulation::new(config, materials(variant), &spheres, walls)
}
