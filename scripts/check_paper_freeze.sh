#!/usr/bin/env bash
# The paper profile is frozen: its bags stay byte for byte what they were at the freeze. This check
# runs the 12 paper-profile experiments in process (auv-experiment run) with the freeze commit's code
# and with the working tree's, and compares every bag file byte for byte and every metrics.json
# without its wall-time fields.
#
#   scripts/check_paper_freeze.sh [--base REV]   # REV: the freeze, 0371cb9 (2026-12-23) by default
#
# The freeze's code is checked out as a git worktree and imported ahead of the editable installs
# (PYTHONPATH), so both sides run in this repository's .venv/ (created if needed). ~2 min on 2 cores.
# Exit 0 when all is identical, 1 naming each file that differs, 2 for a bad argument.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
base="0371cb9"
case "${1:-}" in
  --base) base="${2:?--base needs a revision}" ;;
  "") ;;
  *) echo "check_paper_freeze: unknown argument '$1' (--base REV or nothing)" >&2; exit 2 ;;
esac
git -C "$repo" rev-parse -q --verify "$base^{commit}" > /dev/null \
  || { echo "check_paper_freeze: '$base' is not a commit of this repository" >&2; exit 2; }
"$repo/scripts/bootstrap_venv.sh" --runtime
py="$repo/.venv/bin/python"
work="$(mktemp -d)"
trap 'git -C "$repo" worktree remove --force "$work/base_tree" 2>/dev/null || true; rm -rf "$work"' EXIT
git -C "$repo" worktree add -q --detach "$work/base_tree" "$base"
roots=""
for package in auv_msgs_py auv_sim auv_guidance auv_control auv_eval; do roots="$roots:$work/base_tree/$package"; done

# run_all OUT PYTHONPATH: the 12 runs, a scenario's three controllers at once; a failed run's log
# is shown and ends the check
run_all() {
    local scenario controller pid pids log
    for scenario in paper_ideal paper_disturbance paper_noise paper_regulation; do
        pids=()
        for controller in lqr mrac mrafc; do
            mkdir -p "$1/$scenario"
            PYTHONPATH="$2" "$py" -m auv_eval.experiment.cli run --scenario "$scenario" --controller "$controller" \
                --profile paper --out "$1/$scenario" --quiet > "$1/$scenario/$controller.log" 2>&1 &
            pids+=("$!:$1/$scenario/$controller.log")
        done
        for pid in "${pids[@]}"; do
            log="${pid#*:}"
            wait "${pid%%:*}" || { tail -n 5 "$log" >&2; echo "check_paper_freeze: run failed ($log)" >&2; exit 1; }
        done
    done
}
echo "check_paper_freeze: the 12 paper runs with $base's code" >&2
run_all "$work/base" "${roots#:}"
echo "check_paper_freeze: the 12 paper runs with the working tree's code" >&2
run_all "$work/head" ""
"$py" - "$work/base" "$work/head" <<'PY'
import json
import sys
from pathlib import Path

base, head = Path(sys.argv[1]), Path(sys.argv[2])
TIMINGS = ("wall_time", "realtime_factor", "messages_per_s")


def without_timings(value):
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if not any(t in k for t in TIMINGS)}
    return value


files = sorted(p for p in base.rglob("*") if p.is_file() and (p.parent.name == "bag" or p.name == "metrics.json"))
different = []
for path in files:
    other = head / path.relative_to(base)
    if not other.is_file():
        different.append(f"{path.relative_to(base)} (missing)")
    elif path.name == "metrics.json":
        if without_timings(json.loads(path.read_text())) != without_timings(json.loads(other.read_text())):
            different.append(str(path.relative_to(base)))
    elif path.read_bytes() != other.read_bytes():
        different.append(str(path.relative_to(base)))
for name in different:
    print(f"check_paper_freeze: DIFFERENT {name}")
bags = sum(1 for p in files if p.name != "metrics.json")
print(f"check_paper_freeze: {bags} bag files byte for byte and {len(files) - bags} metrics.json (timings aside): "
      + ("all identical" if not different else f"{len(different)} different"))
sys.exit(1 if different else 0)
PY
