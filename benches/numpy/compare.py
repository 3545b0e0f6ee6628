#!/usr/bin/env python3
"""Compares two Table 2 JSON outputs (`ddpp table2 --json` and `table2.py --json`) cell by cell.

Usage: python3 compare.py DDPP.json NUMPY.json [--tolerance 1e-6]

For every (column, metric) it prints the relative difference of the medians, |a - b| / max(|a|, |b|)
(0 when both are 0), and, beside it, the width of the seeds' 10-90 % band relative to the median,
the yardstick for a statistical agreement. The exit status is 0 when every median agrees within
the tolerance, 1 otherwise.
"""

import argparse
import json
import sys


def relative(a, b):
    scale = max(abs(a), abs(b))
    return 0.0 if scale == 0.0 else abs(a - b) / scale


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("ddpp")
    ap.add_argument("numpy")
    ap.add_argument("--tolerance", type=float, default=1e-6)
    args = ap.parse_args()
    with open(args.ddpp) as f:
        a = json.load(f)
    with open(args.numpy) as f:
        b = json.load(f)
    if a["seeds"] != b["seeds"]:
        sys.exit(f"different seed counts: {a['seeds']} and {b['seeds']}")
    cells_b = {(r["column"], r["metric"]): r for r in b["rows"]}
    worst = (0.0, None)
    worst_band = (0.0, None)
    print(f"{'column':>8} {'metric':>6} {'ddpp median':>14} {'numpy median':>14} {'rel. diff':>10} {'band/median':>11}")
    bad = 0
    for r in a["rows"]:
        key = (r["column"], r["metric"])
        o = cells_b.get(key)
        if o is None:
            sys.exit(f"{key} missing from {args.numpy}")
        d = relative(r["median"], o["median"])
        d_band = max(relative(r["p10"], o["p10"]), relative(r["p90"], o["p90"]))
        band = (r["p90"] - r["p10"]) / r["median"] if r["median"] else 0.0
        flag = "" if d <= args.tolerance else "  <-- differs"
        bad += d > args.tolerance
        print(f"{key[0]:>8} {key[1]:>6} {r['median']:>14.8g} {o['median']:>14.8g} {d:>10.2e} {band:>11.3f}{flag}")
        if d >= worst[0]:
            worst = (d, key)
        if d_band >= worst_band[0]:
            worst_band = (d_band, key)
    print(f"\nlargest relative difference of the medians: {worst[0]:.2e} at {worst[1]}")
    print(f"largest relative difference of the 10 % and 90 % points: {worst_band[0]:.2e} at {worst_band[1]}")
    print(f"{len(a['rows']) - bad} of {len(a['rows'])} medians agree within {args.tolerance:g}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
