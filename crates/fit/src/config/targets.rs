//! What a calibration aims at: targets (a measure and its goal), and the rule that turns an
//! achieved value into a residual.

use super::schema::Statistic;
use sweep::metrics::Metric;

/// What a target asks of its achieved value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// Within `tolerance` of the value.
    Value(f64),
    /// Between the bounds (either may be open).
    Bounds {
        /// At least this.
        at_least: Option<f64>,
        /// At most this.
        at_most: Option<f64>,
    },
}

impl Goal {
    /// The residual of `achieved` (before weight): (a - v) / tolerance for a value; the
    /// distance outside the bounds over the tolerance (0 inside) for bounds.
    pub fn residual(&self, achieved: f64, tolerance: f64) -> f64 {
        match *self {
            Goal::Value(v) => (achieved - v) / tolerance,
            Goal::Bounds { at_least, at_most } => {
                let below = at_least.map_or(0.0, |lo| (lo - achieved).max(0.0));
                let above = at_most.map_or(0.0, |hi| (achieved - hi).max(0.0));
                (above - below) / tolerance
            }
        }
    }

    /// Whether `achieved` meets the goal.
    pub fn met(&self, achieved: f64, tolerance: f64) -> bool {
        match *self {
            Goal::Value(v) => (achieved - v).abs() <= tolerance,
            Goal::Bounds { at_least, at_most } => {
                at_least.is_none_or(|lo| achieved >= lo) && at_most.is_none_or(|hi| achieved <= hi)
            }
        }
    }

    /// How it reads in reports: "7 +- 0.3", "<= 0.2", "in [0.65, 0.95]".
    pub fn describe(&self, tolerance: f64) -> String {
        match *self {
            Goal::Value(v) => format!("{v} +- {tolerance}"),
            Goal::Bounds {
                at_least: Some(lo),
                at_most: Some(hi),
            } => format!("in [{lo}, {hi}]"),
            Goal::Bounds {
                at_least: Some(lo),
                at_most: None,
            } => format!(">= {lo}"),
            Goal::Bounds {
                at_least: None,
                at_most: Some(hi),
            } => format!("<= {hi}"),
            Goal::Bounds { .. } => "any".into(),
        }
    }
}

/// One residual of the cost: its goal, tolerance and weight. Residual r = weight x
/// goal.residual(achieved, tolerance); the cost is the sum of r^2 (so a tolerance acts as one
/// standard deviation of the posterior's likelihood).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResidualRule {
    /// The goal.
    pub goal: Goal,
    /// The tolerance.
    pub tolerance: f64,
    /// The weight.
    pub weight: f64,
}

impl ResidualRule {
    /// The weighted residual of an achieved value.
    pub fn residual(&self, achieved: f64) -> f64 {
        self.weight * self.goal.residual(achieved, self.tolerance)
    }

    /// Whether the value meets the goal.
    pub fn met(&self, achieved: f64) -> bool {
        self.goal.met(achieved, self.tolerance)
    }
}

/// What a target measures, with its goal where the kind has one.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetKind {
    /// A per-run scalar of the sweep, combined over scenarios. The goal is `None` only in a
    /// twin experiment before its truth was simulated ([`super::Calibration::set_twin_targets`]).
    Scalar {
        /// The metric.
        metric: Metric,
        /// How scenarios combine.
        statistic: Statistic,
        /// What to reach.
        goal: Option<Goal>,
    },
    /// C_D,eff at altitudes: `[altitude_ft, value]`, averaged over scenarios.
    CdEff(Vec<[f64; 2]>),
    /// C_D,eff divided by its value at 150,000 ft (the report's Figure 7).
    CdEffRatio(Vec<[f64; 2]>),
}

/// A checked target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// What it measures and aims at.
    pub kind: TargetKind,
    /// Tolerance (per value).
    pub tolerance: f64,
    /// Weight.
    pub weight: f64,
}

/// The column name of a scalar measure: the metric's name for a mean, suffixed by the
/// statistic otherwise (`coning_period_s_spread`, `correlation_slope_pooled`).
pub fn scalar_column(metric: Metric, statistic: Statistic) -> String {
    match statistic {
        Statistic::Mean => metric.name().into_owned(),
        s => format!("{}_{}", metric.name(), s.name()),
    }
}

impl Target {
    /// Column names of the achieved values, one per residual.
    pub fn columns(&self) -> Vec<String> {
        match &self.kind {
            TargetKind::Scalar {
                metric, statistic, ..
            } => vec![scalar_column(*metric, *statistic)],
            TargetKind::CdEff(p) => p
                .iter()
                .map(|[h, _]| format!("cd_eff_at_{h:.0}_ft"))
                .collect(),
            TargetKind::CdEffRatio(p) => p
                .iter()
                .map(|[h, _]| format!("cd_eff_ratio_at_{h:.0}_ft"))
                .collect(),
        }
    }

    /// The goals, one per residual (`None` for a twin's target not yet simulated).
    pub fn goals(&self) -> Vec<Option<Goal>> {
        match &self.kind {
            TargetKind::Scalar { goal, .. } => vec![*goal],
            TargetKind::CdEff(p) | TargetKind::CdEffRatio(p) => {
                p.iter().map(|[_, v]| Some(Goal::Value(*v))).collect()
            }
        }
    }

    /// The residual rules, one per residual (`None` for a twin's target not yet simulated).
    pub fn rules(&self) -> Vec<Option<ResidualRule>> {
        self.goals()
            .into_iter()
            .map(|goal| {
                goal.map(|goal| ResidualRule {
                    goal,
                    tolerance: self.tolerance,
                    weight: self.weight,
                })
            })
            .collect()
    }

    /// The name of what is measured.
    pub fn metric_name(&self) -> String {
        match &self.kind {
            TargetKind::Scalar { metric, .. } => metric.name().into_owned(),
            TargetKind::CdEff(_) => "cd_eff".into(),
            TargetKind::CdEffRatio(_) => "cd_eff_ratio".into(),
        }
    }

    /// How scenarios combine, by name.
    pub fn statistic_name(&self) -> &'static str {
        match &self.kind {
            TargetKind::Scalar { statistic, .. } => statistic.name(),
            _ => Statistic::Mean.name(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residuals_are_tolerance_units_and_zero_inside_a_bound() {
        let value = ResidualRule {
            goal: Goal::Value(7.0),
            tolerance: 0.5,
            weight: 2.0,
        };
        assert_eq!(value.residual(8.0), 4.0);
        assert!(value.met(7.5) && !value.met(7.51));
        let bound = ResidualRule {
            goal: Goal::Bounds {
                at_least: Some(1.0),
                at_most: Some(2.0),
            },
            tolerance: 0.1,
            weight: 1.0,
        };
        assert_eq!(bound.residual(1.5), 0.0);
        assert!((bound.residual(2.2) - 2.0).abs() < 1e-12);
        assert!((bound.residual(0.9) + 1.0).abs() < 1e-12);
    }
}
