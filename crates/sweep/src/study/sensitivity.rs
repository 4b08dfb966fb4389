//! Which sensitivity indices a study yields, and the rules of the `[study]` keys that choose
//! them: `second_order` (Saltelli's N (2d + 2) design, sampler `sobol`), `sensitivity =
//! "pce"` (a polynomial chaos surrogate of an `lhs` or `random` design) and its
//! `max_loo_error` and `pce_max_degree`.

use super::limits::{MAX_PAIR_SUMS, PCE_MAX_RESAMPLES, PCE_MAX_RUNS};
use super::sampler::SamplerKind;
use super::schema::{SensitivityMethod, StudySection};
use sim_core::InputError;
use std::path::Path;

/// The leave-one-out error above which a surrogate's indices are flagged (`max_loo_error`'s
/// default): more than 1 % of the metric's variance not predicted on runs left out of the
/// fit (UQLab's and OpenTURNS' examples call an expansion accurate below 1e-2). The variance
/// an expansion misses, a share e, can move an index S to anywhere in (sqrt(S) +- sqrt(e))^2
/// (docs/sensitivity.md): at e = 0.01, an S of 0.1 lies in [0.047, 0.17].
pub const DEFAULT_MAX_LOO_ERROR: f64 = 0.01;

/// Most polynomial degree `pce_max_degree` may ask for.
pub const MAX_PCE_DEGREE: usize = 30;

/// What `sensitivity.parquet` holds for a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IndexKind {
    /// Saltelli's first- and total-order estimators (sampler `sobol`).
    Sobol,
    /// The same with the second-order indices (`second_order = true`).
    SobolSecondOrder,
    /// Morris's measures (sampler `morris`).
    Morris,
    /// A polynomial chaos expansion's S1, ST and S2 (`sensitivity = "pce"`).
    Pce,
}

impl IndexKind {
    /// The kind of a study's indices, `None` when it has none.
    pub fn of(sampler: SamplerKind, section: &StudySection) -> Option<IndexKind> {
        match (sampler, section.sensitivity) {
            (SamplerKind::Sobol, _) if section.second_order => Some(IndexKind::SobolSecondOrder),
            (SamplerKind::Sobol, _) => Some(IndexKind::Sobol),
            (SamplerKind::Morris, _) => Some(IndexKind::Morris),
            (SamplerKind::Lhs | SamplerKind::Random, Some(SensitivityMethod::Pce)) => {
                Some(IndexKind::Pce)
            }
            _ => None,
        }
    }

    /// Whether the table has the pair rows and the `parameter_2`, `S2`, `S2_conf` columns.
    pub fn has_pairs(self) -> bool {
        matches!(self, IndexKind::SobolSecondOrder | IndexKind::Pce)
    }
}

/// The rules of the sensitivity keys for the sampler in effect (`d` parameters).
pub fn check_sensitivity(
    file: &Path,
    section: &StudySection,
    sampler: SamplerKind,
    d: usize,
) -> Result<(), InputError> {
    let err = |key: &str, message: String| Err(InputError::at_key(file, key, message));
    let name = sampler.name();
    let pce = section.sensitivity == Some(SensitivityMethod::Pce);
    if section.second_order {
        if sampler != SamplerKind::Sobol {
            let why = if pce {
                " (a \"pce\" study always gives S2: remove second_order)"
            } else {
                ""
            };
            return err(
                "study.second_order",
                format!("only used by sampler \"sobol\" (Saltelli's N (2d + 2) design), not {name:?}{why}"),
            );
        }
        if d < 2 {
            return err(
                "study.second_order",
                format!("second-order indices are of pairs of parameters; the study has {d}"),
            );
        }
        let pairs = d * (d - 1) / 2;
        if section.num_resamples.saturating_mul(pairs) > MAX_PAIR_SUMS {
            return err(
                "study.num_resamples",
                format!(
                    "{} resamples of {pairs} parameter pairs keep more than {MAX_PAIR_SUMS} bootstrap sums per metric; expected at most {}",
                    section.num_resamples,
                    MAX_PAIR_SUMS / pairs
                ),
            );
        }
    }
    if let Some(method) = section.sensitivity {
        if !matches!(sampler, SamplerKind::Lhs | SamplerKind::Random) {
            let own = if matches!(sampler, SamplerKind::Sobol | SamplerKind::Morris) {
                format!(
                    "; sampler {name:?} gets its indices from its own design: remove `sensitivity`"
                )
            } else {
                String::new()
            };
            return err(
                "study.sensitivity",
                format!(
                    "{:?} fits a surrogate to a sampled design: use sampler \"lhs\" or \"random\", not {name:?}{own}",
                    method.name()
                ),
            );
        }
        let runs = section.samples.unwrap_or(0);
        let needed = surrogate::ChaosSettings::min_runs(d);
        if runs < needed {
            return err(
                "study.samples",
                format!("a polynomial chaos expansion of {d} parameters needs at least 2 (d + 1) = {needed} runs, got {runs}"),
            );
        }
        if runs > PCE_MAX_RUNS {
            return err(
                "study.samples",
                format!("sensitivity = \"pce\" fits at most {PCE_MAX_RUNS} runs (in memory), got {runs}; for more, use sampler \"sobol\", whose estimators stream"),
            );
        }
        if !(2..=PCE_MAX_RESAMPLES).contains(&section.num_resamples) {
            return err(
                "study.num_resamples",
                format!(
                    "expected 2 to {PCE_MAX_RESAMPLES} bootstrap resamples for sensitivity = \"pce\" (each refits every metric's expansion), got {}",
                    section.num_resamples
                ),
            );
        }
    }
    for (key, given) in [
        ("study.max_loo_error", section.max_loo_error.is_some()),
        ("study.pce_max_degree", section.pce_max_degree.is_some()),
    ] {
        if given && !pce {
            return err(key, "only used with sensitivity = \"pce\"".into());
        }
    }
    if let Some(limit) = section.max_loo_error {
        if !(limit > 0.0 && limit <= 1.0) {
            return err(
                "study.max_loo_error",
                format!("expected a fraction of the variance in (0, 1], got {limit}"),
            );
        }
    }
    if let Some(degree) = section.pce_max_degree {
        if !(1..=MAX_PCE_DEGREE).contains(&degree) {
            return err(
                "study.pce_max_degree",
                format!("expected a degree from 1 to {MAX_PCE_DEGREE}, got {degree}"),
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::schema::StudyFile;

    fn check(study: &str, d: usize) -> Result<Option<IndexKind>, String> {
        let raw: StudyFile = toml::from_str(&format!(
            "[study]\nname = \"t\"\n{study}\n[case]\nx1 = 0.0\n"
        ))
        .unwrap();
        let sampler = raw.study.sampler.unwrap_or(SamplerKind::Single);
        check_sensitivity(Path::new("s.toml"), &raw.study, sampler, d)
            .map(|()| IndexKind::of(sampler, &raw.study))
            .map_err(|e| e.to_string())
    }

    #[test]
    fn kinds_follow_the_sampler_and_the_keys() {
        let sobol = "sampler = \"sobol\"\nsamples = 8";
        assert_eq!(check(sobol, 3), Ok(Some(IndexKind::Sobol)));
        let second = format!("{sobol}\nsecond_order = true");
        assert_eq!(check(&second, 3), Ok(Some(IndexKind::SobolSecondOrder)));
        let pce = "sampler = \"lhs\"\nsamples = 100\nsensitivity = \"pce\"";
        assert_eq!(check(pce, 3), Ok(Some(IndexKind::Pce)));
        assert_eq!(check("sampler = \"lhs\"\nsamples = 100", 3), Ok(None));
        assert!(IndexKind::Pce.has_pairs() && !IndexKind::Sobol.has_pairs());
    }

    #[test]
    fn misplaced_keys_are_named() {
        let e = check("sampler = \"lhs\"\nsamples = 100\nsecond_order = true", 3).unwrap_err();
        assert!(
            e.contains("study.second_order") && e.contains("only used by sampler \"sobol\""),
            "{e}"
        );
        let e = check("sampler = \"grid\"\nsensitivity = \"pce\"", 3).unwrap_err();
        assert!(
            e.contains("study.sensitivity") && e.contains("\"lhs\" or \"random\""),
            "{e}"
        );
        let e = check("sampler = \"sobol\"\nsamples = 8\nsensitivity = \"pce\"", 3).unwrap_err();
        assert!(e.contains("remove `sensitivity`"), "{e}");
        let e = check("sampler = \"lhs\"\nsamples = 100\nmax_loo_error = 0.1", 3).unwrap_err();
        assert!(
            e.contains("study.max_loo_error") && e.contains("only used with"),
            "{e}"
        );
        let e = check("sampler = \"sobol\"\nsamples = 8\nsecond_order = true", 1).unwrap_err();
        assert!(e.contains("pairs of parameters"), "{e}");
    }

    #[test]
    fn sizes_and_ranges_are_checked() {
        let pce = "sampler = \"random\"\nsensitivity = \"pce\"";
        let e = check(&format!("{pce}\nsamples = 7"), 3).unwrap_err();
        assert!(e.contains("at least 2 (d + 1) = 8 runs"), "{e}");
        let e = check(&format!("{pce}\nsamples = 20001"), 3).unwrap_err();
        assert!(e.contains("at most 20000 runs"), "{e}");
        let e = check(&format!("{pce}\nsamples = 100\nnum_resamples = 5000"), 3).unwrap_err();
        assert!(e.contains("study.num_resamples"), "{e}");
        let e = check(&format!("{pce}\nsamples = 100\nmax_loo_error = 0"), 3).unwrap_err();
        assert!(e.contains("(0, 1]"), "{e}");
        let e = check(&format!("{pce}\nsamples = 100\npce_max_degree = 31"), 3).unwrap_err();
        assert!(e.contains("1 to 30"), "{e}");
        let e = check(
            "sampler = \"sobol\"\nsamples = 8\nsecond_order = true\nnum_resamples = 100000",
            50,
        )
        .unwrap_err();
        assert!(
            e.contains("study.num_resamples") && e.contains("1225 parameter pairs"),
            "{e}"
        );
    }
}
