"""Parameter sweeps (issue 5): statistics over seeds of every run metric on a grid of disturbance
amplitudes and noise levels, per controller, and each controller's stability limit.

  auv-experiment sweep --scenario NAME|FILE --controller lqr|mrac|mrafc|all --profile paper|default
                       --out DIR [--seeds N | --seed-list a,b,c] [--disturbance-amplitudes a,b,c]
                       [--noise-levels k1,k2] [--duration S] [--jobs N] [--definition NAME|FILE]
                       [--scheduler processes|local|tcp://HOST:PORT]

Each run is the run ``auv-experiment run`` would make of the scenario resolved with the profile, the
seed, the duration and the grid point's levels (sweeps.scenario_edits), and its metrics are
experiment.runner.run_metrics'. Runs are deterministic functions of (scenario, controller, profile,
overrides, seed): a seed's numbers do not depend on the other seeds, the job count or the schedule.
Where the seed matters (active sensor noise) the seeds of a grid point run as one vectorised
ensemble (sweeps.batched_loop, bit-identical to the scalar loop per seed); without noise a point is
seed-independent and runs once (said so in the outputs). Work is spread over processes (spawn
context, BLAS / OpenMP threads 1) or a dask cluster (sweeps.dask_backend); no bags are written.
Outputs: DIR/sweep.json, sweep.csv, sweep.md and PNG plots (sweeps.sweep_report, sweeps.sweep_plots).
"""
from __future__ import annotations

import concurrent.futures as cf
import contextlib
import math
import multiprocessing
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, TextIO

from auv_control.controller_factory import CONTROLLER_NAMES
from auv_msgs_py.config_loading import ConfigError, build_dataclass

from .dask_backend import POOL, run_on_dask, uses_dask
from .definition import SweepSpec, load_sweep_suite, point_scenario
from .outcome import SweepOutcome, collect
from .plan import SweepPlan, SweepTask, plan_sweep

THREAD_VARIABLES: tuple[str, ...] = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                                     "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS")


# ------------------------------------------------------------------------------------ running
_WORKER_QUEUE: Any = None


def _init_worker(queue: Any) -> None:
    global _WORKER_QUEUE
    _WORKER_QUEUE = queue


def _step_reporter(task_index: int, report: Callable[[int, float], None] | None) -> Callable[[int, int], None] | None:
    if report is None:
        return None
    last = [0.0]

    def on_progress(done: int, total: int) -> None:
        now = time.monotonic()
        if done >= total or now - last[0] > 0.5:
            last[0] = now
            report(task_index, done / total)

    return on_progress


def run_task(spec: SweepSpec, task: SweepTask, report: Callable[[int, float], None] | None = None) -> dict[str, Any]:
    """Run one task (in a worker or in process): {"task": index, "runs": [{seed, metrics}], ...}."""
    from ..experiment.runner import simulate
    from .batched_loop import batched_metrics, seed_run_metrics

    started = time.perf_counter()
    cpu_started = time.process_time()
    on_progress = _step_reporter(task.index, report)
    sc = point_scenario(spec, task.point, task.controller, task.seeds[0])
    if len(task.seeds) == 1:
        result, parts = simulate(sc, task.controller, on_progress=on_progress)
        metrics = [seed_run_metrics(sc, task.controller, result, parts)]
        path = "scalar"
    else:
        metrics = batched_metrics(sc, task.controller, task.seeds, on_progress=on_progress)
        path = "batched"
    return {"task": task.index, "path": path, "wall_time_s": time.perf_counter() - started,
            "cpu_time_s": time.process_time() - cpu_started,
            "rclpy_imported": "rclpy" in sys.modules, "worker_pid": os.getpid(),
            "thread_env": {k: os.environ.get(k) for k in THREAD_VARIABLES[:3]},
            "runs": [{"seed": s, "metrics": m} for s, m in zip(task.seeds, metrics)]}


def _worker(spec: SweepSpec, task: SweepTask) -> dict[str, Any]:
    queue = _WORKER_QUEUE
    report = None if queue is None else (lambda i, f: queue.put((i, f)))
    return run_task(spec, task, report)


@contextlib.contextmanager
def single_threaded_numerics() -> Iterator[None]:
    """OMP / BLAS thread counts 1 in the environment the worker processes inherit (restored after)."""
    saved = {k: os.environ.get(k) for k in THREAD_VARIABLES}
    os.environ.update({k: "1" for k in THREAD_VARIABLES})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class SweepProgress:
    """Runs done / total, step progress and ETA on a stream, at most every ``interval`` s."""

    def __init__(self, plan: SweepPlan, stream: TextIO | None = None, interval: float = 2.0, enabled: bool = True):
        self.sizes = {t.index: len(t.seeds) for t in plan.tasks}
        self.total = plan.total_runs
        self.fraction: dict[int, float] = {}
        self.stream = stream if stream is not None else sys.stderr
        self.interval = interval
        self.enabled = enabled
        self.start = time.perf_counter()
        self._last = -math.inf

    def update(self, task: int, fraction: float) -> None:
        self.fraction[task] = max(self.fraction.get(task, 0.0), min(1.0, fraction))

    def print(self, force: bool = False) -> None:
        now = time.perf_counter()
        if not self.enabled or (not force and now - self._last < self.interval):
            return
        self._last = now
        done_runs = sum(self.sizes[t] for t, f in self.fraction.items() if f >= 1.0)
        work = sum(self.sizes[t] * f for t, f in self.fraction.items()) / self.total if self.total else 1.0
        elapsed = now - self.start
        eta = elapsed * (1.0 - work) / work if work >= 0.005 else math.nan  # too early to extrapolate below 0.5 %
        eta_s = f"ETA {eta:.0f} s" if math.isfinite(eta) else "ETA ?"
        print(f"sweep: {done_runs}/{self.total} runs done ({100 * work:.1f} % of steps), {elapsed:.1f} s elapsed, "
              f"{eta_s}", file=self.stream, flush=True)


def execute(plan: SweepPlan, jobs: int, progress: SweepProgress | None = None,
            scheduler: str = POOL) -> list[dict[str, Any]]:
    """Run every task: on a dask cluster (``scheduler`` local or an address, sweeps.dask_backend), else in
    this process for jobs == 1, else in a spawn-context process pool. Results in plan order."""
    order = sorted(plan.tasks, key=lambda t: -t.cost)  # long ensembles first
    results: dict[int, dict[str, Any]] = {}
    if uses_dask(scheduler):
        def done(out: Mapping[str, Any]) -> None:
            results[out["task"]] = dict(out)
            if progress is not None:
                progress.update(out["task"], 1.0)
                progress.print()

        with single_threaded_numerics():
            run_on_dask(run_task, [(plan.spec, task) for task in order], scheduler, jobs, done)
    elif jobs <= 1:
        report = None if progress is None else (lambda i, f: (progress.update(i, f), progress.print()))
        for task in order:
            results[task.index] = run_task(plan.spec, task, report)
            if progress is not None:
                progress.update(task.index, 1.0)
                progress.print()
    else:
        ctx = multiprocessing.get_context("spawn")
        queue = ctx.Queue()
        with single_threaded_numerics(), cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx,
                                                               initializer=_init_worker, initargs=(queue,)) as pool:
            futures = {pool.submit(_worker, plan.spec, task): task for task in order}
            pending = set(futures)
            while pending:
                done, pending = cf.wait(pending, timeout=0.5, return_when=cf.FIRST_COMPLETED)
                while not queue.empty():
                    try:
                        i, f = queue.get_nowait()
                    except Exception:  # noqa: BLE001 - an empty or closing queue ends the drain
                        break
                    if progress is not None:
                        progress.update(i, f)
                for fut in done:
                    out = fut.result()
                    results[out["task"]] = out
                    if progress is not None:
                        progress.update(out["task"], 1.0)
                if progress is not None:
                    progress.print()
    if progress is not None:
        progress.print(force=True)
    return [results[t.index] for t in plan.tasks]


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_sweep(spec: SweepSpec, out_dir: str | os.PathLike[str] | None = None, jobs: int | None = None,
              progress: bool = True, stream: TextIO | None = None, plots: bool = True,
              scheduler: str = POOL) -> SweepOutcome:
    """Plan, run and summarise ``spec``; with ``out_dir`` write sweep.json, sweep.csv, sweep.md, PNGs.
    ``scheduler``: the process pool (``processes``), a dask LocalCluster (``local``) or a dask address."""
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise ConfigError("jobs", f"must be >= 1, got {jobs}")
    t0 = time.perf_counter()
    plan = plan_sweep(spec, jobs)
    t_plan = time.perf_counter() - t0
    printer = SweepProgress(plan, stream, enabled=progress)
    task_results = execute(plan, jobs, printer, scheduler)
    t_run = time.perf_counter() - t0 - t_plan
    runs, cells, limits = collect(plan, task_results)
    timing = {"scheduler": scheduler, "jobs": jobs, "tasks": len(plan.tasks), "runs": len(runs),
              "samples_per_run": plan.steps,
              "plan_s": t_plan, "run_s": t_run, "wall_s": time.perf_counter() - t0,
              "batched_tasks": sum(1 for r in task_results if r["path"] == "batched"),
              "task_wall_time_s": sum(r["wall_time_s"] for r in task_results),
              "task_cpu_time_s": sum(r["cpu_time_s"] for r in task_results),
              "task_cpu_time_max_s": max(r["cpu_time_s"] for r in task_results),
              "rclpy_imported_in_workers": any(r["rclpy_imported"] for r in task_results),
              "workers_single_threaded": (jobs > 1 or uses_dask(scheduler))
              and all(set(r["thread_env"].values()) == {"1"} for r in task_results)}
    outcome = SweepOutcome(spec, plan, runs, cells, limits, timing)
    if out_dir is not None:
        from .sweep_report import write_reports

        write_reports(outcome, Path(out_dir), plots=plots)
        outcome.timing["wall_s"] = time.perf_counter() - t0
    return outcome


# ------------------------------------------------------------------------------------ CLI
def command_sweep(args: Any) -> int:
    """``auv-experiment sweep``: build the spec from the arguments (and an optional definition), run it,
    write the outputs, print a JSON summary on stdout."""
    import json

    controllers = None if args.controller is None else (
        list(CONTROLLER_NAMES) if args.controller == "all" else [args.controller])
    seeds = args.seed_list if args.seed_list is not None else args.seeds
    fields = {"scenario": args.scenario, "profile": args.profile, "controllers": controllers, "seeds": seeds,
              "disturbance_amplitudes": args.disturbance_amplitudes, "noise_levels": args.noise_levels,
              "duration": args.duration, "adaptation": args.adaptation, "estimator": args.estimator,
              "lost_position_rms": args.lost_position_rms}
    if args.definition is not None:
        specs = load_sweep_suite(args.definition, **fields)
    else:
        if args.scenario is None:
            raise ConfigError("--scenario", "required (or give --definition)")
        specs = [build_dataclass(SweepSpec, {k: v for k, v in fields.items() if v is not None})]
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"--out {out} exists and is not a directory")
    for spec in specs[1:]:  # every scenario of a suite resolves before any work starts
        plan_sweep(spec, 1)
    summaries = []
    for spec in specs:  # a definition listing several scenarios: one sweep each, in DIR/<scenario>/
        where = out if len(specs) == 1 else out / spec.scenario
        outcome = run_sweep(spec, where, jobs=args.jobs, progress=not args.quiet, scheduler=args.scheduler)
        summaries.append({"scenario": spec.scenario, "profile": spec.profile, "out": str(where),
                          "runs": outcome.timing["runs"], "wall_s": round(outcome.timing["wall_s"], 2),
                          "stability_limits": [{k: v for k, v in lim.items()
                                                if k in ("controller", "axis", "limit", "below", "text")}
                                               for lim in outcome.limits]})
    print(json.dumps(summaries[0] if len(summaries) == 1 else summaries, indent=2))
    return 0


__all__ = ["SweepProgress", "command_sweep", "default_jobs", "execute", "run_sweep", "run_task",
           "single_threaded_numerics"]
