//! `soilbin`: the command line. Thin: parsing, unit conversion at the edge and
//! printing; all logic lives in the library crates.

use clap::{Parser, Subcommand};

mod commands;

/// Workbench for soil-engaging tillage tools: analytic prediction, DEM, design studies.
#[derive(Parser)]
#[command(name = "soilbin", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Predict draft, disturbance and looseness of an arrangement (analytic model).
    Predict(commands::predict::Args),
    /// Fit the model's free parameters to a targets file.
    Calibrate(commands::calibrate::Args),
    /// Sweep X, Y, Z or a soil parameter over a grid; CSV + plots.
    Sweep(commands::sweep::Args),
    /// Maximise looseness and minimise draft over a box; optimum + Pareto front.
    Optimize(commands::optimize::Args),
    /// Run a whole study (e.g. `soilbin study paper`) into a report folder.
    Study(commands::study::Args),
    /// Run the DEM verification suite (closed-form benchmarks) through the real engine.
    Verify(commands::verify::Args),
    /// DEM throughput benchmarks on the LIGGGHTS/LAMMPS reference cases (settle, blade) and their input files.
    Bench(commands::bench::Args),
    /// Tine meshes and the assembled implement: STL files and views.
    Tools(commands::tools::Args),
    /// Build a scenario's layered soil bed (Table 2) alone, or find it built.
    Bed(commands::bed::Args),
    /// The DEM of an implement in a soil bin: forces, surface, looseness, disturbance.
    Simulate(commands::simulate::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Predict(a) => commands::predict::run(a),
        Command::Calibrate(a) => commands::calibrate::run(a),
        Command::Sweep(a) => commands::sweep::run(a),
        Command::Optimize(a) => commands::optimize::run(a),
        Command::Study(a) => commands::study::run(a),
        Command::Verify(a) => commands::verify::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Tools(a) => commands::tools::run(a),
        Command::Bed(a) => commands::bed::run(a),
        Command::Simulate(a) => commands::simulate::run(a),
    };
    if let Err(e) = result {
        // One line, naming what was wrong; details of the chain follow on the same line.
        let msg = e
            .chain()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(": ");
        eprintln!("error: {msg}");
        std::process::exit(1);
    }
}
