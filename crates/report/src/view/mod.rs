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

#[cfg(test)]
mod tests {
    use super::data::{columns, PageData, StudyFacts};
    use super::runs_table::{NamedColumn, RunsTable, Values};
    use super::trajectories::{Held, HeldRun, Source};
    use super::*;

    /// A pseudo-random double with all 17 digits (the worst case for the page's size).
    fn noise(k: u64) -> f64 {
        (sample::rank(11, k) >> 11) as f64 / (1u64 << 53) as f64 * 1000.0
    }

    /// A runs table like a 10,000-run Latin hypercube of the coning study: 6 parameters
    /// (one of them text), 9 metrics (one undefined in a fifth of the runs), the motion, a
    /// run in fifty failed.
    fn big_table(n: usize) -> RunsTable {
        let number = |name: &str, salt: u64, holes: u64| NamedColumn {
            name: name.to_string(),
            values: Values::Number(
                (0..n as u64)
                    .map(|k| (holes == 0 || k % holes != 0).then(|| noise(k * 31 + salt)))
                    .collect(),
            ),
        };
        let text = |name: &str, choices: &[&str]| NamedColumn {
            name: name.to_string(),
            values: Values::Text(
                (0..n)
                    .map(|k| Some(choices[k % choices.len()].to_string()))
                    .collect(),
            ),
        };
        RunsTable {
            run_id: (0..n as u64).collect(),
            status: (0..n)
                .map(|k| Some(if k % 50 == 0 { "failed" } else { "ok" }.to_string()))
                .collect(),
            ok: (0..n).map(|k| k % 50 != 0).collect(),
            reason: (0..n)
                .map(|k| (k % 50 == 0).then(|| format!("time limit at {k} s")))
                .collect(),
            parameters: (0..5)
                .map(|p| number(&format!("parachute.p{p}"), p, 0))
                .chain([text(
                    "parachute.aero.table",
                    &["parachutes/tables/a.csv", "parachutes/tables/b.csv"],
                )])
                .collect(),
            metrics: (0..9)
                .map(|m| {
                    number(
                        &format!("metric_{m}_s"),
                        100 + m,
                        if m == 0 { 5 } else { 0 },
                    )
                })
                .collect(),
            motion: Some(text("motion", &["coning", "glide"])),
        }
    }

    fn facts() -> StudyFacts {
        StudyFacts {
            name: "big".into(),
            description: "a big study".into(),
            sampler: "lhs".into(),
            seed: 1,
            version: "0".into(),
            report: "metrics".into(),
            runs_file: "runs.parquet".into(),
            folder: "big".into(),
        }
    }

    /// The page of `table` with `held` (no sensitivity, no campaign).
    fn page_bytes(table: &RunsTable, held: &Held) -> usize {
        let shown = sample::shown_rows(1, &table.run_id, MAX_PAGE_RUNS);
        let data = PageData {
            format: data::FORMAT,
            study: facts(),
            counts: Counts {
                runs: table.len(),
                ok: table.len() - table.failed(),
                failed: table.failed(),
                shown: shown.len(),
                max_shown: MAX_PAGE_RUNS,
            },
            run_id: shown.iter().map(|&i| table.run_id[i]).collect(),
            columns: columns(table, &shown),
            trajectories: TrajectoryBlock::of(held),
            sensitivity: None,
            campaign: None,
        };
        page::assemble("big", &encode::script_json(&data).unwrap()).len()
    }

    fn descent(run_id: u64, n: usize) -> HeldRun {
        let wave = |k: usize, a: f64| a * (k as f64 * 0.9).sin() + k as f64;
        HeldRun {
            run_id,
            along_wind: true,
            series: std::array::from_fn(|s| {
                (0..n).map(|k| wave(k, 10.0 * s as f64 + 1.0)).collect()
            }),
        }
    }

    #[test]
    fn a_page_of_10000_runs_stays_under_5_mb() {
        let table = big_table(10_000);
        let none = Held {
            source: Source::None,
            runs: Vec::new(),
            note: None,
        };
        let without = page_bytes(&table, &none);
        // The trajectories get what the rest leaves of the budget: the budget must leave
        // them some at this size.
        assert!(
            without + 1_000_000 < PAGE_BUDGET_BYTES,
            "{without} bytes without trajectories"
        );
        let budget = MAX_TRAJECTORY_BYTES.min(PAGE_BUDGET_BYTES - without);
        // Fill that budget with 300-sample descents, as trajectories::gather does.
        let mut runs = Vec::new();
        let mut used = 0;
        for id in 0.. {
            let run = descent(id, 300);
            if runs.len() == DEFAULT_TRAJECTORY_RUNS || used + run.page_bytes() > budget {
                break;
            }
            used += run.page_bytes();
            runs.push(run);
        }
        let held = Held {
            source: Source::Table,
            runs,
            note: None,
        };
        let with = page_bytes(&table, &held);
        assert!(with < 5_000_000, "{with} bytes");
        // A held run costs what gather budgets for it, no more.
        assert!(
            with - without <= used,
            "{} bytes of trajectories, {used} budgeted",
            with - without
        );
    }

    #[test]
    fn a_bigger_study_shows_a_sample_of_max_page_runs() {
        let table = big_table(12_000);
        let shown = sample::shown_rows(1, &table.run_id, MAX_PAGE_RUNS);
        assert_eq!(shown.len(), MAX_PAGE_RUNS);
        let cols = columns(&table, &shown);
        // Ranges and categories come from the whole table, so the page's filter bounds and
        // its missing count describe every run, not only the sample.
        let m0 = cols.iter().find(|c| c.name == "metric_0_s").unwrap();
        assert_eq!(m0.missing, 12_000 / 5);
        let Values::Number(all) = &table.metrics[0].values else {
            unreachable!()
        };
        let whole = encode::finite_range(all.iter().flatten().copied()).unwrap();
        assert_eq!((m0.min, m0.max), (Some(whole.0), Some(whole.1)));
    }
}
