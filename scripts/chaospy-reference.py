#!/usr/bin/env python3
"""Reference numbers for chutesweep's polynomial chaos expansion (crates/surrogate/src/pce.rs),
from chaospy and scikit-learn on the very runs our tests use:

    cargo run -q -p surrogate --example chaos_reference_points | python3 scripts/chaospy-reference.py

reads `xi1,xi2,xi3,y` lines (x1, x3 uniform on [-1, 1], x2 standard normal) and prints

1. the orthonormal polynomials' values at the first run (chaospy.generate_expansion(...,
   normed=True): Legendre and Hermite normalised for the distributions, as ours);
2. the Sobol' indices of the least-squares fit of the total-degree-4 basis (chaospy.fit_regression,
   then chaospy.Sens_m, Sens_t, Sens_m2, computed from the polynomial by chaospy itself);
3. the order in which least-angle regression (sklearn.linear_model.lars_path, method "lar",
   on the centred, unit-norm candidate columns, the constant excluded) brings the first ten
   terms in, as multi-indices.

The constants in pce.rs (`CHAOSPY_*`, `LARS_ORDER`) were made with chaospy 4.3.21, numpoly
1.3.9, scikit-learn 1.9.1, NumPy 2.4.6, Python 3.11 (`pip install chaospy==4.3.21
scikit-learn==1.9.1`).
"""
import sys
from importlib.metadata import version

import chaospy
import numpy as np
from sklearn.linear_model import lars_path

DEGREE = 4


def main():
    rows = np.array([[float(v) for v in line.split(",")] for line in sys.stdin if line.strip()])
    xi, y = rows[:, :3].T, rows[:, 3]
    joint = chaospy.J(chaospy.Uniform(-1, 1), chaospy.Normal(0, 1), chaospy.Uniform(-1, 1))
    expansion, norms = chaospy.generate_expansion(DEGREE, joint, normed=True, retall=True)
    # Each orthonormal polynomial's multi-index: the exponent of its term of highest degree.
    exponents = [max(p.exponents.tolist(), key=sum) for p in expansion]
    print(f"// chaospy {version('chaospy')}, numpoly {version('numpoly')}, "
          f"scikit-learn {version('scikit-learn')}, NumPy {np.__version__}: {y.size} runs")
    values = expansion(*xi[:, :1])[:, 0]
    print("// (multi-index, value of the orthonormal polynomial at run 0)")
    for alpha, v in zip(exponents, values):
        print(f"([{alpha[0]}, {alpha[1]}, {alpha[2]}], {float(v)!r}),")

    model = chaospy.fit_regression(expansion, xi, y)
    s1, st, s2 = chaospy.Sens_m(model, joint), chaospy.Sens_t(model, joint), chaospy.Sens_m2(model, joint)
    print("// S1, ST per input; S2 per pair (0, 1), (0, 2), (1, 2)")
    print("[" + ", ".join(repr(float(v)) for v in s1) + "],")
    print("[" + ", ".join(repr(float(v)) for v in st) + "],")
    print("[" + ", ".join(repr(float(s2[i, j])) for i, j in [(0, 1), (0, 2), (1, 2)]) + "],")

    candidates = expansion(*xi).T[:, 1:]
    centred = candidates - candidates.mean(axis=0)
    centred /= np.linalg.norm(centred, axis=0)
    _, active, _ = lars_path(centred, y - y.mean(), method="lar", max_iter=10)
    print("// LAR order of the first ten terms")
    for j in active[:10]:
        alpha = exponents[j + 1]
        print(f"[{alpha[0]}, {alpha[1]}, {alpha[2]}],")


if __name__ == "__main__":
    main()
