//! `manifest.json`: what ran, from which study, how it went and how long it took. The only
//! output with wall-clock values in it (the Parquet tables have none, so they are
//! reproducible to the byte).

use crate::dataset::{Layout, RUNS, TRAJECTORIES};
use crate::error::{Error, IoContext, Result};
use crate::output::TOOL_VERSION;
use crate::plan::{Shard, FIRST_DESIGN_VERSION};
use crate::study::Study;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::{Duration, SystemTime};

/// What a finished run of a study did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunCounts {
    /// Runs in this shard.
    pub planned: usize,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed (rows with their reason).
    pub failed: usize,
    /// Runs found already done (resume).
    pub resumed: usize,
}

/// Which share of the study a folder holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// 0-based shard index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
    /// First run_id of the shard.
    pub first_run_id: usize,
    /// One past the last run_id.
    pub end_run_id: usize,
}

impl ShardInfo {
    /// The shard's figures for a plan of `planned` runs.
    pub fn of(shard: Shard, range: std::ops::Range<usize>) -> Self {
        ShardInfo {
            index: shard.index,
            count: shard.count,
            first_run_id: range.start,
            end_run_id: range.end,
        }
    }
}

/// The manifest of an output folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// "chutesweep".
    pub tool: String,
    /// Tool version.
    pub version: String,
    /// Study name.
    pub study_name: String,
    /// Path of the study file as given.
    pub study_file: String,
    /// SHA-256 of the study text and the prepared case (parachute and tables included).
    pub study_sha256: String,
    /// The study file's text.
    pub study: String,
    /// Sampler name.
    pub sampler: String,
    /// Version of the way the sampler draws its values (`plan::design_version`); 1 for
    /// folders written before it was recorded. Resume and merge refuse to mix versions.
    #[serde(default = "first_design_version")]
    pub design_version: u32,
    /// Study seed.
    pub seed: u64,
    /// `samples` as given (None for grid, list, single).
    pub samples: Option<usize>,
    /// Runs in the whole study.
    pub planned: usize,
    /// Runs in this folder's shard.
    pub planned_in_shard: usize,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Runs found done by an earlier, interrupted attempt.
    pub resumed: usize,
    /// Worker threads.
    pub threads: usize,
    /// Shard.
    pub shard: ShardInfo,
    /// Start (RFC 3339, UTC).
    pub start_time: String,
    /// End (RFC 3339, UTC).
    pub end_time: String,
    /// Wall time of this attempt (s).
    pub wall_time_s: f64,
    /// Runs of this attempt per second of wall time.
    pub runs_per_s: f64,
    /// Seconds from the start of this attempt (study read) to its first run: the cost of
    /// planning the shard and preparing the folder (None when no run was left to do).
    #[serde(default)]
    pub first_run_after_s: Option<f64>,
    /// How the tables are laid out: `file` (runs.parquet) or `dataset` (runs/part-*.parquet).
    #[serde(default = "file_layout")]
    pub layout: Layout,
    /// Files written.
    pub outputs: Vec<String>,
}

fn first_design_version() -> u32 {
    FIRST_DESIGN_VERSION
}

fn file_layout() -> Layout {
    Layout::File
}

/// What a finished attempt did besides its counts: how long, on how many threads, in which
/// layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attempt {
    /// Worker threads.
    pub threads: usize,
    /// Start of the attempt.
    pub started: SystemTime,
    /// Its wall time (s).
    pub wall_time_s: f64,
    /// Seconds from its start to its first run.
    pub first_run_after_s: Option<f64>,
    /// The layout of its tables.
    pub layout: Layout,
}

impl Manifest {
    /// The manifest of a finished run.
    pub fn new(study: &Study, shard: ShardInfo, counts: RunCounts, attempt: Attempt) -> Self {
        let Attempt {
            threads,
            started,
            wall_time_s,
            first_run_after_s,
            layout,
        } = attempt;
        let end = started + Duration::from_secs_f64(wall_time_s);
        let mut outputs = vec![RUNS.output_name(layout)];
        if study.section.trajectories {
            outputs.push(TRAJECTORIES.output_name(layout));
        }
        if shard.count == 1 {
            if let Some(kind) = study.index_kind() {
                outputs.push("sensitivity.parquet".into());
                if kind == crate::study::IndexKind::Pce {
                    outputs.push(crate::pce_indices::FILE.into());
                }
            }
        }
        outputs.push("manifest.json".into());
        let executed = counts.planned - counts.resumed;
        Manifest {
            tool: "chutesweep".into(),
            version: TOOL_VERSION.into(),
            study_name: study.name().into(),
            study_file: std::fs::canonicalize(&study.file)
                .unwrap_or_else(|_| study.file.clone())
                .display()
                .to_string(),
            study_sha256: study.sha256.clone(),
            study: study.text.clone(),
            sampler: study.sampler.name().into(),
            design_version: crate::plan::design_version(study.sampler),
            seed: study.section.seed,
            samples: study.section.samples,
            planned: study.planned_runs(),
            planned_in_shard: counts.planned,
            ok: counts.ok,
            failed: counts.failed,
            resumed: counts.resumed,
            threads,
            shard,
            start_time: humantime::format_rfc3339_seconds(started).to_string(),
            end_time: humantime::format_rfc3339_seconds(end).to_string(),
            wall_time_s,
            runs_per_s: if wall_time_s > 0.0 {
                executed as f64 / wall_time_s
            } else {
                0.0
            },
            first_run_after_s,
            layout,
            outputs,
        }
    }

    /// Reads a manifest.
    pub fn read(path: &Path) -> Result<Manifest> {
        let text = std::fs::read_to_string(path).on(path, "read")?;
        serde_json::from_str(&text)
            .map_err(|e| Error::table(path, format!("not a chutesweep manifest: {e}")))
    }
}
