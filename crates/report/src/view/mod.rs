//! `sweep view DIR`: `DIR/view.html`, one self-contained page to review a finished study in
//! a browser, offline: parallel coordinates of every parameter and metric with brushing, a
//! scatter plot, a sortable table of the selected runs with the polars filter that selects
//! them, one run up close (E1/E2, altitude, angle of attack, spin, the helix from above),
//! the sensitivity indices and, for campaigns, the correlation plot of Figs. 14 and 15.
//!
//! One job per file: [`runs_table`] reads the runs table by role (its column names in one
//! place), [`sample`] chooses the runs shown when there are too many, [`trajectories`] the
//! runs held up close, [`data`] builds the JSON the page embeds, [`encode`] keeps it compact
//! and exact, [`page`] inlines it with the script and library. The page's script
//! (`app.js`) and skeleton (`page.html`, `style.css`) sit beside them; the library is
//! vendored in `vendor/` with its licences. The same folder gives the same bytes.

pub mod data;
pub mod encode;
pub mod page;
pub mod runs_table;
pub mod sample;
pub mod trajectories;

use crate::campaign::{self, Campaign};
use crate::files::write_atomic;
use crate::load::Finished;
use data::{CampaignBlock, Counts, PageData, StudyFacts, TrajectoryBlock};
use runs_table::RunsTable;
use std::path::{Path, PathBuf};
use sweep::dataset::Layout;
use sweep::error::{Error, Result};
use sweep::folder::{lock_existing, Access, STUDY};
use sweep::study::ReportKind;

/// The page's file name in the study folder.
pub const FILE_NAME: &str = "view.html";

/// Most runs a page shows; a bigger study's page shows a seeded sample of this many (its
/// polars filters still apply to the whole table).
pub const MAX_PAGE_RUNS: usize = 10_000;

/// Most runs whose trajectories a page holds, unless told otherwise (`--trajectories N`).
pub const DEFAULT_TRAJECTORY_RUNS: usize = 500;

/// The size the page aims below (the held trajectories fill what the rest leaves, up to
/// [`MAX_TRAJECTORY_BYTES`]): a page that mails and opens quickly.
pub const PAGE_BUDGET_BYTES: usize = 4_500_000;

/// Most bytes of held trajectories (about 2,600,000 / 16 = 160,000 samples).
pub const MAX_TRAJECTORY_BYTES: usize = 2_600_000;

/// What the caller can choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewOptions {
    /// Most runs whose trajectories the page holds.
    pub max_trajectory_runs: usize,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions {
            max_trajectory_runs: DEFAULT_TRAJECTORY_RUNS,
        }
    }
}

/// The limits of the held trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Most runs.
    pub max_trajectory_runs: usize,
    /// Most bytes of page.
    pub trajectory_bytes: usize,
}

/// What `sweep view` wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ViewOutcome {
    /// `DIR/view.html`.
    pub path: PathBuf,
    /// Runs in the table.
    pub runs: usize,
    /// Runs the page shows.
    pub shown: usize,
    /// Runs whose trajectories it holds.
    pub trajectories: usize,
    /// Its size.
    pub bytes: usize,
}

impl ViewOutcome {
    /// One line for the terminal: what the page holds and where it is.
    pub fn summary(&self) -> String {
        let shown = if self.shown < self.runs {
            format!("a seeded sample of {} of {} runs", self.shown, self.runs)
        } else {
            format!("{} runs", self.runs)
        };
        format!(
            "view: {shown}, {} trajectories held -> {} ({:.1} MB; open it in a browser, offline)",
            self.trajectories,
            self.path.display(),
            self.bytes as f64 / 1e6
        )
    }
}

/// Writes `DIR/view.html` for the finished study in `dir`.
pub fn view(dir: &Path, options: &ViewOptions) -> Result<ViewOutcome> {
    // The page is written into DIR: DIR is ours alone meanwhile.
    let _lock = lock_existing(dir, Access::Write, &STUDY)?;
    let f = Finished::load(dir)?;
    let reduced = (f.report_kind() == ReportKind::Campaign)
        .then(|| campaign::reduce(std::slice::from_ref(&f)).map_err(|e| e.chain()));
    write_view(&f, reduced.as_ref().map(|r| r.as_ref()), options)
}

/// Writes the page of `f` (its folder must be locked by the caller), with the campaign
/// reduction `campaign` when it is a campaign (or why that failed).
pub fn write_view(
    f: &Finished,
    campaign: Option<std::result::Result<&Campaign, &String>>,
    options: &ViewOptions,
) -> Result<ViewOutcome> {
    let (html, outcome) = build(f, campaign, options)?;
    let path = f.dir.join(FILE_NAME);
    write_atomic(&path, html.as_bytes())?;
    Ok(ViewOutcome { path, ..outcome })
}

fn facts(f: &Finished) -> StudyFacts {
    let m = &f.manifest;
    StudyFacts {
        name: m.study_name.clone(),
        description: f.file.study.description.clone(),
        sampler: m.sampler.clone(),
        seed: m.seed,
        version: m.version.clone(),
        report: match f.report_kind() {
            ReportKind::Campaign => "campaign",
            ReportKind::Metrics => "metrics",
        }
        .to_string(),
        runs_file: match m.layout {
            Layout::File => "runs.parquet".to_string(),
            Layout::Dataset => "runs/*.parquet".to_string(),
        },
        folder: f
            .dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
    }
}

/// The page's text and what it holds (its path is set by the writer).
pub fn build(
    f: &Finished,
    campaign: Option<std::result::Result<&Campaign, &String>>,
    options: &ViewOptions,
) -> Result<(String, ViewOutcome)> {
    let table = RunsTable::of(&f.runs).map_err(|e| {
        Error::input(format!(
            "{}: the runs table cannot be read by role: {e}",
            f.dir.display()
        ))
    })?;
    let seed = f.manifest.seed;
    let shown = sample::shown_rows(seed, &table.run_id, MAX_PAGE_RUNS);
    let mut data = PageData {
        format: data::FORMAT,
        study: facts(f),
        counts: Counts {
            runs: table.len(),
            ok: table.len() - table.failed(),
            failed: table.failed(),
            shown: shown.len(),
            max_shown: MAX_PAGE_RUNS,
        },
        run_id: shown.iter().map(|&i| table.run_id[i]).collect(),
        columns: data::columns(&table, &shown),
        trajectories: TrajectoryBlock::of(&trajectories::Held {
            source: trajectories::Source::None,
            runs: Vec::new(),
            note: None,
        }),
        sensitivity: f.sensitivity.as_ref().map(data::table_columns),
        campaign: campaign.map(|c| match c {
            Ok(c) => CampaignBlock::of(c),
            Err(why) => CampaignBlock::failed(why.clone()),
        }),
    };
    // The trajectories fill what the rest of the page leaves of its budget.
    let rest = page::fixed_bytes() + encode::script_json(&data).map_err(internal)?.len();
    let limits = Limits {
        max_trajectory_runs: options.max_trajectory_runs,
        trajectory_bytes: MAX_TRAJECTORY_BYTES.min(PAGE_BUDGET_BYTES.saturating_sub(rest)),
    };
    let shown_ids: Vec<u64> = shown.iter().map(|&i| table.run_id[i]).collect();
    let candidates: Vec<u64> = sample::seeded_order(seed, &shown_ids)
        .into_iter()
        .filter(|&k| table.ok[shown[k]])
        .map(|k| shown_ids[k])
        .collect();
    let held = trajectories::gather(f, &candidates, &limits)?;
    data.trajectories = TrajectoryBlock::of(&held);
    let json = encode::script_json(&data).map_err(internal)?;
    let html = page::assemble(&format!("{}: sweep view", data.study.name), &json);
    let outcome = ViewOutcome {
        path: f.dir.join(FILE_NAME),
        runs: table.len(),
        shown: shown.len(),
        trajectories: held.runs.len(),
        bytes: html.len(),
    };
    Ok((html, outcome))
}

fn internal(e: serde_json::Error) -> Error {
    Error::Internal(format!("cannot encode the page's data: {e}"))
}
