//! The files a calibration leaves: `evaluations.parquet`, `best.toml` and
//! `posterior.parquet` (`fit.json` is written by `crate::calibrate`, which owns its types).

use crate::config::{Calibration, TargetKind};
use crate::objective::{Evaluation, Objective};
use crate::posterior::Draws;
use crate::solvers::Termination;
use polars::prelude::*;
use std::path::{Path, PathBuf};
use std::time::SystemTime;
use sweep::error::{Error, Result};
use sweep::output::{write_parquet_atomic, TOOL_VERSION};
use sweep::paths;
use toml::Value;

fn metadata(cal: &Calibration, table: &str) -> Vec<(String, String)> {
    vec![
        ("chutesweep.version".to_string(), TOOL_VERSION.to_string()),
        ("chutesweep.table".to_string(), table.to_string()),
        ("chutesweep.fit".to_string(), cal.section.name.clone()),
        (
            "chutesweep.units".to_string(),
            sweep::output::UNITS_NOTE.to_string(),
        ),
    ]
}

/// `posterior-corner.png` and `.svg`: the draws pair by pair over each parameter's bounds,
/// the marginals over the priors, the twin's truth and the best fit marked.
pub fn draw_corner(
    cal: &Calibration,
    draws: &Draws,
    best: Option<&Evaluation>,
    out_dir: &Path,
) -> Result<()> {
    let axes: Vec<report::posterior_figures::CornerAxis> = cal
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // The prior's density within the bounds, on 100 points: its quantile function
            // differentiated (the density of every prior the file can name).
            let n = 100;
            let q = |u: f64| crate::posterior::summary::prior_quantile(p.prior, p.low, p.high, u);
            let prior_density = (0..n)
                .map(|k| {
                    let (u0, u1) = ((k as f64 + 0.25) / n as f64, (k as f64 + 0.75) / n as f64);
                    let (x0, x1) = (q(u0), q(u1));
                    (
                        (x0 + x1) / 2.0,
                        if x1 > x0 {
                            (u1 - u0) / (x1 - x0)
                        } else {
                            f64::NAN
                        },
                    )
                })
                .collect();
            report::posterior_figures::CornerAxis {
                label: p.path.clone(),
                low: p.low,
                high: p.high,
                truth: cal.twin.as_ref().map(|t| t[i]),
                best: best.map(|b| b.params[i]),
                prior_density,
            }
        })
        .collect();
    report::posterior_figures::corner(
        out_dir,
        &format!("Posterior of {}: {} draws", cal.section.name, draws.len()),
        &axes,
        &draws.params,
    )?;
    Ok(())
}

/// `posterior.parquet`: one row per kept draw: `chain` (the walker), `step` (after
/// burn-in), then one column per parameter path, as `evaluations.parquet` names them.
pub fn write_posterior(cal: &Calibration, draws: &Draws, out_dir: &Path) -> Result<()> {
    let path = out_dir.join("posterior.parquet");
    let n = draws.len();
    let mut columns = vec![
        Column::new(
            "chain".into(),
            draws.chain.iter().map(|&c| c as u32).collect::<Vec<u32>>(),
        ),
        Column::new(
            "step".into(),
            draws.step.iter().map(|&s| s as u32).collect::<Vec<u32>>(),
        ),
    ];
    for (i, p) in cal.parameters.iter().enumerate() {
        columns.push(Column::new(
            p.path.as_str().into(),
            draws.params.iter().map(|x| x[i]).collect::<Vec<f64>>(),
        ));
    }
    let mut df = DataFrame::new(n, columns)?;
    write_parquet_atomic(&path, &mut df, &metadata(cal, "posterior"), 65_536)
}

/// `evaluations.parquet`: one row per evaluation, the search's first (`phase` "search"), then,
/// with `--posterior`, the sampler's real runs ("posterior": refinement and check); the
/// `phase` column and the candidates' columns are there only when there are such rows and
/// candidates, so a calibration without them writes the table it always did.
pub fn write_evaluations(
    cal: &Calibration,
    objective: &Objective,
    evals: &[Evaluation],
    search_evaluations: usize,
    out_dir: &Path,
) -> Result<()> {
    let path = &out_dir.join("evaluations.parquet");
    let n = evals.len();
    let mut columns = vec![Column::new(
        "evaluation".into(),
        evals
            .iter()
            .map(|e| e.evaluation as u64)
            .collect::<Vec<u64>>(),
    )];
    for (i, p) in cal.parameters.iter().enumerate() {
        columns.push(Column::new(
            p.path.as_str().into(),
            evals.iter().map(|e| e.params[i]).collect::<Vec<f64>>(),
        ));
    }
    for (j, name) in objective.column_names().iter().enumerate() {
        columns.push(Column::new(
            name.as_str().into(),
            evals
                .iter()
                .map(|e| e.achieved[j])
                .collect::<Vec<Option<f64>>>(),
        ));
    }
    for (c, name) in objective.observation_names().iter().enumerate() {
        columns.push(Column::new(
            name.as_str().into(),
            evals
                .iter()
                .map(|e| e.observed.get(c).copied().flatten())
                .collect::<Vec<Option<f64>>>(),
        ));
    }
    columns.push(Column::new(
        "cost".into(),
        evals.iter().map(|e| e.cost).collect::<Vec<f64>>(),
    ));
    columns.push(Column::new(
        "status".into(),
        evals
            .iter()
            .map(|e| if e.error.is_none() { "ok" } else { "failed" })
            .collect::<Vec<&str>>(),
    ));
    columns.push(Column::new(
        "error".into(),
        evals
            .iter()
            .map(|e| e.error.as_deref())
            .collect::<Vec<Option<&str>>>(),
    ));
    if n > search_evaluations {
        columns.push(Column::new(
            "phase".into(),
            (0..n)
                .map(|i| {
                    if i < search_evaluations {
                        "search"
                    } else {
                        "posterior"
                    }
                })
                .collect::<Vec<&str>>(),
        ));
    }
    let mut df = DataFrame::new(n, columns)?;
    write_parquet_atomic(path, &mut df, &metadata(cal, "evaluations"), 4096)
}

/// `target` relative to folder `from` when both are absolute (for portable table paths).
fn relative(target: &Path, from: &Path) -> PathBuf {
    let (Ok(target), Ok(from)) = (std::path::absolute(target), std::path::absolute(from)) else {
        return target.to_path_buf();
    };
    let t: Vec<_> = target.components().collect();
    let f: Vec<_> = from.components().collect();
    let common = t.iter().zip(&f).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..f.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    out
}

/// `best.toml`: the parachute with the best evaluation's values (of `evaluations` run).
pub fn write_best_toml(
    cal: &Calibration,
    best: &Evaluation,
    evaluations: usize,
    termination: &Termination,
    out_dir: &Path,
) -> Result<()> {
    let path = &out_dir.join("best.toml");
    let mut case = cal.base.clone();
    for (p, v) in cal.parameters.iter().zip(&best.params) {
        paths::set(&mut case, &p.path, Value::Float(*v));
    }
    let Some(Value::Table(mut parachute)) = case.get("parachute").cloned() else {
        return Err(Error::Internal(
            "the case has no parachute table".to_string(),
        ));
    };
    let folder = path.parent().unwrap_or(Path::new("."));
    if let Some(Value::Table(aero)) = parachute.get_mut("aero") {
        if let Some(Value::String(table)) = aero.get("table").cloned() {
            aero.insert(
                "table".into(),
                Value::String(relative(Path::new(&table), folder).display().to_string()),
            );
        }
    }
    let mut assumptions = match parachute.remove("assumption") {
        Some(Value::Array(a)) => a,
        _ => Vec::new(),
    };
    let targets: Vec<String> = cal
        .targets
        .iter()
        .map(|t| match &t.kind {
            TargetKind::Scalar {
                goal: Some(goal), ..
            } => {
                format!("{} {}", t.columns().join(", "), goal.describe(t.tolerance))
            }
            _ => format!("{} profile +- {}", t.metric_name(), t.tolerance),
        })
        .collect();
    for (p, v) in cal.parameters.iter().zip(&best.params) {
        if let Some(key) = p.path.strip_prefix("parachute.") {
            let mut entry = toml::Table::new();
            entry.insert("key".into(), Value::String(key.into()));
            entry.insert("tag".into(), Value::String("fit".into()));
            entry.insert(
                "source".into(),
                Value::String(format!("fit {} ({})", cal.section.name, cal.file.display())),
            );
            entry.insert(
                "note".into(),
                Value::String(format!("calibrated to {v:.6} for {}", targets.join("; "))),
            );
            assumptions.push(Value::Table(entry));
        }
    }
    parachute.insert("assumption".into(), Value::Array(assumptions));
    let not_parachute: Vec<String> = cal
        .parameters
        .iter()
        .zip(&best.params)
        .filter(|(p, _)| !p.path.starts_with("parachute."))
        .map(|(p, v)| {
            format!(
                "#   {} = {v}  (not a parachute key: set it in the study's case)",
                p.path
            )
        })
        .collect();
    let header = format!(
        "# Calibrated parachute file written by `fit` (chutesweep {TOOL_VERSION}) on {}.\n\
         # Calibration: {} ({}), solver {}, evaluation {} of {}; {}.\n\
         # Fitted to: {}.\n\
         # Fitted values: {}.\n{}{}\n",
        humantime::format_rfc3339_seconds(SystemTime::now()),
        cal.section.name,
        cal.file.display(),
        cal.section.solver.name(),
        best.evaluation + 1,
        evaluations,
        termination.reason,
        targets.join("; "),
        cal.parameters
            .iter()
            .zip(&best.params)
            .map(|(p, v)| format!("{} = {v:.6}", p.path))
            .collect::<Vec<_>>()
            .join(", "),
        not_parachute.join("\n"),
        if not_parachute.is_empty() { "" } else { "\n" },
    );
    let body = toml::to_string(&Value::Table(parachute))
        .map_err(|e| Error::Internal(format!("internal error: cannot write best.toml: {e}")))?;
    // The file must load as a parachute: check before it lands.
    let parsed: Result<sim_core::parachute::ParachuteConfig, _> = toml::from_str(&body);
    if let Err(e) = parsed {
        return Err(Error::Internal(format!(
            "internal error: best.toml would not load as a parachute file: {e}"
        )));
    }
    sweep::output::write_bytes_atomic(path, (header + &body).as_bytes())?;
    Ok(())
}
