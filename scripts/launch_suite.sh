#!/usr/bin/env bash
# Run one scenario as the full node graph over DDS, one OS process per node (or --compose), and record it.
#
#   scripts/launch_suite.sh --scenario NAME|FILE --controller lqr|mrac|mrafc [--profile paper|default|none]
#                           [--duration S] [--out DIR] [--seed N] [--timeout S] [--domain-id N]
#                           [--namespace /NAME] [--compose]
#
# Writes DIR/scenario.yaml (resolved by `auv-experiment resolve`; --profile none: FILE as written),
# DIR/logs/<node>.log, DIR/<controller>/{scenario.yaml, bag/, bag_counts.json, metrics.json} (the
# layout of `auv-experiment run`; metrics recomputed from the bag by auv_eval.bags.cli).
# Nodes: recorder first, then disturbance, noise, [estimator, when the scenario's estimator is on,]
# reference, controller, simulator. The simulator
# drives /clock in lockstep and exits by itself after the last sample; the others are then stopped
# with SIGINT (SIGTERM, SIGKILL after timeouts), the recorder last so it takes everything.
# --compose: every node but the recorder runs in one process ("graph": auv_msgs_py's suite_container,
# logs/graph.log), as Nav2's bringup composes its servers. Same nodes, topics and bag (bit for bit);
# ~2.4x the steps/s of one process per node, one graph alone on 2 cores.
# Every node starts in --namespace (default /auv: -r __ns:=/auv), so its topics are /NAME/...
# (/clock and /diagnostics stay global) and the recorder records that namespace.
# In the Docker image (`ros2` on PATH) nodes start with `ros2 run <pkg> <exe>`; otherwise with the
# console entry points of the repository's .venv (or PATH). Each node runs in its own process group;
# on exit, Ctrl-C, SIGTERM, a timeout or a node dying, every group is stopped: nothing is left behind.
# Exit status: 0 ok; 1 a node failed (a line names it); 2 usage/config error; 124 timeout; 130 interrupted.
set -uo pipefail

usage() { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; }
die_usage() { echo "launch_suite: $*" >&2; echo "usage: see $0 --help" >&2; exit 2; }

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scenario="" controller="" profile="default" duration="" out="" seed="" timeout_s=1800 domain_id="" namespace="/auv" compose=0
while [ $# -gt 0 ]; do
    case "$1" in
        --scenario) scenario="${2:-}"; shift 2 ;;
        --controller) controller="${2:-}"; shift 2 ;;
        --profile) profile="${2:-}"; shift 2 ;;
        --duration) duration="${2:-}"; shift 2 ;;
        --out) out="${2:-}"; shift 2 ;;
        --seed) seed="${2:-}"; shift 2 ;;
        --timeout) timeout_s="${2:-}"; shift 2 ;;
        --domain-id) domain_id="${2:-}"; shift 2 ;;
        --namespace) namespace="${2:-}"; shift 2 ;;
        --compose) compose=1; shift ;;
        -h|--help) usage; exit 0 ;;
        *) die_usage "unknown argument '$1'" ;;
    esac
done
[ -n "$scenario" ] || die_usage "--scenario is required"
case "$controller" in lqr|mrac|mrafc) ;; *) die_usage "--controller must be lqr, mrac or mrafc" ;; esac
case "$profile" in paper|default|none) ;; *) die_usage "--profile must be paper, default or none" ;; esac
[[ "$timeout_s" =~ ^[0-9]+$ ]] || die_usage "--timeout must be a whole number of seconds"
namespace="/${namespace#/}"; namespace="${namespace%/}"; namespace="${namespace:-/}"  # auv, /auv/ -> /auv
[[ "$namespace" =~ ^/([A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*)?$ ]] \
    || die_usage "--namespace must be /NAME[/NAME...] with NAME [A-Za-z_][A-Za-z0-9_]*, got '$namespace'"
if [ -n "$domain_id" ]; then
    [[ "$domain_id" =~ ^[0-9]+$ ]] && [ "$domain_id" -le 232 ] || die_usage "--domain-id must be 0..232"
fi
if [ -z "$out" ]; then
    out="${AUV_MRAFC_OUT:-$repo/out}/launch_$(basename "${scenario%.yaml}")_$controller"
fi

# ---------------------------------------------------------------- how to start things
# The ROS wheels' start-up hook re-executes venv Python once and marks it; an inherited marker from
# another venv breaks `import rclpy` in the children.
unset _ROS_WHEELS_BOOTSTRAP_COMPLETE
# Python for the bag check: -P keeps the working directory off sys.path (run
# from the repository root, ./auv_eval would shadow the installed package).
if command -v ros2 >/dev/null 2>&1; then
    mode="ros2"
    python_cmd=(python3 -P)
else
    mode="venv"
    if [ -x "$repo/.venv/bin/python" ]; then
        python_cmd=("$repo/.venv/bin/python" -P)
    else
        python_cmd=(python3 -P)
    fi
fi

# exe_cmd PKG EXE: the command words that start console script EXE of package PKG.
exe_cmd() {
    local pkg="$1" exe="$2"
    if [ "$mode" = "ros2" ]; then
        printf '%s\n' ros2 run "$pkg" "$exe"
    elif [ -x "$repo/.venv/bin/$exe" ]; then
        printf '%s\n' "$repo/.venv/bin/$exe"
    elif command -v "$exe" >/dev/null 2>&1; then
        command -v "$exe"
    else
        echo "launch_suite: cannot find the '$exe' entry point of $pkg (not in $repo/.venv/bin nor on PATH)" >&2
        return 1
    fi
}

# ---------------------------------------------------------------- isolation
# A private DDS domain on this host only: parallel runs (and tests) never see each other. Without
# --domain-id, the first free id of 1..101 from a random start: an id is taken by holding an flock on
# /tmp/auv_mrafc_domain_locks/<id>.lock for the whole run (the nodes inherit the descriptor, so the
# id stays taken while any of them lives; the kernel drops the lock when the last one exits).
if [ -z "$domain_id" ]; then
    lock_dir="${AUV_MRAFC_DOMAIN_LOCK_DIR:-/tmp/auv_mrafc_domain_locks}"
    mkdir -p "$lock_dir" 2>/dev/null && chmod 1777 "$lock_dir" 2>/dev/null
    first=$(( RANDOM % 101 ))
    for i in $(seq 0 100); do
        candidate=$(( (first + i) % 101 + 1 ))
        if command -v flock >/dev/null 2>&1 && { exec {domain_lock_fd}>>"$lock_dir/$candidate.lock"; } 2>/dev/null; then
            if flock -n "$domain_lock_fd"; then domain_id=$candidate; break; fi
            exec {domain_lock_fd}>&-
        elif ! command -v flock >/dev/null 2>&1; then
            domain_id=$candidate; break  # no flock(1): a random id, as before
        fi
    done
    [ -n "$domain_id" ] || { echo "launch_suite: every ROS domain id 1..101 is taken (locks in $lock_dir)" >&2; exit 2; }
fi
export ROS_DOMAIN_ID="$domain_id"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
unset ROS_STATIC_PEERS ROS_LOCALHOST_ONLY

mkdir -p "$out/logs" "$out/$controller" || { echo "launch_suite: cannot create $out" >&2; exit 2; }
out="$(cd "$out" && pwd)"
run_dir="$out/$controller"
bag="$run_dir/bag"
for stale in "$bag" "$bag"_salvaged "$bag"_counts.json "$run_dir/metrics.json"; do
    [ -e "$stale" ] && rm -rf "$stale"
done

# Fast DDS profile (scripts/fastdds_profile.xml: faster discovery, larger shared-memory queues),
# unless the caller brings one.
if [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ] && [ -z "${FASTDDS_DEFAULT_PROFILES_FILE:-}" ] \
        && [ -f "$repo/scripts/fastdds_profile.xml" ]; then
    export FASTRTPS_DEFAULT_PROFILES_FILE="$repo/scripts/fastdds_profile.xml"
fi

# ---------------------------------------------------------------- process bookkeeping
declare -A pid_of=()      # node -> pid (= process group id: started with setsid)
declare -a started=()     # start order
cleaning=0

# A node is alive while its leader or any process of its group is (the leader runs setsid first,
# so right after the fork the group does not exist yet: check the pid too).
group_alive() { kill -0 "$1" 2>/dev/null || kill -0 -- "-$1" 2>/dev/null; }
# signal_group SIG PID: the whole group, or just the leader if it has not called setsid yet.
signal_group() { kill -s "$1" -- "-$2" 2>/dev/null || kill -s "$1" "$2" 2>/dev/null; }

# stop_group NODE: SIGINT to the node's process group, then SIGTERM, then SIGKILL, each after the
# previous one had STOP_WAIT_INT / STOP_WAIT_TERM seconds (polled) to end the group.
STOP_WAIT_INT=${STOP_WAIT_INT:-8}
STOP_WAIT_TERM=${STOP_WAIT_TERM:-4}
stop_group() {
    local node="$1" pid="${pid_of[$1]:-}" sig waited limit
    [ -n "$pid" ] || return 0
    for sig in INT TERM KILL; do
        group_alive "$pid" || break
        signal_group "$sig" "$pid"
        case "$sig" in INT) limit=$STOP_WAIT_INT ;; TERM) limit=$STOP_WAIT_TERM ;; *) limit=2 ;; esac
        waited=0
        while group_alive "$pid" && [ "$waited" -lt $((limit * 10)) ]; do
            sleep 0.1; waited=$((waited + 1))
        done
        if [ "$sig" != "INT" ] && [ "$cleaning" = 1 ]; then
            echo "launch_suite: $node needed SIG$sig to stop" >&2
        fi
    done
    wait "$pid" 2>/dev/null
}

# Stop every node still running: the compute nodes in parallel, the recorder last.
stop_all() {
    local node pids=()
    for node in "${started[@]}"; do
        [ "$node" = "recorder" ] && continue
        if group_alive "${pid_of[$node]}"; then
            stop_group "$node" & pids+=($!)
        fi
    done
    [ ${#pids[@]} -gt 0 ] && wait "${pids[@]}" 2>/dev/null
    [ -n "${pid_of[recorder]:-}" ] && stop_group recorder
}

on_exit() {
    local status=$?
    # A second Ctrl-C or SIGTERM (run_main.sh sends one to each launcher it stops) must not cut the
    # cleanup short and orphan the nodes: stop_all has its own SIGTERM / SIGKILL deadlines.
    trap - EXIT
    trap '' INT TERM HUP
    cleaning=1
    stop_all
    exit "$status"
}
on_signal() {
    echo "" >&2
    echo "launch_suite: interrupted (SIG$1): stopping every node" >&2
    exit 130
}
trap on_exit EXIT
trap 'on_signal INT' INT
trap 'on_signal TERM' TERM
trap 'on_signal HUP' HUP

# start NODE PKG EXE PARAMS...: start one node in its own process group, logging to logs/NODE.log.
# The arrays start_words (after EXE) and start_ros_args (after the -p PARAMS) are appended when set.
start_words=() start_ros_args=()
start() {
    local node="$1" pkg="$2" exe="$3"; shift 3
    local -a cmd params=()
    local words
    words="$(exe_cmd "$pkg" "$exe")" || exit 2
    mapfile -t cmd <<< "$words"
    local p
    for p in "$@"; do params+=(-p "$p"); done
    params+=(-r "__ns:=$namespace")
    params+=("${start_ros_args[@]}")
    cmd+=("${start_words[@]}")
    echo "$ ${cmd[*]} --ros-args ${params[*]}" > "$out/logs/$node.log"
    setsid "${cmd[@]}" --ros-args "${params[@]}" >> "$out/logs/$node.log" 2>&1 < /dev/null &
    pid_of[$node]=$!
    started+=("$node")
}

# ---------------------------------------------------------------- resolve the scenario
scenario_file="$out/scenario.yaml"
words="$(exe_cmd auv_eval auv-experiment)" || exit 2
mapfile -t resolve_cmd <<< "$words"
# Samples the run will have (N + 1), whether the controller runs every plant step and whether the
# estimator is on: written by the same resolve call (one Python start-up, not two).
facts_file="$out/logs/scenario_facts.txt"
rm -f "$facts_file"
resolve_args=(resolve --scenario "$scenario" --profile "$profile" --controller "$controller" --out "$scenario_file"
              --facts "$facts_file")
# --compose: the same call writes the container's per-node parameter file (auv_eval.experiment.node_graph)
graph_params="$out/logs/graph_params.yaml"
[ "$compose" = 1 ] && resolve_args+=(--graph-params "$graph_params" --namespace "$namespace")
[ -n "$seed" ] && resolve_args+=(--seed "$seed")
[ -n "$duration" ] && resolve_args+=(--duration "$duration")
if ! "${resolve_cmd[@]}" "${resolve_args[@]}" > "$out/logs/resolve.log" 2>&1; then
    cat "$out/logs/resolve.log" >&2
    echo "launch_suite: resolving scenario '$scenario' failed" >&2
    exit 2
fi
cp "$scenario_file" "$run_dir/scenario.yaml"

# ---------------------------------------------------------------- start the graph
graph_nodes=()  # line 2 of the facts: the executables suite_container runs, in start order
if ! { read -r n_samples every_step estimator_on && read -r -a graph_nodes; } < "$facts_file" \
        || [ -z "${estimator_on:-}" ] || [ ${#graph_nodes[@]} -eq 0 ]; then
    echo "launch_suite: cannot read $scenario_file (see $out/logs/resolve.log)" >&2
    exit 2
fi
start recorder auv_eval recorder_node "bag_path:=$bag" "scenario_file:=$scenario_file"
echo "launch_suite: $(basename "${scenario%.yaml}") / $controller, $n_samples samples, ROS_DOMAIN_ID=$ROS_DOMAIN_ID, nodes via $mode, out $out"
# wait_for_recorder: every node's start-up gate also waits for the recorder's subscriptions, so
# step 0 is recorded and the nodes can start while the recorder still does (its death is caught
# below). With control_period > dt the simulator also waits for the (held) command on the other
# steps, so the commands of a step are all published before the next step's /clock.
common=("scenario_file:=$scenario_file" "wait_for_recorder:=true")
wait_every_step="false"
[ "$every_step" = "false" ] && wait_every_step="true"
driver=simulator  # the process whose exit ends the run
if [ "$compose" = 1 ]; then
    # One container: -p values every node declares; the per-node ones in the parameter file keyed by
    # each node's full name that resolve wrote (what a launch file's composable node descriptions do).
    start_words=("${graph_nodes[@]}") start_ros_args=(--params-file "$graph_params")
    start graph auv_msgs_py suite_container "${common[@]}"
    start_words=() start_ros_args=()
    driver=graph
else
start disturbance auv_sim disturbance_node "${common[@]}" "use_sim_time:=true"
start noise auv_sim noise_node "${common[@]}" "use_sim_time:=true"
[ "$estimator_on" = "true" ] && start estimator auv_sim estimator_node "${common[@]}" "use_sim_time:=true"
start reference auv_guidance reference_node "${common[@]}" "use_sim_time:=true"
start controller auv_control controller_node "${common[@]}" "use_sim_time:=true" "controller:=$controller" "autostart:=true"
start simulator auv_sim simulator_node "${common[@]}" "use_sim_time:=false" "wait_every_step:=$wait_every_step"
fi

# ---------------------------------------------------------------- wait for the simulator
counts_file="${bag}_counts.json"
t_start=$SECONDS
last_shown=-1
last_line=$SECONDS
progress() {
    local done_n=0
    if [ -f "$counts_file" ]; then
        done_n=$(grep -o '"/clock": [0-9]*' "$counts_file" | head -n 1 | grep -o '[0-9]*$')
        done_n=${done_n:-0}
    fi
    if [ "$done_n" != "$last_shown" ]; then
        last_shown=$done_n
        if [ -t 2 ]; then
            printf '\rlaunch_suite: %d / %d samples recorded (%d%%), %ds ' "$done_n" "$n_samples" \
                $((done_n * 100 / n_samples)) $((SECONDS - t_start)) >&2
        elif [ $((SECONDS - last_line)) -ge 10 ]; then  # not a terminal: a line every 10 s
            last_line=$SECONDS
            printf 'launch_suite: %d / %d samples recorded, %ds\n' "$done_n" "$n_samples" $((SECONDS - t_start)) >&2
        fi
    fi
}

# A compute node may end by itself with status 0 once it has published its last sample (the noise
# injector does); any other exit before the simulator's, and the recorder's at all, is a failure.
sim_status=""
declare -A done_ok=()
while :; do
    if ! group_alive "${pid_of[$driver]}"; then
        wait "${pid_of[$driver]}"; sim_status=$?
        break
    fi
    for node in "${started[@]}"; do
        [ "$node" = "$driver" ] || [ -n "${done_ok[$node]:-}" ] && continue
        if ! group_alive "${pid_of[$node]}"; then
            wait "${pid_of[$node]}"; st=$?
            if [ "$st" = 0 ] && [ "$node" != recorder ]; then
                done_ok[$node]=1
                continue
            fi
            [ -t 2 ] && echo "" >&2
            echo "launch_suite: node $node exited with status $st before the simulation finished (log: $out/logs/$node.log)" >&2
            tail -n 5 "$out/logs/$node.log" >&2
            exit 1
        fi
    done
    if [ $((SECONDS - t_start)) -ge "$timeout_s" ]; then
        [ -t 2 ] && echo "" >&2
        echo "launch_suite: timeout: the simulation did not finish within ${timeout_s}s" >&2
        exit 124
    fi
    progress
    sleep 0.25
done
sim_wall=$((SECONDS - t_start))
[ -t 2 ] && echo "" >&2
if [ "$sim_status" != 0 ]; then
    echo "launch_suite: node $driver exited with status $sim_status (log: $out/logs/$driver.log)" >&2
    tail -n 5 "$out/logs/$driver.log" >&2
    exit 1
fi

# ---------------------------------------------------------------- stop the others, recorder last
stoppers=()
for node in "${started[@]}"; do
    [ "$node" = recorder ] || [ "$node" = "$driver" ] && continue
    stop_group "$node" & stoppers+=($!)
done
[ ${#stoppers[@]} -gt 0 ] && wait "${stoppers[@]}" 2>/dev/null  # (a bare `wait` would wait for the recorder)
# The recorder takes what DDS still holds (up to its DRAIN_MAX_S), then closes the bag.
signal_group INT "${pid_of[recorder]}"
rec_status=0
for _ in $(seq 1 300); do group_alive "${pid_of[recorder]}" || break; sleep 0.1; done
if group_alive "${pid_of[recorder]}"; then
    echo "launch_suite: node recorder did not close the bag within 30 s of SIGINT" >&2
    stop_group recorder
    exit 1
fi
wait "${pid_of[recorder]}"; rec_status=$?
if [ "$rec_status" != 0 ] || [ ! -f "$bag/metadata.yaml" ]; then
    echo "launch_suite: node recorder exited with status $rec_status without a closed bag (log: $out/logs/recorder.log)" >&2
    exit 1
fi

# ---------------------------------------------------------------- check the bag, write metrics
extra="{\"wall_time_launch_s\": $sim_wall, \"ros_domain_id\": $ROS_DOMAIN_ID, \"launch_mode\": \"$mode\"}"
"${python_cmd[@]}" -m auv_eval.bags.cli metrics --check --bag "$bag" --scenario "$scenario_file" \
    --namespace "$namespace" --out "$run_dir/metrics.json" --extra "$extra" > "$out/logs/metrics.log" 2>&1
case $? in
    0) ;;
    3) grep -v '^ok ' "$out/logs/metrics.log" >&2
       echo "launch_suite: the bag is incomplete (see $out/logs/metrics.log)" >&2
       exit 1 ;;
    *) tail -n 20 "$out/logs/metrics.log" >&2
       echo "launch_suite: computing metrics from the bag failed (see $out/logs/metrics.log)" >&2
       exit 1 ;;
esac
echo "launch_suite: done in ${sim_wall}s: $(tail -n 1 "$out/logs/metrics.log")"
echo "launch_suite: bag $bag, metrics $run_dir/metrics.json"
exit 0
