//! Prints the points and outputs of the polynomial chaos reference test, one run per line
//! (`xi1,xi2,xi3,y`): x1 and x3 uniform on [-1, 1] (Legendre), x2 standard normal (Hermite),
//! 80 Latin-hypercube runs, y = sin(pi x1) exp(0.3 x2) + 2 x3^2 + x1 x3. `scripts/chaospy-
//! reference.py` fits chaospy's expansion of total degree 4 to them and prints the
//! coefficients' indices and the LAR order that `pce.rs`'s tests compare against.
//!
//! Usage: `cargo run -q -p surrogate --example chaos_reference_points | python3
//! scripts/chaospy-reference.py`

fn main() {
    for (x1, x2, x3, y) in reference_points() {
        // {:e} prints the shortest text that parses back to the same f64.
        println!("{x1:e},{x2:e},{x3:e},{y:e}");
    }
}

/// The reference runs (the tests of `pce.rs` include this file and call it).
pub fn reference_points() -> Vec<(f64, f64, f64, f64)> {
    design::lhs(80, 3, 17)
        .expect("a valid design")
        .into_iter()
        .map(|u| {
            let (x1, x2, x3) = (
                2.0 * u[0] - 1.0,
                design::normal_quantile(u[1]),
                2.0 * u[2] - 1.0,
            );
            let y = model(x1, x2, x3);
            (x1, x2, x3, y)
        })
        .collect()
}

fn model(x1: f64, x2: f64, x3: f64) -> f64 {
    (std::f64::consts::PI * x1).sin() * (0.3 * x2).exp() + 2.0 * x3 * x3 + x1 * x3
}
