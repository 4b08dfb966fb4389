//! The report's data reduction over a campaign (Section III and Appendix B), run by run and
//! pooled per parachute and model: steady-state points and the correlation of Figs. 14 and
//! 15, the coning period and half-angle, and C_D,eff at 230,000 and 150,000 ft (Section I,
//! conclusion 5).
//!
//! Each run is rebuilt from the study and its row of `runs.parquet` (so the wind, parachute
//! and atmosphere are exactly those that ran) and reduced by `sim_core::analysis::Reduction`,
//! the reduction the per-run metrics use, with the same band (the study's `window_ft`, or the
//! whole run): the report's per-run numbers are the table's.
//!
//! The pooled correlation fits all of a parachute's points from all of its wind fields at
//! once, as Figs. 14 and 15 plot them.

use crate::load::Finished;
use sim_core::analysis::{self, Correlation, Reduction, SteadyStatePoint};
use sim_core::run::RunSpec;
use sim_core::wind::{TriangleWave, Wind};
use sim_core::{Column, Trajectory};
use sweep::case_run;
use sweep::error::Result;
use sweep::study::{ParamValue, Study};

/// The altitudes at which the report quotes C_D,eff (Section I, conclusion 5; ft).
pub const CD_EFF_ALTITUDES_FT: [f64; 2] = [230_000.0, 150_000.0];

/// The reference wind field for single-run figures (Figs. 4-11, 16): the 100 ft/s,
/// 20,000 ft sawtooth of the repository's single-run studies (the report does not say which
/// field its Figs. 8-11 show).
pub const REFERENCE_FIELD: (f64, f64) = (100.0, 20_000.0);

/// What the report publishes for a parachute (Section III table; Section II; Section I,
/// conclusion 5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Published {
    /// Least-squares slope of the correlation (Figs. 14, 15).
    pub slope: f64,
    /// Standard error of correlation S (ft).
    pub standard_error_ft: f64,
    /// Mean coning period over 240,000 to 150,000 ft (s), Section II.
    pub coning_period_s: Option<f64>,
    /// C_D,eff at 230,000 and 150,000 ft ("approximately 0.8 ... to 1.5").
    pub cd_eff: [Option<f64>; 2],
}

/// The report's numbers for a parachute named `name` ("dgb" or "disc-gap-band", or any name
/// containing "hemisphere", so a calibrated copy of the hemisphere file still matches).
pub fn published(name: &str) -> Option<Published> {
    let name = name.to_ascii_lowercase();
    if name == "dgb" || name.contains("disc-gap-band") || name.starts_with("dgb-") {
        Some(Published {
            slope: 1.00777,
            standard_error_ft: 47.0,
            coning_period_s: None,
            cd_eff: [None, None],
        })
    } else if name.contains("hemisphere") {
        Some(Published {
            slope: 0.94938,
            standard_error_ft: 161.0,
            coning_period_s: Some(7.0),
            cd_eff: [Some(0.8), Some(1.5)],
        })
    } else {
        None
    }
}

/// One reduced run.
#[derive(Debug, Clone)]
pub struct RunReduction {
    /// Its run_id in its folder.
    pub run_id: u64,
    /// Index of its folder in [`Campaign::sources`].
    pub source: usize,
    /// Parachute name (from its file).
    pub parachute: String,
    /// "point-mass" or "rigid-body".
    pub model: String,
    /// The wind field.
    pub wave: TriangleWave,
    /// The run as it ran.
    pub spec: RunSpec,
    /// Its 1-s trajectory.
    pub traj: Trajectory,
    /// Altitude band of the reduction [low, high] (ft).
    pub band_ft: [f64; 2],
    /// C_D,eff at [`CD_EFF_ALTITUDES_FT`], averaged over one coning period when coning.
    pub cd_eff: [Option<f64>; 2],
    /// `correlation_slope` of `runs.parquet`, to check the reduction against the metrics.
    pub table_slope: Option<f64>,
    /// The run's reduction: E1, E2, the coning period, Appendix B's mean error, the
    /// steady-state points and their correlation, motion, spreads and band statistics.
    pub reduction: Reduction,
}

impl RunReduction {
    /// Shear magnitude of the wind field, Vw / dh (1/s).
    pub fn shear_per_s(&self) -> f64 {
        self.wave.amplitude_fps / self.wave.half_period_ft()
    }

    /// A trajectory column.
    pub fn column(&self, c: Column) -> Vec<f64> {
        self.traj.column(c)
    }
}

/// A parachute and model, pooled over its wind fields.
#[derive(Debug, Clone)]
pub struct Group {
    /// Parachute name.
    pub parachute: String,
    /// Model name.
    pub model: String,
    /// Indices into [`Campaign::runs`], in run order.
    pub runs: Vec<usize>,
    /// The run of the reference field (or the first run).
    pub reference: usize,
    /// All steady-state points of all runs.
    pub points: Vec<SteadyStatePoint>,
    /// The pooled correlation.
    pub correlation: Option<Correlation>,
    /// Runs whose E2 shows coning.
    pub coning_runs: usize,
    /// Mean, smallest and largest coning period over the coning runs (s).
    pub coning_period_s: Option<[f64; 3]>,
    /// Mean half-angle over the runs (deg).
    pub half_angle_deg: Option<f64>,
    /// Mean C_D,eff at [`CD_EFF_ALTITUDES_FT`] over the runs.
    pub cd_eff: [Option<f64>; 2],
    /// The reference run again without spin (Fig. 6), for rigid bodies that spin.
    pub non_spinning: Option<Result<Trajectory, String>>,
    /// The report's numbers for this parachute.
    pub published: Option<Published>,
}

/// A folder that went into the campaign.
#[derive(Debug, Clone)]
pub struct Source {
    /// The folder.
    pub dir: std::path::PathBuf,
    /// The study's name.
    pub study_name: String,
    /// The study file it ran from.
    pub study_file: String,
    /// Its SHA-256 as recorded.
    pub study_sha256: String,
    /// Whether the study and its files are unchanged since the run.
    pub unchanged: bool,
    /// Runs in the folder.
    pub runs: usize,
    /// Runs that could not be reduced (failed, or without a trajectory), with the reason.
    pub skipped: Vec<(u64, String)>,
}

/// A reduced campaign: one or more folders.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// The folders, the report's own first.
    pub sources: Vec<Source>,
    /// Every reduced run.
    pub runs: Vec<RunReduction>,
    /// Per parachute and model, in order of first appearance.
    pub groups: Vec<Group>,
}

/// Mean of the finite values, None if there are none.
pub fn mean(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// Mean of the samples of `y` whose time lies within `window_s / 2` of `t_center_s` (all
/// samples at the nearest time when the window is zero); used to take the coning ripple out
/// of a fall rate before a constant-dynamic-pressure curve is drawn through it (Fig. 5).
pub fn time_window_mean(t_s: &[f64], y: &[f64], t_center_s: f64, window_s: f64) -> Option<f64> {
    let half = 0.5 * window_s.max(0.0);
    let inside = t_s
        .iter()
        .zip(y)
        .filter(|(t, _)| (**t - t_center_s).abs() <= half + 1e-9)
        .map(|(_, v)| *v);
    mean(inside).or_else(|| {
        let i = t_s
            .iter()
            .enumerate()
            .min_by(|a, b| {
                (a.1 - t_center_s)
                    .abs()
                    .total_cmp(&(b.1 - t_center_s).abs())
            })?
            .0;
        y.get(i).copied().filter(|v| v.is_finite())
    })
}

/// The values of one run's parameters, read from its row of `runs.parquet`.
fn row_values(study: &Study, finished: &Finished) -> Result<Vec<Vec<Option<ParamValue>>>> {
    let n = finished.runs.height();
    let mut rows = vec![Vec::with_capacity(study.parameters.len()); n];
    for p in &study.parameters {
        let missing = || {
            sweep::study::InputError::new(format!(
                "{}: runs.parquet has no column {:?} for parameter {:?}",
                finished.dir.display(),
                p.path,
                p.path
            ))
        };
        if p.is_text {
            let column = finished.text_column(&p.path).ok_or_else(missing)?;
            for (row, v) in rows.iter_mut().zip(column) {
                row.push(v.map(ParamValue::Text));
            }
        } else {
            let column = finished.number_column(&p.path).ok_or_else(missing)?;
            for (row, v) in rows.iter_mut().zip(column) {
                row.push(v.map(ParamValue::Number));
            }
        }
    }
    Ok(rows)
}

/// Rebuilds one run's specification from its parameter values (the one path of
/// [`sweep::case_run`]).
fn spec_of(study: &Study, values: &[ParamValue]) -> Result<RunSpec, String> {
    let case = study.case_for(values)?;
    case_run::spec_of(case, &study.dir, &study.files)
}

/// Reduces one run by the rules of [`Reduction`] (the same as the per-run metrics).
fn reduce_run(
    run_id: u64,
    source: usize,
    spec: RunSpec,
    traj: Trajectory,
    window_ft: Option<[f64; 2]>,
    table_slope: Option<f64>,
) -> Result<RunReduction, String> {
    let Wind::Triangle(wave) = spec.wind.clone() else {
        return Err("not a triangle wind".into());
    };
    let reduction = Reduction::of(&spec, &traj, window_ft).map_err(|e| e.to_string())?;
    // Figures draw the band the numbers use; without a window that is the whole descent.
    let h = traj.column(Column::HFt);
    let band_ft = window_ft.unwrap_or([
        h.iter().copied().fold(f64::INFINITY, f64::min),
        h.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    ]);
    let cd = reduction.cd_eff_at(&traj, &CD_EFF_ALTITUDES_FT);
    Ok(RunReduction {
        run_id,
        source,
        parachute: spec.parachute.name.clone(),
        model: spec.model.name().to_string(),
        wave,
        band_ft,
        cd_eff: [cd[0], cd[1]],
        table_slope,
        reduction,
        spec,
        traj,
    })
}

/// Reduces the runs of one finished campaign folder into `campaign`.
fn add_folder(campaign: &mut Campaign, finished: &Finished) -> Result<()> {
    let (study, unchanged) = finished.study()?;
    let trajectories = finished.all_trajectories()?;
    let values = row_values(&study, finished)?;
    let statuses = finished.statuses()?;
    let slopes = finished.number_column("correlation_slope");
    let source = campaign.sources.len();
    let mut skipped = Vec::new();
    for (row, (run_id, ok, reason)) in statuses.iter().enumerate() {
        if !ok {
            skipped.push((
                *run_id,
                format!("failed: {}", reason.clone().unwrap_or_default()),
            ));
            continue;
        }
        let Some(vals) = values[row].iter().cloned().collect::<Option<Vec<_>>>() else {
            skipped.push((*run_id, "a parameter value is missing".into()));
            continue;
        };
        let Some(traj) = trajectories.get(run_id) else {
            skipped.push((*run_id, "no trajectory in trajectories.parquet".into()));
            continue;
        };
        let spec = match spec_of(&study, &vals) {
            Ok(s) => s,
            Err(e) => {
                skipped.push((*run_id, format!("cannot rebuild the run: {e}")));
                continue;
            }
        };
        let table_slope = slopes.as_ref().and_then(|s| s[row]);
        match reduce_run(
            *run_id,
            source,
            spec,
            traj.clone(),
            study.section.window_ft,
            table_slope,
        ) {
            Ok(r) => campaign.runs.push(r),
            Err(e) => skipped.push((*run_id, format!("cannot reduce the run: {e}"))),
        }
    }
    campaign.sources.push(Source {
        dir: finished.dir.clone(),
        study_name: finished.manifest.study_name.clone(),
        study_file: finished.manifest.study_file.clone(),
        study_sha256: finished.manifest.study_sha256.clone(),
        unchanged,
        runs: statuses.len(),
        skipped,
    });
    Ok(())
}

/// Pools the runs of one parachute and model.
fn summarise(runs: &[RunReduction], parachute: &str, model: &str, members: Vec<usize>) -> Group {
    let reference = members
        .iter()
        .copied()
        .find(|&i| {
            let w = &runs[i].wave;
            w.amplitude_fps == REFERENCE_FIELD.0 && w.period_ft == REFERENCE_FIELD.1
        })
        .unwrap_or(members[0]);
    let points: Vec<SteadyStatePoint> = members
        .iter()
        .flat_map(|&i| runs[i].reduction.points.iter().copied())
        .collect();
    // The pooling fit's campaign targets use too (sim_core::analysis::campaign).
    let correlation =
        analysis::pooled_correlation(members.iter().map(|&i| &runs[i].reduction.points[..]));
    let periods: Vec<f64> = members
        .iter()
        .filter_map(|&i| runs[i].reduction.coning.as_ref().map(|c| c.period_s))
        .collect();
    let coning_period_s = mean(periods.iter().copied()).map(|m| {
        [
            m,
            periods.iter().copied().fold(f64::INFINITY, f64::min),
            periods.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ]
    });
    let cd = |k: usize| mean(members.iter().filter_map(|&i| runs[i].cd_eff[k]));
    Group {
        parachute: parachute.to_string(),
        model: model.to_string(),
        reference,
        points,
        correlation,
        coning_runs: periods.len(),
        coning_period_s,
        half_angle_deg: mean(
            members
                .iter()
                .filter_map(|&i| runs[i].reduction.stats.mean_tilt_deg),
        ),
        cd_eff: [cd(0), cd(1)],
        non_spinning: None,
        published: published(parachute),
        runs: members,
    }
}

/// The reference run of a spinning rigid body again, with no spin (the report's Fig. 6:
/// "computer runs on a nonspinning (and therefore nonoscillating) parachute").
fn non_spinning_twin(run: &RunReduction) -> Option<Result<Trajectory, String>> {
    if run.model != "rigid-body" || run.spec.release.spin_rate_rad_s == 0.0 {
        return None;
    }
    let mut spec = run.spec.clone();
    spec.release.spin_rate_rad_s = 0.0;
    Some(case_run::simulate_caught(&spec).map(|r| r.trajectory))
}

/// Reduces the folders (each a finished campaign study) into one campaign.
pub fn reduce(folders: &[Finished]) -> Result<Campaign> {
    let mut campaign = Campaign {
        sources: Vec::new(),
        runs: Vec::new(),
        groups: Vec::new(),
    };
    for f in folders {
        add_folder(&mut campaign, f)?;
    }
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in &campaign.runs {
        let key = (r.parachute.clone(), r.model.clone());
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    for (parachute, model) in keys {
        let members: Vec<usize> = (0..campaign.runs.len())
            .filter(|&i| campaign.runs[i].parachute == parachute && campaign.runs[i].model == model)
            .collect();
        let mut group = summarise(&campaign.runs, &parachute, &model, members);
        group.non_spinning = non_spinning_twin(&campaign.runs[group.reference]);
        campaign.groups.push(group);
    }
    Ok(campaign)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_numbers_follow_the_parachute_name() {
        assert_eq!(published("dgb").map(|p| p.slope), Some(1.00777));
        assert_eq!(
            published("hemisphere-calibrated").map(|p| p.standard_error_ft),
            Some(161.0)
        );
        assert!(published("ringsail").is_none());
    }

    #[test]
    fn window_means_take_out_a_ripple() {
        let t: Vec<f64> = (0..=100).map(f64::from).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 5.0 + (2.0 * std::f64::consts::PI * t / 7.0).sin())
            .collect();
        // 7 samples over one period (t = 47..53) cancel the sinusoid to within 0.1.
        let m = time_window_mean(&t, &y, 50.0, 6.0).unwrap();
        assert!((m - 5.0).abs() < 0.1, "{m}");
        assert_eq!(time_window_mean(&t, &y, 50.0, 0.0), Some(y[50]));
        assert_eq!(mean([f64::NAN, 1.0, 3.0]), Some(2.0));
        assert_eq!(mean([]), None);
    }
}
