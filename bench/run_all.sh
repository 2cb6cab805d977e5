#!/usr/bin/env bash
# Run every benchmark (bench/bench_*.py) in turn with the repository's venv; each prints its own
# numbers and the ratio against a baseline it measures in the same run. Usage: bench/run_all.sh [NAME...]
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE "$repo/scripts/bootstrap_venv.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
names=("$@")
if [[ ${#names[@]} -eq 0 ]]; then
  mapfile -t names < <(cd "$repo/bench" && ls bench_*.py | sed 's/^bench_//; s/\.py$//')
fi
status=0
for name in "${names[@]}"; do
  echo "=== bench_${name} ==="
  env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE "$repo/.venv/bin/python" "$repo/bench/bench_${name}.py" || status=$?
done
exit "$status"
