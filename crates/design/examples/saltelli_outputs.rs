//! Prints the Ishigami outputs (a = 7, b = 0.1) of a second-order Saltelli design, one per
//! line, in the design's row order: the input of `scripts/salib-reference.py`, which computes
//! SALib's indices of the same outputs for the reference values of the estimators' tests.
//!
//! Usage: `cargo run -q -p design --example saltelli_outputs -- N D SEED | python3
//! scripts/salib-reference.py D` (defaults: N = 64, D = 3, SEED = 11; the Ishigami function
//! reads the first, middle and last coordinates when D > 3).

use design::ishigami::{ishigami_unit, ISHIGAMI_A, ISHIGAMI_B};
use design::{saltelli_of, SaltelliOrder};

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("N D SEED as whole numbers"))
        .collect();
    let (n, d, seed) = match args[..] {
        [] => (64, 3, 11),
        [n, d, seed] => (n as usize, d as usize, seed),
        _ => panic!("usage: saltelli_outputs [N D SEED]"),
    };
    for u in saltelli_of(n, d, seed, SaltelliOrder::Second).expect("a valid design") {
        let x = [u[0], u[d / 2], u[d - 1]];
        // {:e} prints the shortest text that parses back to the same f64.
        println!("{:e}", ishigami_unit(&x, ISHIGAMI_A, ISHIGAMI_B));
    }
}
