//! Parameters: what a study varies. A `[[parameter]]` table is checked against the case (the
//! path exists and holds a number or a string; values, ranges and distributions are
//! possible) and becomes a [`Parameter`] whose [`Domain`] the designs sample.

use super::err;
use super::model::StudyModel;
use super::schema::{DistributionKind, ParameterSpec};
use crate::paths;
use design::Distribution;
use sim_core::aero::AeroData;
use sim_core::case::is_path_key;
use sim_core::inputs::InputFiles;
use sim_core::wind::TabulatedWind;
use sim_core::InputError;
use std::fmt;
use std::path::Path;
use toml::Value;

/// The path that sweeps whole parachute files.
pub const PARACHUTE_PATH: &str = "parachute";

/// Whether a parameter's string values are files (relative to the study file).
pub fn is_file_parameter(path: &str) -> bool {
    path == PARACHUTE_PATH || is_path_key(path)
}

/// A parameter value: a number or a string (e.g. a drag table file).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A number.
    Number(f64),
    /// A string.
    Text(String),
}

impl ParamValue {
    pub(super) fn from_toml(v: &Value) -> Option<Self> {
        match v {
            Value::Float(f) => Some(ParamValue::Number(*f)),
            Value::Integer(i) => Some(ParamValue::Number(*i as f64)),
            Value::String(s) => Some(ParamValue::Text(s.clone())),
            _ => None,
        }
    }

    /// As a number, if it is one.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            ParamValue::Number(v) => Some(*v),
            ParamValue::Text(_) => None,
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Number(v) => write!(f, "{v}"),
            ParamValue::Text(s) => write!(f, "{s}"),
        }
    }
}

/// Where a parameter's values come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// A finite list (a grid factor, or categorical when sampled).
    Values(Vec<ParamValue>),
    /// A continuous distribution, with the grid steps when it is bounded.
    Continuous {
        /// Inverse CDF source.
        distribution: Distribution,
        /// Bounds when the distribution has them.
        range: Option<[f64; 2]>,
        /// Grid points across the range.
        steps: Option<usize>,
    },
    /// Values come from the rows of a `list` study.
    Listed,
}

/// A validated parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Dotted path into the case.
    pub path: String,
    /// Its values.
    pub domain: Domain,
    /// Whether its column holds text.
    pub is_text: bool,
    /// The leaf was an integer in the case (values are rounded when written).
    pub is_integer: bool,
}

impl Parameter {
    /// The value at unit coordinate u in [0, 1] (inverse CDF, or a categorical pick).
    pub fn at_unit(&self, u: f64) -> Result<ParamValue, String> {
        match &self.domain {
            Domain::Listed => Err(format!("{}: values come from the list rows", self.path)),
            Domain::Values(values) => {
                let i = ((u * values.len() as f64) as usize).min(values.len() - 1);
                Ok(values[i].clone())
            }
            Domain::Continuous { distribution, .. } => distribution
                .quantile(u)
                .map(ParamValue::Number)
                .map_err(|e| e.to_string()),
        }
    }

    /// The value at a Morris level u in {0, 1/(p-1), ..., 1}: the ends of the range map to
    /// its bounds exactly (SALib scales Morris levels linearly onto the bounds).
    pub fn at_level(&self, u: f64) -> ParamValue {
        match &self.domain {
            Domain::Listed => ParamValue::Number(f64::NAN),
            Domain::Values(values) => {
                let i = (u * (values.len() - 1) as f64).round() as usize;
                values[i.min(values.len() - 1)].clone()
            }
            Domain::Continuous {
                distribution,
                range,
                ..
            } => {
                let [lo, hi] = range.unwrap_or([0.0, 1.0]);
                if matches!(distribution, Distribution::LogUniform { .. }) {
                    ParamValue::Number((lo.ln() + u * (hi.ln() - lo.ln())).exp())
                } else {
                    ParamValue::Number(lo + u * (hi - lo))
                }
            }
        }
    }

    /// The number of grid levels, without building them (a plan computes level i on demand).
    pub fn grid_len(&self) -> Option<usize> {
        match &self.domain {
            Domain::Values(v) => Some(v.len()),
            Domain::Continuous {
                range: Some(_),
                steps: Some(n),
                ..
            } => Some(*n),
            _ => None,
        }
    }

    /// Grid level `i` (0-based) of this parameter, of [`Parameter::grid_len`].
    pub fn grid_value(&self, i: usize) -> Option<ParamValue> {
        match &self.domain {
            Domain::Values(v) => v.get(i).cloned(),
            Domain::Continuous {
                distribution,
                range: Some([lo, hi]),
                steps: Some(n),
            } if i < *n => {
                let log = matches!(distribution, Distribution::LogUniform { .. });
                let f = if *n == 1 {
                    0.0
                } else {
                    i as f64 / (*n - 1) as f64
                };
                Some(ParamValue::Number(if log {
                    (lo.ln() + f * (hi.ln() - lo.ln())).exp()
                } else {
                    lo + f * (hi - lo)
                }))
            }
            _ => None,
        }
    }
}

/// Reads a file value of parameter `path` into `files`: a parachute file with its table, an
/// aerodynamic table, a wind table.
fn preload(path: &str, file: &Path, files: &InputFiles) -> Result<(), InputError> {
    if path == PARACHUTE_PATH {
        let tree = sim_core::case::load_parachute_value_with(file, files)?;
        if let Some(table) = tree
            .get("aero")
            .and_then(|a| a.get("table"))
            .and_then(Value::as_str)
        {
            files.get_or_parse(Path::new(table), AeroData::from_csv)?;
        }
    } else if path.ends_with("aero.table") {
        files.get_or_parse(file, AeroData::from_csv)?;
    } else if path.ends_with("wind.file") {
        files.get_or_parse(file, TabulatedWind::from_csv)?;
    }
    Ok(())
}

/// Reads the file a file-valued parameter (`parachute`, `...aero.table`, `wind.file`) names
/// in `value`, once, into `files`, so a run never meets a file that is missing or broken; the
/// same for a grid's `values` and a list's rows (`label` locates the value in messages).
/// File values stay as written (so tables do not depend on where the study lives); they
/// resolve against the study's folder when applied. Other values pass untouched.
pub(super) fn read_file_value(
    file: &Path,
    dir: &Path,
    label: &str,
    path: &str,
    value: &ParamValue,
    files: &InputFiles,
) -> Result<(), InputError> {
    let ParamValue::Text(s) = value else {
        return Ok(());
    };
    if !is_file_parameter(path) {
        return Ok(());
    }
    let resolved = dir.join(s);
    if !resolved.is_file() {
        return Err(err(
            file,
            format!(
                "{label}: file {} does not exist (paths are relative to the study file)",
                resolved.display()
            ),
        ));
    }
    preload(path, &resolved, files).map_err(|e| err(file, format!("{label}: {e}")))
}

/// Checks `[[parameter]]` number `i` against the case; file values are read (once, into
/// `files`) so a run never meets a file that is missing or broken.
pub fn validate_parameter(
    file: &Path,
    dir: &Path,
    model: &StudyModel,
    spec: &ParameterSpec,
    i: usize,
    files: &InputFiles,
) -> Result<Parameter, InputError> {
    let key = format!("parameter[{i}]");
    let base = model.base();
    // The whole parachute is swept by file: `path = "parachute"`, values = parachute files.
    let parachute_leaf = Value::String(String::new());
    let leaf = if spec.path == PARACHUTE_PATH && matches!(model, StudyModel::Simulation { .. }) {
        Some(&parachute_leaf)
    } else {
        paths::get(base, &spec.path)
    };
    let Some(leaf) = leaf else {
        let near = paths::nearest(base, &spec.path, 5);
        return Err(err(
            file,
            format!(
                "{key}.path: {:?} is not a sweepable path of the case; nearest valid paths: {} (run `sweep params {}` for all)",
                spec.path,
                near.join(", "),
                file.display()
            ),
        ));
    };
    let (is_text, is_integer) = match leaf {
        Value::String(_) => (true, false),
        Value::Float(_) => (false, false),
        Value::Integer(_) => (false, true),
        other => {
            return Err(err(
                file,
                format!(
                "{key}.path: {:?} holds a {} and cannot be swept; expected a number or string leaf",
                spec.path,
                other.type_str()
            ),
            ))
        }
    };
    let domain = match (&spec.values, spec.range, spec.distribution, spec.mean, spec.std) {
        (None, None, None, None, None) if spec.steps.is_none() => Domain::Listed,
        (Some(values), None, None, None, None) => {
            if values.is_empty() {
                return Err(err(file, format!("{key}.values: empty; give at least one value")));
            }
            let mut out = Vec::new();
            for (j, v) in values.iter().enumerate() {
                let parsed = ParamValue::from_toml(v);
                let ok = match &parsed {
                    Some(ParamValue::Text(_)) => is_text,
                    Some(ParamValue::Number(x)) => !is_text && x.is_finite(),
                    None => false,
                };
                if !ok {
                    return Err(err(
                        file,
                        format!(
                            "{key}.values[{j}]: expected {} for {:?}, got {v}",
                            if is_text { "a string" } else { "a finite number" },
                            spec.path
                        ),
                    ));
                }
                let value = parsed.expect("checked");
                read_file_value(file, dir, &format!("{key}.values[{j}]"), &spec.path, &value, files)?;
                out.push(value);
            }
            Domain::Values(out)
        }
        (None, _, _, _, _) if is_text => {
            return Err(err(
                file,
                format!("{key}: {:?} is a string; give its choices as `values = [...]`", spec.path),
            ))
        }
        (None, Some([lo, hi]), kind, None, None)
            if matches!(kind, None | Some(DistributionKind::Uniform) | Some(DistributionKind::Loguniform)) =>
        {
            if !(lo.is_finite() && hi.is_finite()) || lo >= hi {
                return Err(err(
                    file,
                    format!("{key}.range: [{lo}, {hi}] is empty or not finite; expected [low, high] with low < high"),
                ));
            }
            let distribution = if kind == Some(DistributionKind::Loguniform) {
                Distribution::loguniform(lo, hi)
            } else {
                Distribution::uniform(lo, hi)
            }
            .map_err(|e| err(file, format!("{key}: {e}")))?;
            if spec.steps == Some(0) {
                return Err(err(file, format!("{key}.steps: expected at least 1")));
            }
            Domain::Continuous {
                distribution,
                range: Some([lo, hi]),
                steps: spec.steps,
            }
        }
        (None, None, Some(kind @ (DistributionKind::Normal | DistributionKind::Lognormal)), Some(mean), Some(std)) => {
            if spec.steps.is_some() {
                return Err(err(file, format!("{key}.steps: only for a bounded `range`")));
            }
            let distribution = if kind == DistributionKind::Normal {
                Distribution::normal(mean, std)
            } else {
                Distribution::lognormal(mean, std)
            }
            .map_err(|e| err(file, format!("{key}: {e}")))?;
            Domain::Continuous {
                distribution,
                range: None,
                steps: None,
            }
        }
        _ => {
            return Err(err(
                file,
                format!(
                    "{key}: give exactly one of: `values = [...]`; `range = [low, high]` (with optional `steps`, `distribution = \"uniform\"` or \"loguniform\"); or `distribution = \"normal\"` or \"lognormal\" with `mean` and `std`"
                ),
            ))
        }
    };
    Ok(Parameter {
        path: spec.path.clone(),
        domain,
        is_text,
        is_integer,
    })
}
