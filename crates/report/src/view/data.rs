//! The data the page embeds, as one JSON document: the study's facts, one array per column
//! of the runs it shows, the held trajectories, the sensitivity table and a campaign's
//! correlation points. Built from the whole table (counts, ranges, categories) and the rows
//! shown; field order is fixed by these types, so the same folder gives the same bytes.

use super::encode::{f64_column, finite_range, pack_12, quantize};
use super::runs_table::{NamedColumn, RunsTable, Values};
use super::trajectories::{Held, Source, SERIES};
use crate::campaign::Campaign;
use polars::prelude::*;
use serde::Serialize;
use std::collections::BTreeSet;

/// The version of this document's layout (the page's script reads this one).
pub const FORMAT: u32 = 1;

/// The whole document.
#[derive(Debug, Clone, Serialize)]
pub struct PageData {
    /// [`FORMAT`].
    pub format: u32,
    /// What ran.
    pub study: StudyFacts,
    /// How many runs, and how many the page shows.
    pub counts: Counts,
    /// run_id of each shown run, in table order.
    pub run_id: Vec<u64>,
    /// The columns: parameters, metrics, motion, status, reason, in that order.
    pub columns: Vec<PageColumn>,
    /// The held trajectories.
    pub trajectories: TrajectoryBlock,
    /// `sensitivity.parquet`, column by column.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<Vec<TableColumn>>,
    /// A campaign's correlation (Figs. 14, 15).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub campaign: Option<CampaignBlock>,
}

/// The study's facts, from its manifest and study text.
#[derive(Debug, Clone, Serialize)]
pub struct StudyFacts {
    /// `[study] name`.
    pub name: String,
    /// `[study] description`.
    pub description: String,
    /// The sampler.
    pub sampler: String,
    /// The study seed.
    pub seed: u64,
    /// The version of chutesweep that ran it.
    pub version: String,
    /// `metrics` or `campaign`.
    pub report: String,
    /// The runs table as polars reads it from the folder: `runs.parquet` or `runs/*.parquet`.
    pub runs_file: String,
    /// The folder's own name.
    pub folder: String,
}

/// Run counts.
#[derive(Debug, Clone, Serialize)]
pub struct Counts {
    /// Runs in the table.
    pub runs: usize,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Runs the page shows.
    pub shown: usize,
    /// Most runs a page shows before it shows a sample.
    pub max_shown: usize,
}

/// What a column is to the page.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A swept parameter.
    Parameter,
    /// A metric.
    Metric,
    /// The kind of motion.
    Motion,
    /// `ok` or `failed`.
    Status,
    /// Why a run failed.
    Reason,
}

/// One column of the runs table.
#[derive(Debug, Clone, Serialize)]
pub struct PageColumn {
    /// Its name in `runs.parquet`.
    pub name: String,
    /// Its role.
    pub role: Role,
    /// `number` or `text`.
    pub kind: &'static str,
    /// Numbers: the shown runs' values ([`f64_column`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub values: Option<String>,
    /// Numbers: the smallest finite value in the whole table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Numbers: the largest finite value in the whole table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// Numbers: whether the whole table has a value that is neither null nor finite (the
    /// page then counts it as missing, and so does its polars filter).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub nonfinite: bool,
    /// Text: every distinct value in the whole table, sorted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub categories: Option<Vec<String>>,
    /// Text: the shown runs' values as indices into `categories`, -1 for null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub codes: Option<Vec<i32>>,
    /// Nulls (and non-finite numbers) in the whole table.
    pub missing: usize,
}

impl PageColumn {
    /// The column `c` of the whole table, with the values of rows `shown`.
    pub fn of(c: &NamedColumn, role: Role, shown: &[usize]) -> PageColumn {
        match &c.values {
            Values::Number(v) => {
                let range = finite_range(v.iter().flatten().copied());
                let nonfinite = v.iter().flatten().any(|x| !x.is_finite());
                let missing = v.iter().filter(|x| !x.is_some_and(f64::is_finite)).count();
                let picked: Vec<Option<f64>> = shown
                    .iter()
                    .map(|&i| v[i].filter(|x| x.is_finite()))
                    .collect();
                PageColumn {
                    name: c.name.clone(),
                    role,
                    kind: "number",
                    values: Some(f64_column(&picked)),
                    min: range.map(|r| r.0),
                    max: range.map(|r| r.1),
                    nonfinite,
                    categories: None,
                    codes: None,
                    missing,
                }
            }
            Values::Text(v) => {
                let categories: Vec<String> = v
                    .iter()
                    .flatten()
                    .cloned()
                    .collect::<BTreeSet<_>>()
                    .into_iter()
                    .collect();
                let code = |s: &Option<String>| {
                    s.as_ref()
                        .and_then(|s| categories.binary_search(s).ok())
                        .map_or(-1, |k| k as i32)
                };
                PageColumn {
                    name: c.name.clone(),
                    role,
                    kind: "text",
                    values: None,
                    min: None,
                    max: None,
                    nonfinite: false,
                    codes: Some(shown.iter().map(|&i| code(&v[i])).collect()),
                    missing: v.iter().filter(|s| s.is_none()).count(),
                    categories: Some(categories),
                }
            }
        }
    }
}

/// The page's columns of `table`, for rows `shown`.
pub fn columns(table: &RunsTable, shown: &[usize]) -> Vec<PageColumn> {
    let mut out: Vec<PageColumn> = Vec::new();
    for c in &table.parameters {
        out.push(PageColumn::of(c, Role::Parameter, shown));
    }
    for c in &table.metrics {
        out.push(PageColumn::of(c, Role::Metric, shown));
    }
    if let Some(c) = &table.motion {
        out.push(PageColumn::of(c, Role::Motion, shown));
    }
    let status = NamedColumn {
        name: super::runs_table::STATUS.to_string(),
        values: Values::Text(table.status.clone()),
    };
    out.push(PageColumn::of(&status, Role::Status, shown));
    let reason = NamedColumn {
        name: super::runs_table::ERROR.to_string(),
        values: Values::Text(table.reason.clone()),
    };
    out.push(PageColumn::of(&reason, Role::Reason, shown));
    out
}

/// The held trajectories as the page reads them.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryBlock {
    /// `table`, `simulated` or `none`.
    pub source: Source,
    /// The names of each run's series, in order.
    pub series: [&'static str; 8],
    /// Why none, or not all, are held.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The runs, in the order they were chosen.
    pub runs: Vec<TrajectoryRun>,
}

/// One run's series, quantized ([`super::encode`]).
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryRun {
    /// The run.
    pub run_id: u64,
    /// Samples.
    pub n: usize,
    /// Whether series 1 and 2 are E1/E2 (else east and north error).
    pub along_wind: bool,
    /// [min, max] of each series (finite values; [0, 0] for none).
    pub ranges: Vec<[f64; 2]>,
    /// The 12-bit codes of the series one after another ([`pack_12`]).
    pub codes: String,
}

impl TrajectoryBlock {
    /// The block of `held`.
    pub fn of(held: &Held) -> TrajectoryBlock {
        let runs = held
            .runs
            .iter()
            .map(|r| {
                let mut ranges = Vec::with_capacity(8);
                let mut codes = Vec::with_capacity(8 * r.len());
                for s in &r.series {
                    let (lo, hi) = finite_range(s.iter().copied()).unwrap_or((0.0, 0.0));
                    ranges.push([lo, hi]);
                    codes.extend(s.iter().map(|v| quantize(*v, lo, hi)));
                }
                TrajectoryRun {
                    run_id: r.run_id,
                    n: r.len(),
                    along_wind: r.along_wind,
                    ranges,
                    codes: pack_12(&codes),
                }
            })
            .collect();
        TrajectoryBlock {
            source: held.source,
            series: SERIES,
            note: held.note.clone(),
            runs,
        }
    }
}

/// A column of a small table (the sensitivity indices), in JSON as it is.
#[derive(Debug, Clone, Serialize)]
pub struct TableColumn {
    /// Its name.
    pub name: String,
    /// Its values (numbers, text or null).
    pub values: TableValues,
}

/// The values of a [`TableColumn`].
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum TableValues {
    /// Numbers (non-finite as null).
    Number(Vec<Option<f64>>),
    /// Text.
    Text(Vec<Option<String>>),
}

/// Every column of `df` that is numeric or text (the sensitivity table: Sobol, Morris, the
/// second-order and surrogate rows, whichever columns it has).
pub fn table_columns(df: &DataFrame) -> Vec<TableColumn> {
    df.columns()
        .iter()
        .filter_map(|c| {
            let values = if c.dtype().is_primitive_numeric() {
                let cast = c.cast(&DataType::Float64).ok()?;
                TableValues::Number(
                    cast.f64()
                        .ok()?
                        .iter()
                        .map(|v| v.filter(|x| x.is_finite()))
                        .collect(),
                )
            } else {
                TableValues::Text(
                    c.str()
                        .ok()?
                        .iter()
                        .map(|v| v.map(str::to_string))
                        .collect(),
                )
            };
            Some(TableColumn {
                name: c.name().to_string(),
                values,
            })
        })
        .collect()
}

/// A campaign's correlation plot, or why there is none.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignBlock {
    /// Per parachute and model.
    pub groups: Vec<CorrelationGroup>,
    /// Why there is no plot (the campaign could not be reduced).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Runs of the folder left out of the reduction, with the reason.
    pub skipped: Vec<(u64, String)>,
}

/// One parachute and model's steady-state points (Figs. 14, 15): x = Vz^2/g, y = |E|/|dVw/dh|.
#[derive(Debug, Clone, Serialize)]
pub struct CorrelationGroup {
    /// Parachute name.
    pub parachute: String,
    /// `point-mass` or `rigid-body`.
    pub model: String,
    /// The report's figure: `Fig. 14` (the DGB), `Fig. 15` (the hemisphere).
    pub figure: String,
    /// The pooled least-squares slope through the origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slope: Option<f64>,
    /// The report's standard error of correlation S (ft).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub standard_error_ft: Option<f64>,
    /// The report's slope for this parachute.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report_slope: Option<f64>,
    /// The report's S (ft).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report_standard_error_ft: Option<f64>,
    /// The run of each point.
    pub run_id: Vec<u64>,
    /// Lag distance Vz^2/g (ft).
    pub x_ft: Vec<f64>,
    /// |E| / |dVw/dh| (ft).
    pub y_ft: Vec<f64>,
}

/// The figure of the report that plots a parachute's correlation.
fn figure_of(parachute: &str) -> &'static str {
    let lower = parachute.to_ascii_lowercase();
    if lower.contains("hemisphere") {
        "Fig. 15"
    } else if lower == "dgb" || lower.contains("disc-gap-band") || lower.starts_with("dgb-") {
        "Fig. 14"
    } else {
        "Figs. 14, 15"
    }
}

impl CampaignBlock {
    /// The correlation points of the campaign's first folder (the one viewed).
    pub fn of(campaign: &Campaign) -> CampaignBlock {
        let mut groups = Vec::new();
        for g in &campaign.groups {
            let mut group = CorrelationGroup {
                parachute: g.parachute.clone(),
                model: g.model.clone(),
                figure: figure_of(&g.parachute).to_string(),
                slope: g.correlation.map(|c| c.slope),
                standard_error_ft: g.correlation.map(|c| c.standard_error_ft),
                report_slope: g.published.map(|p| p.slope),
                report_standard_error_ft: g.published.map(|p| p.standard_error_ft),
                run_id: Vec::new(),
                x_ft: Vec::new(),
                y_ft: Vec::new(),
            };
            for &i in &g.runs {
                let run = &campaign.runs[i];
                if run.source != 0 {
                    continue;
                }
                for p in &run.reduction.points {
                    group.run_id.push(run.run_id);
                    group.x_ft.push(p.lag_distance_ft);
                    group.y_ft.push(p.ratio_ft);
                }
            }
            if !group.run_id.is_empty() {
                groups.push(group);
            }
        }
        CampaignBlock {
            groups,
            note: None,
            skipped: campaign
                .sources
                .first()
                .map(|s| s.skipped.clone())
                .unwrap_or_default(),
        }
    }

    /// No plot, and why.
    pub fn failed(why: String) -> CampaignBlock {
        CampaignBlock {
            groups: Vec::new(),
            note: Some(why),
            skipped: Vec::new(),
        }
    }
}
