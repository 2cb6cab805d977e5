"""scripts/launch_suite.sh end to end: six processes over real DDS, against the in-process runner.

For each case a short scenario (1.5 s simulated, 301 samples) runs once as the node graph
and once in process (``auv-experiment run``) with the same scenario, profile and seed. The DDS bag
must hold one message per sample on every per-sample topic (bag times exactly k * dt_ns), the path
once, and agree with the in-process bag message by message within 1e-12 in every decoded number
(/diagnostics excluded: the nodes' health messages are not the runner's per-sample status).
metrics.json from the bag must give the runner's numbers.

With sensor noise under the default profile the estimator node runs between the noise injector and
the controller (seven processes), and both bags carry its filtered odometry with the filter's covariance.
The measured odometry carries the noise model's covariance in both bags (runner: bag_writer's
RunRecord.measured_covariance). By default the in-process controller gets the Euler angles while
the controller node reads the attitude back from the odometry quaternion (differences of a few
1e-16 that grow to ~1e-13 within 1.5 s); ``auv-experiment run --odometry-round-trip`` feeds it the
states as the nodes decode them, and its bag equals the DDS bag bit for bit.
"""
from __future__ import annotations

import importlib.util
import json
import math
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

import yaml

from bag_compare import BagComparison, compare_bags
from auv_eval.bags.opening import open_bag
from auv_eval.bags.samples import TopicSamples, sample_report, sample_topic
from auv_eval.experiment.scenario import read_resolved, scenario_path
from auv_msgs_py.topics import INTERNAL_TOPIC_KEYS, STANDARD_TOPIC_KEYS, TOPICS, concrete_topics

from ros_process_helpers import VENV_BIN, ros_env, run_launch

DURATION = 1.5
#: rov_spiral with the standard layout's opt-in topics switched on (a scenario file of its own).
OPT_IN = {"cmd_thrust": True, "internals": True}
CASES = [  # controller, scenario, profile, seed, recording section added to the scenario file
    ("lqr", "paper_ideal", "default", None, None),  # layout standard
    ("mrac", "paper_disturbance", "paper", None, None),  # layout paper: every topic
    ("mrafc", "paper_noise", "paper", 7, None),  # sensor noise straight into the feedback (the paper profile)
    ("mrafc", "paper_noise_1p0", "default", 3, None),  # ... through the estimator node (the default profile)
    ("mrac", "rov_spiral", "default", None, OPT_IN),  # the 8-thruster BlueROV2 Heavy, opt-in topics
    ("lqr", "robust_current", "default", None, None),  # a perturbed plant (plant section) in the simulator node
]
DIAGNOSTICS = TOPICS["diagnostics"].resolve()
PATH = TOPICS["reference_path"].resolve()
TF, TF_STATIC = TOPICS["tf"].resolve(), TOPICS["tf_static"].resolve()
MEASURED = TOPICS["odom_measured"].resolve()
FILTERED = TOPICS["odom_filtered"].resolve()
COVARIANCES = ("pose.covariance", "twist.covariance")
TOLERANCE = 1e-12
#: Behind the estimator the loop amplifies the ~1e-16 of the quaternion round trip more (Kalman and
#: control gains in series): measured up to 6e-11 N in the thrusts over 1.5 s, 4 seeds, at k = 1.
TOLERANCE_WITH_ESTIMATOR = 1e-9


@dataclass
class Runs:
    controller: str
    launch_dir: Path
    in_process_dir: Path
    wire_dir: Path
    launch: subprocess.CompletedProcess
    leftovers: list[tuple[int, str]]

    @property
    def tolerance(self) -> float:
        """How far the float-state in-process bag may be from the DDS bag (the round-trip one: 0)."""
        estimator = read_resolved(self.launch_dir / "scenario.yaml").estimator.enabled
        return TOLERANCE_WITH_ESTIMATOR if estimator else TOLERANCE

    @property
    def bag(self) -> Path:
        return self.launch_dir / self.controller / "bag"

    @property
    def reference_bag(self) -> Path:
        return self.in_process_dir / self.controller / "bag"

    def comparison(self, skip_covariance: bool = True) -> BagComparison:
        skip = {MEASURED: COVARIANCES, FILTERED: COVARIANCES} if skip_covariance else None
        return compare_bags(self.bag, self.reference_bag, ignore=[DIAGNOSTICS], skip_fields=skip)


def _with_recording(scenario: str, recording: dict | None, root: Path) -> str:
    """The scenario NAME, or a copy of its file with ``recording`` added."""
    if recording is None:
        return scenario
    data = yaml.safe_load(scenario_path(scenario).read_text())
    data["recording"] = recording
    path = root / f"{scenario}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


@pytest.fixture(scope="module", params=CASES, ids=[f"{c[0]}-{c[1]}" for c in CASES])
def runs(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Runs:
    controller, scenario, profile, seed, recording = request.param
    root = tmp_path_factory.mktemp(f"launch_{controller}")
    scenario = _with_recording(scenario, recording, root)
    extra = ["--profile", profile] + (["--seed", str(seed)] if seed is not None else [])
    out = root / "launch"
    proc, leftovers = run_launch(scenario, controller, out, DURATION, extra)
    cmd = [str(VENV_BIN / "auv-experiment"), "run", "--scenario", scenario, "--controller", controller,
           "--profile", profile, "--duration", str(DURATION), "--out", str(root / "in_process"), "--quiet"]
    if seed is not None:
        cmd += ["--seed", str(seed)]
    ref = subprocess.run(cmd, env=ros_env(0), capture_output=True, text=True, timeout=120)
    assert ref.returncode == 0, ref.stderr
    wire_cmd = [a if a != str(root / "in_process") else str(root / "in_process_wire") for a in cmd]
    wire = subprocess.run(wire_cmd + ["--odometry-round-trip"], env=ros_env(0), capture_output=True, text=True,
                          timeout=120)
    assert wire.returncode == 0, wire.stderr
    return Runs(controller, out, root / "in_process", root / "in_process_wire", proc, leftovers)


@pytest.mark.ros
def test_the_launch_succeeds_and_leaves_no_process(runs: Runs) -> None:
    assert runs.launch.returncode == 0, runs.launch.stdout + runs.launch.stderr
    assert runs.leftovers == []
    assert "done in" in runs.launch.stdout
    for node in ("recorder", "simulator", "disturbance", "noise", "reference", "controller"):
        assert (runs.launch_dir / "logs" / f"{node}.log").is_file(), node
    if importlib.util.find_spec("tf2_msgs") is None:  # the PyPI wheels: the simulator says why it has no /tf
        assert "tf2_msgs is not installed" in (runs.launch_dir / "logs" / "simulator.log").read_text()
    estimator_on = read_resolved(runs.launch_dir / "scenario.yaml").estimator.enabled
    assert (runs.launch_dir / "logs" / "estimator.log").is_file() == estimator_on


@pytest.mark.ros
def test_every_sample_topic_has_one_message_per_step_and_the_path_one(runs: Runs) -> None:
    sc = read_resolved(runs.launch_dir / "scenario.yaml")
    n_samples = sc.simulation.n_steps + 1
    assert n_samples == round(DURATION / sc.simulation.dt) + 1
    report = sample_report(runs.bag, sc.simulation.dt_ns)
    assert report[PATH].count == 1
    assert report.get(TF_STATIC, TopicSamples(TF_STATIC, 1, 0, 0, 0, 0)).count == 1
    assert (TF_STATIC in report) == sc.recording.tf == (TF in report)
    sample_topics = [t for t in report if sample_topic(t)]
    # /clock, 3 odometry streams, 2 wrenches, 2 thrust records [+ /tf, filtered, per-thruster, internals]
    assert len(sample_topics) >= 8
    for topic in sample_topics:
        r = report[topic]
        assert r.count == n_samples and r.complete, f"{topic}: {r}"
        assert r.first_ns == 0 and r.last_ns == (n_samples - 1) * sc.simulation.dt_ns


@pytest.mark.ros
def test_the_bag_holds_exactly_the_topics_of_the_recording_layout(runs: Runs) -> None:
    """paper: every topic of the table; standard: the STANDARD_TOPIC_KEYS (8 per step), plus the opt-in
    groups the scenario names. /diagnostics is declared but quiet in a healthy lockstep run, and a
    law has only its own internals (LQR none, MRAC no memberships)."""
    sc = read_resolved(runs.launch_dir / runs.controller / "scenario.yaml")
    names = tuple(t.name for t in sc.vehicle.thrusters)
    declared = set(concrete_topics(thrusters=names, keys=sc.topic_keys))
    internals = {TOPICS[k].resolve() for k in INTERNAL_TOPIC_KEYS}
    with open_bag(runs.bag) as bag:
        recorded = set(bag.topics)
    absent = {DIAGNOSTICS} | internals | (set() if sc.estimator.enabled else {FILTERED}) \
        | (set() if sc.recording.tf else {TF, TF_STATIC})  # declared keys this run has nothing on
    assert recorded <= declared and declared - recorded <= absent
    assert bool(recorded & internals) == (runs.controller != "lqr" and bool(declared & internals))
    layout = sc.recording.layout
    assert layout == ("paper" if sc.provenance["profile"] == "paper" else "standard")
    if layout == "standard":
        assert set(sc.topic_keys) == set(STANDARD_TOPIC_KEYS) | (
            {"thruster_cmd_thrust", *INTERNAL_TOPIC_KEYS} if runs.controller == "mrac" else set())


@pytest.mark.ros
def test_one_command_topic_per_thruster_of_the_vehicle(runs: Runs) -> None:
    """The per-thruster topics are the scenario vehicle's (8 on the BlueROV2 Heavy), all recorded, where
    the layout has them (paper, or standard with recording.cmd_thrust); else none is."""
    sc = read_resolved(runs.launch_dir / runs.controller / "scenario.yaml")
    names = [t.name for t in sc.vehicle.thrusters]
    want = set(concrete_topics(thrusters=names, keys=["thruster_cmd_thrust"])) \
        if "thruster_cmd_thrust" in sc.topic_keys else set()
    got = {t for t in sample_report(runs.bag, sc.simulation.dt_ns) if t.endswith("/cmd_thrust")}
    assert got == want and len(got) == (len(names) if want else 0)


@pytest.mark.ros
def test_the_dds_bag_agrees_with_the_in_process_bag(runs: Runs) -> None:
    cmp = runs.comparison()
    assert cmp.only_in_a == [] and cmp.only_in_b == [], cmp.summary()
    for t in cmp.topics.values():
        assert t.count_a == t.count_b and t.timestamps_equal, cmp.summary()
    assert cmp.max_abs_difference <= runs.tolerance, cmp.summary()
    # inputs that do not depend on the closed loop are bit-identical
    for topic in ("/clock", TOPICS["reference_state"].resolve(), PATH):
        assert cmp.topics[topic].identical, topic
    if TF in cmp.topics:  # recording.tf (default profile): written from the true odometry, same bytes
        assert cmp.topics[TF_STATIC].identical


@pytest.mark.ros
def test_metrics_from_the_dds_bag_equal_the_runner_metrics(runs: Runs) -> None:
    ours = json.loads((runs.launch_dir / runs.controller / "metrics.json").read_text())
    theirs = json.loads((runs.in_process_dir / runs.controller / "metrics.json").read_text())
    assert ours["samples_recorded"] == ours["samples_expected"] == theirs["samples_expected"]
    for group in ("rms", "max_abs"):
        for axis, v in theirs[group].items():
            assert math.isclose(ours[group][axis], v, rel_tol=0, abs_tol=runs.tolerance), (group, axis)
    assert ours["saturation_fraction"] == theirs["saturation_fraction"]
    assert ours["diverged"] == theirs["diverged"]


@pytest.mark.ros
def test_measured_odometry_covariance_matches_the_runner(runs: Runs) -> None:
    if runs.controller != "mrafc":  # the noisy case
        pytest.skip("no sensor noise in this case")
    cmp = runs.comparison(skip_covariance=False)
    assert cmp.topics[MEASURED].max_abs_difference <= runs.tolerance, cmp.summary()
    # and the covariance is really there (the noise model's diagonal std^2), not zero on both sides
    from auv_eval.bags.reading import read_decoded

    _, msg = read_decoded(runs.reference_bag, [MEASURED])[MEASURED][0]
    assert max(abs(float(v)) for v in msg.pose.covariance) > 0.0


@pytest.mark.ros
def test_the_filtered_odometry_is_recorded_exactly_when_the_estimator_runs(runs: Runs) -> None:
    """The estimator node's topic is in the DDS bag iff the scenario's estimator is on, one message
    per sample, its covariance the filter's own (the prior fused with the first sample, then
    shrinking) and equal to the in-process run's."""
    sc = read_resolved(runs.launch_dir / "scenario.yaml")
    report = sample_report(runs.bag, sc.simulation.dt_ns)
    if not sc.estimator.enabled:
        assert FILTERED not in report
        return
    assert report[FILTERED].count == sc.simulation.n_steps + 1 and report[FILTERED].complete
    from auv_eval.bags.reading import read_decoded

    msgs = read_decoded(runs.bag, [FILTERED])[FILTERED]
    first, last = (float(msgs[i][1].pose.covariance[0]) for i in (0, -1))
    assert 0.0 < first < sc.estimator.config.initial_std[0] ** 2 and 0.0 < last < 0.5 * first
    cmp = runs.comparison(skip_covariance=False)
    assert cmp.topics[FILTERED].max_abs_difference <= runs.tolerance, cmp.summary()


@pytest.mark.ros
def test_the_dds_bag_is_bit_identical_to_the_in_process_bag_with_the_odometry_round_trip(runs: Runs) -> None:
    cmp = compare_bags(runs.bag, runs.wire_dir / runs.controller / "bag", ignore=[DIAGNOSTICS])
    assert cmp.identical, cmp.summary()
