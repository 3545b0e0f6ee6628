#!/usr/bin/env bash
# `ddpp table2 --seeds 100 --threads 2` against the independent numpy implementation of the same
# 600 runs (benches/numpy/table2.py), measured side by side: the two whole processes run in
# turn, A B A B …, and the ratio B/A is taken pair by pair, so that a drift of the machine's
# speed during the measurement moves both alike. Prints each command's median wall time, the
# median of the pairwise ratios, and the load (uptime) before and after. Needs python3 with
# numpy (pip install numpy). Not part of the tests.
#
#   bash benches/table2-vs-numpy.sh            # 5 pairs after 1 warm-up pair
#   RUNS=9 SEEDS=100 bash benches/table2-vs-numpy.sh
#
# It first checks that both compute the same table (benches/numpy/compare.py: every median
# within 1e-6 relative), so the figure is never a ratio between two different computations.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-5}
SEEDS=${SEEDS:-100}
BIN=target/release/ddpp
[ -x "$BIN" ] || cargo build --release --bin ddpp
python3 -c 'import numpy' 2>/dev/null || { echo "numpy is missing: pip install numpy" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$BIN" table2 --seeds "$SEEDS" --threads 2 --json >"$tmp/ddpp.json"
python3 benches/numpy/table2.py --seeds "$SEEDS" --json >"$tmp/numpy.json"
python3 benches/numpy/compare.py "$tmp/ddpp.json" "$tmp/numpy.json" | tail -3

run_a() { "$BIN" table2 --seeds "$SEEDS" --threads 2 --json >/dev/null; }
run_b() { python3 benches/numpy/table2.py --seeds "$SEEDS" --json >/dev/null; }
wall() { local t0=$EPOCHREALTIME; "$@"; local t1=$EPOCHREALTIME; echo "$t0 $t1" | awk '{printf "%.6f\n", $2 - $1}'; }
median() { sort -g | awk '{v[NR] = $1} END {if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

echo "load before: $(uptime)"
run_a; run_b # warm-up pair (page cache, CPU frequency), not counted
: >"$tmp/a"; : >"$tmp/b"; : >"$tmp/ratio"
for _ in $(seq "$RUNS"); do
  a=$(wall run_a)
  b=$(wall run_b)
  echo "$a" >>"$tmp/a"
  echo "$b" >>"$tmp/b"
  awk -v a="$a" -v b="$b" 'BEGIN {printf "%.3f\n", b / a}' >>"$tmp/ratio"
done
echo "load after:  $(uptime)"
echo "A  ddpp table2 --seeds $SEEDS --threads 2:  median wall $(median <"$tmp/a") s  (runs: $(sort -g "$tmp/a" | tr '\n' ' '))"
echo "B  numpy table2.py --seeds $SEEDS:          median wall $(median <"$tmp/b") s  (runs: $(sort -g "$tmp/b" | tr '\n' ' '))"
echo "B / A, median of the $RUNS pairs: $(median <"$tmp/ratio")  (pairs: $(sort -g "$tmp/ratio" | tr '\n' ' '))"
