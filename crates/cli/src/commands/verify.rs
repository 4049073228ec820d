//! `soilbin verify`: the DEM verification suite (closed-form benchmarks run
//! through the real engine, `dem::verify`). Exits non-zero if any check fails.

use anyhow::bail;

use super::SOILBIN_VERSION;

/// Options of `soilbin verify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print one JSON object on stdout (rows under "checks").
    #[arg(long)]
    json: bool,
    /// Run only the group (or checks) whose name starts with NAME, e.g. `chung_ooi_4`.
    #[arg(long, value_name = "NAME")]
    only: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    // inside a pool: parallel regions started from outside one hand each job
    // over to the pool and sleep on it
    let rows = dem::with_threads(None, || dem::verify::run(args.only.as_deref()))?
        .map_err(anyhow::Error::msg)?;
    let failed = rows.iter().filter(|c| !c.pass).count();
    if args.json {
        let out = serde_json::json!({
            "soilbin_version": SOILBIN_VERSION,
            "checks": rows,
            "passed": rows.len() - failed,
            "failed": failed,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{:<52} {:>14} {:>14} {:>10} {:>8} {:<4}",
            "check", "expected", "measured", "error", "tol", "pass"
        );
        for c in &rows {
            let err = if c.tolerance_kind == "rel" {
                c.rel_error
            } else {
                c.abs_error
            };
            println!(
                "{:<52} {:>14.6e} {:>14.6e} {:>10.2e} {:>8.0e} {:<4}  [{} {}] {}",
                c.name,
                c.expected,
                c.measured,
                err,
                c.tolerance,
                if c.pass { "ok" } else { "FAIL" },
                c.tolerance_kind,
                c.unit,
                c.quantity
            );
        }
        println!("{} checks, {} failed", rows.len(), failed);
    }
    if failed > 0 {
        bail!("{failed} of {} verification checks failed", rows.len());
    }
    Ok(())
}
