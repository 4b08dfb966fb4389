//! Samplers: how the runs of a study are chosen (Dakota's "method", SALib's "sample"), the
//! facts every other module asks about them, and the rules a study file must follow for each.

use super::limits::{MAX_RESAMPLES, MAX_RUNS};
use super::parameter::{Domain, Parameter};
use super::schema::{StudyFile, StudySection};
use serde::Deserialize;
use sim_core::InputError;
use std::path::Path;

/// How the runs of a study are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SamplerKind {
    /// The case as written: one run.
    Single,
    /// Rows given in the file (`[[row]]`) or a CSV (`rows_file`).
    List,
    /// Full factorial of every parameter's values or steps.
    Grid,
    /// Monte Carlo.
    Random,
    /// Latin hypercube.
    Lhs,
    /// Saltelli pick-and-freeze on a scrambled Sobol sequence, N (d + 2) runs.
    Sobol,
    /// Morris elementary effects, `samples` trajectories of d + 1 runs.
    Morris,
}

impl SamplerKind {
    /// Every sampler, in documentation order.
    pub const ALL: [SamplerKind; 7] = [
        SamplerKind::Single,
        SamplerKind::List,
        SamplerKind::Grid,
        SamplerKind::Random,
        SamplerKind::Lhs,
        SamplerKind::Sobol,
        SamplerKind::Morris,
    ];

    /// The name used in study files.
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Single => "single",
            SamplerKind::List => "list",
            SamplerKind::Grid => "grid",
            SamplerKind::Random => "random",
            SamplerKind::Lhs => "lhs",
            SamplerKind::Sobol => "sobol",
            SamplerKind::Morris => "morris",
        }
    }

    /// Whether `study.samples` is required (and allowed).
    pub fn needs_samples(self) -> bool {
        matches!(
            self,
            SamplerKind::Random | SamplerKind::Lhs | SamplerKind::Sobol | SamplerKind::Morris
        )
    }

    /// Runs per sample with `d` parameters: N (d + 2) for Saltelli's design, r (d + 1) for
    /// Morris trajectories, one run per sample otherwise.
    pub fn runs_per_sample(self, d: usize) -> usize {
        match self {
            SamplerKind::Sobol => d + 2,
            SamplerKind::Morris => d + 1,
            _ => 1,
        }
    }

    /// Runs per sample of this sampler in a study whose `[study]` is `section`: as
    /// [`SamplerKind::runs_per_sample`], with 2d + 2 for Saltelli's second-order design.
    pub fn runs_per_sample_in(self, section: &StudySection, d: usize) -> usize {
        if self == SamplerKind::Sobol && section.second_order {
            2 * d + 2
        } else {
            self.runs_per_sample(d)
        }
    }

    /// Whether the sampler's own design yields sensitivity indices (`sensitivity.parquet`);
    /// `lhs` and `random` studies get them from a surrogate with `sensitivity = "pce"`.
    pub fn has_indices(self) -> bool {
        matches!(self, SamplerKind::Sobol | SamplerKind::Morris)
    }

    /// The sampler a study runs: the one it names, else `single` without parameters or
    /// `list` with rows.
    pub fn choose(
        file: &Path,
        raw: &StudyFile,
        parameters: &[Parameter],
    ) -> Result<SamplerKind, InputError> {
        let section = &raw.study;
        match (section.sampler, parameters.is_empty()) {
            (Some(s), _) => Ok(s),
            (None, true) => Ok(SamplerKind::Single),
            (None, false) if !raw.rows.is_empty() || section.rows_file.is_some() => {
                Ok(SamplerKind::List)
            }
            (None, false) => Err(InputError::at_key(
                file,
                "study.sampler",
                format!(
                    "the study has parameters, so choose a sampler: one of {}",
                    SamplerKind::ALL.map(SamplerKind::name).join(", ")
                ),
            )),
        }
    }
}

/// The rules of the sampler in effect: samples, parameters, levels, sizes.
pub fn check_sampler(
    file: &Path,
    section: &StudySection,
    sampler: SamplerKind,
    parameters: &[Parameter],
    levels: usize,
    raw: &StudyFile,
) -> Result<(), InputError> {
    let err = |key: &str, message: String| Err(InputError::at_key(file, key, message));
    let name = sampler.name();
    match (sampler.needs_samples(), section.samples) {
        (true, None) | (true, Some(0)) => {
            return err("study.samples", format!("sampler {name:?} needs `samples` >= 1"))
        }
        (false, Some(_)) => {
            return err(
                "study.samples",
                format!("not used by sampler {name:?}; remove it (samples apply to random, lhs, sobol and morris)"),
            )
        }
        _ => {}
    }
    if sampler != SamplerKind::Single && parameters.is_empty() {
        return err(
            "study.sampler",
            format!("{name:?} needs at least one [[parameter]]"),
        );
    }
    if sampler == SamplerKind::Single && !parameters.is_empty() {
        return err(
            "study.sampler",
            "\"single\" runs the case as written; remove the [[parameter]] tables or choose another sampler".into(),
        );
    }
    if sampler != SamplerKind::List && (!raw.rows.is_empty() || section.rows_file.is_some()) {
        return err(
            "row / study.rows_file",
            format!("only used by sampler \"list\", not {name:?}"),
        );
    }
    if section.levels.is_some() && sampler != SamplerKind::Morris {
        return err("study.levels", "only used by sampler \"morris\"".into());
    }
    for (i, p) in parameters.iter().enumerate() {
        if (p.domain == Domain::Listed) != (sampler == SamplerKind::List) {
            return err(
                &format!("parameter[{i}]"),
                if sampler == SamplerKind::List {
                    format!("({}) with sampler \"list\" a parameter gives only its `path`; its values come from the rows", p.path)
                } else {
                    format!("({}) give its values: `values = [...]`, `range = [low, high]`, or a distribution with `mean` and `std`", p.path)
                },
            );
        }
    }
    // Sampled designs hold d + 2 (sobol) or d + 1 (morris) runs per sample: a mistyped
    // `samples` must not overflow the count or plan centuries of runs. The Latin hypercube
    // is generated whole, so it has a smaller cap; the grid's own cap is below.
    if let Some(n) = section.samples.filter(|_| sampler.needs_samples()) {
        let per_sample = sampler.runs_per_sample_in(section, parameters.len());
        if n.checked_mul(per_sample).is_none_or(|t| t > MAX_RUNS) {
            return err(
                "study.samples",
                format!(
                    "{n} samples of sampler {name:?} make more than {MAX_RUNS} runs; expected at most {}",
                    MAX_RUNS / per_sample
                ),
            );
        }
        if sampler == SamplerKind::Lhs && n > super::limits::LHS_MAX_RUNS {
            return err("study.samples", super::limits::lhs_too_large(n));
        }
    }
    // The bootstrap of sensitivity intervals runs after every run is done: check its size
    // now, not after hours of runs (fewer than 2 gives no interval, a huge count never ends).
    if sampler.has_indices() && !(2..=MAX_RESAMPLES).contains(&section.num_resamples) {
        return err(
            "study.num_resamples",
            format!(
                "expected 2 to {MAX_RESAMPLES} bootstrap resamples, got {}",
                section.num_resamples
            ),
        );
    }
    match sampler {
        SamplerKind::Grid => {
            for (i, p) in parameters.iter().enumerate() {
                if p.grid_len().is_none() {
                    return err(
                        &format!("parameter[{i}]"),
                        format!(
                            "({}) a grid needs `values` or a `range` with `steps`",
                            p.path
                        ),
                    );
                }
            }
            let total = parameters
                .iter()
                .try_fold(1usize, |acc, p| acc.checked_mul(p.grid_len().unwrap_or(0)));
            if total.is_none_or(|t| t > MAX_RUNS) {
                return err(
                    "study",
                    format!(
                        "the grid has more than {MAX_RUNS} runs; expected fewer levels or steps"
                    ),
                );
            }
        }
        SamplerKind::Sobol => {
            let n = section.samples.unwrap_or(0);
            if !n.is_power_of_two() || n < 2 {
                return err(
                    "study.samples",
                    format!(
                        "sobol needs a power of two >= 2 base samples N (runs = N ({})); got {n}, nearest {}",
                        if section.second_order { "2d + 2" } else { "d + 2" },
                        n.next_power_of_two().max(2)
                    ),
                );
            }
        }
        SamplerKind::Morris => {
            if levels < 2 || levels % 2 == 1 {
                return err(
                    "study.levels",
                    format!("morris needs an even number of levels >= 2, got {levels}"),
                );
            }
            for (i, p) in parameters.iter().enumerate() {
                if let Domain::Continuous { range: None, .. } = p.domain {
                    return err(
                        &format!("parameter[{i}]"),
                        format!("({}) morris needs bounded parameters (`range` or `values`), not a normal/lognormal distribution", p.path),
                    );
                }
            }
        }
        _ => {}
    }
    for (i, p) in parameters.iter().enumerate() {
        if let Domain::Continuous { steps: Some(_), .. } = p.domain {
            if sampler != SamplerKind::Grid {
                return err(
                    &format!("parameter[{i}].steps"),
                    "only used by sampler \"grid\"".into(),
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use design::Distribution;

    fn raw(study: &str, rows: &str) -> StudyFile {
        toml::from_str(&format!(
            "[study]\nname = \"t\"\n{study}\n[case]\nx1 = 0.0\n{rows}"
        ))
        .unwrap()
    }

    fn uniform(path: &str, steps: Option<usize>) -> Parameter {
        Parameter {
            path: path.into(),
            domain: Domain::Continuous {
                distribution: Distribution::uniform(0.0, 1.0).unwrap(),
                range: Some([0.0, 1.0]),
                steps,
            },
            is_text: false,
            is_integer: false,
        }
    }

    fn check(study: &str, params: &[Parameter]) -> Result<(), String> {
        let r = raw(study, "");
        let sampler = r.study.sampler.unwrap_or(SamplerKind::Single);
        let levels = r.study.levels.unwrap_or(4);
        check_sampler(Path::new("s.toml"), &r.study, sampler, params, levels, &r)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn sampler_facts() {
        assert_eq!(SamplerKind::Sobol.runs_per_sample(5), 7);
        assert_eq!(SamplerKind::Morris.runs_per_sample(5), 6);
        assert_eq!(SamplerKind::Lhs.runs_per_sample(5), 1);
        assert!(SamplerKind::Morris.has_indices() && !SamplerKind::Grid.has_indices());
        assert!(SamplerKind::Random.needs_samples() && !SamplerKind::List.needs_samples());
    }

    #[test]
    fn samples_are_required_exactly_when_used() {
        let p = [uniform("x1", None)];
        let e = check("sampler = \"random\"", &p).unwrap_err();
        assert!(e.contains("study.samples") && e.contains(">= 1"), "{e}");
        let e = check("sampler = \"grid\"\nsamples = 4", &[uniform("x1", Some(3))]).unwrap_err();
        assert!(e.contains("not used by sampler \"grid\""), "{e}");
        assert!(check("sampler = \"random\"\nsamples = 4", &p).is_ok());
    }

    #[test]
    fn sobol_needs_a_power_of_two_and_sizes_are_capped() {
        let p = [uniform("x1", None), uniform("x2", None)];
        let e = check("sampler = \"sobol\"\nsamples = 100", &p).unwrap_err();
        assert!(e.contains("nearest 128"), "{e}");
        let e = check("sampler = \"sobol\"\nsamples = 1099511627776000", &p).unwrap_err();
        assert!(e.contains("more than"), "{e}");
        let e = check("sampler = \"sobol\"\nsamples = 64\nnum_resamples = 1", &p).unwrap_err();
        assert!(e.contains("study.num_resamples"), "{e}");
        assert!(check("sampler = \"sobol\"\nsamples = 64", &p).is_ok());
    }

    #[test]
    fn morris_levels_and_bounds() {
        let p = [uniform("x1", None)];
        let e = check("sampler = \"morris\"\nsamples = 4\nlevels = 3", &p).unwrap_err();
        assert!(e.contains("even number of levels"), "{e}");
        let e = check("sampler = \"lhs\"\nsamples = 4\nlevels = 4", &p).unwrap_err();
        assert!(e.contains("study.levels"), "{e}");
        let normal = Parameter {
            domain: Domain::Continuous {
                distribution: Distribution::normal(0.0, 1.0).unwrap(),
                range: None,
                steps: None,
            },
            ..uniform("x1", None)
        };
        let e = check("sampler = \"morris\"\nsamples = 4", &[normal]).unwrap_err();
        assert!(e.contains("bounded"), "{e}");
    }

    #[test]
    fn grids_need_levels_and_steps_only_for_grids() {
        let e = check("sampler = \"grid\"", &[uniform("x1", None)]).unwrap_err();
        assert!(e.contains("a grid needs"), "{e}");
        let e = check("sampler = \"lhs\"\nsamples = 4", &[uniform("x1", Some(3))]).unwrap_err();
        assert!(e.contains("parameter[0].steps"), "{e}");
        let e = check("sampler = \"single\"", &[uniform("x1", None)]).unwrap_err();
        assert!(e.contains("runs the case as written"), "{e}");
    }

    #[test]
    fn a_sampler_must_be_chosen_for_parameters() {
        let r = raw("", "");
        let e = SamplerKind::choose(Path::new("s.toml"), &r, &[uniform("x1", None)]).unwrap_err();
        assert!(
            e.to_string()
                .contains("choose a sampler: one of single, list"),
            "{e}"
        );
        let r = raw("", "[[row]]\nx1 = 0.5\n");
        assert_eq!(
            SamplerKind::choose(Path::new("s.toml"), &r, &[uniform("x1", None)]).unwrap(),
            SamplerKind::List
        );
    }
}
