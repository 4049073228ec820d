//! `soilbin predict`: the paper's model (or a classical one) for one arrangement; a table
//! with the per-tine breakdown, or `--json` (contract in docs/cli.md).
//!
//! [`ModelArgs`] (parameter file, grid, reading options) is shared with other commands
//! that evaluate the model, so every command resolves options the same way:
//! built-in defaults < the parameter file's `[reading]` table < command-line flags.

use std::path::PathBuf;
use std::sync::LazyLock;

use anyhow::{bail, Context, Result};

use clap::builder::PossibleValue;
use clap::ValueEnum;
use implement::{Arrangement, Pattern};
use model::classic::{predict_arrangement, ClassicInputs, ClassicModel};
use model::paper::{
    self, ClipScope, Mode, NoInteractionTest, Options, ParameterFile, Parameters, ReadingTable,
    RepeatedDisturbance, TillageDepth, WedgeTop,
};
use serde_json::{json, Value};

use super::SOILBIN_VERSION;

/// `--model`: the paper's model or one of the classical ones (their names are the
/// classical model's own command-line names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelArg {
    Paper,
    Classic(ClassicModel),
}

impl ValueEnum for ModelArg {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: LazyLock<Vec<ModelArg>> = LazyLock::new(|| {
            std::iter::once(ModelArg::Paper)
                .chain(ClassicModel::ALL.map(ModelArg::Classic))
                .collect()
        });
        &ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        match self {
            ModelArg::Paper => Some(PossibleValue::new("paper")),
            ModelArg::Classic(m) => m.to_possible_value(),
        }
    }
}

/// Parameter file, grid and reading options of the paper model.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ModelArgs {
    /// Parameter file (TOML, SI); default: the shipped calibrated set (data/paper-params.toml).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Grid spacing of the model, cm.
    #[arg(long = "grid-cm", value_name = "G")]
    pub grid_cm: Option<f64>,
    /// Force mode: paper-literal integration ranges or geometric region labels.
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
    /// Reading of Eq. (3).
    #[arg(long = "no-interaction-test", value_enum)]
    pub no_interaction_test: Option<NoInteractionTest>,
    /// Reading of the wedge's upper surface.
    #[arg(long = "wedge-top", value_enum)]
    pub wedge_top: Option<WedgeTop>,
    /// Keep the μ printed inside the congestion lateral stress (Eqs. 11-12).
    #[arg(long = "mu-in-congestion-stress", value_name = "BOOL")]
    pub mu_in_congestion_stress: Option<bool>,
    /// Keep the leading factor 2 of Eq. (27).
    #[arg(long = "side-cutting-factor-two", value_name = "BOOL")]
    pub side_cutting_factor_two: Option<bool>,
    /// Bulking β_cong of disturbed soil in the congestion zone, in [0, β].
    #[arg(long = "congestion-bulking", value_name = "B")]
    pub congestion_bulking: Option<f64>,
    /// Clip negative element stresses (from −c) at zero in the force integrals.
    #[arg(long = "clip-negative", value_name = "BOOL")]
    pub clip_negative: Option<bool>,
    /// Theoretical tillage depth of A_O.
    #[arg(long = "tillage-depth", value_enum)]
    pub tillage_depth: Option<TillageDepth>,
    /// How repeated-disturbance terms combine with intact ones (paper mode).
    #[arg(long = "repeated-disturbance", value_enum)]
    pub repeated_disturbance: Option<RepeatedDisturbance>,
    /// Lengthen wedges too short to reach the surface from their tine's depth.
    #[arg(long = "wedge-reaches-surface", value_name = "BOOL")]
    pub wedge_reaches_surface: Option<bool>,
    /// Set every wedge's length from its tine's depth (reaches the surface exactly; S_B, S_A unused).
    #[arg(long = "wedge-length-from-depth", value_name = "BOOL")]
    pub wedge_length_from_depth: Option<bool>,
    /// Which stresses --clip-negative clips: all, or the vertical (inertia) ones only.
    #[arg(long = "clip-scope", value_enum)]
    pub clip_scope: Option<ClipScope>,
}

impl ModelArgs {
    /// Parameters and options after defaults, file and flags.
    pub fn resolve(&self) -> Result<(Parameters, Options)> {
        let file = match &self.params {
            Some(path) => ParameterFile::read(path).map_err(anyhow::Error::msg)?,
            None => ParameterFile::parse(
                paper::DEFAULT_PARAMS_TOML,
                "data/paper-params.toml (embedded)",
            )
            .map_err(anyhow::Error::msg)?,
        };
        let mut o = file.options();
        if let Some(g) = self.grid_cm {
            o.grid_m = g / 100.0;
        }
        let flags = ReadingTable {
            mode: self.mode,
            no_interaction_test: self.no_interaction_test,
            wedge_top: self.wedge_top,
            mu_in_congestion_stress: self.mu_in_congestion_stress,
            side_cutting_factor_two: self.side_cutting_factor_two,
            congestion_bulking: self.congestion_bulking,
            clip_negative: self.clip_negative,
            tillage_depth: self.tillage_depth,
            repeated_disturbance: self.repeated_disturbance,
            wedge_reaches_surface: self.wedge_reaches_surface,
            wedge_length_from_depth: self.wedge_length_from_depth,
            clip_scope: self.clip_scope,
        };
        flags.apply(&mut o);
        o.validate(&file.parameters).map_err(anyhow::Error::msg)?;
        Ok((file.parameters, o))
    }
}

/// Options of `soilbin predict`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Arrangement pattern: W, V or A (∧; `Λ` and `∧` accepted).
    #[arg(long, default_value = "W")]
    pub pattern: String,
    /// Longitudinal spacing X, cm.
    #[arg(long, default_value_t = 42.6, allow_negative_numbers = true)]
    pub x: f64,
    /// Lateral spacing Y, cm.
    #[arg(long, default_value_t = 39.7, allow_negative_numbers = true)]
    pub y: f64,
    /// Auxiliary depth Z below the surface, cm.
    #[arg(long, default_value_t = 27.8, allow_negative_numbers = true)]
    pub z: f64,
    /// Which model: the paper's, or a classical narrow-tine model.
    #[arg(long, value_enum, default_value = "paper")]
    pub model: ModelArg,
    #[command(flatten)]
    pub model_args: ModelArgs,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

fn cm(m: f64) -> f64 {
    m * 100.0
}

pub fn run(args: Args) -> Result<()> {
    let pattern: Pattern = args.pattern.parse().context("--pattern")?;
    for (flag, v) in [("--x", args.x), ("--y", args.y), ("--z", args.z)] {
        if !v.is_finite() || v <= 0.0 {
            bail!("{flag} must be a finite number > 0 cm, got {v}");
        }
    }
    let arrangement =
        Arrangement::preset_cm(pattern, args.x, args.y, args.z).map_err(anyhow::Error::msg)?;
    let value = match args.model {
        ModelArg::Paper => paper_json(&args, pattern, &arrangement)?,
        ModelArg::Classic(m) => classic_json(&args, pattern, &arrangement, m)?,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!("{}", table(&value));
    }
    Ok(())
}

fn header(args: &Args, pattern: Pattern, model: &str) -> serde_json::Map<String, Value> {
    let mut m = serde_json::Map::new();
    m.insert("soilbin_version".into(), json!(SOILBIN_VERSION));
    m.insert("pattern".into(), json!(pattern.as_str()));
    m.insert("x_cm".into(), json!(args.x));
    m.insert("y_cm".into(), json!(args.y));
    m.insert("z_cm".into(), json!(args.z));
    m.insert("model".into(), json!(model));
    m
}

/// The paper model's prediction as the contract's JSON object (cm at the edge).
pub fn prediction_json(pred: &paper::Prediction) -> serde_json::Map<String, Value> {
    let mut m = serde_json::Map::new();
    m.insert("draft_n".into(), json!(pred.draft_n));
    m.insert("looseness_pct".into(), json!(pred.looseness_pct));
    m.insert("furrow_width_cm".into(), json!(cm(pred.furrow_width_m)));
    m.insert(
        "disturbance_area_cm2".into(),
        json!(pred.disturbance_area_m2 * 1e4),
    );
    m.insert(
        "disturbance_boundary".into(),
        json!(pred
            .disturbance_boundary_m
            .iter()
            .map(|p| [cm(p[0]), cm(p[1])])
            .collect::<Vec<_>>()),
    );
    m.insert(
        "tines".into(),
        Value::Array(
            pred.tines
                .iter()
                .map(|t| {
                    json!({
                        "name": t.name, "kind": t.kind.as_str(),
                        "x_cm": cm(t.x_m), "y_cm": cm(t.y_m), "depth_cm": cm(t.depth_m),
                        "cutting_n": t.cutting_n, "friction_n": t.friction_n,
                        "inertia_n": t.inertia_n, "draft_n": t.draft_n,
                    })
                })
                .collect(),
        ),
    );
    m.insert("heave_area_cm2".into(), json!(pred.heave_area_m2 * 1e4));
    m.insert(
        "theoretical_area_cm2".into(),
        json!(pred.theoretical_area_m2 * 1e4),
    );
    m.insert(
        "max_heave_height_cm".into(),
        json!(cm(pred.max_heave_height_m)),
    );
    m.insert(
        "heave_profile".into(),
        json!(pred
            .heave_profile_m
            .iter()
            .map(|p| [cm(p[0]), cm(p[1])])
            .collect::<Vec<_>>()),
    );
    let r = pred.regions;
    m.insert(
        "region_volumes_cm3".into(),
        json!({"s1": r.s1_m3 * 1e6, "s2": r.s2_m3 * 1e6, "s3": r.s3_m3 * 1e6, "s4": r.s4_m3 * 1e6, "s5": r.s5_m3 * 1e6}),
    );
    m.insert(
        "congestion_projected_area_cm2".into(),
        json!(pred.congestion_projected_area_m2 * 1e4),
    );
    m.insert("interacting".into(), json!(pred.interacting));
    m.insert("grid_cm".into(), json!(cm(pred.grid_m)));
    m
}

fn paper_json(args: &Args, pattern: Pattern, arrangement: &Arrangement) -> Result<Value> {
    let (params, opts) = args.model_args.resolve()?;
    let pred = paper::predict(arrangement, &params, &opts).map_err(anyhow::Error::msg)?;
    let mut m = header(args, pattern, "paper");
    m.extend(prediction_json(&pred));
    m.insert("mode".into(), serde_json::to_value(opts.mode)?);
    m.insert(
        "reading".into(),
        serde_json::to_value(paper::ReadingTable::from_options(&opts))?,
    );
    m.insert("parameters".into(), serde_json::to_value(&params)?);
    Ok(Value::Object(m))
}

fn classic_json(
    args: &Args,
    pattern: Pattern,
    arrangement: &Arrangement,
    model: ClassicModel,
) -> Result<Value> {
    if args.model_args.params.is_some() || args.model_args.mode.is_some() {
        bail!("--params and --mode apply to --model paper only");
    }
    let pred = predict_arrangement(arrangement, model, &ClassicInputs::default())
        .map_err(anyhow::Error::msg)?;
    let mut m = header(args, pattern, model.as_str());
    m.insert("draft_n".into(), json!(pred.draft_n));
    m.insert("draft_low_n".into(), json!(pred.draft_low_n));
    m.insert("draft_high_n".into(), json!(pred.draft_high_n));
    m.insert("looseness_pct".into(), Value::Null);
    m.insert("furrow_width_cm".into(), Value::Null);
    m.insert("disturbance_area_cm2".into(), Value::Null);
    m.insert("disturbance_boundary".into(), json!([]));
    let by_name = |n: &str| arrangement.tine(n);
    m.insert(
        "tines".into(),
        Value::Array(
            pred.tines
                .iter()
                .map(|t| {
                    let pos = by_name(&t.name);
                    json!({
                        "name": t.name, "kind": t.kind.as_str(),
                        "x_cm": pos.map(|p| cm(p.x_m)), "y_cm": pos.map(|p| cm(p.y_m)),
                        "depth_cm": pos.map(|p| cm(p.depth_m)),
                        "cutting_n": Value::Null, "friction_n": Value::Null, "inertia_n": Value::Null,
                        "draft_n": t.draft_n, "draft_low_n": t.draft_low_n, "draft_high_n": t.draft_high_n,
                    })
                })
                .collect(),
        ),
    );
    Ok(Value::Object(m))
}

fn num(v: &Value) -> String {
    v.as_f64().map_or("-".to_string(), |x| format!("{x:.0}"))
}

/// Plain-text table: configuration, totals, per-tine breakdown.
fn table(v: &Value) -> String {
    let mut s = format!(
        "{} model, pattern {} at X = {} cm, Y = {} cm, Z = {} cm",
        v["model"].as_str().unwrap_or("?"),
        v["pattern"].as_str().unwrap_or("?"),
        v["x_cm"],
        v["y_cm"],
        v["z_cm"]
    );
    if let Some(m) = v["mode"].as_str() {
        s += &format!(" (mode {m}, grid {} cm)", v["grid_cm"]);
    }
    s += "\n";
    s += &format!("  draft            {:>10} N", num(&v["draft_n"]));
    if v["draft_low_n"].is_number() {
        s += &format!(
            "  (band {} – {} N)",
            num(&v["draft_low_n"]),
            num(&v["draft_high_n"])
        );
    }
    s += "\n";
    if let Some(p) = v["looseness_pct"].as_f64() {
        s += &format!("  looseness        {p:>10.2} %\n");
        s += &format!(
            "  furrow width     {:>10.1} cm\n",
            v["furrow_width_cm"].as_f64().unwrap_or(f64::NAN)
        );
        s += &format!(
            "  disturbance area {:>10.0} cm²\n",
            v["disturbance_area_cm2"].as_f64().unwrap_or(f64::NAN)
        );
        s += &format!(
            "  heave area       {:>10.0} cm²\n",
            v["heave_area_cm2"].as_f64().unwrap_or(f64::NAN)
        );
    }
    s += &format!(
        "\n  {:<22} {:>7} {:>7} {:>7} {:>10} {:>10} {:>10} {:>10}\n",
        "tine", "x cm", "y cm", "depth", "cutting N", "friction N", "inertia N", "draft N"
    );
    for t in v["tines"].as_array().into_iter().flatten() {
        let f = |k: &str| t[k].as_f64().map_or("-".into(), |x| format!("{x:.1}"));
        s += &format!(
            "  {:<22} {:>7} {:>7} {:>7} {:>10} {:>10} {:>10} {:>10}\n",
            t["name"].as_str().unwrap_or("?"),
            f("x_cm"),
            f("y_cm"),
            f("depth_cm"),
            num(&t["cutting_n"]),
            num(&t["friction_n"]),
            num(&t["inertia_n"]),
            num(&t["draft_n"])
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    /// Each value's command-line name next to its parameter-file name.
    fn names<T: ValueEnum + Serialize>() -> Vec<(String, String)> {
        T::value_variants()
            .iter()
            .map(|v| {
                let cli = v.to_possible_value().unwrap().get_name().to_string();
                let file = serde_json::to_value(v)
                    .unwrap()
                    .as_str()
                    .unwrap()
                    .to_string();
                (cli, file)
            })
            .collect()
    }

    #[test]
    fn command_line_spellings_are_the_parameter_files_in_kebab_case() {
        let all = [
            names::<Mode>(),
            names::<NoInteractionTest>(),
            names::<WedgeTop>(),
            names::<RepeatedDisturbance>(),
            names::<ClipScope>(),
            names::<TillageDepth>(),
            names::<ClassicModel>(),
        ];
        for (cli, file) in all.iter().flatten() {
            assert_eq!(*cli, file.replace('_', "-"), "parameter-file name {file}");
        }
        let listed: Vec<String> = all.iter().flatten().map(|(c, _)| c.clone()).collect();
        for expected in [
            "z-over-tan",
            "order-aware",
            "mckyes",
            "auxiliary",
            "vertical",
        ] {
            assert!(listed.iter().any(|c| c == expected), "{expected} missing");
        }
    }

    #[test]
    fn model_choice_is_paper_then_the_classical_models() {
        let models: Vec<String> = ModelArg::value_variants()
            .iter()
            .map(|m| m.to_possible_value().unwrap().get_name().to_string())
            .collect();
        assert_eq!(models, ["paper", "mckyes", "godwin", "asabe"]);
        for m in ClassicModel::ALL {
            assert_eq!(
                ModelArg::from_str(m.as_str(), false).unwrap(),
                ModelArg::Classic(m)
            );
        }
        // no per-value help: `--help` keeps its one-line list of values
        assert!(ModelArg::value_variants().iter().all(|m| m
            .to_possible_value()
            .unwrap()
            .get_help()
            .is_none()));
        assert!(RepeatedDisturbance::value_variants().iter().all(|m| m
            .to_possible_value()
            .unwrap()
            .get_help()
            .is_none()));
    }
}
