//! The probability that a point gives a defined result (the runs finish and every target
//! value is defined), from points labelled feasible or not: Kriging of the labels +1 and -1,
//! read as P(feasible) = Phi(mean / sd). A least-squares classifier of the kind Bayesian
//! optimisation uses for unknown constraints; it steers a search away from failures without
//! putting made-up values into the models of the targets.

use crate::{Hyper, Kriging, KrigingConfig, SurrogateError};

/// A fitted feasibility model.
#[derive(Debug, Clone)]
pub struct Feasibility {
    labels: Labels,
}

#[derive(Debug, Clone)]
enum Labels {
    /// Every point had the same outcome.
    All(bool),
    /// Kriging of +1 (feasible) and -1.
    Mixed(Kriging),
}

impl Feasibility {
    /// Fits the labels `feasible` of points `x` (each in [0, 1]^d).
    pub fn fit(
        config: &KrigingConfig,
        x: &[Vec<f64>],
        feasible: &[bool],
        start: Option<&Hyper>,
    ) -> Result<Feasibility, SurrogateError> {
        if feasible.is_empty() {
            return Err(SurrogateError::TooFewPoints { have: 0, need: 1 });
        }
        if feasible.iter().all(|f| *f == feasible[0]) {
            return Ok(Feasibility {
                labels: Labels::All(feasible[0]),
            });
        }
        let y: Vec<f64> = feasible
            .iter()
            .map(|f| if *f { 1.0 } else { -1.0 })
            .collect();
        Ok(Feasibility {
            labels: Labels::Mixed(config.fit(x, &y, start)?),
        })
    }

    /// P(feasible) at each point.
    pub fn probability(&self, x: &[Vec<f64>]) -> Result<Vec<f64>, SurrogateError> {
        match &self.labels {
            Labels::All(f) => Ok(vec![if *f { 1.0 } else { 0.0 }; x.len()]),
            Labels::Mixed(model) => Ok(model
                .predict(x)?
                .into_iter()
                .map(|(m, v)| {
                    let sd = v.max(0.0).sqrt().max(1e-9);
                    design::normal_cdf(m / sd)
                })
                .collect()),
        }
    }

    /// The labels' model's hyper-parameters (none when every point had the same outcome).
    pub fn hyper(&self) -> Option<Hyper> {
        match &self.labels {
            Labels::All(_) => None,
            Labels::Mixed(m) => m.hyper(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_region_of_failures_has_a_low_probability() {
        // Feasible where x < 0.6 (a canopy that cones), failed beyond.
        let x: Vec<Vec<f64>> = (0..20).map(|i| vec![i as f64 / 19.0]).collect();
        let feasible: Vec<bool> = x.iter().map(|p| p[0] < 0.6).collect();
        let model = Feasibility::fit(&KrigingConfig::default(), &x, &feasible, None).unwrap();
        let p = model
            .probability(&[vec![0.2], vec![0.45], vec![0.8], vec![0.97]])
            .unwrap();
        assert!(p[0] > 0.9 && p[1] > 0.9, "{p:?}");
        assert!(p[2] < 0.1 && p[3] < 0.1, "{p:?}");
    }

    #[test]
    fn one_outcome_everywhere_is_certain() {
        let x = vec![vec![0.1], vec![0.5]];
        let all = Feasibility::fit(&KrigingConfig::default(), &x, &[true, true], None).unwrap();
        assert_eq!(all.probability(&[vec![0.9]]).unwrap(), vec![1.0]);
        let none = Feasibility::fit(&KrigingConfig::default(), &x, &[false, false], None).unwrap();
        assert_eq!(none.probability(&[vec![0.9]]).unwrap(), vec![0.0]);
    }
}
