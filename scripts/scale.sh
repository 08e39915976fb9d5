#!/usr/bin/env bash
# The scale table of docs/scale.md: house, one training epoch, graph build and one plan at
# 1 000 and 10 000 frames, each timed with /usr/bin/time -v (wall seconds, peak RSS).
# Usage: scripts/scale.sh [OUT, default out/scale] [frame counts…, default 1000 10000]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/scale}
shift || true
counts=("$@")
[ ${#counts[@]} -eq 0 ] && counts=(1000 10000)
command -v /usr/bin/time >/dev/null || apt-get install -y -qq time >/dev/null
bin=./build/latentmap
mkdir -p "$out"
measure() {  # measure NAME COMMAND…: one table row from /usr/bin/time -v
  local name=$1; shift
  /usr/bin/time -v "$@" >"$out/$name.log" 2>"$out/$name.time" || { cat "$out/$name.log" "$out/$name.time"; exit 1; }
  local wall rss
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$out/$name.time")
  rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.0f", $2 / 1024}' "$out/$name.time")
  echo "| $name | $wall | $rss MB |"
}
echo "| step | wall (m:ss) | peak memory |"
echo "|---|---|---|"
for n in "${counts[@]}"; do
  rm -rf "$out/house-$n" "$out/run-$n"
  measure "house-$n" $bin house --frames "$n" --out "$out/house-$n"
  measure "train-1-epoch-$n" $bin train --data "$out/house-$n" --out "$out/run-$n" --epochs 1
  half=$((n / 2))
  # First graph plan: encodes every frame, builds the k-NN graph (cached in the run folder).
  measure "graph-build-$n" $bin plan --run "$out/run-$n" --from 1 --to "$half" --method graph
  grep -h "graph:.*edges in" "$out/graph-build-$n.log" "$out/graph-build-$n.time" | sed 's/^/    /' >&2 || true
  # One plan with the graph cached: load + encode, Dijkstra, matching, ideal route, metrics.
  measure "plan-graph-$n" $bin plan --run "$out/run-$n" --from 1 --to "$half" --method graph
  measure "plan-gd-energy-$n" $bin plan --run "$out/run-$n" --from 1 --to "$half" --method gd-energy
done
