//! `soilbin optimize`: maximise looseness and minimise draft over a box of
//! spacings; the desirability optimum and the Pareto front (JSON as in the
//! command-line contract, docs/cli.md; CSV, JSON and a plot with `--out DIR`).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use implement::Pattern;
use study::optimize::{optimize, OptimizeSpec, Weights};
use study::sweep::PaperModel;

use super::predict::ModelArgs;
use super::SOILBIN_VERSION;

/// Options of `soilbin optimize`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Arrangement pattern: W, V or A (∧).
    #[arg(long, default_value = "W")]
    pub pattern: String,
    /// Search box in cm, e.g. x=30:50,y=35:55,z=20:40 (omitted axes keep these defaults).
    #[arg(long, default_value = "x=30:50,y=35:55,z=20:40")]
    pub bounds: String,
    /// Spacing of the global scan, cm.
    #[arg(long = "scan-step", default_value_t = 2.0)]
    pub scan_step: f64,
    /// Desirability weights, e.g. draft=1,looseness=1 (default: equal, d = √(d_F d_P)).
    #[arg(long, default_value = "draft=1,looseness=1")]
    pub weights: String,
    /// Seed of NSGA-II (recorded in the output).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// NSGA-II population.
    #[arg(long, default_value_t = 40)]
    pub population: usize,
    /// NSGA-II generations.
    #[arg(long, default_value_t = 20)]
    pub generations: usize,
    /// Also write pareto.csv, optimum.json, pareto.png and pareto.svg into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Allow a scan of more than 2 000 000 points.
    #[arg(long)]
    pub yes: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub model: ModelArgs,
}

fn parse_weights(text: &str) -> Result<Weights> {
    let mut w = Weights::default();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .with_context(|| format!("--weights `{part}`: expected draft=W or looseness=W"))?;
        let v: f64 = v
            .trim()
            .parse()
            .with_context(|| format!("--weights `{part}`: `{v}` is not a number"))?;
        match k.trim() {
            "draft" => w.draft = v,
            "looseness" => w.looseness = v,
            other => {
                bail!("--weights `{part}`: unknown weight `{other}` (expected draft or looseness)")
            }
        }
    }
    Ok(w)
}

pub fn run(args: Args) -> Result<()> {
    let pattern: Pattern = args.pattern.parse().context("--pattern")?;
    let (parameters, options) = args.model.resolve()?;
    let model = PaperModel {
        parameters,
        options,
    };
    let mut spec = OptimizeSpec::new(pattern);
    spec.set_bounds(&args.bounds)?;
    spec.scan_step_cm = args.scan_step;
    spec.weights = parse_weights(&args.weights)?;
    spec.nsga.seed = args.seed;
    spec.nsga.population = args.population;
    spec.nsga.generations = args.generations;
    spec.allow_large = args.yes;
    spec.validate(&model)?;
    if let Some(dir) = &args.out {
        if dir.is_file() {
            bail!("--out {}: is a file, expected a folder", dir.display());
        }
    }
    let t0 = std::time::Instant::now();
    let r = optimize(&model, &spec)?;
    let wall_s = t0.elapsed().as_secs_f64();
    eprintln!(
        "optimize: {} model evaluations in {wall_s:.1} s",
        r.evaluations
    );
    if let Some(dir) = &args.out {
        let files = r.write_outputs(dir, SOILBIN_VERSION, None)?;
        eprintln!(
            "wrote {}",
            files
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if args.json {
        println!("{}", r.to_json(SOILBIN_VERSION));
        return Ok(());
    }
    let o = r.optimum;
    println!(
        "pattern {pattern}: desirability optimum X = {:.2} cm, Y = {:.2} cm, Z = {:.2} cm: draft {:.3} kN, looseness {:.2} % (d = {:.3})",
        o.x_cm, o.y_cm, o.z_cm, o.draft_n / 1000.0, o.looseness_pct, r.desirability
    );
    println!("Pareto front ({} designs):", r.pareto.len());
    println!(
        "{:>8} {:>8} {:>8} {:>10} {:>14}",
        "x_cm", "y_cm", "z_cm", "draft_kn", "looseness_pct"
    );
    for v in &r.pareto {
        println!(
            "{:>8.2} {:>8.2} {:>8.2} {:>10.3} {:>14.3}",
            v.x_cm,
            v.y_cm,
            v.z_cm,
            v.draft_n / 1000.0,
            v.looseness_pct
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_input_is_an_error_and_writes_nothing() {
        let out = std::env::temp_dir().join(format!("soilbin-cli-opt-bad-{}", std::process::id()));
        for (bounds, weights, needle) in [
            (
                "z=20:60",
                "draft=1,looseness=1",
                "outside the model's valid domain",
            ),
            ("x=50:30", "draft=1,looseness=1", "empty or inverted"),
            ("q=1:2", "draft=1,looseness=1", "unknown quantity"),
            ("x=30:50", "draft=-1", "weights must be"),
            ("x=30:50", "speed=1", "unknown weight `speed`"),
        ] {
            let a = Args {
                pattern: "W".into(),
                bounds: bounds.into(),
                scan_step: 2.0,
                weights: weights.into(),
                seed: 1,
                population: 8,
                generations: 1,
                out: Some(out.clone()),
                yes: false,
                json: true,
                model: ModelArgs::default(),
            };
            let e = format!("{:#}", run(a).unwrap_err());
            assert!(e.contains(needle), "{bounds} {weights}: {e}");
            assert!(!out.exists());
        }
    }
}
