//! Times a polynomial chaos fit and its bootstrap on a ten-input function with interactions
//! and a little noise (the shape of the hemisphere metrics): `cargo run --release -p surrogate
//! --example pce_timing -- RUNS`.

use std::time::Instant;
use surrogate::{ChaosSettings, Family};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(800, |a| a.parse().expect("RUNS"));
    let d = 10;
    let xi: Vec<Vec<f64>> = design::lhs(n, d, 3)
        .expect("a design")
        .into_iter()
        .map(|u| u.iter().map(|u| 2.0 * u - 1.0).collect())
        .collect();
    let y: Vec<f64> = xi
        .iter()
        .enumerate()
        .map(|(i, x)| {
            (2.0 * x[0]).sin() * (1.0 + x[5])
                + 0.5 * (x[2] * x[5]).exp()
                + x[3] * x[3] * x[7]
                + 0.3 * x[1]
                + 0.02 * (((i * 7919) % 101) as f64 / 50.0 - 1.0)
        })
        .collect();
    let settings = ChaosSettings::new(vec![Family::Legendre; d]);
    let start = Instant::now();
    let expansion = settings.fit(&xi, &y).expect("a fit");
    let fitted = start.elapsed();
    let weights: Vec<Vec<f64>> = (0..100)
        .map(|r| (0..n).map(|i| ((i * 31 + r * 17) % 3) as f64).collect())
        .collect();
    let start = Instant::now();
    let spread = expansion.bootstrap(&xi, &y, &weights);
    println!(
        "n = {n}: fit {fitted:.2?} (degree {}, {} terms, LOO {:.4}), bootstrap of 100 {:.2?} ({} used)",
        expansion.degree(),
        expansion.terms().len(),
        expansion.loo_error(),
        start.elapsed(),
        spread.resamples
    );
}
