#!/usr/bin/env python3
"""SALib's Sobol' indices (first, total and second order) of model outputs read from stdin,
printed as the Rust constants that the estimators' tests compare against.

The outputs come from our own design, so SALib sees exactly the samples our estimators see:

    cargo run -q -p design --example saltelli_outputs -- 64 3 11 | python3 scripts/salib-reference.py 3

reads N (2D + 2) outputs in SALib's `calc_second_order=True` order and runs
`SALib.analyze.sobol.analyze(problem, Y, calc_second_order=True)`. Only the point estimates
(S1, ST, S2) are compared: the confidence intervals are bootstraps, ours drawn from our own
generator. The reference values in crates/design/src/sensitivity/mod.rs
(`SALIB_SECOND_ORDER_N64_SEED11`) were made with SALib 1.6.0, NumPy 2.4.6, Python 3.11
(`pip install SALib==1.6.0`).
"""
import sys
from importlib.metadata import version

import numpy as np
from SALib.analyze import sobol


def main():
    d = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    y = np.array([float(line) for line in sys.stdin if line.strip()])
    problem = {"num_vars": d, "names": [f"x{i + 1}" for i in range(d)], "bounds": [[0, 1]] * d}
    s = sobol.analyze(problem, y, calc_second_order=True, print_to_console=False, seed=1)
    print(f"// SALib {version('SALib')}, NumPy {np.__version__}: {y.size} outputs, d = {d}")
    print("// (S1, ST) per parameter")
    for s1, st in zip(s["S1"], s["ST"]):
        print(f"({float(s1)!r}, {float(st)!r}),")
    print("// S2 per pair i < j")
    for i in range(d):
        for j in range(i + 1, d):
            print(f"({i}, {j}, {float(s['S2'][i, j])!r}),")


if __name__ == "__main__":
    main()
