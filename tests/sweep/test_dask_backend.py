"""The dask backend of `auv-experiment sweep` (issue 12 item 5): a LocalCluster of several worker
processes gives the process pool's numbers bit for bit; a scheduler that does not answer, or a sweep
without dask installed, is one line and exit status 2."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable

import pytest

from cli_env import REPO, cli_env

pytest.importorskip("distributed")


def _one_line_error(proc: Any) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    return lines[0]


def test_local_cluster_gives_the_pool_numbers(tmp_path: Path) -> None:
    from auv_eval.sweeps.definition import SweepSpec
    from auv_eval.sweeps.runner import run_sweep

    # noise 0: one seed-independent scalar run per law; k = 0.15 with 3 jobs: ensembles of 2 seeds and a
    # single-seed scalar task. Paper laws (batched) and a tracking law (single-seed scalar tasks) in one sweep each.
    specs = [SweepSpec(scenario="paper_noise", profile="paper", controllers=("lqr", "mrafc"), seeds=3,
                       noise_levels=(0.0, 0.15), duration=1.5),
             SweepSpec(scenario="paper_noise", profile="default", controllers=("mrac",), seeds=2, duration=1.0)]
    for n, spec in enumerate(specs):
        pool = run_sweep(spec, tmp_path / f"pool{n}", jobs=3, progress=False, plots=False)
        dask = run_sweep(spec, tmp_path / f"dask{n}", jobs=3, progress=False, plots=False, scheduler="local")
        assert dask.timing["scheduler"] == "local" and dask.timing["workers_single_threaded"]
        assert (tmp_path / f"pool{n}/sweep.csv").read_bytes() == (tmp_path / f"dask{n}/sweep.csv").read_bytes()
        a, b = (json.loads((tmp_path / f"{w}{n}/sweep.json").read_text()) for w in ("pool", "dask"))
        assert a.pop("timing")["scheduler"] == "processes" and b.pop("timing")["scheduler"] == "local"
        assert a == b  # every run, cell and limit (timing: wall times differ)
        assert [r["metrics"] for r in pool.runs] == [r["metrics"] for r in dask.runs]
        assert pool.timing["tasks"] == dask.timing["tasks"] and pool.timing["batched_tasks"] == (2 if n == 0 else 0)


def test_local_cluster_uses_several_worker_processes() -> None:
    from auv_eval.sweeps.definition import SweepSpec
    from auv_eval.sweeps.plan import plan_sweep
    from auv_eval.sweeps.runner import execute

    plan = plan_sweep(SweepSpec(scenario="paper_noise", profile="paper", controllers=("lqr", "mrac", "mrafc"),
                                seeds=1, noise_levels=(0.0, 0.1), duration=1.0), jobs=3)
    results = execute(plan, 3, scheduler="local")
    assert [r["task"] for r in results] == [t.index for t in plan.tasks]  # gathered in plan order
    pids = {r["worker_pid"] for r in results}
    assert os.getpid() not in pids and len(pids) >= 2, pids


@pytest.mark.parametrize("address,expect", [("tcp://127.0.0.1:9", "cannot connect"), ("nohost", "port")])
def test_unreachable_scheduler_is_one_line_exit_2(tmp_path: Path, run_cli: Callable[..., Any],
                                                  monkeypatch: pytest.MonkeyPatch, address: str, expect: str) -> None:
    monkeypatch.setenv("DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT", "1s")
    proc = run_cli("sweep", "--scenario", "paper_noise", "--controller", "lqr", "--profile", "paper", "--seeds", "1",
                   "--duration", "0.5", "--scheduler", address, "--out", str(tmp_path / "o"))
    line = _one_line_error(proc)
    assert "--scheduler" in line and address in line and expect in line
    assert not (tmp_path / "o").exists()


def test_without_dask_the_pool_works_and_a_dask_scheduler_is_one_line(tmp_path: Path) -> None:
    """dask is imported only for a dask scheduler: with it unimportable the default path runs."""
    code = ("import sys; sys.modules.update(dask=None, distributed=None); "
            "from auv_eval.experiment.cli import main; sys.exit(main(sys.argv[1:]))")
    base = [sys.executable, "-c", code, "sweep", "--scenario", "paper_ideal", "--controller", "lqr", "--profile",
            "paper", "--duration", "0.5", "--jobs", "1", "--quiet"]
    ok = subprocess.run(base + ["--out", str(tmp_path / "ok")], capture_output=True, text=True, env=cli_env(),
                        cwd=str(REPO), timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert (tmp_path / "ok" / "sweep.csv").is_file()
    bad = subprocess.run(base + ["--scheduler", "local", "--out", str(tmp_path / "bad")], capture_output=True,
                         text=True, env=cli_env(), cwd=str(REPO), timeout=300)
    assert "needs dask.distributed" in _one_line_error(bad)
