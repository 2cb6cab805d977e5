"""Arguments of ``auv-experiment sweep`` (argparse only: the CLI builds its parser without importing numpy).

Level and seed lists are comma-separated; a malformed list is a usage error (one line, exit 2).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path


def level_list(text: str) -> tuple[float, ...]:
    """'0.2,0.4,1' -> (0.2, 0.4, 1.0): finite, >= 0, distinct."""
    items = [s.strip() for s in text.split(",")]
    if not items or any(not s for s in items):
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}")
    try:
        values = tuple(float(s) for s in items)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if any(not math.isfinite(v) or v < 0.0 for v in values):
        raise argparse.ArgumentTypeError(f"levels must be finite numbers >= 0, got {text!r}")
    if len(set(values)) != len(values):
        raise argparse.ArgumentTypeError(f"levels must be distinct, got {text!r}")
    return values


def seed_list(text: str) -> tuple[int, ...]:
    """'0,3,7' -> (0, 3, 7): integers >= 0, distinct."""
    items = [s.strip() for s in text.split(",")]
    try:
        values = tuple(int(s) for s in items)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None
    if any(v < 0 for v in values) or len(set(values)) != len(values):
        raise argparse.ArgumentTypeError(f"seeds must be distinct integers >= 0, got {text!r}")
    return values


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {v}")
    return v


def add_sweep_arguments(p: argparse.ArgumentParser, controller_choices: tuple[str, ...],
                        profile_choices: tuple[str, ...]) -> None:
    """The sweep subcommand's options (defaults None: a --definition file or SweepSpec's default applies)."""
    p.add_argument("--scenario", default=None, help="scenario name (see `list`) or path to a YAML file")
    p.add_argument("--definition", default=None,
                   help="sweep definition NAME (auv_eval/config/sweeps) or FILE; the other options override it")
    p.add_argument("--controller", choices=controller_choices, default=None, help="controller(s) to sweep (default: all)")
    p.add_argument("--profile", choices=profile_choices, default=None, help="profile overlay (default: default)")
    p.add_argument("--out", required=True, type=Path, help="output directory (sweep.json, sweep.csv, sweep.md, PNGs)")
    seeds = p.add_mutually_exclusive_group()
    seeds.add_argument("--seeds", type=positive_int, default=None, help="seeds 0 .. N-1 (default 16)")
    seeds.add_argument("--seed-list", type=seed_list, default=None, help="explicit seeds, e.g. 0,5,9")
    p.add_argument("--disturbance-amplitudes", type=level_list, default=None,
                   help="wave-pulse amplitudes (N, N m on all six axes), e.g. 0.2,0.4,1.0")
    p.add_argument("--noise-levels", type=level_list, default=None,
                   help="noise levels: the paper model's gain k, or a scale on the gaussian std, e.g. 0.05,0.15,1")
    p.add_argument("--duration", type=float, default=None, help="override simulation.duration (s)")
    p.add_argument("--adaptation", choices=("on", "off"), default=None,
                   help="off: MRAC and MRAFC with their adaptation switched off (default: on)")
    p.add_argument("--estimator", choices=("on", "off"), default=None,
                   help="off: the scenario's state estimator switched off, the controllers fed the noisy "
                        "measurement (default: on, as the profile resolves it)")
    p.add_argument("--jobs", type=positive_int, default=None,
                   help="worker processes of the pool or of --scheduler local (default: all cores)")
    p.add_argument("--scheduler", default="processes",
                   help="processes (local process pool, default), local (a dask LocalCluster of --jobs workers) "
                        "or a dask scheduler address, e.g. tcp://host:8786 (docs/sweeps/README.md)")
    p.add_argument("--lost-position-rms", type=float, default=None,
                   help="a run is lost above this position RMS (m; default 1.0) or when it diverges")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


__all__ = ["add_sweep_arguments", "level_list", "positive_int", "seed_list"]
