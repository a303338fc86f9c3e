#!/bin/bash
# Issue 7's time targets against this machine, from bench_simulation's medians.
#
#   bench/check_targets.sh [BENCH_SIMULATION]     (default: build-perf/bench_simulation)
#
# Targets (one 25 s p2p-T nominal run, one core): PC <= 12 ms, WC <= 9 ms, MC <= 9 ms.
# Prints one line per controller and exits 1 if any median is over its target. A timing on a
# shared machine is a sample, not a proof: re-run when a figure is near its target, and look at
# the load average printed first.
set -euo pipefail
bin=${1:-build-perf/bench_simulation}
[ -x "$bin" ] || { echo "check_targets: $bin: not an executable (build it: ninja -C build-perf bench_simulation)" >&2; exit 2; }
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
"$bin" --benchmark_filter='BM_Simulate/(PC|WC|MC)_p2pT_nominal' --benchmark_repetitions=5 \
       --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null |
  awk -F, '/_median"/ {
      name = $1; gsub(/"/, "", name); split(name, p, "[/_]"); c = p[3]
      ms = $3; unit = $5; if (unit == "us") ms /= 1000; if (unit == "ns") ms /= 1e6
      target = (c == "PC") ? 12 : 9
      ok = ms <= target; bad += !ok
      printf "%s  median %6.2f ms  target %2d ms  %s\n", c, ms, target, ok ? "met" : "MISSED"
    }
    END { exit bad > 0 }'
