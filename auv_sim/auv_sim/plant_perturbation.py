"""The ``plant:`` scenario section: a simulated plant that differs from the design model (issue 12).

The controllers keep the nominal vehicle file; only the plant the simulator steps is perturbed:
mass, inertia, added-mass and damping scales, a buoyancy offset (N, + heavy), a centre-of-gravity
shift, per-thruster efficiencies from an onset time (0 = a dead thruster) and an ocean current.
The perturbed model is the nominal vehicle's own code: ``perturbed_params`` gives a VehicleParams
that auv_sim.Vehicle turns into the generated dynamics as for any vehicle file; a current uses
``fast_dynamics.build_relative_state_derivative`` (nu_r = nu - nu_c, Fossen 2021 Section 10.3).

``build_plant`` is the one constructor of the simulated plant (in-process runner, simulator node):
with no section, or every value nominal, it returns ``Plant(vehicle, integrator)`` exactly as
before, so the paper profile's code path and numbers are unchanged.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Optional, Sequence

import numpy as np

from auv_msgs_py.config_loading import ConfigError, build_dataclass, require, require_mapping

from .fast_dynamics import ThrustWrench, WrenchModel, build_relative_state_derivative, build_thrust_wrench
from .integrators import integrator_step
from .plant import ArrayLike, Plant
from .vehicle import Vehicle, float_list
from .vehicle_params import VehicleParams, as_vector3

Vector3 = tuple[float, float, float]
_ZERO3: Vector3 = (0.0, 0.0, 0.0)
#: entropy word of the current's random stream (SeedSequence([seed, this])): independent of the
#: sensor-noise draws that use the same simulation.seed
_CURRENT_STREAM = 0x63757272


@dataclass(frozen=True)
class ThrusterFault:
    """Thruster ``thruster`` (a name of the vehicle file) delivers ``efficiency`` x its saturated command
    from t = ``t_on`` s on (0: dead; the latest onset per thruster wins)."""

    thruster: str
    efficiency: float
    t_on: float = 0.0

    def __post_init__(self) -> None:
        require(0.0 <= self.efficiency <= 1.0, "efficiency", f"must be in [0, 1], got {self.efficiency!r}")
        require(self.t_on >= 0.0, "t_on", f"must be >= 0 s, got {self.t_on!r}")


@dataclass(frozen=True)
class GaussMarkovCurrent:
    """A slowly varying part of the current, per NED axis a stationary first-order Gauss-Markov process
    c' = -c / time_constant + w (Fossen 2021 Section 10.3's current-speed model), sampled exactly:
    c_{k+1} = a c_k + std sqrt(1 - a^2) n_k, a = exp(-dt / time_constant), c_0 = 0, n_k ~ N(0, 1)
    seeded by simulation.seed."""

    std: Vector3
    time_constant: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "std", as_vector3(self.std, "std"))
        require(all(s >= 0.0 for s in self.std), "std", f"must be >= 0 m/s, got {self.std}")
        require(self.time_constant > 0.0, "time_constant", f"must be > 0 s, got {self.time_constant!r}")


@dataclass(frozen=True)
class CurrentConfig:
    """Ocean current, irrotational, in NED (m/s): the constant ``velocity`` plus an optional Gauss-Markov part."""

    velocity: Vector3 = _ZERO3
    gauss_markov: Optional[GaussMarkovCurrent] = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "velocity", as_vector3(self.velocity, "velocity"))

    @property
    def active(self) -> bool:
        return any(self.velocity) or (self.gauss_markov is not None and any(self.gauss_markov.std))


@dataclass(frozen=True)
class PlantPerturbation:
    """The ``plant`` section (all defaults: the nominal plant).

    mass_scale scales m (and W = m g); the buoyancy follows, so the vehicle keeps its nominal trim
    W - B, and ``buoyancy_offset`` (N, + heavy) then sets B' = B + (W' - W) - offset. inertia_scale
    scales I_o, added_mass_scale every added-mass derivative, damping_scale every linear and quadratic
    damping derivative; cg_shift (m, body FRD) is added to r_G.
    """

    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    added_mass_scale: float = 1.0
    damping_scale: float = 1.0
    buoyancy_offset: float = 0.0
    cg_shift: Vector3 = _ZERO3
    thruster_faults: tuple[ThrusterFault, ...] = ()
    current: CurrentConfig = field(default_factory=CurrentConfig)

    def __post_init__(self) -> None:
        for name in ("mass_scale", "inertia_scale", "added_mass_scale", "damping_scale"):
            value = getattr(self, name)
            require(math.isfinite(value) and value > 0.0, name, f"must be a finite number > 0, got {value!r}")
        object.__setattr__(self, "cg_shift", as_vector3(self.cg_shift, "cg_shift"))
        object.__setattr__(self, "thruster_faults", tuple(self.thruster_faults))

    @property
    def nominal(self) -> bool:
        """True when the plant equals the design model (faults of efficiency 1 change nothing)."""
        return (self.mass_scale == self.inertia_scale == self.added_mass_scale == self.damping_scale == 1.0
                and self.buoyancy_offset == 0.0 and not any(self.cg_shift) and not self.current.active
                and all(f.efficiency == 1.0 for f in self.thruster_faults))

    @property
    def random(self) -> bool:
        """True when the seed changes the plant (a Gauss-Markov current)."""
        gm = self.current.gauss_markov
        return gm is not None and any(gm.std)


def build_plant_perturbation(data: Any, thruster_names: Sequence[str], prefix: str = "plant") -> PlantPerturbation:
    """PlantPerturbation of the ``plant`` mapping (None or absent: nominal); ConfigError naming the field,
    also for a fault on a thruster the vehicle does not have."""
    if data is None:
        return PlantPerturbation()
    p = build_dataclass(PlantPerturbation, require_mapping(data, prefix), prefix=prefix)
    for i, fault in enumerate(p.thruster_faults):
        if fault.thruster not in thruster_names:
            raise ConfigError(f"{prefix}.thruster_faults[{i}].thruster",
                              f"no thruster {fault.thruster!r} on the vehicle (it has {', '.join(thruster_names)})")
    return p


def _scaled(obj: Any, s: float) -> Any:
    """A copy of the dataclass ``obj`` with every (numeric) field times ``s``."""
    return dataclasses.replace(obj, **{f.name: getattr(obj, f.name) * s for f in dataclasses.fields(obj)})


def perturbed_params(params: VehicleParams, p: PlantPerturbation) -> VehicleParams:
    """The plant's VehicleParams: ``params`` with the section's scales, buoyancy offset and r_G shift."""
    mass = params.mass * p.mass_scale
    buoyancy = mass * params.gravity - (params.weight - params.buoyancy_force + p.buoyancy_offset)  # W' - B' = trim + offset
    damping = dataclasses.replace(params.damping, quadratic=_scaled(params.damping.quadratic, p.damping_scale),
                                  linear=_scaled(params.damping.linear, p.damping_scale))
    r_g = tuple(a + b for a, b in zip(params.center_of_gravity, p.cg_shift))
    try:
        return params.replace(mass=mass, inertia=_scaled(params.inertia, p.inertia_scale), damping=damping,
                              added_mass=_scaled(params.added_mass, p.added_mass_scale), center_of_gravity=r_g,
                              buoyancy=buoyancy, displaced_volume=None)
    except ConfigError as exc:
        raise ConfigError("plant", f"the perturbed vehicle is invalid: {exc.field}: {exc.problem}") from None


class CurrentSeries:
    """v_c^n(t_k) (NED, m/s) for k = 0, 1, ... of a run: the constant velocity plus the Gauss-Markov part."""

    def __init__(self, config: CurrentConfig, seed: int) -> None:
        self.velocity = config.velocity
        self.gauss_markov = config.gauss_markov
        self._rng = np.random.default_rng([int(seed), _CURRENT_STREAM])
        self._c = [0.0, 0.0, 0.0]

    def advance(self, dt: float) -> list[float]:
        """v_c^n of the present step, then the Gauss-Markov state moves on by dt."""
        out = [v + c for v, c in zip(self.velocity, self._c)]
        gm = self.gauss_markov
        if gm is not None:
            a = math.exp(-dt / gm.time_constant)
            gain = math.sqrt(1.0 - a * a)
            n = self._rng.standard_normal(3).tolist()
            self._c = [a * c + s * gain * e for c, s, e in zip(self._c, gm.std, n)]
        return out


class PerturbedPlant(Plant):
    """auv_sim.Plant of the perturbed vehicle with thruster efficiencies and a current that depend on
    time. The plant keeps its own clock: its i-th step integrates [t_i, t_i + dt] from t_0 = 0 (one
    plant per run, as build_plant makes it); efficiencies and the current are held over each step."""

    def __init__(self, vehicle: Vehicle, integrator: str, perturbation: PlantPerturbation, seed: int = 0) -> None:
        super().__init__(vehicle, integrator)
        self.perturbation = perturbation
        # the generic step over a derivative of its own (the nominal one until a current replaces it)
        self._integrate = integrator_step(integrator)
        self._derivative = vehicle._state_derivative
        alloc = vehicle.allocation
        names = list(alloc.names)
        onsets = sorted({int(round(f.t_on * 1e9)) for f in perturbation.thruster_faults})
        #: (onset ns, T diag(efficiency) clip(f)) in time order; before the first onset: the nominal wrench
        self._wrenches: list[tuple[int, ThrustWrench]] = [(-1, self._thrust_wrench)]
        for onset in onsets:
            eff = np.ones(alloc.count)
            for fault in sorted(perturbation.thruster_faults, key=lambda f: f.t_on):
                if int(round(fault.t_on * 1e9)) <= onset:
                    eff[names.index(fault.thruster)] = fault.efficiency
            self._wrenches.append((onset, build_thrust_wrench(np.asarray(alloc.matrix) * eff, alloc.limits)))
        self.current = CurrentSeries(perturbation.current, seed) if perturbation.current.active else None
        if self.current is not None:
            p = vehicle.params
            model = WrenchModel(vehicle.M, vehicle.D_linear, dataclasses.asdict(p.damping.quadratic), vehicle.weight,
                                vehicle.buoyancy, p.center_of_gravity, p.center_of_buoyancy)
            self._derivative = build_relative_state_derivative(model, vehicle.M_RB, -vehicle.M_A, vehicle.M_inv)
        self.t_ns = 0

    def __repr__(self) -> str:
        return f"PerturbedPlant({self.vehicle!r}, integrator={self.integrator!r}, {self.perturbation})"

    def _total_wrench(self, thrusts: ArrayLike, tau_ext: Optional[ArrayLike]) -> list[float]:
        wrench = next(w for onset, w in reversed(self._wrenches) if onset <= self.t_ns)
        tau = wrench(float_list(thrusts, self._n_thrusters, "thrusts"))
        if tau_ext is not None:
            tau = [a + b for a, b in zip(tau, float_list(tau_ext, 6, "tau_ext"))]
        return tau

    def step(self, x: ArrayLike, thrusts: ArrayLike, dt: float, tau_ext: Optional[ArrayLike] = None,
             attitude_for_model: Optional[ArrayLike] = None) -> np.ndarray:
        """Plant.step at the plant's time t_i (faults from their onset on, the current of step i as the
        derivative's ninth to eleventh input), then the clock advances by dt."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt!r}")
        s = float_list(x, 12, "x")
        tau = self._total_wrench(thrusts, tau_ext)
        if self.current is not None:
            tau = tau + self.current.advance(float(dt))
        att = None if attitude_for_model is None else float_list(attitude_for_model, 3, "attitude_for_model")
        self.t_ns += int(round(dt * 1e9))
        return np.array(self._integrate(self._derivative, s, tau, float(dt), att))


def build_plant(vehicle: Vehicle, integrator: str, perturbation: PlantPerturbation | None = None,
                seed: int = 0) -> Plant:
    """The simulated plant of a run: ``Plant(vehicle, integrator)`` when ``perturbation`` is None or
    nominal (today's code path), else a PerturbedPlant of the perturbed vehicle (``vehicle`` itself,
    the controllers' design model, is not changed)."""
    if perturbation is None or perturbation.nominal:
        return Plant(vehicle, integrator)
    return PerturbedPlant(Vehicle(perturbed_params(vehicle.params, perturbation)), integrator, perturbation, seed)


__all__ = ["CurrentConfig", "CurrentSeries", "GaussMarkovCurrent", "PerturbedPlant", "PlantPerturbation",
           "ThrusterFault", "build_plant", "build_plant_perturbation", "perturbed_params"]
