#!/bin/bash
# Interleaved A/B timing of Google Benchmark programs on a noisy shared machine.
#
#   bench/compare_bench.sh FILTER ROUNDS BENCH_A [BENCH_B ...]
#
# Each round runs every program once (3 repetitions, median kept), in turn, so a slow spell
# of the machine hits all of them alike; the report gives, per program and benchmark, the
# minimum and the median of the ROUNDS per-round medians, in the benchmark's time unit.
# Example: bench/compare_bench.sh 'nominal' 6 /tmp/before/bench_simulation build-perf/bench_simulation
set -euo pipefail
if [ $# -lt 3 ]; then sed -n 2,10p "$0"; exit 2; fi
filter=$1; rounds=$2; shift 2
out=$(mktemp); trap 'rm -f "$out"' EXIT
for _ in $(seq "$rounds"); do
  for b in "$@"; do
    "$b" --benchmark_filter="$filter" --benchmark_repetitions=3 \
         --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null |
      grep '_median"' | awk -F, -v b="$b" '{gsub(/"/, "", $1); print b, $1, $3}' >> "$out"
  done
done
sort -k2,2 -k1,1 -k3,3g "$out" | awk '
  { k = $2 " " $1; v[k] = v[k] " " $3 }
  END { for (k in v) { n = split(v[k], a, " "); split(k, kk, " ");
        printf "%-40s %-45s min %8.3f  median %8.3f  (n=%d)\n", kk[1], kk[2], a[1], a[int((n + 1) / 2)], n } }' | sort
