//! `sweep merge`: joins the folders of a sharded study into one, checking that every shard
//! is there exactly once, finished, from the same study and drawn by the same design version.
//! Shards hold contiguous run_id ranges, so the merged tables are their concatenation in
//! shard order, byte-identical to the same study run in one process (in either layout).
//!
//! Memory does not grow with the number of shards or their size: each shard's manifest is
//! reduced to a few numbers as it is read, the tables are copied batch by batch, and the
//! sensitivity indices are computed from the merged table in passes (`indices`).

use crate::dataset::{self, LayoutChoice, Table, TableWriter, RUNS, TRAJECTORIES};
use crate::error::{Error, Result};
use crate::folder::{abandon, claim_merge_output, lock_existing, Access, STUDY};
use crate::indices;
use crate::manifest::{Attempt, Manifest, ShardInfo};
use crate::output::{design_metadata, metadata_of};
use crate::plan::{design_version_named, Plan, Shard};
use crate::runner::RunCounts;
use crate::study::Study;
use crate::summary::StudyShape;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// What merge keeps of a shard's manifest.
#[derive(Debug, Clone)]
struct ShardSummary {
    dir: PathBuf,
    index: usize,
    count: usize,
    sha256: String,
    design_version: u32,
    ok: usize,
    failed: usize,
    planned_in_shard: usize,
    first_run_id: usize,
    end_run_id: usize,
    threads: usize,
}

/// Merges `shard_dirs` into `out_dir` with tables in `layout`; returns the merged counts.
pub fn merge(
    shard_dirs: &[PathBuf],
    out_dir: &Path,
    force: bool,
    // Printing is the caller's (the summary, crate::summary); kept for the callers.
    _quiet: bool,
    layout: LayoutChoice,
) -> Result<RunCounts> {
    let started = SystemTime::now();
    let clock = std::time::Instant::now();
    if shard_dirs.is_empty() {
        return Err(Error::input("merge: no shard folders given"));
    }
    // --out among the shards would be read and rewritten at once.
    if let Ok(out) = std::fs::canonicalize(out_dir) {
        if let Some(same) = shard_dirs
            .iter()
            .find(|d| std::fs::canonicalize(d).is_ok_and(|d| d == out))
        {
            return Err(Error::input(format!(
                "merge: --out {} is also one of the shard folders given ({}); merge into another folder",
                out_dir.display(),
                same.display()
            )));
        }
    }
    let mut first: Option<Manifest> = None;
    let mut shards: Vec<ShardSummary> = Vec::with_capacity(shard_dirs.len());
    // Shards are read shared (no study may write them meanwhile); --out is ours alone.
    let mut shard_locks = Vec::new();
    for dir in shard_dirs {
        shard_locks.push(lock_existing(dir, Access::Read, &STUDY)?);
        let path = dir.join("manifest.json");
        if !path.is_file() {
            return Err(Error::input(format!(
                "{}: no manifest.json: the shard has not finished (rerun it with --resume)",
                dir.display()
            )));
        }
        let m = Manifest::read(&path)?;
        shards.push(ShardSummary {
            dir: dir.clone(),
            index: m.shard.index,
            count: m.shard.count,
            sha256: m.study_sha256.clone(),
            design_version: m.design_version,
            ok: m.ok,
            failed: m.failed,
            planned_in_shard: m.planned_in_shard,
            first_run_id: m.shard.first_run_id,
            end_run_id: m.shard.end_run_id,
            threads: m.threads,
        });
        first.get_or_insert(m);
    }
    let Some(first) = first else {
        return Err(Error::input("merge: no shard folders given"));
    };
    let first_dir = shards[0].dir.clone();
    let count = first.shard.count;
    let current_version = design_version_named(&first.sampler);
    for m in &shards {
        if m.sha256 != first.study_sha256 {
            return Err(Error::input(format!(
                "{}: from a different study (or a changed one) than {}",
                m.dir.display(),
                first_dir.display()
            )));
        }
        if m.count != count {
            return Err(Error::input(format!(
                "{}: shard {}/{} does not match the {} shards of {}",
                m.dir.display(),
                m.index,
                m.count,
                count,
                first_dir.display()
            )));
        }
        if m.design_version != first.design_version {
            return Err(Error::input(format!(
                "{}: drawn with design version {} of sampler {:?}, {} with version {}: their runs come from two different designs; rerun the shards of one version",
                m.dir.display(),
                m.design_version,
                first.sampler,
                first_dir.display(),
                first.design_version
            )));
        }
        if let Some(version) = current_version.filter(|&v| v != m.design_version) {
            return Err(Error::input(format!(
                "{}: drawn with design version {} of sampler {:?}; this sweep draws version {} (other numbers; docs/study-file.md, \"Changes\"): merge it with the chutesweep that ran it, or rerun the shards",
                m.dir.display(),
                m.design_version,
                first.sampler,
                version
            )));
        }
    }
    shards.sort_by_key(|m| m.index);
    for (i, m) in shards.iter().enumerate() {
        if m.index != i {
            let missing = if m.index > i {
                format!("shard {i} is missing")
            } else {
                format!("shard {} is given twice", m.index)
            };
            return Err(Error::input(format!(
                "merge: {missing} (at {}); expected shards 0..{count}",
                m.dir.display()
            )));
        }
        if m.ok + m.failed != m.planned_in_shard {
            return Err(Error::input(format!(
                "{}: incomplete shard ({} of {} runs)",
                m.dir.display(),
                m.ok + m.failed,
                m.planned_in_shard
            )));
        }
    }
    if shards.len() != count {
        return Err(Error::input(format!(
            "merge: {} shard folders given, the study has {count}",
            shards.len()
        )));
    }
    // The folder is new, empty or a study folder (with --force, its earlier results are
    // gone now); one that merge created is removed again if the merge fails.
    let out = claim_merge_output(out_dir, force)?;
    dataset::remove_temporaries(out_dir)?;
    let merged = write_merged(&first, &shards, out_dir, layout, started, clock);
    if merged.is_err() && out.created {
        abandon(out.lock);
    }
    merged
}

/// Writes the merged tables, summary and manifest of `shards` (checked, in shard order) into
/// `out_dir`, which this process holds.
fn write_merged(
    first: &Manifest,
    shards: &[ShardSummary],
    out_dir: &Path,
    layout: LayoutChoice,
    started: SystemTime,
    clock: std::time::Instant,
) -> Result<RunCounts> {
    let layout = layout.resolve(first.planned);
    let metadata = |table: &str| {
        let mut m = metadata_of(&first.study_name, &first.study_sha256, table);
        m.extend(design_metadata(&first.sampler, first.design_version));
        m
    };
    let runs = shards
        .iter()
        .map(|m| Table::open(&m.dir, RUNS))
        .collect::<Result<Vec<_>>>()?;
    let empty = runs[0].empty()?;
    let mut writer = TableWriter::new(out_dir, RUNS, layout, metadata("runs"), empty)?;
    for (table, shard) in runs.iter().zip(shards) {
        // Each shard must hold its own run_ids, once each and in order: said of the shard,
        // not of the merged table being written.
        let mut next = shard.first_run_id as u64;
        for batch in table.batches(None, dataset::BATCH_ROWS) {
            let batch = batch?;
            let ids = batch.column("run_id")?.u64()?;
            if let Some((found, expected)) = ids
                .iter()
                .zip(next..)
                .find(|(id, expected)| *id != Some(*expected))
            {
                return Err(Error::input(format!(
                    "{}: shard {}/{} should hold run_ids {}..{} in order, but its {} has run_id {} where {expected} belongs; rerun that shard with --force",
                    shard.dir.display(),
                    shard.index,
                    shard.count,
                    shard.first_run_id,
                    shard.end_run_id,
                    table.path.file_name().unwrap_or_default().to_string_lossy(),
                    found.map_or("null".to_string(), |f| f.to_string())
                )));
            }
            next += ids.len() as u64;
            writer.push(batch)?;
        }
        if next != shard.end_run_id as u64 {
            return Err(Error::input(format!(
                "{}: shard {}/{} should hold run_ids {}..{}, but its runs table ends at {next}; rerun that shard with --force",
                shard.dir.display(),
                shard.index,
                shard.count,
                shard.first_run_id,
                shard.end_run_id
            )));
        }
    }
    // Checked before the rename: a wrong table never lands under its final name.
    let mut failed = 0;
    writer.finish_checked(|merged, written| {
        if written != first.planned {
            return Err(Error::Internal(format!(
                "merge: {written} runs merged, the study plans {}; not written",
                first.planned
            )));
        }
        failed = crate::runner::check_runs(merged, 0..first.planned)?;
        Ok(())
    })?;
    let trajectories = shards
        .iter()
        .map(|m| Table::find(&m.dir, TRAJECTORIES))
        .collect::<Result<Vec<_>>>()?;
    if trajectories.iter().all(Option::is_some) {
        let trajectories: Vec<Table> = trajectories.into_iter().flatten().collect();
        let empty = trajectories[0].empty()?;
        dataset::concatenate(
            &trajectories,
            out_dir,
            TRAJECTORIES,
            layout,
            metadata("trajectories"),
            empty,
        )?;
    } else {
        dataset::remove(out_dir, TRAJECTORIES)?;
    }
    let merged = Table::open(out_dir, RUNS)?;
    let ok = first.planned - failed;
    let counts = RunCounts {
        planned: first.planned,
        ok,
        failed,
        resumed: 0,
    };
    let threads = shards.iter().map(|m| m.threads).max().unwrap_or(1);
    // Sensitivity needs the design: rebuild it from the study file, checked by its hash.
    match Study::load(Path::new(&first.study_file)) {
        Ok(study) if study.sha256 == first.study_sha256 => {
            let plan = Plan::new(&study)?;
            // Not printed here: the summary shows the table (crate::summary).
            indices::write_sensitivity(&study, &plan, &merged, out_dir, true)?;
            crate::summary::finish_or_warn(&StudyShape::of(&study, Shard::WHOLE), out_dir);
            let mut manifest = Manifest::new(
                &study,
                ShardInfo::of(Shard::WHOLE, 0..first.planned),
                counts,
                Attempt {
                    threads,
                    started,
                    wall_time_s: clock.elapsed().as_secs_f64(),
                    first_run_after_s: None,
                    layout,
                },
            );
            manifest.runs_per_s = 0.0;
            crate::output::write_json_atomic(&out_dir.join("manifest.json"), &manifest)?;
        }
        _ => {
            crate::errln!(
                "warning: {} is missing or changed; merged the tables but not the sensitivity indices",
                first.study_file
            );
            // The study as run, from the manifest's copy, still names its parameters and
            // metrics (when the files it loads are where they were).
            match Study::from_text(Path::new(&first.study_file), first.study.clone()) {
                Ok(study) => {
                    crate::summary::finish_or_warn(&StudyShape::of(&study, Shard::WHOLE), out_dir);
                }
                Err(e) => crate::errln!(
                    "warning: no {} for {}: the study does not load from its manifest ({e})",
                    crate::summary::FILE,
                    out_dir.display()
                ),
            }
            let mut manifest = first.clone();
            manifest.shard = ShardInfo::of(Shard::WHOLE, 0..first.planned);
            manifest.planned_in_shard = first.planned;
            manifest.ok = ok;
            manifest.failed = failed;
            manifest.layout = layout;
            manifest.first_run_after_s = None;
            manifest.outputs = [Some(RUNS), trajectories_kept(out_dir)]
                .into_iter()
                .flatten()
                .map(|k| k.output_name(layout))
                .chain(["manifest.json".to_string()])
                .collect();
            crate::output::write_json_atomic(&out_dir.join("manifest.json"), &manifest)?;
        }
    }
    Ok(counts)
}

fn trajectories_kept(dir: &Path) -> Option<dataset::TableKind> {
    Table::find(dir, TRAJECTORIES)
        .ok()
        .flatten()
        .map(|_| TRAJECTORIES)
}
