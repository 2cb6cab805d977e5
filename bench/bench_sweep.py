#!/usr/bin/env python3
"""Speed of `auv-experiment sweep`: one full run vs a 256-seed sweep of the same configuration.

Configuration: paper_noise (sensor noise k = 0.15), MRAFC, paper profile (Euler, dt 0.005 s), 125 s
simulated (25 001 samples). Baseline measured in the same run: one `auv-experiment run --no-bag`
(auv_eval.experiment.runner.run_controller, scalar closed loop). The sweep runs the 256 seeds as vectorised
ensembles (auv_eval.sweeps.batched_loop) on all cores and writes its outputs. Target: sweep time
<= 10 x one run (with 2 cores, process parallelism alone would give about 128 x). On a machine shared
with other work the wall times drift; the CPU-time ratio (the sweep's busiest worker plus the parent's
own CPU time, vs the single run's CPU time) is printed next to the wall-time ratio, and a paired
in-process estimate: the best of 3 alternating short runs of one ensemble (one worker's share) and of
one scalar run, which filters out the other load.
With ``--profile default`` the tracking laws and the EKF run as batched ensembles too
(auv_control.tracking.batched, auv_sim.batched_estimation; ``--scenario paper_noise_authors``: seeded
noise without the estimator); ``--scheduler local`` runs the sweep on a dask LocalCluster instead.
Run: .venv/bin/python bench/bench_sweep.py [--seeds N] [--duration S] [--jobs N] [--profile paper|default]
     [--scheduler processes|local|ADDRESS] [--scenario NAME]
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from auv_eval.experiment.runner import run_controller, simulate
from auv_eval.experiment.scenario import Overrides, resolve_scenario
from auv_eval.sweeps.definition import SweepSpec
from auv_eval.sweeps.plan import MAX_BATCH
from auv_eval.sweeps.runner import default_jobs, run_sweep
from auv_eval.sweeps.batched_loop import run_batched_loop

TARGET_RATIO = 10.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=256)
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the paper's 125)")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    parser.add_argument("--paired-duration", type=float, default=10.0, help="simulated s of the paired estimate")
    parser.add_argument("--profile", choices=("paper", "default"), default="paper")
    parser.add_argument("--scheduler", default="processes", help="processes, local (dask) or a dask address")
    parser.add_argument("--scenario", default="paper_noise",
                        help="e.g. paper_noise_authors: seeded noise the default profile runs without the estimator")
    args = parser.parse_args()
    jobs = args.jobs or default_jobs()
    sc = resolve_scenario(args.scenario, args.profile, Overrides(duration=args.duration, controller="mrafc"))
    print(f"{args.scenario} / mrafc / {args.profile}, estimator {sc.estimator.enabled}, scheduler {args.scheduler}: "
          f"{sc.simulation.integrator}, dt {sc.simulation.dt} s, "
          f"{sc.simulation.duration:g} s simulated, {sc.simulation.n_steps + 1} samples; {jobs} job(s)")
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        run = run_controller(sc, "mrafc", tmp / "single", write_bag=False)
        one, one_cpu = time.perf_counter() - t0, time.process_time() - c0
        print(f"one run (auv-experiment run --no-bag path): {one:.2f} s wall ({one_cpu:.2f} s CPU), closed loop {run.sim_seconds:.2f} s, "
              f"rms x {run.metrics['rms']['x']:.4g} m")
        spec = SweepSpec(scenario=args.scenario, profile=args.profile, controllers=("mrafc",), seeds=args.seeds,
                         duration=args.duration)
        t0, c0 = time.perf_counter(), time.process_time()
        outcome = run_sweep(spec, tmp / "sweep", jobs=jobs, progress=False, scheduler=args.scheduler)
        sweep, parent_cpu = time.perf_counter() - t0, time.process_time() - c0
        t = outcome.timing
        cell = outcome.cells[0]
        print(f"{args.seeds}-seed sweep: {sweep:.2f} s wall ({t['tasks']} ensemble task(s), "
              f"{t['task_wall_time_s']:.2f} s wall / {t['task_cpu_time_s']:.2f} s CPU summed over tasks, busiest "
              f"worker {t['task_cpu_time_max_s']:.2f} s CPU, parent {parent_cpu:.2f} s CPU), "
              f"rms x {cell['metrics']['rms.x']['mean']:.4g} +- {cell['metrics']['rms.x']['std']:.2g} m")
        seed0 = next(r for r in outcome.runs if r["seed"] == 0)["metrics"]["rms"]
        print(f"seed 0 in the sweep == the single run: {seed0 == run.metrics['rms']}")
        ratio = sweep / one
        cpu_ratio = (t["task_cpu_time_max_s"] + parent_cpu) / one_cpu
        print(f"per run: {sweep / args.seeds * 1e3:.1f} ms in the sweep vs {one * 1e3:.0f} ms alone "
              f"({one * args.seeds / sweep:.1f} x throughput)")
        print(f"ratio sweep / one run: {ratio:.2f} x (target <= {TARGET_RATIO:g} x: "
              f"{'met' if ratio <= TARGET_RATIO else 'NOT met'}; process parallelism alone: "
              f"~{args.seeds / jobs:.0f} x)")
        print(f"CPU-time ratio (busiest worker + parent) / one run: {cpu_ratio:.2f} x "
              f"(process start-up and scheduling waits not included)")
        paired(args.scenario, args.profile, args.seeds, jobs, args.paired_duration)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def paired(scenario: str, profile: str, seeds: int, jobs: int, duration: float) -> None:
    """Best of 3 alternating in-process timings of one worker's ensemble and of one scalar run."""
    per_worker = min(MAX_BATCH, -(-seeds // jobs))
    sc = resolve_scenario(scenario, profile, Overrides(duration=duration, controller="mrafc"))
    ens, one = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        run_batched_loop(sc, "mrafc", list(range(per_worker)))
        ens.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        simulate(sc, "mrafc")
        one.append(time.perf_counter() - t0)
    rounds = -(-seeds // (per_worker * jobs))
    est = rounds * min(ens) / min(one)
    print(f"paired estimate ({duration:g} s runs, best of 3): ensemble of {per_worker} {min(ens):.2f} s, one run "
          f"{min(one):.2f} s -> {seeds} seeds on {jobs} cores ~ {est:.2f} x one run (+ process start-up)")


if __name__ == "__main__":
    main()
