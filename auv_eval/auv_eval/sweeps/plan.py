"""A sweep's plan: every grid point resolved once (errors before any work starts), seed-independent
points detected, and the runs split into tasks (seed ensembles of at most MAX_BATCH)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from .definition import GridPoint, SweepSpec, grid, point_scenario
from .scenario_edits import seed_dependent

#: Largest ensemble one process steps at once: beyond this a seed costs about as much as in a smaller
#: ensemble, and splitting keeps every core busy.
MAX_BATCH = 128


@dataclass(frozen=True)
class SweepTask:
    """Runs of one controller at one grid point: a batch of seeds (one seed: the scalar runner)."""

    index: int
    point_index: int
    point: GridPoint
    controller: str
    seeds: tuple[int, ...]

    @property
    def cost(self) -> float:
        """Rough cost in single runs (a 128-seed ensemble step costs about 30 scalar steps here)."""
        return 1.0 if len(self.seeds) == 1 else 1.0 + len(self.seeds) / 30.0


@dataclass
class SweepPlan:
    spec: SweepSpec
    points: list[GridPoint]
    seed_independent: list[bool]  # per point
    tasks: list[SweepTask]
    steps: int  # samples per run
    noise_model: str = "none"  # the scenario's sensor-noise model (paper, gaussian, none): what a noise level scales

    @property
    def total_runs(self) -> int:
        return sum(len(t.seeds) for t in self.tasks)


def plan_sweep(spec: SweepSpec, jobs: int) -> SweepPlan:
    """Resolve every point once (errors before any work starts), detect seed-independent points and
    split the seeds of the others into ensembles (at most MAX_BATCH, enough tasks for ``jobs``)."""
    points = grid(spec)
    seeds = spec.seed_list
    independent = []
    steps = 0
    noise_model = "none"
    for point in points:
        scs = [point_scenario(spec, point, c, seeds[0]) for c in spec.controllers]
        independent.append(not seed_dependent(scs[0]))
        steps = scs[0].simulation.n_steps + 1
        noise_model = scs[0].noise.model.model
    dependent_configs = sum(not ind for ind in independent) * len(spec.controllers)
    per_config = max(1, math.ceil(jobs / dependent_configs)) if dependent_configs else 1
    chunk = max(1, min(MAX_BATCH, math.ceil(len(seeds) / per_config)))
    tasks: list[SweepTask] = []
    for i, (point, ind) in enumerate(zip(points, independent)):
        for c in spec.controllers:
            groups = [seeds[:1]] if ind else [seeds[j:j + chunk] for j in range(0, len(seeds), chunk)]
            for g in groups:
                tasks.append(SweepTask(len(tasks), i, point, c, tuple(g)))
    return SweepPlan(spec, points, independent, tasks, steps, noise_model)
