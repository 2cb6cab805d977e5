"""Read one run's bag into a RunRecord (the one run object, bags.run_record): pick the topics, check their types, decode, convert to NED/FRD, align
on header.stamp, rebuild the reference the controller tracked, and note what had to be skipped.

The tracked reference: with the authors' heading rule (MODEL.md section 3) the controller's psi_ref
is atan2 evaluated at its own heading position, not the guidance's psi; bags.run_metrics rebuilds it
from the resolved scenario and the measured / reference-model topics, and this module uses it so
that the numbers equal the runner's metrics.json. Without a scenario file the
reference topic is taken as is.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from auv_msgs_py import frames
from auv_msgs_py.vector_layouts import THRUSTER_NAMES

from ..bags.opening import OpenedBag, open_bag
from ..bags.run_record import LabelledSeries, RunRecord
from ..bags.cache import decode_topics
from auv_eval.metrics import is_piecewise_constant
from ..bags.input_errors import EvaluationInputError
from ..bags.decoding import TopicArrays, thruster_labels
from .run_discovery import RunSource
from .stamp_alignment import Alignment, align, sort_unique, take
from .topic_selection import JOINT_STATE, ROLES, TopicSelection, topic_selection

Progress = Callable[[int, int], None]
#: Roles whose gaps remove samples from the evaluation (metrics need them at every sample).
METRIC_ROLES: tuple[str, ...] = ("reference", "thrusts")


@dataclass
class LoadOptions:
    """How to read a bag: topic names per role, frame convention ('auto' = from frame ids), thrust limits (N)."""

    selection: TopicSelection = field(default_factory=topic_selection)
    convention: str = "auto"
    thrust_limits: tuple[float, ...] | None = None
    use_scenario: bool = True
    fast_decode: bool = True


@dataclass
class Provenance:
    """What auv-evaluate knows about a RunRecord it read: the run's identity, the topics used per role,
    their frame convention (NED | ENU) and stamp alignment (exact | hold), what was warned about or
    skipped, and the trajectory kind (spiral | regulation | unknown, from the scenario or the reference)."""

    source: RunSource
    reference_for_rms: str
    has_twist: bool
    trajectory_kind: str = "unknown"
    topics: dict[str, str] = field(default_factory=dict)
    conventions: dict[str, str] = field(default_factory=dict)
    alignment: dict[str, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    bag_mode: str = "rosbags"
    storage: str = "mcap"

    @property
    def label(self) -> str:
        return self.source.label or self.source.controller

    @property
    def scenario(self) -> str:
        return self.source.scenario


# ------------------------------------------------------------------------------------ topic choice
def choose_topics(bag: OpenedBag, selection: TopicSelection, warnings: list[str], skipped: list[str]) -> dict[str, str]:
    """{role: topic} present in the bag with an accepted type; EvaluationInputError for required or explicit misses."""
    chosen: dict[str, str] = {}
    for name, role in ROLES.items():
        if name in selection.disabled:
            skipped.append(f"{name}: turned off (--topics {name}=none)")
            continue
        cands = selection.candidates.get(name, ())
        present = [c for c in cands if c in bag.topics]
        if not present:
            if role.required or name in selection.explicit:
                same_type = sorted(t for t, info in bag.topics.items() if info.msgtype in role.types)
                hint = f"; topics of type {'/'.join(x.rsplit('/', 1)[-1] for x in role.types)} in the bag: " \
                       f"{', '.join(same_type)}" if same_type else ""
                raise EvaluationInputError(bag.path, f"no {name} topic {' or '.join(cands)} in the bag{hint} "
                                                     f"(give --topics {name}=NAME)")
            if name not in ("measured", "reference_model"):  # only matter for the heading rebuild, which says so
                skipped.append(f"{name}: no topic {' or '.join(cands)} in the bag ({role.gives} skipped)")
            continue
        topic = present[0]
        msgtype = bag.topics[topic].msgtype
        if msgtype not in role.types:
            raise EvaluationInputError(bag.path, f"topic {topic} ({name}) has type {msgtype}, expected "
                                                 f"{' or '.join(role.types)}")
        if name == "state" and topic != cands[0] and name not in selection.explicit:
            warnings.append(f"state: {cands[0]} is not in the bag, using {topic} (what the controller measured)")
        chosen[name] = topic
    return chosen


# ------------------------------------------------------------------------------------ conversions
def topic_convention(arrays: TopicArrays, requested: str, warnings: list[str], role: str) -> str:
    """'NED' or 'ENU' for one topic: forced by ``requested`` or read from its frame ids (REP-103 suffixes)."""
    fids = [f for key in ("frame_id", "child_frame_id") for f in arrays.strings.get(key, ()) if f]
    detected = {frames.frame_convention(f) for f in fids}
    if requested.upper() in frames.CONVENTIONS:
        conv = frames.check_convention(requested)
        if detected and detected != {conv}:
            warnings.append(f"{role}: frame ids {fids} suggest {'/'.join(sorted(detected))}, read as {conv} "
                            "(--convention)")
        return conv
    if len(detected) > 1:
        warnings.append(f"{role}: frame ids {fids} mix conventions; read as {frames.frame_convention(fids[0])}")
    conv = frames.frame_convention(fids[0]) if fids else "NED"
    if conv == "ENU" and role in ("state", "reference"):
        warnings.append(f"{role}: frame ids {fids} have no _ned/_frd suffix: read as ENU/FLU (REP-103); "
                        "give --convention NED if the bag is NED")
    return conv


def pose_arrays(arrays: TopicArrays, conv: str) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """(eta (n, 6) NED/FRD with angles in (-pi, pi], nu (n, 6) FRD or None) of an Odometry / PoseStamped topic."""
    f = arrays.fields
    p = f["position"]
    o = f["orientation"]  # x, y, z, w
    q = np.column_stack([o[:, 3], o[:, 0], o[:, 1], o[:, 2]])
    norm = np.linalg.norm(q, axis=1)
    bad = ~(np.isfinite(norm) & (norm > 1e-6))
    q[bad] = (1.0, 0.0, 0.0, 0.0)
    if conv == "ENU":
        p = frames.position_enu_to_ned(p)
        q = frames.quat_enu_flu_to_ned_frd(q)
    eta = np.column_stack([p, frames.quat_to_euler(q)])
    eta[bad, 3:] = np.nan  # an unusable quaternion is a missing attitude, not identity
    nu = None
    if "linear" in f:
        nu = np.column_stack([f["linear"], f["angular"]])
        if conv == "ENU":
            nu = frames.twist_flu_to_frd(nu)
    return eta, nu


def wrench_array(arrays: TopicArrays, conv: str) -> NDArray[np.float64]:
    tau = np.column_stack([arrays.fields["force"], arrays.fields["torque"]])
    return frames.wrench_flu_to_frd(tau) if conv == "ENU" else tau


# ------------------------------------------------------------------------------------ scenario
def short_run_warning(scenario: Any, stamps_ns: NDArray[np.int64], warnings: list[str]) -> None:
    """A warning when the bag holds fewer state samples than the scenario's duration implies (a run
    that stopped early: its metrics cover less than the scenario and are not comparable)."""
    sim = scenario.simulation
    expected = sim.n_steps + 1
    if len(stamps_ns) < expected:
        last = (int(stamps_ns[-1]) - int(stamps_ns[0])) * 1e-9 if len(stamps_ns) else 0.0
        warnings.append(f"short run: {len(stamps_ns)} of the {expected} state samples its scenario's "
                        f"{sim.duration:g} s imply; its metrics cover {last:g} s, not comparable with a full run")


def load_scenario(source: RunSource, warnings: list[str]) -> Any | None:
    """The resolved Scenario of the run (auv_eval.experiment.scenario), with the run's controller; None if unusable."""
    if source.scenario_file is None:
        return None
    try:
        from auv_msgs_py.config_loading import ConfigError

        from auv_eval.experiment.scenario import read_resolved
    except ImportError as exc:  # pragma: no cover - the suite's packages are dependencies of auv_eval
        warnings.append(f"scenario file not used ({exc})")
        return None
    try:
        sc = read_resolved(source.scenario_file)
        if sc.controller.name != source.controller and source.controller in ("lqr", "mrac", "mrafc"):
            sc = sc.with_controller(source.controller)
        return sc
    except (ConfigError, OSError, ValueError, TypeError, KeyError) as exc:
        warnings.append(f"{source.scenario_file}: not a valid resolved scenario ({exc}); "
                        "evaluated against the reference topic as recorded")
        return None


def _scenario_limits(scenario: Any, names: tuple[str, ...]) -> NDArray[np.float64] | None:
    by_name = {t.name: float(t.limit) for t in scenario.vehicle.thrusters}
    if not all(n in by_name for n in names):
        return None
    return np.array([by_name[n] for n in names])


def tracked_reference(scenario: Any, eta_ref: NDArray[np.float64], x_meas: NDArray[np.float64] | None,
                      internals: dict[str, LabelledSeries], warnings: list[str]) -> tuple[NDArray[np.float64], str]:
    """(eta_ref the controller tracked, how it was obtained) via bags.run_metrics.tracked_eta_reference."""
    from auv_eval.bags.run_metrics import heading_positions, tracked_eta_reference

    x_meas = x_meas if x_meas is not None else np.full((eta_ref.shape[0], 12), np.nan)
    try:
        if heading_positions(scenario, x_meas, internals) is None:
            return eta_ref, "guidance eta_ref (the controller tracks the guidance heading)"
        ref = tracked_eta_reference(scenario, eta_ref, x_meas, internals)
    except (KeyError, ValueError, AttributeError) as exc:
        warnings.append(f"psi: the controller's own heading reference (authors' rule) cannot be rebuilt "
                        f"({type(exc).__name__}: {exc}); psi errors are against the guidance reference")
        return eta_ref, "guidance eta_ref (controller heading not rebuildable)"
    return ref, "controller x_ref (authors' heading rebuilt from the bag)"


# ------------------------------------------------------------------------------------ the run
def load_run(source: RunSource, options: LoadOptions | None = None, progress: Progress | None = None) -> RunRecord:
    """RunRecord (with its Provenance) of one run; EvaluationInputError (one line, names the bag) for unusable input."""
    options = options or LoadOptions()
    try:
        return _load_run(source, options, progress)
    except EvaluationInputError as exc:
        if exc.path is None:
            raise EvaluationInputError(source.bag, exc.problem) from None
        raise


def _load_run(source: RunSource, options: LoadOptions, progress: Progress | None) -> RunRecord:
    warnings: list[str] = []
    skipped: list[str] = []
    bag = open_bag(source.bag)
    warnings.extend(bag.warnings)
    chosen = choose_topics(bag, options.selection, warnings, skipped)
    decoded = decode_topics(bag, chosen.values(), options.fast_decode, progress)
    arrays = {role: decoded[topic] for role, topic in chosen.items()}
    for role, a in arrays.items():
        if a.dropped:
            warnings.append(f"{role}: {a.dropped} message(s) with a malformed stamp or size left out")
    state = arrays["state"]
    if len(state.stamps_ns) == 0:
        raise EvaluationInputError(bag.path, f"state topic {chosen['state']} has no messages")
    if len(arrays["reference"].stamps_ns) == 0:
        raise EvaluationInputError(bag.path, f"reference topic {chosen['reference']} has no messages")
    for role in list(arrays):
        if role not in ("state", "reference") and len(arrays[role].stamps_ns) == 0:
            skipped.append(f"{role}: topic {chosen[role]} has no messages ({ROLES[role].gives} skipped)")
            del arrays[role]
            del chosen[role]

    conventions = {role: topic_convention(a, options.convention, warnings, role)
                   for role, a in arrays.items() if a.msgtype != JOINT_STATE and "layout_dim" not in a.strings}
    order, dup = sort_unique(state.stamps_ns)
    if dup:
        warnings.append(f"state: {dup} message(s) with a repeated header.stamp left out (first kept)")
    grid = state.stamps_ns[order]
    eta, nu = pose_arrays(state, conventions["state"])
    eta, nu = eta[order], (nu[order] if nu is not None else None)
    x = np.column_stack([eta, nu if nu is not None else np.full((len(grid), 6), np.nan)])

    aligned: dict[str, Alignment] = {role: align(grid, a.stamps_ns) for role, a in arrays.items() if role != "state"}
    keep = np.ones(len(grid), dtype=bool)
    for role in METRIC_ROLES:
        if role in aligned:
            keep &= aligned[role].valid
    if not keep.any():
        ref = arrays["reference"].stamps_ns
        raise EvaluationInputError(bag.path, f"no state stamp has a reference sample (state stamps "
                                             f"{grid[0] * 1e-9:.3f}..{grid[-1] * 1e-9:.3f} s, reference "
                                             f"{ref.min() * 1e-9:.3f}..{ref.max() * 1e-9:.3f} s)")
    dropped = int((~keep).sum())
    if dropped:
        missing = [r for r in METRIC_ROLES if r in aligned and not aligned[r].valid.all()]
        warnings.append(f"{dropped} of {len(grid)} state samples left out: no {' / '.join(missing)} sample at their stamp")
    grid, x = grid[keep], x[keep]
    aligned = {role: Alignment(al.index[keep], al.mode) for role, al in aligned.items()}
    for role, al in aligned.items():
        if al.mode == "hold":
            warnings.append(f"{role}: stamps differ from the state's; held the latest sample at or before each state stamp")

    guidance_ref = take(pose_arrays(arrays["reference"], conventions["reference"])[0], aligned["reference"])

    scenario = load_scenario(source, warnings) if options.use_scenario else None
    if scenario is not None:
        short_run_warning(scenario, grid, warnings)
    x_meas = None
    if "measured" in arrays:
        m_eta, m_nu = pose_arrays(arrays["measured"], conventions["measured"])
        x_meas = np.column_stack([take(m_eta, aligned["measured"]), take(m_nu, aligned["measured"]) if m_nu is not None
                                  else np.full((len(grid), 6), np.nan)])
    internals: dict[str, LabelledSeries] = {}
    for role, key in (("reference_model", "reference_model_state"), ("memberships", "membership_degrees")):
        if role in arrays:
            internals[key] = LabelledSeries(tuple(arrays[role].strings.get("name", ())),
                                            take(arrays[role].fields["position"], aligned[role]))
    eta_ref, ref_note = guidance_ref, "reference topic as recorded"
    if scenario is not None:
        eta_ref, ref_note = tracked_reference(scenario, guidance_ref, x_meas, internals, warnings)
        gap = ~np.all(np.isfinite(eta_ref), axis=1) & np.all(np.isfinite(guidance_ref), axis=1)
        if gap.any() and not gap.all():
            warnings.append(f"{int(gap.sum())} samples left out: the controller's heading position is missing there")
            sel = ~gap
            grid, x, eta_ref, guidance_ref = grid[sel], x[sel], eta_ref[sel], guidance_ref[sel]
            x_meas = x_meas[sel] if x_meas is not None else None
            internals = {k: LabelledSeries(s.labels, s.values[sel]) for k, s in internals.items()}
            aligned = {role: Alignment(al.index[sel], al.mode) for role, al in aligned.items()}
        elif gap.all():
            warnings.append("psi: controller heading position missing at every sample; using the guidance reference")
            eta_ref, ref_note = guidance_ref, "guidance eta_ref (controller heading not rebuildable)"

    info = Provenance(source=source, reference_for_rms=ref_note, has_twist=nu is not None, topics=dict(chosen),
                      conventions={r: c for r, c in conventions.items() if r in chosen},
                      alignment={r: a.mode for r, a in aligned.items()}, warnings=warnings, skipped=skipped,
                      bag_mode=bag.mode, storage=bag.storage)
    if not info.has_twist:
        skipped.append("state twist: the state topic is a PoseStamped (no body velocities)")
    thrusts, names, limits = None, THRUSTER_NAMES, None
    if "thrusts" in arrays:
        th = arrays["thrusts"]
        names = thruster_labels(th, THRUSTER_NAMES)
        values = th.fields["effort"] if th.msgtype == JOINT_STATE else th.fields["data"]
        if th.msgtype == JOINT_STATE and np.all(np.isnan(values)) and not np.all(np.isnan(th.fields["position"])):
            values = th.fields["position"]
            warnings.append(f"thrusts: {chosen['thrusts']} has no effort values; read position as thrust (N)")
        thrusts = take(values, aligned["thrusts"])
        if th.stamp_source != "header.stamp":
            warnings.append(f"thrusts: {chosen['thrusts']} has no header; aligned on bag time")
        if options.thrust_limits is not None:
            lim = options.thrust_limits
            if len(lim) == 1:
                limits = np.full(len(names), float(lim[0]))
            elif len(lim) == len(names):
                limits = np.asarray(lim, dtype=np.float64)
            else:
                raise EvaluationInputError(bag.path, f"--thrust-limit has {len(lim)} values for {len(names)} thrusters")
        elif scenario is not None:
            limits = _scenario_limits(scenario, names)
        if limits is None:
            skipped.append("saturation fraction: thrust limits unknown (no scenario file; give --thrust-limit N)")
    tau_ext = None
    if "disturbance" in arrays:
        tau_ext = take(wrench_array(arrays["disturbance"], conventions["disturbance"]), aligned["disturbance"])
    if source.controller in ("lqr", "mrac"):  # these laws have no membership degrees: nothing was lost
        info.skipped = skipped = [s for s in skipped if not s.startswith("memberships:")]
    if scenario is not None:
        info.trajectory_kind = scenario.trajectory_kind
    else:
        info.trajectory_kind = "regulation" if is_piecewise_constant(eta_ref) else "unknown"
    return RunRecord(t_ns=grid, x_true=x, eta_ref=guidance_ref, eta_tracked=eta_ref, x_meas=x_meas, thrusts=thrusts,
                     thruster_names=names, thrust_limits=limits, tau_ext=tau_ext, internals=internals,
                     controller=source.controller, t0_ns=int(state.stamps_ns[order][0]), provenance=info)


__all__ = ["LoadOptions", "METRIC_ROLES", "Provenance", "choose_topics", "load_run", "load_scenario", "pose_arrays",
           "topic_convention", "tracked_reference"]
