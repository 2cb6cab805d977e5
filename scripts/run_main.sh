#!/usr/bin/env bash
# README command 1, the main job: the paper's experiment set as the real node graph over DDS.
#
#   scripts/run_main.sh [--profile paper|default] [--quick] [--out DIR] [--scenarios "A B ..."]
#                       [--controllers "lqr mrac mrafc"] [--transport ros|inprocess] [--jobs N]
#                       [--one-process-per-node]
#
# For each scenario (ideal, wave disturbance and sensor noise on the spiral, and regulation) and
# each controller (LQR, MRAC, MRAFC) it runs the node graph in lockstep over DDS and records the
# rosbag2 bag (scripts/launch_suite.sh --compose: every node but the recorder in one process;
# --one-process-per-node: one process per node, the same bags, slower), then evaluates all bags offline with
# `auv-evaluate --compare` and prints the tables next to the paper's. --quick runs 20 s of
# simulated time per run instead of 125 s; --transport inprocess uses `auv-experiment run` (same
# cores, same bags, no DDS). --jobs N (default 2): N lanes of runs at once, scenarios dealt round
# robin to the lanes, a lane's runs one after the other (runs of one scenario share DIR/SCENARIO,
# so they never overlap); each graph has its own ROS domain. Two composed lanes on 2 cores give
# ~1.1x the steps/s of one (bench_lockstep "two graphs at once") and overlap the start-ups.
# Creates .venv/ first if needed.
# Output: DIR (default out/main_<profile>); DIR/logs/lane<i>.log has each lane's launcher output.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
profile="paper" quick=0 out="" transport="ros" jobs=2 compose=(--compose)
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
        --jobs) jobs="${2:-}"; shift 2 ;;
        --one-process-per-node) compose=(); shift ;;
        -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "run_main: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done
case "$profile" in paper|default) ;; *) echo "run_main: --profile must be paper or default" >&2; exit 2 ;; esac
case "$transport" in ros|inprocess) ;; *) echo "run_main: --transport must be ros or inprocess" >&2; exit 2 ;; esac
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "run_main: --jobs must be a positive whole number" >&2; exit 2; }
out="${out:-$repo/out/main_$profile}"

env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE "$repo/scripts/bootstrap_venv.sh" --runtime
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
[ "$jobs" -gt "${#scenario_list[@]}" ] && jobs=${#scenario_list[@]}
[ "$jobs" -lt 1 ] && jobs=1
start=$(date +%s)
mkdir -p "$out/logs"
done_file="$out/logs/runs_done"
: > "$done_file"

# run_lane I: the scenarios I, I + jobs, ... with every controller, one run after the other; stops at
# the first failed run (its status is the lane's). Progress lines go to stderr, the launcher's
# output to DIR/logs/lane<I>.log (and its last lines to stderr when a run fails).
run_lane() {
    local lane="$1" i scenario controller status log="$out/logs/lane$1.log"
    # A Ctrl-C or SIGTERM that reaches the lane itself (`pkill -f run_main.sh` matches the lanes too)
    # stops its launcher, which stops its nodes, and waits for that instead of leaving it orphaned;
    # the run is started in the background and waited for, as bash runs a trap only between commands.
    trap 'pkill -TERM -P "$BASHPID" 2>/dev/null; wait; exit 143' INT TERM
    for (( i = lane; i < ${#scenario_list[@]}; i += jobs )); do
        scenario="${scenario_list[$i]}"
        for controller in "${controller_list[@]}"; do
            echo "run_main: lane $lane: $scenario / $controller ($transport, profile $profile," \
                 "$(wc -l < "$done_file")/$total done, $(( $(date +%s) - start ))s elapsed)" >&2
            status=0
            if [ "$transport" = "ros" ]; then
                "$repo/scripts/launch_suite.sh" --scenario "$scenario" --controller "$controller" \
                    --profile "$profile" --out "$out/$scenario" "${duration_args[@]}" "${compose[@]}" >> "$log" 2>&1 &
            else
                "$bin/auv-experiment" run --scenario "$scenario" --controller "$controller" \
                    --profile "$profile" --out "$out/$scenario" "${duration_args[@]}" >> "$log" 2>&1 &
            fi
            wait "$!" || status=$?
            if [ "$status" -ne 0 ]; then
                tail -n 15 "$log" >&2
                echo "run_main: $scenario / $controller failed (status $status; log $log)" >&2
                return "$status"
            fi
            { grep -h "launch_suite: done in" "$log" || true; } | tail -n 1 | sed "s|^|run_main: lane $lane: |" >&2
            echo "$scenario/$controller" >> "$done_file"
        done
    done
}

lane_pids=()
# stop_lanes: SIGTERM to each running lane's current launcher (found by its parent, the lane); the
# launcher stops its nodes and exits, the lane then ends on that failure; waits for all of it.
stop_lanes() {
    local pid
    for pid in "${lane_pids[@]}"; do
        pkill -TERM -P "$pid" 2>/dev/null || true
    done
    wait 2>/dev/null || true
}
trap 'echo "run_main: interrupted: stopping the runs" >&2; stop_lanes; exit 130' INT TERM
for (( lane = 0; lane < jobs; lane++ )); do
    run_lane "$lane" &
    lane_pids+=($!)
done
failed=0
for (( left = ${#lane_pids[@]}; left > 0; left-- )); do
    status=0
    wait -n || status=$?  # the first lane to end (the lanes are this script's only children)
    if [ "$status" -ne 0 ]; then
        failed=1
        stop_lanes
        break
    fi
done
trap - INT TERM
if [ "$failed" -ne 0 ]; then
    echo "run_main: a run failed; $(wc -l < "$done_file")/$total runs done, no report" >&2
    exit 1
fi
echo "run_main: $total runs in $(( $(date +%s) - start ))s" >&2

echo "run_main: evaluating the bags offline" >&2
"$bin/auv-evaluate" "$out" --out "$out/report" --compare
elapsed=$(( $(date +%s) - start ))
echo
cat "$out/report/tables.md"
echo
echo "run_main: $total runs in ${elapsed}s. Report: $out/report (tables.md, tables.csv, metrics.json, figures/)"
