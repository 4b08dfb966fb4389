//! The runs table as the page reads it: which columns are parameters, metrics, the motion,
//! a run's status and its reason, every row of the whole table.
//!
//! The names of the table's fixed columns and of a run's status are spelled in the block of
//! constants below and nowhere else in the page's code, so a typed list of the runs table's
//! columns in `sweep` replaces that block alone.

use polars::prelude::*;
use sweep::metrics::Metric;

/// The run's index in the study's plan.
pub const RUN_ID: &str = "run_id";
/// `ok` or `failed`.
pub const STATUS: &str = "status";
/// The reason a run failed (null for a run that succeeded).
pub const ERROR: &str = "error";
/// The kind of motion (null for a failed run).
pub const MOTION: &str = "motion";
/// The status of a run that succeeded.
pub const STATUS_OK: &str = "ok";
/// Columns that are bookkeeping, neither parameters nor metrics.
const BOOKKEEPING: [&str; 3] = ["seed", "steps", "rhs_evaluations"];

/// One column's values, every row.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Numbers (None where null).
    Number(Vec<Option<f64>>),
    /// Text (None where null).
    Text(Vec<Option<String>>),
}

impl Values {
    /// Number of rows.
    pub fn len(&self) -> usize {
        match self {
            Values::Number(v) => v.len(),
            Values::Text(v) => v.len(),
        }
    }

    /// Whether it has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A named column.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedColumn {
    /// Its name in `runs.parquet` (a parameter's dotted path, a metric's name).
    pub name: String,
    /// Its values.
    pub values: Values,
}

/// The whole runs table, split by role.
#[derive(Debug, Clone, PartialEq)]
pub struct RunsTable {
    /// run_id per row.
    pub run_id: Vec<u64>,
    /// Each run's status as the table spells it.
    pub status: Vec<Option<String>>,
    /// Whether each run succeeded.
    pub ok: Vec<bool>,
    /// The reason of each failed run.
    pub reason: Vec<Option<String>>,
    /// Parameters, in table order (the study's order).
    pub parameters: Vec<NamedColumn>,
    /// Metrics, in table order.
    pub metrics: Vec<NamedColumn>,
    /// The kind of motion, when the table has it (simulation studies).
    pub motion: Option<NamedColumn>,
}

fn values_of(column: &Column) -> Option<Values> {
    if column.dtype().is_primitive_numeric() {
        let cast = column.cast(&DataType::Float64).ok()?;
        let values = cast.f64().ok()?;
        return Some(Values::Number(values.iter().collect()));
    }
    let text = column.str().ok()?;
    Some(Values::Text(
        text.iter().map(|v| v.map(str::to_string)).collect(),
    ))
}

impl RunsTable {
    /// Splits `runs` into its roles: a metric is a column whose name is a metric's
    /// (`sweep::metrics::Metric`), a parameter any other column that is not fixed.
    pub fn of(runs: &DataFrame) -> PolarsResult<RunsTable> {
        let run_id = runs
            .column(RUN_ID)?
            .u64()?
            .iter()
            .map(|v| v.unwrap_or(u64::MAX))
            .collect();
        let status: Vec<Option<String>> = runs
            .column(STATUS)?
            .str()?
            .iter()
            .map(|s| s.map(str::to_string))
            .collect();
        let ok = status
            .iter()
            .map(|s| s.as_deref() == Some(STATUS_OK))
            .collect();
        let reason = match runs.column(ERROR) {
            Ok(c) => c.str()?.iter().map(|v| v.map(str::to_string)).collect(),
            Err(_) => vec![None; runs.height()],
        };
        let mut table = RunsTable {
            run_id,
            status,
            ok,
            reason,
            parameters: Vec::new(),
            metrics: Vec::new(),
            motion: None,
        };
        for column in runs.columns() {
            let name = column.name().as_str();
            if [RUN_ID, STATUS, ERROR].contains(&name) || BOOKKEEPING.contains(&name) {
                continue;
            }
            let Some(values) = values_of(column) else {
                continue;
            };
            let named = NamedColumn {
                name: name.to_string(),
                values,
            };
            if name == MOTION {
                table.motion = Some(named);
            } else if Metric::parse(name).is_some() && matches!(named.values, Values::Number(_)) {
                table.metrics.push(named);
            } else {
                table.parameters.push(named);
            }
        }
        Ok(table)
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.run_id.len()
    }

    /// Whether the table has no runs.
    pub fn is_empty(&self) -> bool {
        self.run_id.is_empty()
    }

    /// Runs that failed.
    pub fn failed(&self) -> usize {
        self.ok.iter().filter(|ok| !**ok).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_split_by_role() {
        let df = df!(
            "run_id" => [0u64, 1, 2],
            "status" => ["ok", "failed", "ok"],
            "error" => [None, Some("time limit"), None],
            "seed" => [5u64, 6, 7],
            "release.spin_rate_rad_s" => [0.0, 0.5, 1.0],
            "parachute.aero.table" => ["a.csv", "b.csv", "a.csv"],
            "coning_period_s" => [Some(7.0), None, None],
            "t_end_s" => [Some(300.0), None, Some(310.0)],
            "motion" => [Some("coning"), None, Some("glide")],
            "steps" => [Some(10u64), None, Some(12)],
            "rhs_evaluations" => [Some(70u64), None, Some(80)]
        )
        .unwrap();
        let t = RunsTable::of(&df).unwrap();
        assert_eq!(t.run_id, [0, 1, 2]);
        assert_eq!(t.ok, [true, false, true]);
        assert_eq!(t.failed(), 1);
        assert_eq!(t.reason[1].as_deref(), Some("time limit"));
        let names = |c: &[NamedColumn]| c.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
        assert_eq!(
            names(&t.parameters),
            ["release.spin_rate_rad_s", "parachute.aero.table"]
        );
        assert_eq!(names(&t.metrics), ["coning_period_s", "t_end_s"]);
        assert_eq!(
            t.metrics[0].values,
            Values::Number(vec![Some(7.0), None, None])
        );
        assert!(matches!(
            t.motion.as_ref().map(|m| &m.values),
            Some(Values::Text(_))
        ));
    }
}
