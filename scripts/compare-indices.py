#!/usr/bin/env python3
"""Compares the S1 and ST of two sensitivity tables metric by metric: a surrogate's
(sensitivity = "pce") against a Saltelli reference (sampler = "sobol"), as docs/performance.md
reports them.

    python3 scripts/compare-indices.py REFERENCE/sensitivity.parquet SURROGATE/sensitivity.parquet

For every metric and parameter it prints both estimates, their difference, and whether the
difference is within the reference's confidence half-width; per metric, the surrogate's
leave-one-out error, and whether the reference lies within the band that error allows,
(sqrt(S) +- sqrt(e))^2 widened by the reference's half-width (docs/sensitivity.md). Needs
pyarrow (`pip install pyarrow`).
"""
import sys

import pyarrow.parquet as pq


def rows(path):
    table = pq.read_table(path).to_pylist()
    return {(r["metric"], r["parameter"]): r for r in table if r.get("parameter_2") is None}


def main():
    reference, surrogate = rows(sys.argv[1]), rows(sys.argv[2])
    within = banded = total = 0
    print("| metric | parameter | S1 ref | S1 pce | ST ref | ST pce | within the ref's intervals | within the LOO band | pce LOO error |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key, ref in reference.items():
        sur = surrogate.get(key)
        if sur is None:
            continue
        ok, band = [], []
        e = sur.get("loo_error") or 0.0
        for name in ("S1", "ST"):
            difference = abs(sur[name] - ref[name])
            conf = ref[name + "_conf"]
            ok.append(difference <= conf)
            root = max(sur[name], 0.0) ** 0.5
            low, high = max(root - e ** 0.5, 0.0) ** 2, (root + e ** 0.5) ** 2
            band.append(low - conf <= ref[name] <= high + conf)
        within += sum(ok)
        banded += sum(band)
        total += len(ok)
        metric, parameter = key
        print(
            f"| {metric} | {parameter.split('.')[-1]} | {ref['S1']:.3f} +- {ref['S1_conf']:.3f} | {sur['S1']:.3f} "
            f"| {ref['ST']:.3f} +- {ref['ST_conf']:.3f} | {sur['ST']:.3f} | {'yes' if all(ok) else 'S1 ' * (not ok[0]) + 'ST' * (not ok[1])} "
            f"| {'yes' if all(band) else 'S1 ' * (not band[0]) + 'ST' * (not band[1])} "
            f"| {sur.get('loo_error', float('nan')):.3f} |"
        )
    print(f"\n{within} of {total} estimates within the reference's confidence half-widths; "
          f"{banded} of {total} within the band of the surrogate's LOO error")


if __name__ == "__main__":
    main()
