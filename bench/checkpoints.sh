#!/bin/bash
# What checkpoints cost a tuning: the same job run with a checkpoint after every batch
# (checkpoint_seconds = 0, the rule before 2026-12-25) and with the default (after the first
# batch, then every 2 s), interleaved ROUNDS times so a slow spell of the shared machine hits
# both alike. Prints one markdown row per run and the median wall-time ratio.
#
#   bench/checkpoints.sh QUADTUNE JOB.toml ROUNDS [OUT_DIR]
#
# Example: bench/checkpoints.sh build/quadtune data/jobs/auto-pc-p2p.toml 5
set -euo pipefail
if [ $# -lt 3 ]; then sed -n 2,9p "$0"; exit 2; fi
bin=$1; job=$2; rounds=$3; work=${4:-$(mktemp -d)}
mkdir -p "$work"
jobdir=$(cd "$(dirname "$job")" && pwd)
every="$jobdir/.checkpoints-every-batch.toml"
trap 'rm -f "$every"' EXIT
# The top-level key goes before the first table; the job's relative paths still resolve
# because the copy sits beside the original.
awk 'BEGIN { done = 0 } /^\[/ && !done { print "checkpoint_seconds = 0"; done = 1 } { print }' "$job" > "$every"
echo "| round | checkpoints | wall s | user s | sys s |"
echo "|---:|---|---:|---:|---:|"
ratios=()
for r in $(seq "$rounds"); do
  declare -A wall=()
  for variant in every default; do
    file=$job; [ $variant = every ] && file=$every
    out="$work/$variant-$r"; rm -rf "$out"
    /usr/bin/time -f "%e %U %S" -o "$work/time" "$bin" tune "$file" --threads 1 --quiet --out "$out" > /dev/null
    read -r e u s < "$work/time"
    label=$([ $variant = every ] && echo "every batch" || echo "default (2 s)")
    echo "| $r | $label | $e | $u | $s |"
    wall[$variant]=$e
  done
  ratios+=("$(python3 -c "print(${wall[default]} / ${wall[every]})")")
done
printf '%s\n' "${ratios[@]}" | sort -g | awk '{ a[NR] = $1 } END { printf "\nmedian wall-time ratio default / every batch: %.3f (n = %d)\n", a[int((NR + 1) / 2)], NR }'
