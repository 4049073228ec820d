//! `soilbin study paper`: the paper's model study in one command.
//!
//! Runs, with one parameter set: the pattern comparison of Fig. 10 (W, V, ∧ at
//! X = Y = 35, Z = 30 cm), the three one-factor sweeps of Fig. 12 at the paper's
//! levels (R26), the disturbance profiles of Fig. 13, the desirability optimum with
//! its Pareto front, the held-out checks of paper-model.md §7.4/§7.5 (each with its
//! numbers and a pass/fail against a criterion fixed in this file, never tuned), and
//! the comparison with the classical narrow-tine models. Everything is computed
//! first and written afterwards, so a failure leaves no half-written folder.

use std::path::{Path, PathBuf};

use implement::{Arrangement, Pattern};
use model::classic::{self, ClassicInputs, ClassicModel};
use serde::Serialize;

use crate::optimize::{self, DesignValue, OptimizeResult, OptimizeSpec};
use crate::plot::{self, BarFigure, XyFigure, XyPanel, XySeries};
use crate::sweep::{
    self, Axis, DesignModel, DesignPoint, Evaluation, Quantity, StudyError, SweepResult, SweepSpec,
};

/// The version recorded in every JSON and report.
pub const SOILBIN_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The paper's reported optimum (R19–R21): X, Y, Z in cm, draft N, looseness %.
pub const PAPER_OPTIMUM: ([f64; 3], f64, f64) = ([42.6, 39.7, 27.8], 30_503.0, 11.77);
/// Baseline of the pattern comparison (R1), cm.
pub const BASELINE_CM: [f64; 3] = [35.0, 35.0, 30.0];

/// Role of a check in the calibration (paper-model.md §7.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Used as a calibration target: reported to show the fit, not evidence.
    CalibrationTarget,
    /// Not used in the fit: a genuine test of the reconstruction.
    HeldOut,
    /// Reported for information; no pass/fail criterion in the paper.
    Info,
}

impl Role {
    fn as_str(self) -> &'static str {
        match self {
            Role::CalibrationTarget => "calibration target",
            Role::HeldOut => "held out",
            Role::Info => "info",
        }
    }
}

/// One check of the study.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    pub id: String,
    pub role: Role,
    /// What the paper says.
    pub statement: String,
    /// Our numeric criterion.
    pub criterion: String,
    /// What the model gives.
    pub measured: String,
    /// `None` for info rows.
    pub pass: Option<bool>,
}

/// Classical-model drafts for one design next to the paper model's.
#[derive(Debug, Clone, Serialize)]
pub struct ClassicRow {
    pub design: String,
    pub pattern: String,
    pub x_cm: f64,
    pub y_cm: f64,
    pub z_cm: f64,
    pub paper_model_draft_n: f64,
    /// (model, draft N, ASABE band low/high N) or the model's error message.
    pub models: Vec<ClassicEntry>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ClassicEntry {
    pub model: String,
    pub draft_n: Option<f64>,
    pub draft_low_n: Option<f64>,
    pub draft_high_n: Option<f64>,
    pub error: Option<String>,
}

/// All results of the study.
#[derive(Debug, Clone)]
pub struct PaperStudy {
    /// Where the parameters came from (shown in the report).
    pub parameter_source: String,
    pub patterns: Vec<(Pattern, Evaluation)>,
    pub sweep_x: SweepResult,
    pub sweep_y: SweepResult,
    pub sweep_z: SweepResult,
    pub at_paper_optimum: Evaluation,
    pub optimum: OptimizeResult,
    pub checks: Vec<Check>,
    pub classic: Vec<ClassicRow>,
}

fn one_factor(q: Quantity, range: [f64; 2], fixed_cm: [f64; 3]) -> SweepSpec {
    SweepSpec {
        pattern: Pattern::W,
        fixed_cm,
        axes: vec![Axis {
            quantity: q,
            start: range[0],
            end: range[1],
            step: 1.0,
        }],
        allow_large: false,
    }
}

/// The Fig. 12 sweeps (R7–R13, R26): X 30–50 at Y 35, Z 30; Y 35–55 at X 40, Z 30;
/// Z 20–40 at X 40, Y 45; W pattern, 1 cm steps.
pub fn fig12_specs() -> [SweepSpec; 3] {
    [
        one_factor(Quantity::X, [30.0, 50.0], [40.0, 35.0, 30.0]),
        one_factor(Quantity::Y, [35.0, 55.0], [40.0, 35.0, 30.0]),
        one_factor(Quantity::Z, [20.0, 40.0], [40.0, 45.0, 30.0]),
    ]
}

/// Run the whole study. `classic_inputs` = `None` skips the classical comparison.
pub fn run(
    model: &dyn DesignModel,
    optimize_spec: &OptimizeSpec,
    classic_inputs: Option<&ClassicInputs>,
    parameter_source: &str,
) -> Result<PaperStudy, StudyError> {
    let [sx, sy, sz] = fig12_specs();
    for s in [&sx, &sy, &sz] {
        s.validate(model)?;
    }
    optimize_spec.validate(model)?;

    let [bx, by, bz] = BASELINE_CM;
    let patterns = Pattern::ALL
        .iter()
        .map(|&p| {
            model
                .evaluate(&DesignPoint::new(p, bx, by, bz))
                .map(|e| (p, e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let sweep_x = sweep::run(model, &sx)?;
    let sweep_y = sweep::run(model, &sy)?;
    let sweep_z = sweep::run(model, &sz)?;
    let ([px, py, pz], _, _) = PAPER_OPTIMUM;
    let at_paper_optimum = model.evaluate(&DesignPoint::new(Pattern::W, px, py, pz))?;
    let optimum = optimize::optimize(model, optimize_spec)?;

    let mut study = PaperStudy {
        parameter_source: parameter_source.to_string(),
        patterns,
        sweep_x,
        sweep_y,
        sweep_z,
        at_paper_optimum,
        optimum,
        checks: Vec::new(),
        classic: Vec::new(),
    };
    study.checks = checks(&study);
    if let Some(inputs) = classic_inputs {
        study.classic = classic_rows(&study, inputs)?;
    }
    Ok(study)
}

fn classic_rows(s: &PaperStudy, inputs: &ClassicInputs) -> Result<Vec<ClassicRow>, StudyError> {
    let mut designs: Vec<(String, Pattern, [f64; 3], f64)> = s
        .patterns
        .iter()
        .map(|(p, e)| (format!("{p} baseline"), *p, BASELINE_CM, e.draft_n))
        .collect();
    designs.push((
        "W, paper's optimum".into(),
        Pattern::W,
        PAPER_OPTIMUM.0,
        s.at_paper_optimum.draft_n,
    ));
    let o = s.optimum.optimum;
    designs.push((
        "W, our optimum".into(),
        s.optimum.spec.pattern,
        [o.x_cm, o.y_cm, o.z_cm],
        o.draft_n,
    ));
    designs
        .into_iter()
        .map(|(design, pattern, [x, y, z], paper_draft)| {
            let arr = Arrangement::preset_cm(pattern, x, y, z)
                .map_err(|e| StudyError::Invalid(e.to_string()))?;
            let models = ClassicModel::ALL
                .iter()
                .map(|&m| match classic::predict_arrangement(&arr, m, inputs) {
                    Ok(r) => ClassicEntry {
                        model: m.as_str().into(),
                        draft_n: Some(r.draft_n),
                        draft_low_n: r.draft_low_n,
                        draft_high_n: r.draft_high_n,
                        error: None,
                    },
                    Err(e) => ClassicEntry {
                        model: m.as_str().into(),
                        draft_n: None,
                        draft_low_n: None,
                        draft_high_n: None,
                        error: Some(e.to_string()),
                    },
                })
                .collect();
            Ok(ClassicRow {
                design,
                pattern: pattern.as_str().into(),
                x_cm: x,
                y_cm: y,
                z_cm: z,
                paper_model_draft_n: paper_draft,
                models,
            })
        })
        .collect()
}

/// Values of a 1-D sweep: (quantity value, evaluation).
fn series(r: &SweepResult) -> Vec<(f64, &Evaluation)> {
    let q = &r.spec.axes[0].quantity;
    r.points
        .iter()
        .zip(&r.evaluations)
        .map(|(p, e)| (sweep::quantity_value(p, q).unwrap_or(f64::NAN), e))
        .collect()
}

fn at<'a>(s: &[(f64, &'a Evaluation)], v: f64) -> &'a Evaluation {
    s.iter()
        .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
        .map(|x| x.1)
        .expect("non-empty sweep")
}

fn argmin(s: &[(f64, &Evaluation)], f: impl Fn(&Evaluation) -> f64) -> f64 {
    s.iter()
        .min_by(|a, b| f(a.1).total_cmp(&f(b.1)))
        .map(|x| x.0)
        .unwrap_or(f64::NAN)
}

fn argmax(s: &[(f64, &Evaluation)], f: impl Fn(&Evaluation) -> f64) -> f64 {
    s.iter()
        .max_by(|a, b| f(a.1).total_cmp(&f(b.1)).then(b.0.total_cmp(&a.0)))
        .map(|x| x.0)
        .unwrap_or(f64::NAN)
}

/// Least-squares fit y = a + b x (+ c x² when `quadratic`); returns (coefficients, R²).
pub fn poly_fit(x: &[f64], y: &[f64], quadratic: bool) -> (Vec<f64>, f64) {
    let m = if quadratic { 3 } else { 2 };
    let n = x.len();
    if n < m {
        return (vec![f64::NAN; m], f64::NAN);
    }
    // Centre x for conditioning; coefficients are returned for the centred variable.
    let xm = x.iter().sum::<f64>() / n as f64;
    let mut a = vec![vec![0.0; m + 1]; m];
    for (&xi, &yi) in x.iter().zip(y) {
        let t = xi - xm;
        let basis: Vec<f64> = (0..m).map(|k| t.powi(k as i32)).collect();
        for r in 0..m {
            for c in 0..m {
                a[r][c] += basis[r] * basis[c];
            }
            a[r][m] += basis[r] * yi;
        }
    }
    // Gauss–Jordan with partial pivoting on the tiny normal system.
    for col in 0..m {
        let piv = (col..m)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        let d = a[col][col];
        if d.abs() < 1e-300 {
            return (vec![f64::NAN; m], f64::NAN);
        }
        for v in a[col].iter_mut() {
            *v /= d;
        }
        for r in 0..m {
            if r != col {
                let f = a[r][col];
                let pivot_row = a[col].clone();
                for (v, p) in a[r].iter_mut().zip(&pivot_row) {
                    *v -= f * p;
                }
            }
        }
    }
    let coef: Vec<f64> = (0..m).map(|r| a[r][m]).collect();
    let ym = y.iter().sum::<f64>() / n as f64;
    let (mut ss_res, mut ss_tot) = (0.0, 0.0);
    for (&xi, &yi) in x.iter().zip(y) {
        let t = xi - xm;
        let fit: f64 = coef
            .iter()
            .enumerate()
            .map(|(k, c)| c * t.powi(k as i32))
            .sum();
        ss_res += (yi - fit).powi(2);
        ss_tot += (yi - ym).powi(2);
    }
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        1.0
    };
    (coef, r2)
}

fn range_of(s: &[(f64, &Evaluation)], f: impl Fn(&Evaluation) -> f64) -> f64 {
    let v: Vec<f64> = s.iter().map(|x| f(x.1)).collect();
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn kn(v: f64) -> String {
    format!("{:.3} kN", v / 1000.0)
}

/// The checks of paper-model.md §7.4 with the criteria stated there (or, where the
/// paper gives only words, the criterion written here, fixed before looking).
fn checks(s: &PaperStudy) -> Vec<Check> {
    let mut out = Vec::new();
    let mut push = |id: &str,
                    role: Role,
                    statement: &str,
                    criterion: String,
                    measured: String,
                    pass: Option<bool>| {
        out.push(Check {
            id: id.into(),
            role,
            statement: statement.into(),
            criterion,
            measured,
            pass,
        })
    };
    let get = |p: Pattern| {
        &s.patterns
            .iter()
            .find(|x| x.0 == p)
            .expect("all patterns")
            .1
    };
    let (w, v, a) = (get(Pattern::W), get(Pattern::V), get(Pattern::A));
    push(
        "R4",
        Role::CalibrationTarget,
        "draft ordering of patterns V > ∧ > W at X = Y = 35, Z = 30 cm",
        "F_V > F_∧ > F_W".into(),
        format!(
            "F_W = {}, F_V = {}, F_∧ = {}",
            kn(w.draft_n),
            kn(v.draft_n),
            kn(a.draft_n)
        ),
        Some(v.draft_n > a.draft_n && a.draft_n > w.draft_n),
    );
    push(
        "R5",
        Role::HeldOut,
        "W has the largest looseness at the baseline",
        "P_W > P_V and P_W > P_∧".into(),
        format!(
            "P_W = {:.3} %, P_V = {:.3} %, P_∧ = {:.3} % (margin {:+.4} points)",
            w.looseness_pct,
            v.looseness_pct,
            a.looseness_pct,
            w.looseness_pct - v.looseness_pct.max(a.looseness_pct)
        ),
        Some(w.looseness_pct > v.looseness_pct && w.looseness_pct > a.looseness_pct),
    );

    let xs = series(&s.sweep_x);
    let ys = series(&s.sweep_y);
    let zs = series(&s.sweep_z);
    let fx = argmin(&xs, |e| e.draft_n);
    push(
        "R7a",
        Role::CalibrationTarget,
        "Fig. 12a: draft minimum at X = 40 cm (W, Y = 35, Z = 30)",
        "argmin_X F within 37.5–42.5 cm".into(),
        format!("argmin_X F = {fx} cm (F = {})", kn(at(&xs, fx).draft_n)),
        Some((37.5..=42.5).contains(&fx)),
    );
    let px = argmax(&xs, |e| e.looseness_pct);
    push(
        "R7b",
        Role::HeldOut,
        "Fig. 12a: looseness maximum at X = 40 cm",
        "argmax_X P within 37.5–42.5 cm".into(),
        format!(
            "argmax_X P = {px} cm (P = {:.2} %)",
            at(&xs, px).looseness_pct
        ),
        Some((37.5..=42.5).contains(&px)),
    );
    let r8 = at(&xs, 50.0).draft_n / at(&xs, 40.0).draft_n - 1.0;
    push(
        "R8",
        Role::HeldOut,
        "for X > 40 cm the draft rises by 1.67 %",
        "0.5 % < F(50)/F(40) − 1 < 3 %".into(),
        format!(
            "F(40) = {}, F(50) = {}: {:+.2} %",
            kn(at(&xs, 40.0).draft_n),
            kn(at(&xs, 50.0).draft_n),
            100.0 * r8
        ),
        Some(r8 > 0.005 && r8 < 0.03),
    );
    let fy: Vec<f64> = ys.iter().map(|x| x.1.draft_n).collect();
    let mono_y = fy.windows(2).all(|w| w[1] >= w[0]) && fy.last() > fy.first();
    let slope_lo = (at(&ys, 45.0).draft_n - at(&ys, 35.0).draft_n) / 10.0;
    let slope_hi = (at(&ys, 55.0).draft_n - at(&ys, 45.0).draft_n) / 10.0;
    push(
        "R9",
        Role::HeldOut,
        "Fig. 12b: draft increases with Y, more steeply for Y = 45–55 than 35–45 cm (W, X = 40, Z = 30)",
        "F non-decreasing at every 1 cm step and F(55) > F(35); slope(45–55) > slope(35–45)".into(),
        format!(
            "F(35) = {}, F(45) = {}, F(55) = {}; monotone: {}; slopes {:.1} and {:.1} N/cm",
            kn(at(&ys, 35.0).draft_n),
            kn(at(&ys, 45.0).draft_n),
            kn(at(&ys, 55.0).draft_n),
            if mono_y { "yes" } else { "no" },
            slope_lo,
            slope_hi
        ),
        Some(mono_y && slope_hi > slope_lo),
    );
    let py = argmax(&ys, |e| e.looseness_pct);
    push(
        "R10",
        Role::HeldOut,
        "looseness peaks at Y = 45 cm",
        "argmax_Y P within 42.5–47.5 cm".into(),
        format!(
            "argmax_Y P = {py} cm (P = {:.2} %)",
            at(&ys, py).looseness_pct
        ),
        Some((42.5..=47.5).contains(&py)),
    );
    let fz: Vec<f64> = zs.iter().map(|x| x.1.draft_n).collect();
    let zv: Vec<f64> = zs.iter().map(|x| x.0).collect();
    let mono_z = fz.windows(2).all(|w| w[1] >= w[0]) && fz.last() > fz.first();
    let (qz, r2z) = poly_fit(&zv, &fz, true);
    let sz_lo = (at(&zs, 30.0).draft_n - at(&zs, 20.0).draft_n) / 10.0;
    let sz_hi = (at(&zs, 40.0).draft_n - at(&zs, 30.0).draft_n) / 10.0;
    push(
        "R12",
        Role::HeldOut,
        "Fig. 12c: draft grows quadratically with Z, steeper for Z = 30–40 cm (W, X = 40, Y = 45)",
        "F non-decreasing at every step, F(40) > F(20); quadratic-fit curvature > 0; slope(30–40) > slope(20–30)".into(),
        format!(
            "F(20) = {}, F(30) = {}, F(40) = {}; monotone: {}; curvature {:.2} N/cm² (R² {:.4}); slopes {:.1} and {:.1} N/cm",
            kn(at(&zs, 20.0).draft_n),
            kn(at(&zs, 30.0).draft_n),
            kn(at(&zs, 40.0).draft_n),
            if mono_z { "yes" } else { "no" },
            qz[2],
            r2z,
            sz_lo,
            sz_hi
        ),
        Some(mono_z && qz[2] > 0.0 && sz_hi > sz_lo),
    );
    let (p20, p30, p40) = (
        at(&zs, 20.0).looseness_pct,
        at(&zs, 30.0).looseness_pct,
        at(&zs, 40.0).looseness_pct,
    );
    push(
        "R13",
        Role::HeldOut,
        "looseness rises then falls with Z: Z = 30 best, Z = 20 lowest",
        "P(30) > P(40) > P(20)".into(),
        format!("P(20) = {p20:.3} %, P(30) = {p30:.3} %, P(40) = {p40:.3} %"),
        Some(p30 > p40 && p40 > p20),
    );
    let xv: Vec<f64> = xs.iter().map(|x| x.0).collect();
    let yv: Vec<f64> = ys.iter().map(|x| x.0).collect();
    let (_, r2fx) = poly_fit(
        &xv,
        &xs.iter().map(|x| x.1.draft_n).collect::<Vec<_>>(),
        true,
    );
    let (_, r2fy) = poly_fit(&yv, &fy, true);
    push(
        "R14",
        Role::Info,
        "draft–spacing relations are quadratic",
        "quadratic fit R² ≳ 0.95 (reported only)".into(),
        format!("R²: F(X) {r2fx:.4}, F(Y) {r2fy:.4}, F(Z) {r2z:.4}"),
        None,
    );
    let area = |e: &Evaluation| e.disturbance_area_m2 * 1e4;
    let (ax, ay, az) = (
        range_of(&xs, area),
        range_of(&ys, area),
        range_of(&zs, area),
    );
    push(
        "R15",
        Role::HeldOut,
        "Fig. 13: X has minimal influence on the disturbance area compared with Y and Z",
        "range over X < 0.25 × min(range over Y, range over Z)".into(),
        format!("ranges of A_dist: X {ax:.1} cm², Y {ay:.1} cm², Z {az:.1} cm²"),
        Some(ax < 0.25 * ay.min(az)),
    );
    let da: Vec<f64> = ys.iter().map(|x| x.1.furrow_width_m * 100.0).collect();
    let (lin, r2d) = poly_fit(&yv, &da, false);
    let heave_y: Vec<f64> = ys.iter().map(|x| x.1.max_heave_m * 100.0).collect();
    let hmean = heave_y.iter().sum::<f64>() / heave_y.len() as f64;
    let hspread = (heave_y.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - heave_y.iter().copied().fold(f64::INFINITY, f64::min))
        / hmean.abs().max(1e-12);
    push(
        "R16",
        Role::HeldOut,
        "Fig. 13a: larger Y → little change in heave height, furrow width grows linearly (D_A = 4Y + const)",
        "linear fit of D_A(Y): slope within 4 ± 0.2, R² > 0.99; largest heave height > 0 with (max − min)/mean < 10 %".into(),
        format!(
            "D_A slope {:.3} (R² {r2d:.5}); largest heave {:.2}–{:.2} cm (spread {:.1} %)",
            lin[1],
            heave_y.iter().copied().fold(f64::INFINITY, f64::min),
            heave_y.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            100.0 * hspread
        ),
        // A heave that is zero everywhere is no evidence of "little change": require heave.
        Some((lin[1] - 4.0).abs() <= 0.2 && r2d > 0.99 && hmean > 0.0 && hspread < 0.10),
    );
    let h = |z: f64| at(&zs, z).max_heave_m * 100.0;
    push(
        "R17",
        Role::HeldOut,
        "Fig. 13b: larger Z → markedly higher heave; at Z = 40 cm looseness falls",
        "h_max(20) < h_max(30) < h_max(40) and P(40) < P(30)".into(),
        format!(
            "h_max: {:.2}, {:.2}, {:.2} cm at Z = 20, 30, 40; P(30) = {p30:.2} %, P(40) = {p40:.2} %",
            h(20.0),
            h(30.0),
            h(40.0)
        ),
        Some(h(20.0) < h(30.0) && h(30.0) < h(40.0) && p40 < p30),
    );
    let o = s.optimum.optimum;
    let ([px0, py0, pz0], pf, pp) = PAPER_OPTIMUM;
    let d = [
        (o.x_cm - px0).abs(),
        (o.y_cm - py0).abs(),
        (o.z_cm - pz0).abs(),
    ];
    push(
        "R19",
        Role::HeldOut,
        "optimum (model): X = 42.6, Y = 39.7, Z = 27.8 cm",
        "desirability optimum within ±2 cm of each".into(),
        format!(
            "X = {:.2}, Y = {:.2}, Z = {:.2} cm (off by {:.2}, {:.2}, {:.2} cm); F = {}, P = {:.2} %",
            o.x_cm,
            o.y_cm,
            o.z_cm,
            d[0],
            d[1],
            d[2],
            kn(o.draft_n),
            o.looseness_pct
        ),
        Some(d.iter().all(|&v| v <= 2.0)),
    );
    let e = &s.at_paper_optimum;
    push(
        "R20",
        Role::CalibrationTarget,
        "predicted draft at the paper's optimum 30 503 N",
        "within 2 %".into(),
        format!(
            "F = {} ({:+.2} %)",
            kn(e.draft_n),
            100.0 * (e.draft_n / pf - 1.0)
        ),
        Some((e.draft_n / pf - 1.0).abs() <= 0.02),
    );
    push(
        "R21",
        Role::CalibrationTarget,
        "predicted looseness at the paper's optimum 11.77 %",
        "within 0.3 percentage points".into(),
        format!(
            "P = {:.2} % ({:+.2} points)",
            e.looseness_pct,
            e.looseness_pct - pp
        ),
        Some((e.looseness_pct - pp).abs() <= 0.3),
    );
    out
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

impl Check {
    /// "held out", "calibration target" or "info".
    pub fn role_name(&self) -> &'static str {
        self.role.as_str()
    }
}

impl PaperStudy {
    /// Number of held-out checks that pass, and their total.
    pub fn held_out_score(&self) -> (usize, usize) {
        let h: Vec<&Check> = self
            .checks
            .iter()
            .filter(|c| c.role == Role::HeldOut)
            .collect();
        (h.iter().filter(|c| c.pass == Some(true)).count(), h.len())
    }

    /// The study's JSON record.
    pub fn to_json(&self) -> serde_json::Value {
        let pat: Vec<serde_json::Value> = self
            .patterns
            .iter()
            .map(|(p, e)| {
                serde_json::json!({
                    "pattern": p.as_str(),
                    "x_cm": BASELINE_CM[0], "y_cm": BASELINE_CM[1], "z_cm": BASELINE_CM[2],
                    "draft_n": e.draft_n, "looseness_pct": e.looseness_pct,
                    "furrow_width_cm": e.furrow_width_m * 100.0,
                    "disturbance_area_cm2": e.disturbance_area_m2 * 1e4,
                })
            })
            .collect();
        let (pass, total) = self.held_out_score();
        serde_json::json!({
            "soilbin_version": SOILBIN_VERSION,
            "study": "paper",
            "parameters": self.parameter_source,
            "seed": self.optimum.spec.nsga.seed,
            "patterns": pat,
            "paper_optimum": {
                "x_cm": PAPER_OPTIMUM.0[0], "y_cm": PAPER_OPTIMUM.0[1], "z_cm": PAPER_OPTIMUM.0[2],
                "draft_n": self.at_paper_optimum.draft_n,
                "looseness_pct": self.at_paper_optimum.looseness_pct,
                "paper_draft_n": PAPER_OPTIMUM.1, "paper_looseness_pct": PAPER_OPTIMUM.2,
            },
            "optimum": self.optimum.to_json(SOILBIN_VERSION),
            "checks": self.checks,
            "held_out_passed": pass,
            "held_out_total": total,
            "classic": self.classic,
        })
    }

    /// Write the report folder; returns the files written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        std::fs::create_dir_all(dir).map_err(|e| StudyError::io(dir, e))?;
        let mut files = Vec::new();
        // Pattern comparison.
        let path = dir.join("patterns.csv");
        let mut w = csv::Writer::from_path(&path).map_err(|e| StudyError::io(&path, e))?;
        let tine_names: Vec<String> = self.patterns[0]
            .1
            .tines
            .iter()
            .map(|t| t.name.clone())
            .collect();
        let mut header: Vec<String> = [
            "pattern",
            "x_cm",
            "y_cm",
            "z_cm",
            "draft_n",
            "looseness_pct",
            "furrow_width_cm",
            "disturbance_area_cm2",
            "max_heave_cm",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        header.extend(tine_names.iter().map(|t| format!("{t}_draft_n")));
        w.write_record(&header)
            .map_err(|e| StudyError::io(&path, e))?;
        for (p, e) in &self.patterns {
            let mut row = vec![p.as_str().to_string()];
            row.extend(
                [
                    BASELINE_CM[0],
                    BASELINE_CM[1],
                    BASELINE_CM[2],
                    e.draft_n,
                    e.looseness_pct,
                    e.furrow_width_m * 100.0,
                    e.disturbance_area_m2 * 1e4,
                    e.max_heave_m * 100.0,
                ]
                .map(sweep::fmt_num),
            );
            for n in &tine_names {
                row.push(
                    e.tines
                        .iter()
                        .find(|t| &t.name == n)
                        .map_or(String::new(), |t| sweep::fmt_num(t.draft_n)),
                );
            }
            w.write_record(&row).map_err(|e| StudyError::io(&path, e))?;
        }
        w.flush().map_err(|e| StudyError::io(&path, e))?;
        files.push(path);
        let names: Vec<String> = self
            .patterns
            .iter()
            .map(|(p, _)| {
                if *p == Pattern::A {
                    "∧ (A)".to_string()
                } else {
                    p.to_string()
                }
            })
            .collect();
        let bars = BarFigure {
            title: "Pattern comparison at X = Y = 35 cm, Z = 30 cm (Fig. 10 analog)".into(),
            categories: names,
            panels: vec![
                (
                    "total draft F (kN)".into(),
                    self.patterns.iter().map(|p| p.1.draft_n / 1000.0).collect(),
                ),
                (
                    "soil looseness P (%)".into(),
                    self.patterns.iter().map(|p| p.1.looseness_pct).collect(),
                ),
            ],
        };
        files.extend(plot::save(&bars, dir, "patterns")?);
        for (r, stem) in [
            (&self.sweep_x, "sweep_x"),
            (&self.sweep_y, "sweep_y"),
            (&self.sweep_z, "sweep_z"),
        ] {
            files.extend(r.write_outputs(dir, stem)?);
        }
        files.extend(self.profiles_figure(dir)?);
        files.extend(self.optimum.write_outputs(
            dir,
            SOILBIN_VERSION,
            Some((PAPER_OPTIMUM.1, PAPER_OPTIMUM.2)),
        )?);
        let path = dir.join("checks.csv");
        let mut w = csv::Writer::from_path(&path).map_err(|e| StudyError::io(&path, e))?;
        w.write_record(["id", "role", "statement", "criterion", "measured", "pass"])
            .map_err(|e| StudyError::io(&path, e))?;
        for c in &self.checks {
            w.write_record([
                c.id.as_str(),
                c.role.as_str(),
                &c.statement,
                &c.criterion,
                &c.measured,
                c.pass.map_or("", |p| if p { "true" } else { "false" }),
            ])
            .map_err(|e| StudyError::io(&path, e))?;
        }
        w.flush().map_err(|e| StudyError::io(&path, e))?;
        files.push(path);
        if !self.classic.is_empty() {
            let path = dir.join("classic.csv");
            let mut w = csv::Writer::from_path(&path).map_err(|e| StudyError::io(&path, e))?;
            w.write_record([
                "design",
                "pattern",
                "x_cm",
                "y_cm",
                "z_cm",
                "paper_model_draft_n",
                "mckyes_draft_n",
                "godwin_draft_n",
                "asabe_draft_n",
                "asabe_low_n",
                "asabe_high_n",
            ])
            .map_err(|e| StudyError::io(&path, e))?;
            for r in &self.classic {
                let get = |m: &str| r.models.iter().find(|e| e.model == m);
                let num = |v: Option<f64>| v.map_or(String::new(), sweep::fmt_num);
                let mut row = vec![r.design.clone(), r.pattern.clone()];
                row.extend([r.x_cm, r.y_cm, r.z_cm, r.paper_model_draft_n].map(sweep::fmt_num));
                for m in ["mckyes", "godwin", "asabe"] {
                    row.push(num(get(m).and_then(|e| e.draft_n)));
                }
                row.push(num(get("asabe").and_then(|e| e.draft_low_n)));
                row.push(num(get("asabe").and_then(|e| e.draft_high_n)));
                w.write_record(&row).map_err(|e| StudyError::io(&path, e))?;
            }
            w.flush().map_err(|e| StudyError::io(&path, e))?;
            files.push(path);
        }
        let path = dir.join("study.json");
        let text =
            serde_json::to_string_pretty(&self.to_json()).map_err(|e| StudyError::io(&path, e))?;
        std::fs::write(&path, text + "\n").map_err(|e| StudyError::io(&path, e))?;
        files.push(path);
        let path = dir.join("summary.md");
        std::fs::write(&path, self.summary_markdown(&files, dir))
            .map_err(|e| StudyError::io(&path, e))?;
        files.push(path);
        Ok(files)
    }

    fn profiles_figure(&self, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let h_cm = implement::DEFAULT_BROKEN_LINE_DEPTH_M * 100.0;
        let curves = |r: &SweepResult, levels: [f64; 3], name: &str| {
            let s = series(r);
            let mut out = Vec::new();
            for l in levels {
                let e = at(&s, l);
                // Boundary (y, z above the tips) → (y cm, height relative to the surface cm).
                let b: Vec<(f64, f64)> = e
                    .disturbance_boundary_m
                    .iter()
                    .map(|p| (p[0] * 100.0, p[1] * 100.0 - h_cm))
                    .collect();
                let hv: Vec<(f64, f64)> = e
                    .heave_profile_m
                    .iter()
                    .map(|p| (p[0] * 100.0, p[1] * 100.0))
                    .collect();
                out.push(XySeries {
                    name: format!("{name} = {l} cm"),
                    points: b,
                    companion: false,
                });
                out.push(XySeries {
                    name: String::new(),
                    points: hv,
                    companion: true,
                });
            }
            out
        };
        let fig = XyFigure {
            title:
                "Disturbance boundary (thick) and surface heave (thin), W pattern (Fig. 13 analog)"
                    .into(),
            panels: vec![
                XyPanel {
                    title: "(a) Y = 35, 45, 55 cm at X = 40, Z = 30 cm".into(),
                    x_label: "lateral position y (cm)".into(),
                    y_label: "height above the original surface (cm)".into(),
                    series: curves(&self.sweep_y, [35.0, 45.0, 55.0], "Y"),
                },
                XyPanel {
                    title: "(b) Z = 20, 30, 40 cm at X = 40, Y = 45 cm".into(),
                    x_label: "lateral position y (cm)".into(),
                    y_label: "height above the original surface (cm)".into(),
                    series: curves(&self.sweep_z, [20.0, 30.0, 40.0], "Z"),
                },
            ],
        };
        plot::save(&fig, dir, "profiles")
    }

    /// The Markdown report: [`SUMMARY_TEMPLATE`] filled from [`SummaryContext`].
    pub fn summary_markdown(&self, files: &[PathBuf], dir: &Path) -> String {
        let context = SummaryContext::new(self, files, dir);
        summary_environment()
            .get_template(SUMMARY_TEMPLATE_NAME)
            .and_then(|t| t.render(minijinja::value::Serde(&context)))
            .expect("the embedded summary template renders any study")
    }
}

/// The report's prose and table layout; the numbers come from [`SummaryContext`].
pub const SUMMARY_TEMPLATE: &str = include_str!("../templates/summary.md.j2");
const SUMMARY_TEMPLATE_NAME: &str = "summary.md.j2";

/// The template engine with the report's filters: `fixed(n)` (n decimals, Rust's
/// `{:.n}`), `plain` (Rust's `{}` for a float, so 30.0 prints `30`, as the report's
/// levels and settings always did) and `md` (escape `|` inside a table cell).
fn summary_environment() -> minijinja::Environment<'static> {
    let mut env = minijinja::Environment::new();
    env.set_syntax(
        minijinja::syntax::SyntaxConfig::builder()
            .trim_blocks(true)
            .lstrip_blocks(true)
            .keep_trailing_newline(true)
            .build()
            .expect("default delimiters"),
    );
    env.set_auto_escape_callback(|_| minijinja::AutoEscape::None);
    env.set_undefined_behavior(minijinja::UndefinedBehavior::Strict);
    env.add_filter("fixed", |v: f64, digits: usize| format!("{v:.digits$}"));
    env.add_filter("plain", |v: f64| format!("{v}"));
    env.add_filter("md", |v: String| md_escape(&v));
    env.add_template(SUMMARY_TEMPLATE_NAME, SUMMARY_TEMPLATE)
        .expect("the embedded summary template parses");
    env
}

/// One design's totals in the report's units.
#[derive(Debug, Clone, Serialize)]
struct DesignCells {
    x_cm: f64,
    y_cm: f64,
    z_cm: f64,
    draft_kn: f64,
    looseness_pct: f64,
}

impl From<&DesignValue> for DesignCells {
    fn from(v: &DesignValue) -> Self {
        DesignCells {
            x_cm: v.x_cm,
            y_cm: v.y_cm,
            z_cm: v.z_cm,
            draft_kn: v.draft_n / 1000.0,
            looseness_pct: v.looseness_pct,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
struct EvaluationCells {
    draft_kn: f64,
    looseness_pct: f64,
}

#[derive(Debug, Clone, Serialize)]
struct PatternCells {
    label: String,
    draft_kn: f64,
    looseness_pct: f64,
    furrow_width_cm: f64,
    disturbance_area_cm2: f64,
}

/// A design's total and per-tine drafts, in the order of the table's tine columns
/// (`None` where the design has no such tine).
#[derive(Debug, Clone, Serialize)]
struct PerTineCells {
    label: String,
    draft_kn: f64,
    tine_draft_kn: Vec<Option<f64>>,
}

#[derive(Debug, Clone, Serialize)]
struct TineCells {
    name: String,
    cutting_kn: f64,
    friction_kn: f64,
    inertia_kn: f64,
    draft_kn: f64,
}

#[derive(Debug, Clone, Serialize)]
struct SweepLevelCells {
    sweep: &'static str,
    level_cm: f64,
    draft_kn: f64,
    looseness_pct: f64,
    disturbance_area_cm2: f64,
    max_heave_cm: f64,
}

/// The optimiser's settings, as the method paragraph states them.
#[derive(Debug, Clone, Serialize)]
struct MethodCells {
    scan_step_cm: f64,
    scan_designs: usize,
    tolerance_cm: f64,
    refine_starts: usize,
    weight_draft: f64,
    weight_looseness: f64,
    population: usize,
    generations: usize,
    seed: u64,
    evaluations: usize,
}

#[derive(Debug, Clone, Serialize)]
struct CheckCells {
    id: String,
    role: &'static str,
    statement: String,
    criterion: String,
    measured: String,
    pass: Option<bool>,
}

#[derive(Debug, Clone, Serialize)]
struct ClassicCell {
    draft_kn: Option<f64>,
    draft_low_kn: Option<f64>,
    draft_high_kn: Option<f64>,
    error: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
struct ClassicCells {
    design: String,
    x_cm: f64,
    y_cm: f64,
    z_cm: f64,
    paper_model_draft_kn: f64,
    mckyes: Option<ClassicCell>,
    godwin: Option<ClassicCell>,
    asabe: Option<ClassicCell>,
}

/// Everything `summary.md` shows, in the units the report prints (kN, cm, cm², %).
#[derive(Debug, Clone, Serialize)]
pub struct SummaryContext {
    version: &'static str,
    parameter_source: String,
    at_paper_optimum: EvaluationCells,
    optimum: DesignCells,
    desirability: f64,
    held_out_passed: usize,
    held_out_total: usize,
    patterns: Vec<PatternCells>,
    tine_names: Vec<String>,
    designs: Vec<PerTineCells>,
    optimum_tines: Vec<TineCells>,
    sweep_levels: Vec<SweepLevelCells>,
    method: MethodCells,
    best_scan: DesignCells,
    pareto_designs: usize,
    pareto_selection: Vec<DesignCells>,
    checks: Vec<CheckCells>,
    classic: Vec<ClassicCells>,
    files: Vec<String>,
}

impl SummaryContext {
    /// The report's data for `study`; `files` are listed relative to `dir`.
    pub fn new(study: &PaperStudy, files: &[PathBuf], dir: &Path) -> Self {
        let o = &study.optimum;
        let e0 = &study.at_paper_optimum;
        let (held_out_passed, held_out_total) = study.held_out_score();
        let patterns = study
            .patterns
            .iter()
            .map(|(p, e)| PatternCells {
                label: if *p == Pattern::A {
                    "∧ (A)".to_string()
                } else {
                    p.to_string()
                },
                draft_kn: e.draft_n / 1000.0,
                looseness_pct: e.looseness_pct,
                furrow_width_cm: e.furrow_width_m * 100.0,
                disturbance_area_cm2: e.disturbance_area_m2 * 1e4,
            })
            .collect();
        let tine_names: Vec<String> = e0.tines.iter().map(|t| t.name.clone()).collect();
        let mut per_design: Vec<(String, &Evaluation)> = study
            .patterns
            .iter()
            .map(|(p, e)| (format!("{p} at 35/35/30"), e))
            .collect();
        per_design.push(("W at 42.6/39.7/27.8".into(), e0));
        let designs = per_design
            .into_iter()
            .map(|(label, e)| PerTineCells {
                label,
                draft_kn: e.draft_n / 1000.0,
                tine_draft_kn: tine_names
                    .iter()
                    .map(|n| {
                        e.tines
                            .iter()
                            .find(|t| &t.name == n)
                            .map(|t| t.draft_n / 1000.0)
                    })
                    .collect(),
            })
            .collect();
        let optimum_tines = e0
            .tines
            .iter()
            .map(|t| TineCells {
                name: t.name.clone(),
                cutting_kn: t.cutting_n / 1000.0,
                friction_kn: t.friction_n / 1000.0,
                inertia_kn: t.inertia_n / 1000.0,
                draft_kn: t.draft_n / 1000.0,
            })
            .collect();
        let mut sweep_levels = Vec::new();
        for (r, name, levels) in [
            (&study.sweep_x, "X", [30.0, 40.0, 50.0]),
            (&study.sweep_y, "Y", [35.0, 45.0, 55.0]),
            (&study.sweep_z, "Z", [20.0, 30.0, 40.0]),
        ] {
            let s = series(r);
            for l in levels {
                let e = at(&s, l);
                sweep_levels.push(SweepLevelCells {
                    sweep: name,
                    level_cm: l,
                    draft_kn: e.draft_n / 1000.0,
                    looseness_pct: e.looseness_pct,
                    disturbance_area_cm2: e.disturbance_area_m2 * 1e4,
                    max_heave_cm: e.max_heave_m * 100.0,
                });
            }
        }
        // Up to 8 front designs spread evenly from the lowest draft to the highest looseness.
        let n = o.pareto.len();
        let k = n.min(8);
        let mut picked: Vec<usize> = (0..k)
            .map(|i| if k > 1 { i * (n - 1) / (k - 1) } else { 0 })
            .collect();
        picked.dedup();
        let checks = study
            .checks
            .iter()
            .map(|c| CheckCells {
                id: c.id.clone(),
                role: c.role.as_str(),
                statement: c.statement.clone(),
                criterion: c.criterion.clone(),
                measured: c.measured.clone(),
                pass: c.pass,
            })
            .collect();
        let classic = study
            .classic
            .iter()
            .map(|r| {
                let cell = |name: &str| {
                    r.models
                        .iter()
                        .find(|e| e.model == name)
                        .map(|e| ClassicCell {
                            draft_kn: e.draft_n.map(|v| v / 1000.0),
                            draft_low_kn: e.draft_low_n.map(|v| v / 1000.0),
                            draft_high_kn: e.draft_high_n.map(|v| v / 1000.0),
                            error: e.error.clone(),
                        })
                };
                ClassicCells {
                    design: r.design.clone(),
                    x_cm: r.x_cm,
                    y_cm: r.y_cm,
                    z_cm: r.z_cm,
                    paper_model_draft_kn: r.paper_model_draft_n / 1000.0,
                    mckyes: cell(ClassicModel::McKyes.as_str()),
                    godwin: cell(ClassicModel::Godwin.as_str()),
                    asabe: cell(ClassicModel::Asabe.as_str()),
                }
            })
            .collect();
        SummaryContext {
            version: SOILBIN_VERSION,
            parameter_source: study.parameter_source.clone(),
            at_paper_optimum: EvaluationCells {
                draft_kn: e0.draft_n / 1000.0,
                looseness_pct: e0.looseness_pct,
            },
            optimum: DesignCells::from(&o.optimum),
            desirability: o.desirability,
            held_out_passed,
            held_out_total,
            patterns,
            tine_names,
            designs,
            optimum_tines,
            sweep_levels,
            method: MethodCells {
                scan_step_cm: o.spec.scan_step_cm,
                scan_designs: o.scan.len(),
                tolerance_cm: o.spec.tolerance_cm,
                refine_starts: o.spec.refine_starts,
                weight_draft: o.spec.weights.draft,
                weight_looseness: o.spec.weights.looseness,
                population: o.spec.nsga.population,
                generations: o.spec.nsga.generations,
                seed: o.spec.nsga.seed,
                evaluations: o.evaluations,
            },
            best_scan: DesignCells::from(&o.best_scan),
            pareto_designs: n,
            pareto_selection: picked.into_iter().map(|i| (&o.pareto[i]).into()).collect(),
            checks,
            classic,
            files: files
                .iter()
                .map(|f| f.strip_prefix(dir).unwrap_or(f).display().to_string())
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::tests::Synthetic;

    #[test]
    fn poly_fit_recovers_a_quadratic() {
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 1.0 + 2.0 * v + 3.0 * v * v).collect();
        let (c, r2) = poly_fit(&x, &y, true);
        // Centred at 4.5: 1 + 2x + 3x² = (1 + 9 + 60.75) + (2 + 27) t + 3 t².
        assert!(
            (c[2] - 3.0).abs() < 1e-9 && (c[1] - 29.0).abs() < 1e-9 && (c[0] - 70.75).abs() < 1e-9
        );
        assert!((r2 - 1.0).abs() < 1e-12);
        let (l, _) = poly_fit(
            &x,
            &x.iter().map(|v| 4.0 * v + 20.0).collect::<Vec<_>>(),
            false,
        );
        assert!((l[1] - 4.0).abs() < 1e-12);
    }

    #[test]
    fn study_on_a_synthetic_model_writes_a_complete_folder() {
        let mut spec = OptimizeSpec::new(Pattern::W);
        spec.nsga.population = 12;
        spec.nsga.generations = 3;
        spec.scan_step_cm = 5.0;
        let s = run(
            &Synthetic,
            &spec,
            Some(&ClassicInputs::default()),
            "synthetic",
        )
        .unwrap();
        // Synthetic: draft minimum and looseness maximum at X = 40 → R7a/R7b pass;
        // looseness peak in Y at 45 → R10 passes; V has the larger draft.
        let by_id = |id: &str| s.checks.iter().find(|c| c.id == id).unwrap().pass;
        assert_eq!(by_id("R7a"), Some(true));
        assert_eq!(by_id("R7b"), Some(true));
        assert_eq!(by_id("R10"), Some(true));
        // F rises linearly in Y (no extra slope above 45): R9's second half fails, as it should.
        assert_eq!(by_id("R9"), Some(false));
        // D_A = 4Y + 20 exactly.
        assert_eq!(by_id("R16"), Some(true));
        let dir = std::env::temp_dir().join(format!("soilbin-study-{}", std::process::id()));
        let files = s.write(&dir).unwrap();
        for name in [
            "summary.md",
            "study.json",
            "checks.csv",
            "patterns.csv",
            "patterns.png",
            "patterns.svg",
            "sweep_x.csv",
            "sweep_x.png",
            "sweep_y.svg",
            "sweep_z.png",
            "profiles.png",
            "pareto.csv",
            "pareto.png",
            "pareto.svg",
            "optimum.json",
            "classic.csv",
        ] {
            let p = dir.join(name);
            assert!(
                files.contains(&p) || name == "summary.md",
                "{name} not listed"
            );
            assert!(
                std::fs::metadata(&p).map(|m| m.len() > 0).unwrap_or(false),
                "{name} missing or empty"
            );
        }
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap())
                .unwrap();
        assert_eq!(json["soilbin_version"], SOILBIN_VERSION);
        let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
        assert!(md.contains(SOILBIN_VERSION) && md.contains("| R13 |") && md.contains("McKyes"));
        // the template's structure, not just its text: one row per check and per
        // classical design, no tag left unrendered, the empty branch of section 6
        assert!(!md.contains("{{") && !md.contains("{%") && md.ends_with("same files.\n"));
        let rows = |md: &str, prefix: &str| md.lines().filter(|l| l.starts_with(prefix)).count();
        for c in &s.checks {
            assert_eq!(rows(&md, &format!("| {} | ", c.id)), 1, "{}", c.id);
        }
        assert!(md.contains(&format!(
            "The front has {} non-dominated",
            s.optimum.pareto.len()
        )));
        let mut bare = s.clone();
        bare.classic.clear();
        let md = bare.summary_markdown(&files, &dir);
        assert!(md.contains("## 6. Classical narrow-tine models\n\nNot run.\n\n## Files\n"));
        if std::env::var_os("SOILBIN_KEEP_TEST_OUTPUT").is_none() {
            std::fs::remove_dir_all(&dir).ok();
        } else {
            eprintln!("kept {}", dir.display());
        }
    }
}
