"""Vehicles drawn around a vehicle: the training distribution of a fleet-wide policy (``fleet:`` of a training
config) and the held-out vehicles it is tested on.

A drawn vehicle is its template's scenario with the inertia scaled per principal direction of the body frame
(``J' = D J D``, ``D = diag(sqrt(f))``: a positive-definite inertia whose moments change by ``f``), every wheel's
torque limit and spin inertia scaled (one factor each for all wheels), and the wheel spin axes turned together by a
rotation about a random axis. Each factor is ``exp(u)`` with ``|u|`` uniform in ``[log lo, log hi]`` and a random
sign: ``lo = 1`` draws around the template (within ``hi``), ``lo > 1`` only outside ``lo`` (the held-out vehicles).
The template's own case (initial state, faults, disturbances, timing) is kept; every vehicle-sized default of the
drawn scenario is derived again from the drawn vehicle.
"""

from __future__ import annotations

import math

import numpy as np

from attitude_rl.config.scenario import Scenario, check_wheel_mass


def _factor(rng: np.random.Generator, lo: float, hi: float) -> float:
    u = rng.uniform(math.log(lo), math.log(hi))
    return math.exp(u if rng.random() < 0.5 else -u)


def _rotation(rng: np.random.Generator, lo_deg: float, hi_deg: float) -> np.ndarray:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = math.radians(rng.uniform(lo_deg, hi_deg))
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K


def draw_vehicle(template: Scenario, rng: np.random.Generator, spread: tuple[float, float] = (1.0, 1.5),
                 rotation_deg: tuple[float, float] = (0.0, 10.0), name: str | None = None) -> Scenario:
    """A vehicle drawn around ``template`` (see the module docstring); ``spread``: the factors' ``(lo, hi)``,
    ``rotation_deg``: the wheel axes' turn ``(lo, hi)``. Draws again (up to 100 times) where the drawn inertia would
    not exceed the wheels' own spin inertia."""
    data = template.model_dump()
    wheels = template.wheels
    for _ in range(100):
        f = np.array([_factor(rng, *spread) for _ in range(3)])
        D = np.diag(np.sqrt(f))
        J = D @ np.asarray(template.spacecraft.inertia_kgm2, float) @ D
        torque = _factor(rng, *spread)
        js = _factor(rng, *spread)
        R = _rotation(rng, *rotation_deg)
        axes = wheels.gs_B @ R.T
        w = {**data["wheels"], "preset": None, "spin_axes": axes.tolist(),
             "max_torque_nm": (wheels.per_wheel("max_torque_nm") * torque).tolist(),
             "js_kgm2": (wheels.per_wheel("js_kgm2") * js).tolist()}
        spacecraft = {**data["spacecraft"], "inertia_kgm2": J.tolist()}
        candidate = {**data, "spacecraft": spacecraft, "wheels": w,
                     "name": name or f"{template.name}-drawn"}
        try:
            sc = Scenario.model_validate(candidate)
            check_wheel_mass(sc.spacecraft, sc.wheels)
        except ValueError:
            continue
        return sc
    raise ValueError(f"{template.name}: no drawn vehicle in 100 tries had an inertia above its wheels' own")


def fleet_vehicles(templates: list[Scenario], drawn_per_vehicle: int, seed: int, spread: float,
                   rotation_deg: float) -> list[Scenario]:
    """The training vehicles of a fleet: each template, then ``drawn_per_vehicle`` vehicles drawn around it."""
    rng = np.random.default_rng(seed)
    out = []
    for t in templates:
        out.append(t)
        out += [draw_vehicle(t, rng, (1.0, spread), (0.0, rotation_deg), name=f"{t.name}-drawn{k}")
                for k in range(drawn_per_vehicle)]
    return out
