//! The trajectories the page holds for "one run up close": read from the folder's
//! trajectories table when the study kept them, otherwise run again through the study's one
//! run path (`sweep::evaluate`), which gives the very descent that made the run's row (runs
//! are pure functions of the study and the run_id), but only when the study file and every
//! file it loads are unchanged since (the manifest's SHA-256).
//!
//! Each held run carries eight series: time, E1 and E2 (the horizontal error along and across
//! the wind, as the report resolves it, Appendix B), altitude, angle of attack, spin rate and
//! the ground track (x east, y north) that draws the helix seen from above. E1/E2 need the
//! run's wind direction, hence its rebuilt case; where that cannot be had the page shows the
//! east and north error instead and says so.

use super::Limits;
use crate::load::Finished;
use rayon::prelude::*;
use sim_core::analysis::{horizontal_error_components, wind_azimuth_deg};
use sim_core::trajectory::{Row, TRAJECTORY_COLUMNS, TRAJECTORY_WIDTH};
use sim_core::{Column, Trajectory};
use std::collections::BTreeMap;
use sweep::case_run;
use sweep::error::Result;
use sweep::evaluate::evaluate;
use sweep::plan::{design_version, Plan};
use sweep::study::{Study, StudyModel};

/// The series of a held run, in the order the page reads them.
pub const SERIES: [&str; 8] = [
    "t_s",
    "e1_fps",
    "e2_fps",
    "h_ft",
    "alpha_deg",
    "spin_rate_rad_s",
    "x_ft",
    "y_ft",
];

/// Where the held trajectories came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// `trajectories.parquet` (or the `trajectories/` dataset).
    Table,
    /// Run again through the study's run path.
    Simulated,
    /// None held.
    None,
}

/// One run's series.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldRun {
    /// The run.
    pub run_id: u64,
    /// Whether `series[1..3]` are E1/E2 along and across the wind (else east and north).
    pub along_wind: bool,
    /// The [`SERIES`], one value per sample.
    pub series: [Vec<f64>; 8],
}

impl HeldRun {
    /// Samples in the run.
    pub fn len(&self) -> usize {
        self.series[0].len()
    }

    /// Whether it has no sample.
    pub fn is_empty(&self) -> bool {
        self.series[0].is_empty()
    }

    /// What it costs the page: 8 series of 12-bit codes in base64 (16 characters a sample)
    /// plus its ranges and keys.
    pub fn page_bytes(&self) -> usize {
        16 * self.len() + 420
    }
}

/// The trajectories the page holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    /// Where they came from.
    pub source: Source,
    /// In the order they were chosen.
    pub runs: Vec<HeldRun>,
    /// Why none (or not all that fit) are held, for the page to say.
    pub note: Option<String>,
}

impl Held {
    fn none(note: impl Into<String>) -> Held {
        Held {
            source: Source::None,
            runs: Vec::new(),
            note: Some(note.into()),
        }
    }
}

fn series_of(traj: &Trajectory, azimuth_deg: Option<f64>) -> [Vec<f64>; 8] {
    let (e1, e2) = match azimuth_deg {
        Some(a) => horizontal_error_components(traj, a),
        None => (traj.column(Column::ErrXFps), traj.column(Column::ErrYFps)),
    };
    [
        traj.column(Column::TS),
        e1,
        e2,
        traj.column(Column::HFt),
        traj.column(Column::AlphaDeg),
        traj.column(Column::SpinRateRadS),
        traj.column(Column::XFt),
        traj.column(Column::YFt),
    ]
}

/// The study rebuilt, with its plan, when the folder's runs can be re-derived from it.
struct Rebuilt {
    study: Study,
    plan: Plan,
    unchanged: bool,
}

impl Rebuilt {
    fn of(f: &Finished) -> std::result::Result<Rebuilt, String> {
        let (study, unchanged) = f.study().map_err(|e| e.chain())?;
        if design_version(study.sampler) != f.manifest.design_version {
            return Err(format!(
                "the folder's design version {} is not this version's {}",
                f.manifest.design_version,
                design_version(study.sampler)
            ));
        }
        let plan = Plan::new(&study).map_err(|e| e.to_string())?;
        Ok(Rebuilt {
            study,
            plan,
            unchanged,
        })
    }

    /// The run's wind azimuth, from its rebuilt case.
    fn azimuth_deg(&self, run_id: u64) -> Option<f64> {
        let values = self.plan.row(run_id).ok()?;
        let case = self.study.case_for(&values).ok()?;
        let spec = case_run::spec_of(case, &self.study.dir, &self.study.files).ok()?;
        Some(wind_azimuth_deg(&spec))
    }

    /// The run again, through the study's run path.
    fn simulate(&self, run_id: u64) -> Option<Trajectory> {
        let values = self.plan.row(run_id).ok()?;
        let record = evaluate(&self.study, run_id, &values, true);
        record
            .error
            .is_none()
            .then_some(record.trajectory)
            .flatten()
    }
}

/// Takes runs in order while they fit the byte budget and the run count.
fn take_within(runs: impl IntoIterator<Item = HeldRun>, limits: &Limits) -> (Vec<HeldRun>, bool) {
    let mut out = Vec::new();
    let mut used = 0;
    for run in runs {
        if out.len() == limits.max_trajectory_runs {
            return (out, true);
        }
        if used + run.page_bytes() > limits.trajectory_bytes {
            return (out, true);
        }
        used += run.page_bytes();
        out.push(run);
    }
    (out, false)
}

/// The trajectories of the runs `candidates` (run_ids of runs that succeeded, in the order
/// to choose them) that fit `limits`.
pub fn gather(f: &Finished, candidates: &[u64], limits: &Limits) -> Result<Held> {
    if limits.max_trajectory_runs == 0 {
        return Ok(Held::none("no trajectory asked for (--trajectories 0)"));
    }
    if candidates.is_empty() {
        return Ok(Held::none("no run succeeded"));
    }
    let rebuilt = Rebuilt::of(f);
    if let Ok(r) = &rebuilt {
        if matches!(r.study.model, StudyModel::Ishigami { .. }) {
            return Ok(Held::none("the Ishigami test function has no trajectory"));
        }
    }
    let wanted: Vec<u64> = candidates
        .iter()
        .take(limits.max_trajectory_runs)
        .copied()
        .collect();
    if f.trajectories_path.is_some() {
        let rows = f.some_trajectories(&wanted, &TRAJECTORY_COLUMNS)?;
        let mut by_id: BTreeMap<u64, Vec<Vec<f64>>> = rows.into_iter().collect();
        let runs = wanted.iter().filter_map(|id| {
            let rows = by_id.remove(id)?;
            let traj = Trajectory {
                rows: rows
                    .iter()
                    .map(|r| {
                        let mut row: Row = [f64::NAN; TRAJECTORY_WIDTH];
                        row.copy_from_slice(&r[..TRAJECTORY_WIDTH]);
                        row
                    })
                    .collect(),
            };
            let azimuth = rebuilt.as_ref().ok().and_then(|r| r.azimuth_deg(*id));
            Some(HeldRun {
                run_id: *id,
                along_wind: azimuth.is_some(),
                series: series_of(&traj, azimuth),
            })
        });
        let (runs, cut) = take_within(runs, limits);
        return Ok(Held {
            source: Source::Table,
            note: cut.then(|| budget_note(runs.len(), candidates.len())),
            runs,
        });
    }
    let rebuilt = match rebuilt {
        Ok(r) if r.unchanged => r,
        Ok(_) => {
            return Ok(Held::none(
                "the study kept no trajectories (trajectories = true) and its files changed since it ran, so its runs are not run again",
            ))
        }
        Err(why) => {
            return Ok(Held::none(format!(
                "the study kept no trajectories (trajectories = true) and cannot be run again: {why}"
            )))
        }
    };
    // In chunks, so a tight budget stops the work early; each chunk runs on every core.
    let mut runs = Vec::new();
    let mut used = 0;
    let mut cut = false;
    'chunks: for chunk in wanted.chunks(64) {
        let simulated: Vec<Option<HeldRun>> = chunk
            .par_iter()
            .map(|&id| {
                let traj = rebuilt.simulate(id)?;
                let azimuth = rebuilt.azimuth_deg(id);
                Some(HeldRun {
                    run_id: id,
                    along_wind: azimuth.is_some(),
                    series: series_of(&traj, azimuth),
                })
            })
            .collect();
        for run in simulated.into_iter().flatten() {
            if used + run.page_bytes() > limits.trajectory_bytes {
                cut = true;
                break 'chunks;
            }
            used += run.page_bytes();
            runs.push(run);
        }
    }
    cut |= runs.len() < candidates.len() && wanted.len() < candidates.len();
    Ok(Held {
        source: Source::Simulated,
        note: cut.then(|| budget_note(runs.len(), candidates.len())),
        runs,
    })
}

fn budget_note(held: usize, candidates: usize) -> String {
    format!(
        "{held} of the {candidates} shown runs that succeeded: the first in the page's seeded order that fit its size budget"
    )
}
