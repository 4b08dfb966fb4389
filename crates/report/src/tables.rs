//! `report/correlation.parquet`: the Section III table, one row per parachute and model,
//! with the report's own numbers beside ours (null where the report has none).
//!
//! Columns: `parachute`, `model`, `n_points` (steady-state points pooled over the wind
//! fields), `slope` (least squares through the origin, the report's "least-squares slope"),
//! `slope_with_intercept` and `intercept_ft` (ordinary least squares), `standard_error_ft`
//! (the report's S = sqrt(mean((y - x)^2)), about y = x), `report_slope`,
//! `report_standard_error_ft`.

use crate::campaign::Campaign;
use polars::prelude::*;
use std::path::Path;
use sweep::error::Result;
use sweep::output::{metadata_of, write_parquet_atomic, RUNS_ROW_GROUP};

/// The column names of `correlation.parquet`, in order.
pub const CORRELATION_COLUMNS: [&str; 9] = [
    "parachute",
    "model",
    "n_points",
    "slope",
    "slope_with_intercept",
    "intercept_ft",
    "standard_error_ft",
    "report_slope",
    "report_standard_error_ft",
];

/// The correlation table of a campaign.
fn correlation_frame(campaign: &Campaign) -> PolarsResult<DataFrame> {
    let g = &campaign.groups;
    let c = |f: &dyn Fn(&sim_core::analysis::Correlation) -> Option<f64>| -> Vec<Option<f64>> {
        g.iter()
            .map(|x| x.correlation.as_ref().and_then(f))
            .collect()
    };
    let columns = vec![
        Column::new(
            CORRELATION_COLUMNS[0].into(),
            g.iter().map(|x| x.parachute.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            CORRELATION_COLUMNS[1].into(),
            g.iter().map(|x| x.model.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            CORRELATION_COLUMNS[2].into(),
            g.iter()
                .map(|x| x.correlation.map_or(0, |c| c.n as u64))
                .collect::<Vec<u64>>(),
        ),
        Column::new(CORRELATION_COLUMNS[3].into(), c(&|c| Some(c.slope))),
        Column::new(
            CORRELATION_COLUMNS[4].into(),
            c(&|c| c.ols.map(|l| l.slope)),
        ),
        Column::new(
            CORRELATION_COLUMNS[5].into(),
            c(&|c| c.ols.map(|l| l.intercept)),
        ),
        Column::new(
            CORRELATION_COLUMNS[6].into(),
            c(&|c| Some(c.standard_error_ft)),
        ),
        Column::new(
            CORRELATION_COLUMNS[7].into(),
            g.iter()
                .map(|x| x.published.map(|p| p.slope))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            CORRELATION_COLUMNS[8].into(),
            g.iter()
                .map(|x| x.published.map(|p| p.standard_error_ft))
                .collect::<Vec<_>>(),
        ),
    ];
    DataFrame::new(g.len(), columns)
}

/// Writes `correlation.parquet` into `dir` (atomically), tagged with the first source's
/// study name and hash.
pub fn write_correlation(campaign: &Campaign, dir: &Path) -> Result<()> {
    let mut df = correlation_frame(campaign)?;
    let (name, sha) = campaign
        .sources
        .first()
        .map(|s| (s.study_name.as_str(), s.study_sha256.as_str()))
        .unwrap_or(("", ""));
    write_parquet_atomic(
        &dir.join("correlation.parquet"),
        &mut df,
        &metadata_of(name, sha, "correlation"),
        RUNS_ROW_GROUP,
    )
}
