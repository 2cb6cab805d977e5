#!/usr/bin/env bash
# README command 1, the main job: the paper's experiment set as the real node graph over DDS.
#
#   scripts/run_main.sh [--profile paper|default] [--quick] [--out DIR] [--scenarios "A B ..."]
#                       [--controllers "lqr mrac mrafc"] [--transport ros|inprocess]
#
# For each scenario (ideal, wave disturbance and sensor noise on the spiral, and regulation) and
# each controller (LQR, MRAC, MRAFC) it starts every node as its own process in lockstep
# (scripts/launch_suite.sh), records the rosbag2 bag, then evaluates all bags offline with
# `auv-evaluate --compare` and prints the tables next to the paper's. --quick runs 20 s of
# simulated time per run instead of 125 s; --transport inprocess uses `auv-experiment run` (same
# cores, same bags, no DDS). Creates .venv/ first if needed. Output: DIR (default out/main_<profile>).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
profile="paper" quick=0 out="" transport="ros"
scenarios="paper_ideal paper_disturbance paper_noise paper_regulation"
controllers="lqr mrac mrafc"
while [ $# -gt 0 ]; do
    case "$1" in
        --profile) profile="${2:-}"; shift 2 ;;
        --quick) quick=1; shift ;;
        --out) out="${2:-}"; shift 2 ;;
        --scenarios) scenarios="${2:-}"; shift 2 ;;
        --controllers) controllers="${2:-}"; shift 2 ;;
        --transport) transport="${2:-}"; shift 2 ;;
        -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "run_main: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done
case "$profile" in paper|default) ;; *) echo "run_main: --profile must be paper or default" >&2; exit 2 ;; esac
case "$transport" in ros|inprocess) ;; *) echo "run_main: --transport must be ros or inprocess" >&2; exit 2 ;; esac
out="${out:-$repo/out/main_$profile}"

env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE "$repo/scripts/bootstrap_venv.sh"
unset _ROS_WHEELS_BOOTSTRAP_COMPLETE
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
bin="$repo/.venv/bin"

if [ -e "$out" ]; then
    echo "run_main: $out exists; moving it to $out.previous" >&2
    rm -rf "$out.previous"
    mv "$out" "$out.previous"
fi
mkdir -p "$out"
duration_args=()
[ "$quick" -eq 1 ] && duration_args=(--duration 20)

read -r -a scenario_list <<< "$scenarios"
read -r -a controller_list <<< "$controllers"
total=$(( ${#scenario_list[@]} * ${#controller_list[@]} ))
n=0
start=$(date +%s)
for scenario in "${scenario_list[@]}"; do
    for controller in "${controller_list[@]}"; do
        n=$((n + 1))
        elapsed=$(( $(date +%s) - start ))
        echo "run_main: [$n/$total] $scenario / $controller ($transport, profile $profile, ${elapsed}s elapsed)" >&2
        if [ "$transport" = "ros" ]; then
            "$repo/scripts/launch_suite.sh" --scenario "$scenario" --controller "$controller" \
                --profile "$profile" --out "$out/$scenario" "${duration_args[@]}"
        else
            "$bin/auv-experiment" run --scenario "$scenario" --controller "$controller" \
                --profile "$profile" --out "$out/$scenario" "${duration_args[@]}"
        fi
    done
done

echo "run_main: evaluating the bags offline" >&2
"$bin/auv-evaluate" "$out" --out "$out/report" --compare
elapsed=$(( $(date +%s) - start ))
echo
cat "$out/report/tables.md"
echo
echo "run_main: $total runs in ${elapsed}s. Report: $out/report (tables.md, tables.csv, metrics.json, figures/)"
