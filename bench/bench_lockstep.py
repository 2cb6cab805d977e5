"""Lockstep speed of the node graph against the DDS round-trip bound, and realtime control-period jitter.

  .venv/bin/python bench/bench_lockstep.py [--ring-seconds 5] [--duration 25] [--realtime-duration 10]
                                           [--scenario paper_ideal] [--controller mrafc] [--profile default]
                                           [--layouts paper,standard] [--skip-graph] [--skip-realtime]
                                           [--realtime-load N]

1. Bound: a 3-process DDS ring with the critical path's hops and messages, simulator -> noise
   (nav_msgs/Odometry) -> controller (nav_msgs/Odometry) -> simulator (std_msgs/Float64MultiArray),
   lockstep QoS, pre-serialized payloads published raw and taken raw by a plain wait-set loop, no
   work per hop. Laps per second = the most lockstep steps per second these processes can do.
2. Lockstep: the full graph (scripts/launch_suite.sh: six processes incl. the recorder) on a
   200 Hz scenario (dt 5 ms) of ``--duration`` simulated seconds. Steps/s = samples between the
   first and last /clock over the simulator's publish times of those two messages (DDS source
   timestamps, kept by the recorder in bag_counts.json), so start-up and shutdown are excluded.
   CPU per step of each process over the same interval (from /proc; robust to other load on the
   machine, unlike steps/s), and the steps/s those CPU costs allow on this machine's cores.
   Ratio = steps/s / ring laps/s (issue 14 target >= 0.40); real-time factor = simulated s / wall s.
   Also the five compute nodes alone (started directly, no recorder), timed by a best-effort
   /clock listener, to show what the recorder costs (target >= 0.60). Each is run once per
   recording layout (``--layouts``; the scenario resolved with ``--profile``, then its
   ``recording.layout`` set: ``paper`` publishes and records every topic, 17 messages per step,
   ``standard`` what evaluation needs, 8), in the same run so that their ratio is robust to load.
   Then the composed graph (``launch_suite.sh --compose``: every node but the recorder in one
   process) on the first layout: alone, its compute nodes alone (one suite_container, no recorder),
   and as two graphs at once against two one-process-per-node graphs at once (what the main job's
   two lanes do on 2 cores).
3. Realtime: the same graph with ``simulation.time_mode: realtime``; the bench subscribes to the
   controller's command (thruster_manager/input_stamped) and compares the controller's publish
   times w_k (DDS source timestamps) with the commands' stamps t_k: control-period jitter =
   |(w_k - w_{k-1}) - (t_k - t_{k-1})| over consecutive commands, p50 / p99 (target p99 <= 2 ms);
   also the drift |(w_k - w_0) - (t_k - t_0)| (median removed) of the time base. One command per
   stamp (the first: keep-alive commands repeat the newest /clock stamp; see command_timing).
   Baseline in the same run: a SCHED_FIFO 5 ms sleeper's wake-up lateness (the machine's floor for
   one wake-up; the chain has three). ``--realtime-load N`` repeats the run with N busy-loop
   processes at normal priority. A failing bag-metrics step of launch_suite.sh is tolerated here
   (a realtime bag need not hold one command per sample); the nodes must have finished.

Both processes groups run in a private ROS_DOMAIN_ID with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from auv_eval.experiment.node_graph import composed_executables, graph_facts, write_composed_parameters

REPO = Path(__file__).resolve().parents[1]
LAUNCH = REPO / "scripts" / "launch_suite.sh"
RING_TOPICS = ("/bench/ring/odom_true", "/bench/ring/odom_measured", "/bench/ring/forces")
RING_TYPES = ("nav_msgs/msg/Odometry", "nav_msgs/msg/Odometry", "std_msgs/msg/Float64MultiArray")


FASTDDS_PROFILE = REPO / "scripts" / "fastdds_profile.xml"


def child_env(domain_id: int) -> dict[str, str]:
    """Private domain, and the suite's Fast DDS profile for the ring as well as the graph."""
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               FASTRTPS_DEFAULT_PROFILES_FILE=str(FASTDDS_PROFILE))
    return env


# ------------------------------------------------------------------------------------ ring
def _payload(msg_type: str) -> bytes:
    from rclpy.serialization import serialize_message

    from auv_msgs_py import conversions as conv

    if msg_type == "nav_msgs/msg/Odometry":
        return serialize_message(conv.state_to_odometry(np.linspace(0.1, 1.2, 12), 5_000_000))
    return serialize_message(conv.thrusts_to_float64_multi_array(np.linspace(-1, 1, 6)))


def ring_member(index: int, seconds: float, warmup: float) -> None:
    """Member ``index`` of the ring: takes topic index-1, publishes topic index; member 0 measures."""
    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    from auv_msgs_py.qos import qos_profile
    from auv_msgs_py.topics import import_message_class

    out_topic, out_type = RING_TOPICS[index], RING_TYPES[index]
    in_topic, in_type = RING_TOPICS[index - 1], RING_TYPES[index - 1]
    rclpy.init()
    node = rclpy.create_node(f"ring_{index}")
    qos = qos_profile("lockstep")
    pub = node.create_publisher(import_message_class(out_type), out_topic, qos)
    sub = node.create_subscription(import_message_class(in_type), in_topic, lambda _m: None, qos, raw=True)
    payload = _payload(out_type)
    deadline = time.monotonic() + 20
    while (pub.get_subscription_count() < 1 or sub.get_publisher_count() < 1) and time.monotonic() < deadline:
        time.sleep(0.01)
    ws = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, node.context.handle)
    handle = sub.handle
    laps = 0
    result: dict[str, Any] = {}
    if index == 0:
        time.sleep(0.5)  # the others finish matching too
        t_measure = None
        t_end = None
        lat: list[float] = []
        start = time.perf_counter()
        t_send = time.perf_counter()
        pub.publish(payload)
        while True:
            ws.clear_entities()
            ws.add_subscription(handle)
            ws.wait(1_000_000_000)
            if handle.take_message(sub.msg_type, True) is None:
                if time.perf_counter() - start > warmup + seconds + 10:
                    break
                continue
            now = time.perf_counter()
            if t_measure is None and now - start >= warmup:
                t_measure, laps = now, 0
            elif t_measure is not None:
                laps += 1
                lat.append(now - t_send)
                if now - t_measure >= seconds:
                    t_end = now
                    break
            t_send = time.perf_counter()
            pub.publish(payload)
        if t_measure is not None and t_end is not None:
            a = np.array(lat) * 1e3
            result = {"laps": laps, "seconds": t_end - t_measure, "laps_per_s": laps / (t_end - t_measure),
                      "lap_ms_p50": float(np.percentile(a, 50)), "lap_ms_p99": float(np.percentile(a, 99))}
        print(json.dumps(result), flush=True)
    else:
        while True:
            ws.clear_entities()
            ws.add_subscription(handle)
            ws.wait(2_000_000_000)
            if handle.take_message(sub.msg_type, True) is None:
                break  # quiet for 2 s: the measurement is over
            pub.publish(payload)
    node.destroy_node()
    rclpy.shutdown()


def run_ring(seconds: float, warmup: float = 1.0, attempts: int = 2) -> dict[str, Any]:
    """Laps per second of the ring (a second attempt if the first one's peers did not match)."""
    for attempt in range(attempts):
        try:
            return _run_ring_once(seconds, warmup)
        except RuntimeError:
            if attempt == attempts - 1:
                raise
    raise AssertionError("unreachable")


def _run_ring_once(seconds: float, warmup: float) -> dict[str, Any]:
    domain = random.randint(1, 101)
    procs = [subprocess.Popen([sys.executable, __file__, "--ring-member", str(i), "--ring-seconds", str(seconds)],
                              env=child_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i in (1, 2, 0)]
    try:
        out, err = procs[-1].communicate(timeout=seconds + warmup + 60)
        for p in procs[:-1]:
            p.wait(timeout=15)
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
    lines = [ln for ln in out.splitlines() if ln.startswith("{")]
    if not lines or not json.loads(lines[-1]):
        raise RuntimeError(f"ring measurement failed: {err[-2000:]}")
    return json.loads(lines[-1])


# ------------------------------------------------------------------------------------ graph runs
def resolve_scenario(scenario: str, controller: str, duration: float, out: Path, realtime: bool,
                     profile: str = "default", layout: str | None = None) -> Path:
    """A resolved scenario file (optionally switched to realtime, and to recording ``layout``) that
    launch_suite.sh runs as it is (--profile none)."""
    import yaml

    path = out / f"scenario_{'realtime' if realtime else 'lockstep'}_{layout or profile}.yaml"
    exe = Path(sys.executable).with_name("auv-experiment")
    cmd = [str(exe) if exe.exists() else "auv-experiment", "resolve", "--scenario", scenario, "--profile", profile,
           "--controller", controller, "--duration", str(duration), "--out", str(path)]
    subprocess.run(cmd, check=True, env=child_env(0), capture_output=True, text=True)
    doc = yaml.safe_load(path.read_text())
    doc["simulation"]["time_mode"] = "realtime" if realtime else "lockstep"
    if layout is not None:
        doc["recording"] = {"layout": layout}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def launch_command(scenario_file: Path, controller: str, duration: float, out: Path, domain: int,
                   timeout: int, compose: bool = False) -> list[str]:
    """launch_suite.sh on a resolved file, taken as it is (--profile none); ``compose``: --compose."""
    return ["bash", str(LAUNCH), "--scenario", str(scenario_file), "--controller", controller, "--profile", "none",
            "--duration", str(duration), "--out", str(out), "--domain-id", str(domain), "--timeout", str(timeout)] \
        + (["--compose"] if compose else [])


def launch(scenario_file: Path, controller: str, duration: float, out: Path, domain: int,
           timeout: int) -> subprocess.CompletedProcess:
    return subprocess.run(launch_command(scenario_file, controller, duration, out, domain, timeout),
                          env=child_env(domain), capture_output=True, text=True, timeout=timeout + 120)


def _node_cpu(marker: str) -> dict[str, float]:
    """CPU seconds (user + system, all threads) of every suite node process whose command line holds ``marker``."""
    tck = os.sysconf("SC_CLK_TCK")
    out: dict[str, float] = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                words = f.read().decode(errors="replace").split("\0")
            if not any(marker in w for w in words):
                continue
            names = ["container"] if any(w.endswith("suite_container") for w in words) else \
                [w.rsplit("/", 1)[-1] for w in words if w.endswith("_node")]
            if not names:
                continue
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            out[names[0]] = out.get(names[0], 0.0) + (int(fields[11]) + int(fields[12])) / tck
        except (OSError, ValueError, IndexError):
            continue
    return out


def _cpu_at(series: list[tuple[float, dict[str, float]]], name: str, t: float) -> float:
    """CPU seconds of node ``name`` at wall time t (linear between samples; first / last sample outside)."""
    pts = [(w, c[name]) for w, c in series if name in c]
    if not pts:
        return 0.0
    if t <= pts[0][0]:
        return pts[0][1]
    for (wa, ca), (wb, cb) in zip(pts, pts[1:]):
        if wa <= t <= wb:
            return ca + (cb - ca) * (t - wa) / (wb - wa) if wb > wa else cb
    return pts[-1][1]


def graph_lockstep(sc: Path, controller: str, duration: float, work: Path, compose: bool = False) -> dict[str, Any]:
    """Steps/s of the full graph on resolved file ``sc``, and CPU per step of each node process between the
    first and last /clock (sampled from /proc every 50 ms; the recorder's until it exits, as it catches up)."""
    out = work / f"lockstep_{sc.stem}{'_composed' if compose else ''}"
    domain = random.randint(1, 101)
    timeout = int(60 + duration * 20)
    started = time.perf_counter()
    proc = subprocess.Popen(launch_command(sc, controller, duration, out, domain, timeout, compose),
                            env=child_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    series: list[tuple[float, dict[str, float]]] = []
    while proc.poll() is None and time.perf_counter() - started < timeout + 120:
        series.append((time.time(), _node_cpu(str(out))))
        time.sleep(0.05)
    _, stderr = proc.communicate(timeout=60)
    wall_total = time.perf_counter() - started
    if proc.returncode != 0:
        raise RuntimeError(f"launch_suite.sh failed ({proc.returncode}):\n{stderr[-3000:]}")
    counts = json.loads((out / controller / "bag_counts.json").read_text())
    first, last = counts["clock_source_first_ns"], counts["clock_source_last_ns"]
    steps = counts["received"]["/clock"] - 1
    seconds = (last - first) * 1e-9
    dt = 0.005
    t0, t1 = first * 1e-9, last * 1e-9
    names = sorted({n for _, c in series for n in c})
    cpu_us = {n: 1e6 * (_cpu_at(series, n, t1 if n != "recorder_node" else float("inf")) - _cpu_at(series, n, t0))
              / max(steps, 1) for n in names}
    # records that came in the controller's bundles (one delivery each) are counted under their topics
    delivered = counts["total_received"] - counts.get("bundle_parts_received", 0) + counts.get("bundles_received", 0)
    return {"steps": steps, "seconds": seconds, "steps_per_s": steps / seconds, "realtime_factor": steps * dt / seconds,
            "wall_total_s": wall_total, "messages": counts["total_written"], "delivered": delivered,
            "cpu_us_per_step": cpu_us}


def _steps_per_s(run_dir: Path) -> float:
    """Lockstep steps/s of a finished launch (bag_counts.json: /clock source times of the first and last step)."""
    counts = json.loads((run_dir / "bag_counts.json").read_text())
    return (counts["received"]["/clock"] - 1) / ((counts["clock_source_last_ns"] - counts["clock_source_first_ns"]) * 1e-9)


def two_graphs_at_once(sc: Path, controller: str, duration: float, work: Path, compose: bool) -> list[float]:
    """Steps/s of each of two full graphs run side by side (the main job's two lanes)."""
    timeout = int(60 + duration * 40)
    outs = [work / f"pair{i}_{sc.stem}{'_composed' if compose else ''}" for i in range(2)]
    domains = random.sample(range(1, 102), 2)
    procs = [subprocess.Popen(launch_command(sc, controller, duration, out, d, timeout, compose), env=child_env(d),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for out, d in zip(outs, domains)]
    for p in procs:
        _, err = p.communicate(timeout=timeout + 120)
        if p.returncode != 0:
            raise RuntimeError(f"launch_suite.sh failed ({p.returncode}):\n{err[-3000:]}")
    return [_steps_per_s(out / controller) for out in outs]


NODES = (("disturbance_node", ["-p", "use_sim_time:=true"]), ("noise_node", ["-p", "use_sim_time:=true"]),
         ("reference_node", ["-p", "use_sim_time:=true"]), ("controller_node", ["-p", "use_sim_time:=true", "-p",
                                                                            "autostart:=true"]),
         ("simulator_node", []))


def _compute_commands(sc: Path, controller: str, compose: bool) -> list[list[str]]:
    """The command lines of the five compute nodes: one process each, or one suite_container (the
    controller's own parameters then in a parameter file under its full name)."""
    bin_dir = Path(sys.executable).parent
    if not compose:
        return [[str(bin_dir / exe), "--ros-args", "-p", f"scenario_file:={sc}"] + args
                + (["-p", f"controller:={controller}"] if exe == "controller_node" else []) for exe, args in NODES]
    facts = graph_facts(sc)  # as launch_suite.sh --compose: the same executables and per-node parameters
    params = write_composed_parameters(sc.with_name(f"{sc.stem}_container_params.yaml"), "/auv", controller, facts)
    return [[str(bin_dir / "suite_container"), *composed_executables(facts), "--ros-args", "-p", f"scenario_file:={sc}",
             "--params-file", str(params)]]


def nodes_only_lockstep(sc: Path, controller: str, duration: float, compose: bool = False) -> dict[str, Any]:
    """The five compute nodes started directly on resolved file ``sc`` (``compose``: as one
    suite_container), no recorder; speed from a best-effort /clock listener."""
    domain = random.randint(1, 101)
    env = child_env(domain)
    listener = subprocess.Popen([sys.executable, __file__, "--listen-clock", str(duration * 20 + 60)], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
             for cmd in _compute_commands(sc, controller, compose)]
    try:
        procs[-1].wait(timeout=duration * 20 + 60)
        lout, lerr = listener.communicate(timeout=30)
    finally:
        for p in procs + [listener]:
            if p.poll() is None:
                p.send_signal(2)
        for p in procs + [listener]:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    lines = [ln for ln in lout.splitlines() if ln.startswith("{")]
    if not lines:
        raise RuntimeError(f"clock listener got nothing: {lerr[-2000:]}")
    d = json.loads(lines[-1])
    steps = (d["last_stamp_ns"] - d["first_stamp_ns"]) // 5_000_000
    seconds = (d["last_source_ns"] - d["first_source_ns"]) * 1e-9
    return {"steps": steps, "seconds": seconds, "steps_per_s": steps / seconds, "realtime_factor": steps * 0.005 / seconds}


def _raw_samples(msg_class: Any, topic: str, qos: Any, node_name: str, seconds: float) -> Any:
    """(stamp ns, DDS source timestamp ns) of each raw sample on ``topic``, for up to ``seconds`` or
    until quiet for 2 s after data (a plain wait-set loop in its own rclpy context)."""
    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    from auv_msgs_py.cdr_layout import leading_time_ns

    rclpy.init()
    node = rclpy.create_node(node_name)
    sub = node.create_subscription(msg_class, topic, lambda _m: None, qos, raw=True)
    ws = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, node.context.handle)
    end = time.monotonic() + seconds
    last_data = None
    try:
        while time.monotonic() < end:
            ws.clear_entities()
            ws.add_subscription(sub.handle)
            ws.wait(200_000_000)
            got = False
            while (taken := sub.handle.take_message(sub.msg_type, True)) is not None:
                yield leading_time_ns(taken[0]), int(taken[1]["source_timestamp"])
                got = True
            if got:
                last_data = time.monotonic()
            elif last_data is not None and time.monotonic() - last_data > 2.0:
                break
    finally:
        node.destroy_node()
        rclpy.shutdown()


def listen_clock(seconds: float) -> None:
    """First and last /clock (stamp, DDS source timestamp) until quiet for 2 s after data."""
    from rclpy.qos import qos_profile_sensor_data
    from rosgraph_msgs.msg import Clock

    first = last = None
    for pair in _raw_samples(Clock, "/clock", qos_profile_sensor_data, "bench_clock_listener", seconds):
        first = first or pair
        last = pair
    if first and last:
        print(json.dumps({"first_stamp_ns": first[0], "first_source_ns": first[1],
                          "last_stamp_ns": last[0], "last_source_ns": last[1]}), flush=True)


def graph_realtime(scenario: str, controller: str, duration: float, work: Path, load: int = 0) -> dict[str, Any]:
    """Realtime run with a bench subscriber on the controller's command topic, a wake-up probe (the
    machine's floor, measured meanwhile) and ``load`` busy-loop processes at normal priority."""
    sc = resolve_scenario(scenario, controller, duration, work, realtime=True)
    out = work / f"realtime_load{load}"
    domain = random.randint(1, 101)
    listener = subprocess.Popen([sys.executable, __file__, "--listen-commands", str(duration + 60)],
                                env=child_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(load)]
    probe = subprocess.Popen([sys.executable, __file__, "--wake-probe", str(duration + 8)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    try:
        proc = launch(sc, controller, duration, out, domain, timeout=int(60 + duration * 3))
        try:
            lout, lerr = listener.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            listener.kill()
            lout, lerr = listener.communicate()
        probe.terminate()
        pout, _ = probe.communicate(timeout=10)
    finally:
        for p in hogs + [probe, listener]:
            if p.poll() is None:
                p.kill()
                p.wait()
    # A realtime bag need not have one command per sample (best-effort odometry, keep-alive commands),
    # so its metrics step may fail; the jitter only needs the nodes to have run to the end.
    metrics_only = proc.returncode == 1 and ("computing metrics from the bag failed" in proc.stderr
                                             or "the bag is incomplete" in proc.stderr)
    if proc.returncode != 0 and not metrics_only:
        raise RuntimeError(f"launch_suite.sh (realtime) failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    lines = [ln for ln in lout.splitlines() if ln.startswith("{")]
    if not lines:
        raise RuntimeError(f"command listener got nothing: {lerr[-2000:]}")
    data = json.loads(lines[-1])
    result = command_timing(np.array(data["stamp_ns"], dtype=np.int64), np.array(data["source_ns"], dtype=np.int64))
    plines = [ln for ln in pout.splitlines() if ln.startswith("{")]
    result["probe"] = json.loads(plines[-1]) if plines else None
    sim_log = out / "logs" / "simulator.log"
    result["simulator_log"] = sim_log.read_text().strip().splitlines()[-1] if sim_log.exists() else ""
    result["expected"] = int(round(duration / 0.005)) + 1
    result["metrics_failed"] = metrics_only
    return result


def command_timing(stamps: np.ndarray, source: np.ndarray) -> dict[str, Any]:
    """Control-period jitter and drift of commands given their stamps t and publish times w (ns).

    Commands that share a stamp count once, by the first one published (the answer to that sample):
    the controller's keep-alive commands (zero while a fault lasts, a held command after 1.5 silent
    periods) are stamped with its node clock, the newest /clock, so they repeat the stamp of the
    sample answered before them. The first stamp is left out: before the run every keep-alive zero
    carries it. The number of repeated stamps is reported."""
    order = np.lexsort((source, stamps))
    stamps, source = stamps[order], source[order]
    first = np.insert(stamps[1:] != stamps[:-1], 0, True)
    extra = int(stamps.size - np.count_nonzero(first))
    stamps, source = stamps[first][1:], source[first][1:]
    rel = (source - source[0]) - (stamps - stamps[0])
    rel = rel - np.median(rel)
    period_err = np.abs(np.diff(source) - np.diff(stamps))
    return {
        "commands": int(stamps.size),
        "repeated_stamps": extra,
        "jitter_ms_p50": float(np.percentile(np.abs(rel), 50) * 1e-6),
        "jitter_ms_p99": float(np.percentile(np.abs(rel), 99) * 1e-6),
        "period_error_ms_p50": float(np.percentile(period_err, 50) * 1e-6),
        "period_error_ms_p99": float(np.percentile(period_err, 99) * 1e-6),
        "period_error_over_2ms_pct": float(np.mean(period_err > 2_000_000) * 100),
        "control_period_ms": float(np.median(np.diff(stamps)) * 1e-6),
    }


def wake_probe(seconds: float, period_ns: int = 5_000_000) -> None:
    """The machine's floor: lateness of a SCHED_FIFO (priority 10, if allowed) sleeper with deadlines
    every 5 ms, the chain's best case for one wake-up; prints its p50 / p99 until terminated."""
    import signal

    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
        fifo = True
    except (OSError, AttributeError):
        fifo = False
    late: list[int] = []
    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    t0 = time.monotonic_ns() + period_ns
    end = t0 + int(seconds * 1e9)
    k = 0
    while not stop["now"] and time.monotonic_ns() < end:
        deadline = t0 + k * period_ns
        now = time.monotonic_ns()
        if deadline > now:
            time.sleep((deadline - now) * 1e-9)
        late.append(time.monotonic_ns() - deadline)
        k = max(k + 1, (time.monotonic_ns() - t0) // period_ns + 1)  # skip what was missed
    a = np.array(late, dtype=np.float64) * 1e-6
    print(json.dumps({"fifo": fifo, "wakeups": int(a.size), "late_ms_p50": float(np.percentile(a, 50)),
                      "late_ms_p99": float(np.percentile(a, 99)), "over_2ms_pct": float(np.mean(a > 2.0) * 100)}),
          flush=True)


def listen_commands(seconds: float) -> None:
    """Collect (header stamp, DDS source timestamp) of every commanded wrench until quiet after data."""
    from auv_msgs_py.qos import qos_profile
    from auv_msgs_py.topics import TOPICS

    spec = TOPICS["commanded_wrench"]
    pairs = list(_raw_samples(spec.msg_class(), spec.resolve(), qos_profile(spec.qos_key(realtime=True)),
                              "bench_command_listener", seconds))
    print(json.dumps({"stamp_ns": [p[0] for p in pairs], "source_ns": [p[1] for p in pairs]}), flush=True)


# ------------------------------------------------------------------------------------ main
def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--ring-seconds", type=float, default=5.0)
    p.add_argument("--duration", type=float, default=25.0, help="simulated seconds of the lockstep run")
    p.add_argument("--realtime-duration", type=float, default=10.0)
    p.add_argument("--realtime-load", type=int, default=0,
                   help="also run the realtime graph with this many busy-loop processes (normal priority)")
    p.add_argument("--scenario", default="paper_ideal")
    p.add_argument("--controller", default="mrafc", choices=("lqr", "mrac", "mrafc"))
    p.add_argument("--profile", default="default", choices=("paper", "default"))
    p.add_argument("--layouts", type=lambda v: v.split(","), default=["paper", "standard"],
                   help="recording layouts of the lockstep runs, comma-separated (default: paper,standard)")
    p.add_argument("--skip-graph", action="store_true")
    p.add_argument("--skip-realtime", action="store_true")
    p.add_argument("--ring-member", type=int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--listen-commands", type=float, default=None, help=argparse.SUPPRESS)
    p.add_argument("--listen-clock", type=float, default=None, help=argparse.SUPPRESS)
    p.add_argument("--wake-probe", type=float, default=None, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.listen_clock is not None:
        listen_clock(args.listen_clock)
        return 0
    if args.wake_probe is not None:
        wake_probe(args.wake_probe)
        return 0
    if args.ring_member is not None:
        ring_member(args.ring_member, args.ring_seconds, warmup=1.0)
        return 0
    if args.listen_commands is not None:
        listen_commands(args.listen_commands)
        return 0

    print(f"bench_lockstep: {os.cpu_count()} CPUs")
    ring = run_ring(args.ring_seconds)
    print("DDS ring, 3 processes / 3 hops (Odometry, Odometry, Float64MultiArray; raw, wait-set loop):")
    print(f"  {ring['laps_per_s']:8.0f} laps/s   lap p50 {ring['lap_ms_p50']:.3f} ms  p99 {ring['lap_ms_p99']:.3f} ms"
          f"   = the lockstep bound (steps/s)")
    status = 0
    with tempfile.TemporaryDirectory(prefix="bench_lockstep_") as tmp:
        work = Path(tmp)
        if not args.skip_graph:
            results = {}
            for layout in args.layouts:
                sc = resolve_scenario(args.scenario, args.controller, args.duration, work, realtime=False,
                                      profile=args.profile, layout=layout)
                # the bound again just before each graph: on a shared machine the load drifts within minutes
                bound = ring["laps_per_s"] if layout == args.layouts[0] else run_ring(args.ring_seconds)["laps_per_s"]
                results[layout] = g = graph_lockstep(sc, args.controller, args.duration, work)
                g["nodes_only"] = o = nodes_only_lockstep(sc, args.controller, args.duration)
                ratio = g["steps_per_s"] / bound
                print(f"full graph lockstep, recording layout {layout} ({args.scenario}/{args.controller}, profile "
                      f"{args.profile}, 200 Hz, {args.duration:g} s simulated, 6 processes incl. recorder):")
                print(f"  {g['steps_per_s']:8.0f} steps/s  ({g['steps']} steps in {g['seconds']:.2f} s; "
                      f"{g['messages']} messages recorded = {g['messages'] / (g['steps'] + 1):.1f} per step, "
                      f"{g['delivered'] / (g['steps'] + 1):.1f} of them over DDS; "
                      f"launch total {g['wall_total_s']:.1f} s)")
                print(f"  ratio to the ring bound ({bound:.0f} laps/s just before): {ratio:.2f}   (target >= 0.40)"
                      f"{'' if ratio >= 0.40 else '  BELOW TARGET'}")
                print(f"  real-time factor: {g['realtime_factor']:.1f}x")
                cpu = g["cpu_us_per_step"]
                total = sum(cpu.values())
                print("  CPU per step (us, all threads of each process; the recorder's until it exits):")
                print("   " + "  ".join(f"{n.removesuffix('_node')} {v:.0f}" for n, v in cpu.items())
                      + f"  total {total:.0f} -> {os.cpu_count()} cores allow at most "
                      f"{os.cpu_count() * 1e6 / total if total else float('inf'):.0f} steps/s")
                o_ratio = o["steps_per_s"] / bound
                print(f"  compute nodes only (5 processes started directly, no recorder): {o['steps_per_s']:.0f} steps/s"
                      f"  ratio {o_ratio:.2f} (target >= 0.60){'' if o_ratio >= 0.60 else '  BELOW TARGET'}"
                      f"  real-time factor {o['realtime_factor']:.1f}x")
                print(f"  the recorder costs {100 * (1 - g['steps_per_s'] / o['steps_per_s']):.0f}% of the lockstep speed here")
            layout = args.layouts[0]
            sc = resolve_scenario(args.scenario, args.controller, args.duration, work, realtime=False,
                                  profile=args.profile, layout=layout)
            bound = run_ring(args.ring_seconds)["laps_per_s"]
            c = graph_lockstep(sc, args.controller, args.duration, work, compose=True)
            ratio = c["steps_per_s"] / bound
            print(f"composed graph lockstep (launch_suite.sh --compose: every node but the recorder in one process; "
                  f"layout {layout}):")
            print(f"  {c['steps_per_s']:8.0f} steps/s  ratio to the ring bound ({bound:.0f} laps/s just before): "
                  f"{ratio:.2f}   (target >= 0.40){'' if ratio >= 0.40 else '  BELOW TARGET'}; "
                  f"{c['steps_per_s'] / results[layout]['steps_per_s']:.2f}x the one-process-per-node graph above")
            print("  (its critical path stays inside one process; the ring's crosses 3)")
            cpu = c["cpu_us_per_step"]
            print("  CPU per step (us): " + "  ".join(f"{n.removesuffix('_node')} {v:.0f}" for n, v in cpu.items())
                  + f"  total {sum(cpu.values()):.0f} ({sum(cpu.values()) / sum(results[layout]['cpu_us_per_step'].values()):.2f}x)")
            o = nodes_only_lockstep(sc, args.controller, args.duration, compose=True)
            o_ratio = o["steps_per_s"] / bound
            print(f"  compute nodes only, composed (one suite_container, no recorder): {o['steps_per_s']:.0f} steps/s"
                  f"  ratio {o_ratio:.2f} (target >= 0.60){'' if o_ratio >= 0.60 else '  BELOW TARGET'}")
            separate = two_graphs_at_once(sc, args.controller, args.duration, work, compose=False)
            composed = two_graphs_at_once(sc, args.controller, args.duration, work, compose=True)
            print(f"two graphs at once (the main job's two lanes; layout {layout}): one process per node "
                  f"{' / '.join(f'{v:.0f}' for v in separate)} steps/s, composed "
                  f"{' / '.join(f'{v:.0f}' for v in composed)} steps/s = {sum(composed) / sum(separate):.2f}x")
            if len(results) == 2:
                p, st = results["paper"], results["standard"]
                print(f"standard / paper layout in this run: full graph {st['steps_per_s'] / p['steps_per_s']:.2f}x "
                      f"steps/s, {sum(st['cpu_us_per_step'].values()) / sum(p['cpu_us_per_step'].values()):.2f}x "
                      f"CPU per step; compute nodes {st['nodes_only']['steps_per_s'] / p['nodes_only']['steps_per_s']:.2f}x")
            print(f"  load average during the bench: {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
                  f"(other work on the machine slows every number: compare ratios within one run)")
        if not args.skip_realtime:
            for load in sorted({0, args.realtime_load}):
                r = graph_realtime(args.scenario, args.controller, args.realtime_duration, work, load)
                print(f"realtime mode ({args.realtime_duration:g} s, control period {r['control_period_ms']:.1f} ms, "
                      f"{r['commands']} commands"
                      + (f", {load} busy-loop process(es) running" if load else "") + "):")
                print(f"  control-period jitter |dw - dt| between consecutive commands: p50 "
                      f"{r['period_error_ms_p50']:.3f} ms  p99 {r['period_error_ms_p99']:.3f} ms   (target p99 <= 2 ms)"
                      f"{'' if r['period_error_ms_p99'] <= 2.0 else '  ABOVE TARGET'};  "
                      f"{r['period_error_over_2ms_pct']:.1f}% above 2 ms")
                print(f"  drift of command publish time vs its stamp (median removed): p50 {r['jitter_ms_p50']:.3f} ms"
                      f"  p99 {r['jitter_ms_p99']:.3f} ms")
                pr = r["probe"]
                if pr:
                    print(f"  floor meanwhile: a {'SCHED_FIFO' if pr['fifo'] else 'normal-priority'} 5 ms sleeper "
                          f"wakes late by p50 {pr['late_ms_p50']:.3f} ms  p99 {pr['late_ms_p99']:.3f} ms "
                          f"({pr['over_2ms_pct']:.1f}% above 2 ms)")
                print(f"  commands received: {r['commands']} distinct stamps of {r['expected']} samples "
                      f"(+{r['repeated_stamps']} keep-alive commands repeating a stamp)"
                      + ("; the suite's bag metrics step failed on this realtime bag (not part of this measure)"
                         if r["metrics_failed"] else ""))
                if r["simulator_log"]:
                    print(f"  simulator: {r['simulator_log'].split(']: ', 1)[-1]}")
    return status


if __name__ == "__main__":
    sys.exit(main())
