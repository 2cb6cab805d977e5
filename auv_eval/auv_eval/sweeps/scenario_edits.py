"""Sweep overrides of a resolved Scenario: the wave-pulse amplitude, the noise level, the seed, any
field by dotted path (a parameter axis), the adaptive laws' adaptation switch and the estimator switch.

Edits go through the resolved mapping and scenario.validate, so an overridden scenario is exactly
what a scenario file with those numbers would resolve to (every section re-checked by its owner).
The seed edit (``with_seed``) is the fast path for a batch of seeds: a dataclass replace of the two
fields resolve_scenario(..., Overrides(seed=s)) sets (simulation.seed and the noise model's seed,
which scenario.validate derives from it); tests/sweep checks it against a full resolution.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

from auv_msgs_py.config_loading import ConfigError

from ..experiment.scenario import PROVENANCE_KEY, Scenario, deep_merge, validate

#: Keys of the sweep's overrides in the resolved file's provenance record (resolved_from.overrides).
AMPLITUDE_KEY = "disturbance_amplitude"
NOISE_LEVEL_KEY = "noise_level"
_GAUSSIAN_STD_FIELDS = ("position_std", "attitude_std", "linear_velocity_std", "angular_velocity_std")


def _level(value: float, field: str) -> float:
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise ConfigError(field, f"must be a finite number >= 0, got {value!r}")
    return v


def _scaled(std: Any, scale: float) -> Any:
    """A std entry (one number or three) times ``scale``."""
    if isinstance(std, (list, tuple)):
        return [float(s) * scale for s in std]
    return float(std) * scale


def with_levels(scenario: Scenario, disturbance_amplitude: float | None = None,
                noise_level: float | None = None) -> Scenario:
    """``scenario`` with every wave_pulse term's amplitude set to ``disturbance_amplitude`` (the same on
    all six axes, N and N m) and the noise level set to ``noise_level``: the paper model's gain k, or
    for the gaussian model a scale on every standard deviation (bias and dropout unchanged).

    None keeps the scenario's value. ConfigError when the scenario has no wave pulse (amplitude
    given) or no noise model (level given), or a level is negative or not finite.
    """
    if disturbance_amplitude is None and noise_level is None:
        return scenario
    data = scenario.to_mapping()
    prov = dict(data.get(PROVENANCE_KEY) or {})
    overrides = dict(prov.get("overrides") or {})
    if disturbance_amplitude is not None:
        amp = _level(disturbance_amplitude, "disturbance_amplitude")
        pulses = [t for t in data["disturbance"] if t.get("kind") == "wave_pulse"]
        if not pulses:
            raise ConfigError("disturbance", f"scenario {scenario.name!r} has no wave_pulse term to set the "
                                             "amplitude of (use a disturbance scenario, e.g. paper_disturbance)")
        for term in pulses:
            term["amplitude"] = amp
        overrides[AMPLITUDE_KEY] = amp
    if noise_level is not None:
        level = _level(noise_level, "noise_level")
        noise = data["noise"]
        if noise["kind"] == "paper":
            noise["gain"] = level
        elif noise["kind"] == "gaussian":
            for name in _GAUSSIAN_STD_FIELDS:
                noise[name] = _scaled(noise[name], level)
        else:
            raise ConfigError("noise", f"scenario {scenario.name!r} has no noise model to set the level of "
                                       "(use a noise scenario, e.g. paper_noise)")
        overrides[NOISE_LEVEL_KEY] = level
    if prov:
        prov["overrides"] = overrides
        data[PROVENANCE_KEY] = prov
    return validate(data, prov.get("source_file"))


def _revalidated(scenario: Scenario, data: dict[str, Any], key: str, value: Any) -> Scenario:
    """validate(``data``) with ``key: value`` recorded in the provenance's overrides."""
    prov = dict(data.get(PROVENANCE_KEY) or {})
    if prov:
        prov["overrides"] = {**dict(prov.get("overrides") or {}), key: value}
        data[PROVENANCE_KEY] = prov
    return validate(data, prov.get("source_file"))


def with_parameter(scenario: Scenario, values: dict[str, float]) -> Scenario:
    """``scenario`` with each dotted field set (``plant.mass_scale``, ``disturbance.0.amplitude``: list
    items by index; missing mappings on the way are created, so a section the scenario leaves to its
    default can be set). The result is validated like a file with those numbers."""
    data = scenario.to_mapping()
    for path, value in values.items():
        *head, last = path.split(".")
        node: Any = data
        for key in head:
            if isinstance(node, list) and key.isdigit() and int(key) < len(node):
                node = node[int(key)]
            elif isinstance(node, dict):
                node = node.setdefault(key, {})
            else:
                raise ConfigError(f"parameter.fields.{path}", f"no field {key!r} in the resolved scenario {scenario.name!r}")
        if isinstance(node, list) and last.isdigit() and int(last) < len(node):
            node[int(last)] = float(value)
        elif isinstance(node, dict):
            node[last] = float(value)
        else:
            raise ConfigError(f"parameter.fields.{path}", f"no field {last!r} in the resolved scenario {scenario.name!r}")
    return _revalidated(scenario, data, "parameter", dict(values))


#: Per law: the controller options that switch its adaptation off, leaving the rest of the law as it is
#: (docs/controllers.md): the tracking MRAC keeps its LQR baseline (Theta stays 0), the MRAFC its fixed
#: fuzzy state feedback K* (eq. 37-38 scaled by 0). The LQR has nothing to switch off.
ADAPTATION_OFF: dict[str, dict[str, Any]] = {"mrac": {"adaptation": {"rate": 0.0}}, "mrafc": {"adaptation_gain": 0.0}}


def with_adaptation(scenario: Scenario, on: bool) -> Scenario:
    """``scenario`` with the MRAC's and MRAFC's adaptation off (``on`` False; True returns it unchanged).
    ConfigError for the paper-design MRAC: it is adaptive only (u = (K_P + K_I) rho), nothing is left
    without its adaptation."""
    if on:
        return scenario
    data = scenario.to_mapping()
    ctl = data["controller"]
    if ctl["name"] == "mrac" and ctl["mrac"].get("design") == "paper":
        raise ConfigError("adaptation", "the paper MRAC is adaptive only (u = (K_P + K_I) rho): no adaptation-off "
                                        "variant; use the default profile's tracking MRAC")
    for law, options in ADAPTATION_OFF.items():
        ctl[law] = deep_merge(ctl[law], options)
    return _revalidated(scenario, data, "adaptation", "off")


def with_estimator(scenario: Scenario, on: bool) -> Scenario:
    """``scenario`` with its state estimator off (``on`` False): the controller gets the noisy measured
    odometry itself, what the paper does; True, or a scenario without an estimator, returns it unchanged."""
    if on or not scenario.estimator.enabled:
        return scenario
    data = scenario.to_mapping()
    data["estimator"] = {**data["estimator"], "enabled": False}
    return _revalidated(scenario, data, "estimator", "off")


def with_seed(scenario: Scenario, seed: int) -> Scenario:
    """``scenario`` with simulation.seed = ``seed`` and the noise model's (derived) seed with it: what
    resolve_scenario(..., Overrides(seed=seed)) gives, without re-reading and re-validating the files."""
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ConfigError("simulation.seed", f"must be an integer >= 0, got {seed!r}")
    seed = int(seed)
    sim = dataclasses.replace(scenario.simulation, seed=seed)
    model = scenario.noise.model
    if model.model == "paper":
        model = dataclasses.replace(model, paper=dataclasses.replace(model.paper, seed=seed))
    elif model.model == "gaussian":
        model = dataclasses.replace(model, gaussian=dataclasses.replace(model.gaussian, seed=seed))
    noise = dataclasses.replace(scenario.noise, model=model)
    prov = dict(scenario.provenance)
    if prov:
        prov["overrides"] = {**dict(prov.get("overrides") or {}), "seed": seed}
    return dataclasses.replace(scenario, simulation=sim, noise=noise, provenance=prov)


def seed_dependent(scenario: Scenario) -> bool:
    """True when the seed changes the run: the sensor-noise draws and a Gauss-Markov current use simulation.seed."""
    return bool(scenario.noise.active) or scenario.plant.random


__all__ = ["AMPLITUDE_KEY", "NOISE_LEVEL_KEY", "seed_dependent", "with_estimator", "with_levels", "with_seed"]
