//! The peer benchmark cases, kept out of the engine: `settle` (spheres falling
//! from a jittered lattice into a box) and `blade` (a box blade ploughing a
//! settled bed), on which soilbin is timed against LIGGGHTS and LAMMPS. This
//! crate defines each case (sizes, materials, time step, placement), builds
//! its `dem` simulation, and writes the inputs the peers' decks under
//! `bench/` read, byte for byte as they were first generated, so that every
//! code starts from the same positions.

pub mod blade;
pub mod case_files;
pub mod python_format;
pub mod python_random;
pub mod settle;

pub use settle::Variant;
