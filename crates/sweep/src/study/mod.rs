//! Study files: what to vary, how to sample it, what to measure.
//!
//! [`StudyFile`] is the file as written (serde, unknown keys rejected, errors with line and
//! column); [`Study::load`] checks everything before any run: the base case is valid, every
//! parameter path exists and has the right type, every range and sampler setting is
//! possible, and every file a run can use is read once into the study's input store. An
//! error here is the user's to fix ([`InputError`], exit code 2) and nothing has been written.
//!
//! One module a job: [`schema`] (the file as written), [`model`] (the case tree or the
//! Ishigami function), [`parameter`] (what is varied), [`sampler`] (sampler facts and rules),
//! `metric_choice`, `rows` (the `list` rows), [`sensitivity`] (which indices, and the rules of
//! their keys), [`apply`] (values into the case),
//! [`hashing`] (the study's identity), [`limits`] and [`names`].

pub mod apply;
pub mod hashing;
pub mod limits;
mod metric_choice;
pub mod model;
pub mod names;
pub mod parameter;
mod rows;
pub mod sampler;
pub mod schema;
pub mod sensitivity;

pub use limits::{MAX_RESAMPLES, MAX_RUNS};
pub use model::{prepare_model, StudyModel};
pub use names::{check_folder_name, folder_of};
pub use parameter::{Domain, ParamValue, Parameter, PARACHUTE_PATH};
pub use sampler::SamplerKind;
pub use schema::{
    DistributionKind, ParameterSpec, ReportKind, SensitivityMethod, StudyFile, StudySection,
};
pub use sensitivity::IndexKind;
pub use sim_core::InputError;

use crate::metrics::Metric;
use sim_core::inputs::InputFiles;
use sim_core::Problem;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An input error in `file` from a validator line "key.path: message".
pub(crate) fn err(file: &Path, message: impl fmt::Display) -> InputError {
    InputError::in_file(file, Problem::from_line(message.to_string()))
}

/// A study ready to plan.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file.
    pub file: PathBuf,
    /// Its folder (relative paths resolve here).
    pub dir: PathBuf,
    /// Its text, as read.
    pub text: String,
    /// SHA-256 of the text and of the prepared base case (so a changed parachute file counts).
    pub sha256: String,
    /// `[study]` as written.
    pub section: StudySection,
    /// The sampler in effect.
    pub sampler: SamplerKind,
    /// The model.
    pub model: StudyModel,
    /// Parameters, in file order.
    pub parameters: Vec<Parameter>,
    /// Metrics, in the order of their columns.
    pub metrics: Vec<Metric>,
    /// Rows of the `list` sampler.
    pub list_rows: Vec<Vec<ParamValue>>,
    /// Morris levels in effect.
    pub levels: usize,
    /// Every file a run can read, read once at load and frozen (shared by every run).
    pub files: Arc<InputFiles>,
}

impl Study {
    /// Reads and checks a study file.
    pub fn load(file: &Path) -> Result<Study, InputError> {
        if file.is_dir() {
            return Err(err(file, "is a directory; expected a study file (.toml)"));
        }
        // read_text: a non-UTF-8 file is reported with its line and column.
        let text = sim_core::files::read_text(file).map_err(|e| {
            InputError::new(format!("cannot read study file {}: {e}", file.display()))
        })?;
        Study::from_text(file, text)
    }

    /// Checks a study given as text (as if read from `file`).
    pub fn from_text(file: &Path, text: String) -> Result<Study, InputError> {
        let raw: StudyFile =
            toml::from_str(&text).map_err(|e| InputError::toml(file, &text, &e))?;
        let files = Arc::new(InputFiles::new());
        let dir = folder_of(file);
        let section = raw.study.clone();
        check_folder_name(file, "study.name", &section.name)?;
        let model = prepare_model(file, &dir, raw.case.clone(), &files)?;
        let metrics = metric_choice::choose_metrics(file, &section, &model)?;
        let mut parameters = Vec::new();
        for (i, spec) in raw.parameters.iter().enumerate() {
            let p = parameter::validate_parameter(file, &dir, &model, spec, i, &files)?;
            if parameters.iter().any(|q: &Parameter| q.path == p.path) {
                return Err(err(
                    file,
                    format!("parameter[{i}].path: {:?} is given twice", p.path),
                ));
            }
            parameters.push(p);
        }
        let sampler = SamplerKind::choose(file, &raw, &parameters)?;
        let levels = section.levels.unwrap_or(4);
        sampler::check_sampler(file, &section, sampler, &parameters, levels, &raw)?;
        sensitivity::check_sensitivity(file, &section, sampler, parameters.len())?;
        let list_rows = if sampler == SamplerKind::List {
            rows::list_rows(file, &dir, &section, &raw.rows, &parameters, &files)?
        } else {
            Vec::new()
        };
        if !(section.conf_level > 0.0 && section.conf_level < 1.0) {
            return Err(err(
                file,
                format!(
                    "study.conf_level: expected a probability in (0, 1), got {}",
                    section.conf_level
                ),
            ));
        }
        for (i, pair) in section.report_pairs.iter().enumerate() {
            for (j, name) in pair.iter().enumerate() {
                if !metrics.iter().any(|m| m.name() == name.as_str()) {
                    return Err(err(
                        file,
                        format!(
                            "study.report_pairs[{i}][{j}]: {name:?} is not one of the study's metrics ({})",
                            metrics.iter().map(|m| m.name().into_owned()).collect::<Vec<_>>().join(", ")
                        ),
                    ));
                }
            }
        }
        if section.report == ReportKind::Campaign {
            model::check_campaign(file, &section, &model)?;
        }
        if let Some([lo, hi]) = section.window_ft {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(err(
                    file,
                    format!("study.window_ft: expected [low, high] altitudes with low < high, got [{lo}, {hi}]"),
                ));
            }
        }
        // Every file a run can use is now in the store: freeze it, so no run reads the disk.
        files.freeze();
        let sha256 = hashing::study_hash(&text, model.base(), &files);
        Ok(Study {
            file: file.to_path_buf(),
            dir,
            text,
            sha256,
            section,
            sampler,
            model,
            parameters,
            metrics,
            list_rows,
            levels,
            files,
        })
    }

    /// The study's name.
    pub fn name(&self) -> &str {
        &self.section.name
    }

    /// Total runs the study plans (over all shards).
    pub fn planned_runs(&self) -> usize {
        let n = self.section.samples.unwrap_or(0);
        let d = self.parameters.len();
        match self.sampler {
            SamplerKind::Single => 1,
            SamplerKind::List => self.list_rows.len(),
            SamplerKind::Grid => self
                .parameters
                .iter()
                .map(|p| p.grid_len().unwrap_or(0))
                .product(),
            s => n * s.runs_per_sample_in(&self.section, d),
        }
    }

    /// What `sensitivity.parquet` holds for this study (`None`: no indices).
    pub fn index_kind(&self) -> Option<IndexKind> {
        IndexKind::of(self.sampler, &self.section)
    }
}
