//! Finding a finished study in an output folder: its manifest, its study file (the text the
//! manifest keeps) and its tables, each one file or a partitioned dataset (`dataset`).
//! Anything that makes the folder unusable is an [`InputError`](sweep::study::InputError) (exit code 2) naming the
//! folder and what to do.

use polars::prelude::*;
use sim_core::trajectory::{Trajectory, TRAJECTORY_COLUMNS, TRAJECTORY_WIDTH};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use sweep::dataset::{Table, RUNS, TRAJECTORIES};
use sweep::error::{Error, Result};
use sweep::manifest::Manifest;
use sweep::output::{read_parquet, TRAJECTORY_ROW_GROUP};
use sweep::study::{ReportKind, Study, StudyFile};

/// A finished study folder.
#[derive(Debug, Clone)]
pub struct Finished {
    /// The folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// The study file as run (parsed from the manifest's copy, no files read).
    pub file: StudyFile,
    /// `runs.parquet` (or the `runs/` dataset), whole.
    pub runs: DataFrame,
    /// `sensitivity.parquet`, for studies with indices (sobol, morris, `sensitivity = "pce"`).
    pub sensitivity: Option<DataFrame>,
    /// The warnings `sensitivity.parquet` keeps in its metadata (tables with pairs).
    pub sensitivity_warnings: Vec<String>,
    /// `pce.parquet`: a polynomial chaos study's leave-one-out predictions.
    pub pce: Option<DataFrame>,
    /// `trajectories.parquet` (or the `trajectories/` dataset) when the study kept them.
    pub trajectories_path: Option<PathBuf>,
    /// The trajectories table behind `trajectories_path`.
    trajectories: Option<Table>,
}

/// A folder that is not a readable finished study is the user's to fix (exit code 2).
fn input(message: String) -> Error {
    Error::input(message)
}

impl Finished {
    /// Reads the folder, or says why it is not a finished study.
    pub fn load(dir: &Path) -> Result<Finished> {
        let shown = dir.display();
        if !dir.is_dir() {
            return Err(input(format!(
                "{shown}: no such folder; give the output folder of a finished study (e.g. results/<study name>)"
            )));
        }
        let manifest_path = dir.join("manifest.json");
        if !manifest_path.is_file() {
            return Err(input(if dir.join(".parts").is_dir() {
                format!("{shown}: the study has not finished (an interrupted or running `sweep` left .parts/ and no manifest.json); finish it with `sweep STUDY.toml --out {shown} --resume`")
            } else {
                format!("{shown}: not a finished chutesweep output (no manifest.json); run a study into it first: `sweep STUDY.toml --out {shown}`")
            }));
        }
        let manifest =
            Manifest::read(&manifest_path).map_err(|e| input(format!("{shown}: {}", e.chain())))?;
        let file: StudyFile = toml::from_str(&manifest.study).map_err(|e| {
            input(format!(
                "{shown}: the study text in manifest.json does not parse: {}",
                e.to_string().trim_end()
            ))
        })?;
        let table = Table::find(dir, RUNS).map_err(|e| input(e.chain()))?;
        let Some(table) = table else {
            return Err(input(format!(
                "{shown}: runs.parquet (or runs/) is missing; the folder is incomplete (rerun the study with --force)"
            )));
        };
        let runs = table.read(None).map_err(|e| input(e.chain()))?;
        for column in ["run_id", "status"] {
            if runs.column(column).is_err() {
                return Err(input(format!(
                    "{}: no {column:?} column; not a chutesweep runs table",
                    table.path.display()
                )));
            }
        }
        let sensitivity_path = dir.join("sensitivity.parquet");
        let sensitivity = if sensitivity_path.is_file() {
            Some(read_parquet(&sensitivity_path).map_err(|e| input(e.chain()))?)
        } else {
            None
        };
        let sensitivity_warnings = if sensitivity_path.is_file() {
            let metadata = sweep::output::read_key_value_metadata(&sensitivity_path)
                .map_err(|e| input(e.chain()))?;
            match metadata.get(sweep::indices::columns::WARNINGS_KEY) {
                Some(text) => serde_json::from_str(text)
                    .map_err(|e| input(format!("{}: {e}", sensitivity_path.display())))?,
                None => Vec::new(),
            }
        } else {
            Vec::new()
        };
        let pce_path = dir.join(sweep::pce_indices::FILE);
        let pce = if pce_path.is_file() {
            Some(read_parquet(&pce_path).map_err(|e| input(e.chain()))?)
        } else {
            None
        };
        let trajectories = Table::find(dir, TRAJECTORIES).map_err(|e| input(e.chain()))?;
        Ok(Finished {
            dir: dir.to_path_buf(),
            manifest,
            file,
            runs,
            sensitivity,
            sensitivity_warnings,
            pce,
            trajectories_path: trajectories.as_ref().map(|t| t.path.clone()),
            trajectories,
        })
    }

    /// What the study asks `sweep report` to draw.
    pub fn report_kind(&self) -> ReportKind {
        self.file.study.report
    }

    /// The study rebuilt from the manifest's text as if read from its original file, so that
    /// its relative parachute and table paths resolve as they did for the run; the flag says
    /// whether the study and the files it loads are unchanged since (same SHA-256).
    pub fn study(&self) -> Result<(Study, bool)> {
        let file = Path::new(&self.manifest.study_file);
        let study = Study::from_text(file, self.manifest.study.clone()).map_err(|e| {
            input(format!(
                "{}: cannot rebuild the study's runs from {} ({e}); the report needs the parachute and table files the study names where they were when it ran",
                self.dir.display(),
                file.display()
            ))
        })?;
        let unchanged = study.sha256 == self.manifest.study_sha256;
        Ok((study, unchanged))
    }

    /// The run_ids and statuses of `runs.parquet`, in table order.
    pub fn statuses(&self) -> Result<Vec<(u64, bool, Option<String>)>> {
        let ids = self.runs.column("run_id")?.u64()?.clone();
        let status = self.runs.column("status")?.str()?.clone();
        let error = self
            .runs
            .column("error")
            .ok()
            .and_then(|c| c.str().ok().cloned());
        Ok(ids
            .iter()
            .zip(status.iter())
            .enumerate()
            .filter_map(|(i, (id, s))| {
                let reason = error.as_ref().and_then(|e| e.get(i).map(str::to_string));
                id.map(|id| (id, s == Some("ok"), reason))
            })
            .collect())
    }

    /// A numeric column of `runs.parquet` as f64 (None where null; None for a missing or
    /// non-numeric column).
    pub fn number_column(&self, name: &str) -> Option<Vec<Option<f64>>> {
        let column = self.runs.column(name).ok()?;
        if !column.dtype().is_primitive_numeric() {
            return None;
        }
        let column = column.cast(&DataType::Float64).ok()?;
        let values = column.f64().ok()?;
        Some(values.iter().collect())
    }

    /// A text column of `runs.parquet`.
    pub fn text_column(&self, name: &str) -> Option<Vec<Option<String>>> {
        let column = self.runs.column(name).ok()?;
        let values = column.str().ok()?;
        Some(values.iter().map(|v| v.map(str::to_string)).collect())
    }

    /// Every trajectory of the folder, by run_id (campaign studies: tens of runs of about
    /// a thousand rows each).
    pub fn all_trajectories(&self) -> Result<BTreeMap<u64, Trajectory>> {
        let Some(table) = &self.trajectories else {
            return Err(input(format!(
                "{}: no trajectories.parquet; this report needs the study's trajectories (`trajectories = true`)",
                self.dir.display()
            )));
        };
        let df = table.read(None).map_err(|e| input(e.chain()))?;
        trajectories_of(&df, &table.path)
    }

    /// The trajectories of the runs `run_ids` only (read a row group at a time up to the
    /// last run asked for, so a huge table is never loaded whole), restricted to `columns`: one `(run_id, rows)` per run found,
    /// each row holding the columns in the order asked.
    pub fn some_trajectories(
        &self,
        run_ids: &[u64],
        columns: &[&str],
    ) -> Result<Vec<(u64, Vec<Vec<f64>>)>> {
        let Some(table) = &self.trajectories else {
            return Ok(Vec::new());
        };
        let Some(&last) = run_ids.iter().max() else {
            return Ok(Vec::new());
        };
        let wanted: std::collections::BTreeSet<u64> = run_ids.iter().copied().collect();
        let mut selection = vec!["run_id"];
        selection.extend_from_slice(columns);
        let mut out: Vec<(u64, Vec<Vec<f64>>)> = Vec::new();
        // Whole row groups at a time, in run_id order (the table is sorted, one file or a
        // dataset), stopping after the last run asked for: a huge table is never loaded whole.
        for batch in table.batches(Some(&selection), TRAJECTORY_ROW_GROUP) {
            let df = batch?;
            let id_column = df.column("run_id")?.u64()?.clone();
            let data: Vec<Vec<f64>> = columns
                .iter()
                .map(|c| -> Result<Vec<f64>> {
                    Ok(df
                        .column(c)?
                        .f64()?
                        .iter()
                        .map(|v| v.unwrap_or(f64::NAN))
                        .collect())
                })
                .collect::<Result<_>>()?;
            for (i, id) in id_column.iter().enumerate() {
                let Some(id) = id.filter(|id| wanted.contains(id)) else {
                    continue;
                };
                let row: Vec<f64> = data.iter().map(|c| c[i]).collect();
                match out.last_mut() {
                    Some((previous, rows)) if *previous == id => rows.push(row),
                    _ => out.push((id, vec![row])),
                }
            }
            // Rows of run `last` may go on into the next row group.
            if id_column.last().is_none_or(|id| id > last) {
                break;
            }
        }
        Ok(out)
    }
}

/// Splits a trajectories table into one [`Trajectory`] per run_id.
fn trajectories_of(df: &DataFrame, path: &Path) -> Result<BTreeMap<u64, Trajectory>> {
    let ids = df
        .column("run_id")
        .and_then(|c| c.u64().cloned())
        .map_err(|e| input(format!("{}: {e}", path.display())))?;
    let mut columns: Vec<Vec<f64>> = Vec::with_capacity(TRAJECTORY_WIDTH);
    for name in TRAJECTORY_COLUMNS {
        let c = df
            .column(name)
            .and_then(|c| c.f64().cloned())
            .map_err(|e| {
                input(format!(
                    "{}: column {name}: {e}; written by another version?",
                    path.display()
                ))
            })?;
        columns.push(c.iter().map(|v| v.unwrap_or(f64::NAN)).collect());
    }
    let mut out: BTreeMap<u64, Trajectory> = BTreeMap::new();
    for (i, id) in ids.iter().enumerate() {
        let Some(id) = id else { continue };
        let mut row = [0.0; TRAJECTORY_WIDTH];
        for (cell, column) in row.iter_mut().zip(&columns) {
            *cell = column[i];
        }
        out.entry(id).or_default().rows.push(row);
    }
    Ok(out)
}
