//! `soilbin bench case lattice|stl|params`: the input files of the peer cases,
//! for the LIGGGHTS/LAMMPS decks under `bench/` (and `--data`/`--stl`), byte
//! for byte as `bench settle` and `bench blade` build them in memory.

use std::path::{Path, PathBuf};

use anyhow::Context;
use bench_cases::case_files::{self, DEFAULT_SEED};
use bench_cases::Variant;

/// Options of `soilbin bench case`.
#[derive(clap::Args, Debug)]
pub struct CaseArgs {
    #[command(subcommand)]
    file: CaseFile,
}

#[derive(clap::Subcommand, Debug)]
enum CaseFile {
    /// The jittered lattice data file (spacing 0.021 m, jitter ±0.2 mm, 0.3 m
    /// headroom); prints the box as LX=, LY=, LZ= and N= lines.
    Lattice {
        nx: usize,
        ny: usize,
        nz: usize,
        out: PathBuf,
        /// Seed of the jitter (Python's random.Random stream).
        #[arg(default_value_t = DEFAULT_SEED, allow_negative_numbers = true)]
        seed: i64,
    },
    /// The blade STL: a closed box 0.03 × 0.2 × 0.4 m from the origin.
    Stl { out: PathBuf },
    /// The variant's derived contact parameters, KEY=VALUE lines for the decks.
    Params {
        #[arg(value_enum)]
        variant: Variant,
    },
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

pub fn run(a: CaseArgs) -> anyhow::Result<()> {
    match a.file {
        CaseFile::Lattice {
            nx,
            ny,
            nz,
            out,
            seed,
        } => {
            let f = case_files::lattice([nx, ny, nz], seed);
            write(&out, &f.text)?;
            print!("{}", f.summary());
        }
        CaseFile::Stl { out } => write(&out, &case_files::blade_stl())?,
        CaseFile::Params { variant } => print!("{}", case_files::params(variant)),
    }
    Ok(())
}
