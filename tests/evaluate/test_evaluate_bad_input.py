"""Bad input gives one stderr line naming the problem, exit status 2 and no traceback; damaged but
readable bags (truncated MCAP, a writer killed with SIGKILL, metadata.yaml missing) are evaluated up to
their last complete message with a warning."""
from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from auv_eval.evaluate_cli import main
from auv_msgs_py.topics import TOPICS

from evaluate_helpers import child_env, evaluate_subprocess, report_runs, rewrite_bag, stderr_lines

TOL = 1e-12


def evaluate(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, list[str]]:
    code = main(list(args))
    return code, stderr_lines(capsys.readouterr().err)


def assert_one_line_error(code: int, lines: list[str], *words: str) -> None:
    assert code == 2, lines
    assert len(lines) == 1, lines
    assert lines[0].startswith("auv-evaluate: error: ") and "Traceback" not in lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])


def mcap_of(run: Path) -> Path:
    (mcap,) = (run / "bag").glob("*.mcap")
    return mcap


# ------------------------------------------------------------------------------ one-line errors
def test_missing_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, lines = evaluate(capsys, str(tmp_path / "nope"), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, "nope", "does not exist")
    assert not (tmp_path / "r").exists()  # nothing written for bad input


def test_zero_byte_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "run.mcap"
    empty.write_bytes(b"")
    code, lines = evaluate(capsys, str(empty), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, "run.mcap", "empty file")


@pytest.mark.parametrize("name", ["noise.mcap", "noise.db3", "notes.txt"])
def test_garbage_file(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    junk = tmp_path / name
    junk.write_bytes(np.random.default_rng(1).bytes(4096))
    code, lines = evaluate(capsys, str(junk), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, name)
    assert "not a" in lines[0]


def test_directory_without_a_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    d = tmp_path / "empty_dir"
    (d / "sub").mkdir(parents=True)
    (d / "sub" / "readme.txt").write_text("no bag here")
    code, lines = evaluate(capsys, str(d), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, "empty_dir", "no rosbag2 bag")


def test_bag_without_the_state_topic(mrafc_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rewrite_bag(mrafc_run / "bag", tmp_path / "b", keep=[TOPICS["reference_state"].resolve(), "/clock"])
    code, lines = evaluate(capsys, str(tmp_path / "b"), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, "no state topic", TOPICS["odom_true"].resolve(), "--topics state=")


def test_bag_without_the_reference(mrafc_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rewrite_bag(mrafc_run / "bag", tmp_path / "b", keep=[TOPICS["odom_true"].resolve()])
    code, lines = evaluate(capsys, str(tmp_path / "b"), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, "no reference topic", TOPICS["reference_state"].resolve())


def test_empty_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    with Writer(tmp_path / "b", version=9) as w:
        w.add_connection(TOPICS["odom_true"].resolve(), "nav_msgs/msg/Odometry", typestore=ts)
        w.add_connection(TOPICS["reference_state"].resolve(), "nav_msgs/msg/Odometry", typestore=ts)
    code, lines = evaluate(capsys, str(tmp_path / "b"), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, "no messages")


def test_wrong_message_type_for_a_topic(mrafc_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The state topic recorded as WrenchStamped: named with its type and the expected ones."""
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    W = ts.types["geometry_msgs/msg/WrenchStamped"]
    V = ts.types["geometry_msgs/msg/Vector3"]
    Wr = ts.types["geometry_msgs/msg/Wrench"]
    topic = TOPICS["odom_true"].resolve()
    rewrite_bag(mrafc_run / "bag", tmp_path / "b",
                retype={topic: ("geometry_msgs/msg/WrenchStamped",
                                lambda t, m: W(header=m.header, wrench=Wr(force=V(x=1.0, y=0.0, z=0.0),
                                                                          torque=V(x=0.0, y=0.0, z=0.0))))})
    code, lines = evaluate(capsys, str(tmp_path / "b"), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, topic, "geometry_msgs/msg/WrenchStamped", "nav_msgs/msg/Odometry")


def test_bytes_that_do_not_match_the_declared_type(mrafc_run: Path, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """A connection declared Odometry whose messages are WrenchStamped bytes (mismatched types)."""
    from rosbags.rosbag2 import Reader, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    wrench, odom = TOPICS["disturbance_wrench"].resolve(), TOPICS["odom_true"].resolve()
    with Reader(mrafc_run / "bag") as r, Writer(tmp_path / "b", version=9) as w:
        c_state = w.add_connection(odom, "nav_msgs/msg/Odometry", typestore=ts)
        c_ref = w.add_connection(TOPICS["reference_state"].resolve(), "nav_msgs/msg/Odometry", typestore=ts)
        for c, t, data in r.messages(connections=[c for c in r.connections if c.topic in (wrench, c.topic)]):
            if c.topic == wrench:
                w.write(c_state, t, data)
            elif c.topic == TOPICS["reference_state"].resolve():
                w.write(c_ref, t, data)
    code, lines = evaluate(capsys, str(tmp_path / "b"), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, odom, "cannot be decoded as nav_msgs/msg/Odometry")


def test_bad_options_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], mrafc_run: Path) -> None:
    for args, word in ((["--topics", "state"], "role=TOPIC"), (["--topics", "speed=/x"], "unknown role"),
                       (["--topics", "state=none"], "required"), (["--thrust-limit", "-1"], "> 0"),
                       (["--convention", "XYZ"], "invalid choice"), (["--settling-band", "2"], "settling")):
        code, lines = evaluate(capsys, str(mrafc_run), "--out", str(tmp_path / "r"), *args)
        assert_one_line_error(code, lines, word)


def test_explicit_topic_missing_from_the_bag(mrafc_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, lines = evaluate(capsys, str(mrafc_run), "--out", str(tmp_path / "r"), "--topics", "disturbance=/no/such")
    assert_one_line_error(code, lines, "/no/such")


def test_subprocess_error_has_no_traceback(tmp_path: Path) -> None:
    junk = tmp_path / "x.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 50)
    proc = evaluate_subprocess(str(junk), "--out", str(tmp_path / "r"))
    assert proc.returncode == 2
    assert len(stderr_lines(proc.stderr)) == 1 and "Traceback" not in proc.stderr
    assert "x.mcap" in proc.stderr


def test_skip_bad_evaluates_the_rest(mrafc_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not a bag")
    code, lines = evaluate(capsys, str(mrafc_run), str(junk), "--out", str(tmp_path / "r"), "--skip-bad", "--no-figures")
    assert code == 0
    assert any("skipped" in line and "junk.mcap" in line for line in lines)
    assert list(report_runs(tmp_path / "r")) == ["paper_ideal/mrafc"]


# ------------------------------------------------------------------------------ damaged but readable
def _full_metrics(run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> dict:
    code, lines = evaluate(capsys, str(run), "--out", str(tmp_path / "full"), "--no-figures")
    assert code == 0, lines
    return report_runs(tmp_path / "full")["paper_ideal/mrafc"]


def _prefix_rms(run: Path, n: int) -> dict[str, float]:
    """RMS over the first n samples of the intact bag (the metric is a mean over samples)."""
    from auv_eval.evaluation.run_discovery import describe_run
    from auv_eval.evaluation.run_loading import load_run
    from auv_eval.metrics import AXES, rms, tracking_error

    data = load_run(describe_run(run / "bag"))
    return dict(zip(AXES, rms(tracking_error(data.x_true[:n, :6], data.tracked[:n])).tolist()))


def test_metadata_yaml_missing_reads_the_mcap_directly(mrafc_run: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    runner = json.loads((mrafc_run / "metrics.json").read_text())
    (mrafc_run / "bag" / "metadata.yaml").unlink()
    code, lines = evaluate(capsys, str(mrafc_run), "--out", str(tmp_path / "r"), "--no-figures")
    assert code == 0
    assert any("warning" in line and "metadata.yaml is missing" in line for line in lines)
    m = report_runs(tmp_path / "r")["paper_ideal/mrafc"]["metrics"]
    for axis, v in runner["rms"].items():
        assert m["rms"][axis] == pytest.approx(v, abs=TOL)


@pytest.mark.parametrize("fraction", [0.35, 0.7, 0.95])
@pytest.mark.parametrize("metadata", ["kept", "removed"])
def test_truncated_mcap_is_evaluated_up_to_its_last_complete_chunk(
        fraction: float, metadata: str, mrafc_run: Path, intact_mrafc: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    full = _full_metrics(mrafc_run, tmp_path, capsys)
    mcap = mcap_of(mrafc_run)
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * fraction)])
    if metadata == "removed":  # what a killed writer leaves
        (mrafc_run / "bag" / "metadata.yaml").unlink()
    code, lines = evaluate(capsys, str(mrafc_run), "--out", str(tmp_path / "r"), "--no-figures")
    assert code == 0, lines
    assert any("partially written bag" in line for line in lines), lines
    entry = report_runs(tmp_path / "r")["paper_ideal/mrafc"]
    n = entry["metrics"]["samples"]
    assert 0 < n < full["metrics"]["samples"]
    assert entry["read_mode"] == "salvage"
    # the same numbers as the intact bag's first n samples (header.stamp alignment, nothing shifted)
    for axis, v in _prefix_rms(intact_mrafc, n).items():
        assert entry["metrics"]["rms"][axis] == pytest.approx(v, abs=TOL)


@pytest.mark.parametrize("keep_bytes", [0, 8, 300])
def test_mcap_truncated_before_any_complete_chunk(keep_bytes: int, mrafc_run: Path, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    mcap = mcap_of(mrafc_run)
    mcap.write_bytes(mcap.read_bytes()[:keep_bytes])
    code, lines = evaluate(capsys, str(mrafc_run), "--out", str(tmp_path / "r"))
    assert_one_line_error(code, lines, str(mrafc_run / "bag"))


_KILLED_WRITER = r"""
import os, signal, sys
from rosbags.rosbag2 import Reader
from auv_eval.bags.writer import BagWriter
src, dst, stop_ns = sys.argv[1], sys.argv[2], int(sys.argv[3])
w = BagWriter(dst)
with Reader(src) as r:
    for c in r.connections:
        w.add_topic(c.topic, c.msgtype, "lockstep")
    last = None
    for c, t, data in r.messages():
        if last is not None and t != last and t % 500_000_000 == 0:
            w.flush()  # a chunk closed every 0.5 s of bag time, as the recorder does every second
        if t > stop_ns:
            break
        w.write(c.topic, t, data)
        last = t
os.kill(os.getpid(), signal.SIGKILL)
"""


def test_bag_of_a_writer_killed_with_sigkill(mrafc_run: Path, intact_mrafc: Path, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """The recorder's chunked writer killed at bag time 2.2 s: the chunks closed up to 2.0 s are evaluated."""
    bag = tmp_path / "killed" / "bag"
    bag.parent.mkdir()
    proc = subprocess.run([sys.executable, "-c", _KILLED_WRITER, str(mrafc_run / "bag"), str(bag), "2200000000"],
                          env=child_env(), capture_output=True, text=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    assert not (bag / "metadata.yaml").exists()
    shutil.copy(mrafc_run / "scenario.yaml", bag.parent / "scenario.yaml")
    code, lines = evaluate(capsys, str(bag), "--out", str(tmp_path / "r"), "--no-figures")
    assert code == 0, lines
    assert any("partially written bag" in line for line in lines)
    (entry,) = report_runs(tmp_path / "r").values()
    # the last flush before the kill closed the chunk ending with the samples below t = 2.0 s (dt = 5 ms):
    # samples k = 0 .. 399 are complete, the open chunk (2.0 .. 2.2 s) is lost
    assert entry["metrics"]["samples"] == 400
    for axis, v in _prefix_rms(intact_mrafc, 400).items():
        assert entry["metrics"]["rms"][axis] == pytest.approx(v, abs=TOL)
