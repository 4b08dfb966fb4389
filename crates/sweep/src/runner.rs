//! Running a study: its share of runs on every core, streamed to disk in chunks, resumable
//! after a crash, and finished into the tables of the output folder.
//!
//! Output folder layout while running: `.parts/state.json` (what is being run),
//! `.parts/runs/part-<first run_id>.parquet` and `.parts/trajectories/...` (one per finished
//! chunk). Finishing writes `runs.parquet`, `trajectories.parquet` (or `runs/` and
//! `trajectories/` datasets, see `dataset`), `sensitivity.parquet` (sobol and morris) and
//! `manifest.json`, then removes `.parts`.
//!
//! Memory does not grow with the study: the plan computes each run's values on demand, what is
//! done and what is left are lists of run_id ranges (one per part file), and the finished
//! tables are checked and analysed batch by batch.

use crate::dataset::{LayoutChoice, Table, TableWriter, BATCH_ROWS, RUNS, TRAJECTORIES};
use crate::error::{Error, IoContext, Result};
use crate::evaluate::{evaluate, RunRecord};
use crate::folder::{claim, Found, Intent, STUDY};
use crate::indices;
pub use crate::manifest::RunCounts;
use crate::manifest::{Attempt, Manifest, ShardInfo};
use crate::output::{
    file_metadata, runs_frame, trajectories_frame, write_json_atomic, write_parquet_atomic,
    RUNS_ROW_GROUP, TRAJECTORY_ROW_GROUP,
};
use crate::plan::{design_version, run_seed, Plan, Shard, FIRST_DESIGN_VERSION};
use crate::study::{ParamValue, Study};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

/// How to run a study.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The output folder.
    pub out_dir: PathBuf,
    /// Worker threads (None: one per core).
    pub threads: Option<usize>,
    /// No progress bar.
    pub quiet: bool,
    /// Continue an interrupted run in `out_dir`.
    pub resume: bool,
    /// Replace an existing output folder.
    pub force: bool,
    /// Which share of the runs.
    pub shard: Shard,
    /// How the finished tables are laid out.
    pub layout: LayoutChoice,
}

/// `.parts/state.json`: identifies the interrupted run so `--resume` continues the same one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct State {
    study_sha256: String,
    shard_index: usize,
    shard_count: usize,
    planned: usize,
    /// `plan::design_version` of the sampler (absent, so 1, in folders of chutesweep 0.1).
    #[serde(default = "first_design_version")]
    design_version: u32,
}

fn first_design_version() -> u32 {
    FIRST_DESIGN_VERSION
}

const PARTS: &str = ".parts";

fn part_name(first_run_id: u64) -> String {
    format!("part-{first_run_id:012}.parquet")
}

/// Finished part files of a folder, sorted by first run_id (temporary files ignored).
fn list_parts(dir: &Path) -> Result<Vec<PathBuf>> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    crate::dataset::part_files(dir)
}

/// Checks that what `--resume` found in the (claimed) folder is this study's interrupted
/// run, then lays out `.parts` and its `state.json`.
fn prepare_folder(study: &Study, opts: &RunOptions, state: &State, found: Found) -> Result<()> {
    let dir = &opts.out_dir;
    if found == Found::Earlier {
        let state_file = dir.join(PARTS).join("state.json");
        let previous: Option<State> = std::fs::read_to_string(&state_file)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        match previous {
            Some(p) if p == *state => {}
            Some(p) if p.study_sha256 != state.study_sha256 => return Err(Error::input(format!(
                "{}: --resume: the study (or a file it loads) changed since the interrupted run; rerun with --force to start over",
                dir.display()
            ))),
            Some(p) if p.design_version != state.design_version => return Err(Error::input(format!(
                "{}: --resume: the interrupted run drew its values with design version {} of sampler {:?}, this sweep draws version {} (other numbers; docs/study-file.md, \"Changes\"); finish it with the chutesweep that started it, or rerun with --force",
                dir.display(),
                p.design_version,
                study.sampler.name(),
                state.design_version
            ))),
            Some(p) => return Err(Error::input(format!(
                "{}: --resume: the interrupted run was {}, not {}; resume it with the same --shard ({})",
                dir.display(),
                shard_name(Shard { index: p.shard_index, count: p.shard_count }),
                shard_name(opts.shard),
                if p.shard_count == 1 { "none".to_string() } else { format!("{}/{}", p.shard_index, p.shard_count) }
            ))),
            None if dir.join("manifest.json").is_file() => {}
            // Killed between creating .parts and writing its state.json: nothing ran
            // yet, so start afresh rather than refuse the resume.
            None if dir.join(PARTS).is_dir()
                && list_parts(&dir.join(PARTS).join("runs"))?.is_empty()
                && list_parts(&dir.join(PARTS).join("trajectories"))?.is_empty() => {}
            None => return Err(Error::input(format!(
                "{}: --resume: no interrupted run of study {:?} here (no .parts/state.json)",
                dir.display(),
                study.name()
            ))),
        }
        crate::dataset::remove_temporaries(dir)?;
    }
    for sub in ["runs", "trajectories"] {
        std::fs::create_dir_all(dir.join(PARTS).join(sub)).on(&dir.join(PARTS), "create")?;
    }
    write_json_atomic(&dir.join(PARTS).join("state.json"), state)
}

/// "the whole study" or "shard K/N", for messages.
fn shard_name(shard: Shard) -> String {
    if shard.count == 1 {
        "the whole study".into()
    } else {
        format!("shard {}/{}", shard.index, shard.count)
    }
}

/// The run_id ranges of the chunks an earlier attempt finished. A chunk is done only when
/// every table it owes is there and readable: its runs part and, when the study keeps
/// trajectories, its trajectories part, holding only the chunk's runs. A chunk short of one
/// (a part removed, e.g. after the tool reported it unreadable, or truncated) is said,
/// removed and run again; it never counts as done with its trajectories missing. A
/// trajectories part whose runs part never landed is an unfinished chunk: dropped.
fn finished_chunks(
    runs_dir: &Path,
    traj_dir: &Path,
    trajectories: bool,
) -> Result<Vec<std::ops::Range<u64>>> {
    let mut done = Vec::new();
    for part in list_parts(runs_dir)? {
        let traj = traj_dir.join(part.file_name().unwrap_or_default());
        let verdict = (|| -> std::result::Result<Vec<u64>, String> {
            // The whole runs part (it is small), so a damaged one is found now, not when
            // the parts are joined.
            let runs = crate::output::read_parquet(&part).map_err(|e| e.chain())?;
            let ids: Vec<u64> = runs
                .column("run_id")
                .and_then(|c| c.u64().map(|c| c.into_no_null_iter().collect()))
                .map_err(|e| format!("no run_id column: {e}"))?;
            if trajectories {
                if !traj.is_file() {
                    return Err(format!(
                        "its trajectories part {} is missing",
                        traj.display()
                    ));
                }
                let theirs = part_run_ids(&traj).map_err(|e| e.chain())?;
                let (lo, hi) = (ids.iter().min(), ids.iter().max());
                if let Some(stray) = theirs
                    .iter()
                    .find(|id| lo.is_none_or(|lo| *id < lo) || hi.is_none_or(|hi| *id > hi))
                {
                    return Err(format!(
                        "its trajectories part {} holds run {stray}, not one of this chunk's",
                        traj.display()
                    ));
                }
            }
            Ok(ids)
        })();
        match verdict {
            Ok(ids) => done.extend(ranges_of(ids)),
            Err(why) => {
                crate::errln!(
                    "warning: {}: the chunk is incomplete ({why}); its runs are run again",
                    part.display()
                );
                for file in [&part, &traj] {
                    match std::fs::remove_file(file) {
                        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                            return Err(Error::io("remove", file, e))
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    done.sort_by_key(|r| r.start);
    for part in list_parts(traj_dir)? {
        if !runs_dir
            .join(part.file_name().unwrap_or_default())
            .is_file()
        {
            std::fs::remove_file(&part).on(&part, "remove")?;
        }
    }
    Ok(done)
}

/// Removes `.parts` whole or not at all: it is renamed aside first (atomic), then deleted. A
/// kill in the middle of deleting it in place could leave a runs part without its
/// trajectories part, and a resume would then skip those runs' trajectories. Folders set
/// aside by earlier kills go too.
fn remove_parts(dir: &Path) {
    let aside = dir.join(format!("{PARTS}.{}.old", std::process::id()));
    if std::fs::rename(dir.join(PARTS), &aside).is_err() {
        return;
    }
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(&format!("{PARTS}.")) && name.ends_with(".old") {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// The run_id ranges of `range` not covered by `done` (sorted, disjoint): what is left.
fn gaps(range: std::ops::Range<u64>, done: &[std::ops::Range<u64>]) -> Vec<std::ops::Range<u64>> {
    let mut left = Vec::new();
    let mut next = range.start;
    for d in done {
        let (start, end) = (d.start.max(range.start), d.end.min(range.end));
        if start >= end {
            continue;
        }
        if start > next {
            left.push(next..start);
        }
        next = next.max(end);
    }
    if next < range.end {
        left.push(next..range.end);
    }
    left
}

/// The contiguous run_id ranges of a list of ids (sorted or not).
fn ranges_of(mut ids: Vec<u64>) -> Vec<std::ops::Range<u64>> {
    ids.sort_unstable();
    ids.dedup();
    let mut out: Vec<std::ops::Range<u64>> = Vec::new();
    for id in ids {
        match out.last_mut() {
            Some(r) if r.end == id => r.end += 1,
            _ => out.push(id..id + 1),
        }
    }
    out
}

/// The run_ids of a part file.
fn part_run_ids(path: &Path) -> Result<Vec<u64>> {
    let df = crate::output::read_columns(path, &["run_id"])?;
    Ok(df.column("run_id")?.u64()?.into_no_null_iter().collect())
}

/// One run, or the failed record of a run whose values could not be drawn.
fn run_one(study: &Study, plan: &Plan, id: u64) -> RunRecord {
    match plan.row(id) {
        Ok(values) => evaluate(study, id, &values, study.section.trajectories),
        Err(reason) => RunRecord {
            run_id: id,
            seed: run_seed(study.section.seed, id),
            error: Some(format!("cannot draw the run's values: {reason}")),
            values: vec![ParamValue::Number(f64::NAN); study.parameters.len()],
            metrics: vec![None; study.metrics.len()],
            motion: None,
            steps: None,
            rhs_evaluations: None,
            trajectory: None,
        },
    }
}

/// Runs the study's share of runs into `opts.out_dir`.
pub fn run_study(study: &Study, opts: &RunOptions) -> Result<RunCounts> {
    let started = SystemTime::now();
    let clock = Instant::now();
    let plan = Plan::new(study)?;
    let range = opts.shard.range(plan.len());
    let state = State {
        study_sha256: study.sha256.clone(),
        shard_index: opts.shard.index,
        shard_count: opts.shard.count,
        planned: plan.len(),
        design_version: design_version(study.sampler),
    };
    let threads = crate::study::limits::worker_threads(opts.threads)?;
    let dir = &opts.out_dir;
    // The folder is this process's until the study returns (docs/reliability.md).
    let folder = claim(dir, Intent::of_flags(opts.resume, opts.force), &STUDY)?;
    if opts.resume && dir.join("manifest.json").is_file() && !dir.join(PARTS).is_dir() {
        let manifest = Manifest::read(&dir.join("manifest.json"))?;
        if manifest.study_sha256 != study.sha256 {
            return Err(Error::input(format!(
                "{}: --resume: this folder holds a finished run of a different study; use --force to replace it",
                dir.display()
            )));
        }
        let held = Shard {
            index: manifest.shard.index,
            count: manifest.shard.count,
        };
        if held != opts.shard {
            // It is complete as what it is, not as what was asked: half the runs of a
            // study are not the study.
            return Err(Error::input(format!(
                "{}: --resume: this folder holds {} (run_ids {}..{}), not {}; {}",
                dir.display(),
                shard_name(held),
                manifest.shard.first_run_id,
                manifest.shard.end_run_id,
                shard_name(opts.shard),
                if held.count > 1 && opts.shard == Shard::WHOLE {
                    "join the shard folders with `sweep merge --out DIR SHARD...`, or run the whole study into another folder".to_string()
                } else {
                    format!(
                        "resume it with --shard {}/{}, or use another folder",
                        held.index, held.count
                    )
                }
            )));
        }
        crate::errln!("{}: already complete; nothing to resume", dir.display());
        return Ok(RunCounts {
            planned: manifest.planned_in_shard,
            ok: manifest.ok,
            failed: manifest.failed,
            resumed: manifest.planned_in_shard,
        });
    }
    prepare_folder(study, opts, &state, folder.found)?;
    let runs_dir = dir.join(PARTS).join("runs");
    let traj_dir = dir.join(PARTS).join("trajectories");

    // What earlier, interrupted attempts finished: one run_id range per complete chunk.
    let done_ids = finished_chunks(&runs_dir, &traj_dir, study.section.trajectories)?;
    let todo = gaps(range.start as u64..range.end as u64, &done_ids);
    let left: u64 = todo.iter().map(|r| r.end - r.start).sum();
    let resumed = range.len() - left as usize;

    let bar = if opts.quiet {
        ProgressBar::with_draw_target(Some(range.len() as u64), ProgressDrawTarget::hidden())
    } else {
        ProgressBar::new(range.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, {per_sec}, ETA {eta}",
        )
        .expect("valid template"),
    );
    bar.set_position(resumed as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Internal(format!("cannot start worker threads: {e}")))?;
    // Chunks grow until one takes about a second, so cheap runs do not drown in part files
    // and expensive ones still reach the disk often; their size never shows in the tables.
    // A chunk never straddles a run an earlier attempt finished: every part file covers a
    // contiguous run_id range.
    let mut chunk_size = (4 * threads).max(16) as u64;
    let metadata_runs = file_metadata(study, "runs");
    let metadata_traj = file_metadata(study, "trajectories");
    let mut first_run_after_s = None;
    for gap in todo {
        let mut start = gap.start;
        while start < gap.end {
            let chunk = start..(start + chunk_size).min(gap.end);
            start = chunk.end;
            first_run_after_s.get_or_insert_with(|| clock.elapsed().as_secs_f64());
            let chunk_clock = Instant::now();
            let records: Vec<RunRecord> = pool.install(|| {
                // usize ids: rayon splits (and collects in order) an indexed range.
                (chunk.start as usize..chunk.end as usize)
                    .into_par_iter()
                    .map(|id| {
                        let r = run_one(study, &plan, id as u64);
                        bar.inc(1);
                        r
                    })
                    .collect()
            });
            let name = part_name(chunk.start);
            if study.section.trajectories {
                write_parquet_atomic(
                    &traj_dir.join(&name),
                    &mut trajectories_frame(&records)?,
                    &metadata_traj,
                    TRAJECTORY_ROW_GROUP,
                )?;
            }
            // The runs part lands last: its presence marks the chunk done.
            write_parquet_atomic(
                &runs_dir.join(&name),
                &mut runs_frame(study, &records)?,
                &metadata_runs,
                RUNS_ROW_GROUP,
            )?;
            if chunk_clock.elapsed().as_secs_f64() < 0.5 {
                // Capped so a chunk's records stay a few MB: memory must not grow with the study.
                chunk_size = (chunk_size * 2).min(8_192);
            }
        }
    }
    bar.finish_and_clear();

    let layout = opts.layout.resolve(range.len());
    let counts = finish(study, &plan, opts, range.clone(), resumed, layout)?;
    crate::summary::finish_or_warn(&crate::summary::StudyShape::of(study, opts.shard), dir);
    let manifest = Manifest::new(
        study,
        ShardInfo::of(opts.shard, range),
        counts,
        Attempt {
            threads,
            started,
            wall_time_s: clock.elapsed().as_secs_f64(),
            first_run_after_s,
            layout,
        },
    );
    write_json_atomic(&dir.join("manifest.json"), &manifest)?;
    remove_parts(dir);
    Ok(counts)
}

/// Streams a runs table and checks that it holds run_ids `range` once each, in order;
/// returns how many of its runs failed.
pub(crate) fn check_runs(table: &Table, range: std::ops::Range<usize>) -> Result<usize> {
    let mut next = range.start as u64;
    let mut failed = 0;
    for batch in table.batches(Some(&["run_id", "status"]), BATCH_ROWS) {
        let batch = batch?;
        let ids = batch.column("run_id")?.u64()?;
        for id in ids.iter() {
            if id != Some(next) {
                return Err(Error::table(
                    &table.path,
                    format!(
                        "internal error: run_id {id:?} where {next} belongs (expected run_ids {}..{} once each)",
                        range.start, range.end
                    ),
                ));
            }
            next += 1;
        }
        failed += batch
            .column("status")?
            .str()?
            .iter()
            .filter(|s| *s != Some("ok"))
            .count();
    }
    if next != range.end as u64 {
        return Err(Error::table(
            &table.path,
            format!(
                "internal error: run_ids {}..{next}, expected {}..{}",
                range.start, range.start, range.end
            ),
        ));
    }
    Ok(failed)
}

/// A part file being joined into the final tables; a damaged one is an error that says how
/// to recover (its chunk reruns once the part is gone: [`finished_chunks`]).
fn read_part(part: &Path) -> Result<polars::prelude::DataFrame> {
    crate::output::read_parquet(part).map_err(|e| {
        Error::table(
            part,
            format!(
                "a finished chunk's part file cannot be read ({}); delete it and rerun with --resume: that chunk's runs are run again",
                e.chain()
            ),
        )
    })
}

/// Joins the parts into the final tables and computes sensitivity indices.
fn finish(
    study: &Study,
    plan: &Plan,
    opts: &RunOptions,
    range: std::ops::Range<usize>,
    resumed: usize,
    layout: crate::dataset::Layout,
) -> Result<RunCounts> {
    let dir = &opts.out_dir;
    let mut runs = TableWriter::new(
        dir,
        RUNS,
        layout,
        file_metadata(study, "runs"),
        runs_frame(study, &[])?,
    )?;
    for part in list_parts(&dir.join(PARTS).join("runs"))? {
        runs.push(read_part(&part)?)?;
    }
    // Checked before the rename: a wrong table never lands under its final name.
    let mut failed = 0;
    runs.finish_checked(|joined, written| {
        if written != range.len() {
            return Err(Error::Internal(format!(
                "internal error: {written} runs written, expected run_ids {}..{} once each; not written",
                range.start,
                range.end
            )));
        }
        failed = check_runs(joined, range.clone())?;
        Ok(())
    })?;
    if study.section.trajectories {
        let mut trajectories = TableWriter::new(
            dir,
            TRAJECTORIES,
            layout,
            file_metadata(study, "trajectories"),
            trajectories_frame(&[])?,
        )?;
        for part in list_parts(&dir.join(PARTS).join("trajectories"))? {
            trajectories.push(read_part(&part)?)?;
        }
        trajectories.finish()?;
    }
    if opts.shard.count == 1 {
        // Not printed here: the summary shows the table (crate::summary).
        indices::write_sensitivity(study, plan, &Table::open(dir, RUNS)?, dir, true)?;
    }
    Ok(RunCounts {
        planned: range.len(),
        ok: range.len() - failed,
        failed,
        resumed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::single_range_in_vec_init, reason = "one finished range")]
    fn what_is_left_is_the_gaps_between_finished_ranges() {
        assert_eq!(gaps(0..10, &[]), vec![0..10]);
        assert_eq!(gaps(0..10, &[0..3, 5..10]), vec![3..5]);
        assert_eq!(gaps(0..10, &[2..4, 4..6, 8..9]), vec![0..2, 6..8, 9..10]);
        assert_eq!(gaps(100..200, &[0..150]), vec![150..200]);
        assert!(gaps(0..10, &[0..10]).is_empty());
        assert_eq!(ranges_of(vec![5, 0, 1, 2, 6, 9]), vec![0..3, 5..7, 9..10]);
    }
}
