"""Helpers of the node tests (fixtures in conftest.py): resolved scenario files, node processes and a
test-side rclpy peer in its own Context.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

def resolved_scenario(path: Path, name: str = "paper_ideal", profile: str = "paper", duration: float = 1.0,
                      seed: int | None = None, edit: Callable[[dict], None] | None = None) -> Path:
    """Write the resolved scenario NAME (profile, duration, seed) to ``path``; ``edit`` changes the mapping."""
    import yaml

    from auv_eval.scenario import Overrides, resolve_scenario, scenario_yaml

    sc = resolve_scenario(name, profile=profile, overrides=Overrides(seed=seed, duration=duration))
    text = scenario_yaml(sc)
    if edit is not None:
        data = yaml.safe_load(text)
        edit(data)
        text = yaml.safe_dump(data, sort_keys=False)
    path.write_text(text, encoding="utf-8")
    return path


class NodeProcess:
    """One node started as ``python -m module --ros-args -p ...``; output goes to a log file."""

    def __init__(self, module: str, params: dict[str, Any], env: dict[str, str], log: Path) -> None:
        args = [sys.executable, "-m", module, "--ros-args"]
        for k, v in params.items():
            value = str(v).lower() if isinstance(v, bool) else str(v)
            args += ["-p", f"{k}:={value}"]
        self.log_path = log
        self._log = log.open("w")
        self.proc = subprocess.Popen(args, env=env, stdout=self._log, stderr=subprocess.STDOUT)

    def wait(self, timeout: float) -> int:
        return self.proc.wait(timeout=timeout)

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._log.close()
        return self.proc.returncode

    @property
    def output(self) -> str:
        self._log.flush()
        return self.log_path.read_text()


class Peer:
    """A test-side rclpy node in its own Context, spun on demand with a SingleThreadedExecutor."""

    def __init__(self, name: str) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context, start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def settle(self, seconds: float) -> None:
        """Spin for ``seconds`` (discovery traffic flows) whatever arrives."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def spin_until(self, condition: Callable[[], bool], timeout: float, what: str = "condition") -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out after {timeout} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.02)

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def lockstep_qos() -> Any:
    """What the nodes use for the per-step streams (reliable, keep-all)."""
    from auv_msgs_py.ros_runtime.qos_profiles import topic_qos

    return topic_qos("odom_true", "lockstep")


def wait_readers(peer: Peer, publisher: Any, count: int = 1, timeout: float = 20.0) -> None:
    """Spin ``peer`` until ``publisher`` has matched ``count`` readers (the node passed its gate)."""
    peer.spin_until(lambda: publisher.get_subscription_count() >= count, timeout,
                    f"{count} reader(s) on {publisher.topic_name}")


def wait_writers(peer: Peer, subscription: Any, count: int = 1, timeout: float = 20.0) -> None:
    peer.spin_until(lambda: subscription.get_publisher_count() >= count, timeout,
                    f"{count} writer(s) on {subscription.topic_name}")


def wait_exit(proc: NodeProcess, peer: Peer, timeout: float = 20.0) -> int:
    """Spin ``peer`` (so DDS keeps flowing) until the node process exits; its exit code."""
    peer.spin_until(lambda: proc.proc.poll() is not None, timeout, "the node to exit")
    return proc.proc.returncode
