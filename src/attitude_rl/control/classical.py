"""Closed-loop classical controllers with a ``predict(obs)`` interface (SB3 style, returns ``(action, None)``).

- ``pd``: the paper's baseline: mrpFeedback + allocation over all non-backup wheels, always (fault-unaware).
- ``pd-fdir``: the same, with :class:`~attitude_rl.control.fdir.WheelFaultDetector` removing a wheel it
  finds failed and switching in a backup.
- ``pd-oracle``: told the truth: at each fault's start time the faulty wheel is removed (backup switched in);
  the upper bound for any fault-aware controller of this PD.
- ``pid-fdir``: the strongest classical design here: mrpFeedback with gated integral feedback (no wind-up in
  slews), the FDIR, and fault accommodation (:mod:`attitude_rl.control.accommodation`: a failed wheel's gain
  and the torque it still delivers are estimated; it is kept with its gain or dropped, and its torque is fed
  forward). Gains: ``controller.pid`` (tuned, docs/controllers.md).
- ``pid-oracle``: the same law told the truth (each fault's kind, start and parameters): the upper reference.

The action is the wheel motor torque command in N m, one per wheel.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.control.accommodation import FaultAccommodation
from attitude_rl.control.allocation import Allocator, spans_three_axes
from attitude_rl.control.fdir import Detection, WheelFaultDetector
from attitude_rl.control.guidance import BatchGuidance
from attitude_rl.control.momentum_management import MtbMomentumManagement
from attitude_rl.control.mrp_feedback import MrpFeedback
from attitude_rl.control.null_space import NullSpaceDamping, add_within_limits
from attitude_rl.control.sensors import Measurement


@runtime_checkable
class FlightController(Protocol):
    """What the closed loop (:func:`attitude_rl.experiments.simulate.run_closed_loop_batch`) flies: flight
    software for ``n`` spacecraft at once (``n = 1`` for one).

    ``predict(m)`` takes a :class:`Measurement` with rows (n, ...) and returns ``(u_nm (n, n_wheels), None)``;
    ``reset()`` starts over; ``detections[k]`` lists spacecraft ``k``'s wheel-failure declarations.
    """

    name: str
    n: int
    detections: list[list[Detection]]

    def predict(self, m: Measurement, state=None, episode_start=None, deterministic: bool = True): ...

    def reset(self) -> None: ...


def backup_after(failed: int, spares: list[int]) -> int | None:
    """The backup wheel switched in when ``failed`` is declared failed: the first spare that is not the
    failed wheel itself (``spares`` in configured order). The one home of the "failed wheel -> next backup"
    rule, with :func:`active_wheels` (its form for a whole set of failure flags)."""
    return next((b for b in spares if b != failed), None)


def active_wheels(failed: np.ndarray, backup: list[int]) -> np.ndarray:
    """The wheels in use given failure flags ``failed`` (n_wheels,): the nominal (non-backup) wheels that have
    not failed, plus, for each failed nominal wheel, the next healthy backup in configured order."""
    f = np.asarray(failed, bool)
    active = np.ones(len(f), bool)
    active[list(backup)] = False
    spares = [b for b in backup if not f[b]]
    for wheel in np.flatnonzero(active & f):
        b = backup_after(int(wheel), spares)
        if b is not None:
            spares.remove(b)
            active[b] = True
    return active & ~f


def fault_active(start_s: float, end_s: float | None, t_s: float) -> bool:
    """Whether a fault on ``[start_s, end_s)`` (``end_s`` None: permanent) is active at ``t_s`` (to 1e-9 s): what
    the oracles are told."""
    return start_s <= t_s + 1e-9 and (end_s is None or t_s < end_s - 1e-9)


def as_scenarios(sc: Scenario | Sequence[Scenario]) -> list[Scenario]:
    """One scenario, or a batch that shares the plant, timing and controller settings (spacecraft differ in
    initial state, target schedule, faults and sensor seeds only)."""
    if isinstance(sc, (str, bytes, dict)) or not isinstance(sc, (Scenario, Sequence)):
        raise ValueError(f"a Scenario (attitude_rl.config.load_scenario(path), or Scenario.model_validate(a dict)) "
                         f"or a list of them expected, got {type(sc).__name__}")
    scs = [sc] if isinstance(sc, Scenario) else list(sc)
    if not scs:
        raise ValueError("no scenario given")
    if bad := [type(s).__name__ for s in scs if not isinstance(s, Scenario)]:
        raise ValueError(f"a batch of Scenario objects expected, got a {bad[0]} in it")
    own = {"name", "initial", "faults", "sensors", "target"}
    ref = scs[0].model_dump(exclude=own)
    for other in scs[1:]:
        if other.model_dump(exclude=own) != ref:
            raise ValueError(f"scenario {other.name!r} differs from {scs[0].name!r} in more than the initial "
                             "state, target, faults and sensor seed: fly it in another batch")
    return scs


class PDController:
    """MRP feedback PD + minimum-norm allocation with a fault-handling mode (``none``, ``fdir``, ``oracle``),
    for one scenario or a batch of them (:func:`as_scenarios`)."""

    def __init__(self, sc: Scenario | Sequence[Scenario], mode: str = "none"):
        if mode not in ("none", "fdir", "oracle"):
            raise ValueError(f"unknown fault-handling mode {mode!r}; allowed: none, fdir, oracle")
        scs = as_scenarios(sc)
        sc = scs[0]
        w, c = sc.wheels, sc.controller
        self.mode = mode
        self.n = len(scs)
        self.name = {"none": "pd", "fdir": "pd-fdir", "oracle": "pd-oracle"}[mode]
        self.gs_B = w.gs_B
        self.max_torque_nm = w.per_wheel("max_torque_nm")
        self.guidance = BatchGuidance.from_scenarios(scs)
        self.law = MrpFeedback(c.K_nm, c.P_nms, sc.spacecraft.inertia_kgm2, self.gs_B, w.per_wheel("js_kgm2"),
                               Ki=c.Ki, integral_limit=c.integral_limit)
        self.allocator = Allocator(self.gs_B, self.max_torque_nm)
        self.backup_initial = list(w.backup)
        self.fdir = WheelFaultDetector.from_scenario(sc, n=self.n)
        # only the oracle is told the fault schedule (each spacecraft its own)
        self._oracle_faults = [[(f.wheel, f.start_s, f.end_s) for f in s.faults] if mode == "oracle" else []
                               for s in scs]
        # torque bars (a scenario's magnetorquers): wheel momentum dumped, the bars' torque taken up by the wheels
        self.momentum = MtbMomentumManagement.from_scenario(sc)
        self.n_bars = 0 if sc.magnetorquers is None else sc.magnetorquers.n_bars
        self.reset()

    def reset(self) -> None:
        self.available = np.ones((self.n, len(self.gs_B)), bool)
        self.available[:, self.backup_initial] = False
        self.spares = [list(self.backup_initial) for _ in range(self.n)]
        self.detections: list[list[Detection]] = [[] for _ in range(self.n)]
        self.law.reset(self.n)
        self.fdir.reset()
        self.dipole_Am2 = np.zeros((self.n, self.n_bars))  # the bars' command of the last predict (none: (n, 0))

    def dump_momentum(self, obs: Measurement, u: np.ndarray) -> np.ndarray:
        """Wheel torques ``u`` (n, n_wheels) plus the momentum management's (within the torque limits); sets
        :attr:`dipole_Am2`. Without bars, ``u`` unchanged."""
        if self.momentum is None or obs.B_B_T is None:
            return u
        du, self.dipole_Am2 = self.momentum.command(obs.B_B_T, obs.Omega, self.available)
        return np.clip(u + du, -self.max_torque_nm, self.max_torque_nm)

    def reset_rows(self, index) -> None:
        """Start over for the spacecraft in ``index`` only (new training episodes; the caller restarts the
        FDIR rows with their first measurement, :meth:`WheelFaultDetector.restart`)."""
        for k in np.atleast_1d(np.arange(self.n)[index]):
            self.available[k] = True
            self.available[k, self.backup_initial] = False
            self.spares[k] = list(self.backup_initial)
            self.detections[k] = []
        self.law.int_sigma[index] = 0.0

    def can_drop(self, k: int, wheel: int) -> bool:
        """Whether spacecraft ``k`` keeps three axes of control with ``wheel`` dropped (its backup, if any, in)."""
        remaining = self.available[k].copy()
        remaining[wheel] = False
        backup = backup_after(wheel, self.spares[k])
        if backup is not None:
            remaining[backup] = True
        return spans_three_axes(self.gs_B[remaining])

    def _declare_failed(self, k: int, wheel: int, t_s: float) -> None:
        available, spares = self.available[k], self.spares[k]
        if not available[wheel] and wheel not in spares:
            return
        if not self.can_drop(k, wheel):
            return  # dropping it would leave the remaining wheels unable to control 3 axes: keep using it
        backup = backup_after(wheel, spares)
        available[wheel] = False
        if wheel in spares:
            spares.remove(wheel)
        if backup is not None:
            spares.remove(backup)
            available[backup] = True
        self.detections[k].append(Detection(wheel=wheel, t_s=t_s, backup_activated=backup))

    def predict(self, obs: Measurement, state=None, episode_start=None, deterministic: bool = True):
        one = np.ndim(obs.omega_BN_B) == 1
        if self.mode == "fdir":
            for k, wheel in self.fdir.update(obs.t_s, obs.omega_BN_B, obs.Omega):
                self._declare_failed(k, wheel, obs.t_s)
        elif self.mode == "oracle":
            for k, faults in enumerate(self._oracle_faults):
                for wheel, start, end in faults:
                    if fault_active(start, end, obs.t_s) and (self.available[k, wheel] or wheel in self.spares[k]):
                        self._declare_failed(k, wheel, obs.t_s)
        sigma = np.atleast_2d(obs.sigma_BN)
        omega = np.atleast_2d(obs.omega_BN_B)
        err = self.guidance.error(obs.t_s, sigma, omega)
        Lr = self.law.torque(obs.t_s, err, omega, np.atleast_2d(obs.Omega), self.available)
        u = self.dump_momentum(obs, self.allocator(Lr, self.available))
        if self.mode == "fdir":
            self.fdir.commanded(u)
        return (u[0] if one else u), None


class PIDController(PDController):
    """``pid-fdir`` (``mode="fdir"``) and ``pid-oracle`` (``mode="oracle"``): see the module docstring."""

    def __init__(self, sc: Scenario | Sequence[Scenario], mode: str = "fdir"):
        if mode not in ("fdir", "oracle"):
            raise ValueError(f"unknown fault-handling mode {mode!r} for pid; allowed: fdir, oracle")
        super().__init__(sc, mode)
        scs = as_scenarios(sc)
        sc0 = scs[0]
        w, pid = sc0.wheels, sc0.controller.pid
        self.name = f"pid-{mode}"
        self.pid = pid
        self.law = MrpFeedback(pid.K_nm, pid.P_nms, sc0.spacecraft.inertia_kgm2, self.gs_B, w.per_wheel("js_kgm2"),
                               Ki=pid.Ki, integral_limit=pid.integral_limit, gate_rad=np.radians(pid.gate_deg))
        T = self.period_s = sc0.simulation.control_period_s
        self.accommodation = FaultAccommodation(self.n, len(self.gs_B), round(pid.estimation_window_s / T),
                                                min(1.0, T / pid.bias_time_s))
        self.fdir.persistence_s = pid.persistence_s
        self._oracle_truth = [list(s.faults) if mode == "oracle" else [] for s in scs]
        self._allocators: dict[bytes, Allocator] = {}
        self.null = NullSpaceDamping(self.gs_B, pid.null_space_gain_nms) if pid.null_space_gain_nms > 0 else None
        self.reset()

    def reset(self) -> None:
        super().reset()
        if hasattr(self, "accommodation"):
            self.accommodation.reset()
            self._oracle_done = [set() for _ in range(self.n)]

    def _accommodate(self, k: int, wheel: int, gain: float, bias_nm: float, t_s: float) -> None:
        self.accommodation.set(k, wheel, gain, bias_nm)
        if gain < self.pid.min_gain:
            self._declare_failed(k, wheel, t_s)  # drop it (backup in); its torque is still fed forward
        else:
            self.detections[k].append(Detection(wheel=wheel, t_s=t_s, backup_activated=None))

    def _oracle(self, t_s: float, Omega: np.ndarray) -> None:
        """Told the truth: at each fault's start, its wheel, kind and parameters; from there the bias is tracked
        from telemetry as in ``pid-fdir``."""
        for k, faults in enumerate(self._oracle_truth):
            for i, f in enumerate(faults):
                if not fault_active(f.start_s, f.end_s, t_s) or i in self._oracle_done[k]:
                    continue
                # a wheel with extra Coulomb friction (>= 5 % of its torque limit in the campaign) cannot deliver the
                # micro-N m torques of fine pointing near zero speed (stick-slip): retired like the FDIR does
                gain = {"unresponsive": 0.0, "degraded": f.factor, "stuck_torque": 0.0, "friction": 0.0}[f.kind]
                if f.kind == "friction" and not self.can_drop(k, f.wheel):
                    gain = 1.0  # no redundancy to retire it into: its motor still works, its friction is fed forward
                # a retired friction wheel stops within a second or so (its friction brakes it; it is commanded 0),
                # after which it delivers nothing: start its bias at 0 and let the telemetry filter follow it
                bias = f.torque_nm if f.kind == "stuck_torque" else 0.0
                self._oracle_done[k].add(i)
                self._accommodate(k, f.wheel, float(gain), float(bias), t_s)

    def _allocator(self, gains: np.ndarray) -> Allocator:
        key = gains.tobytes()
        if key not in self._allocators:
            self._allocators[key] = Allocator(self.gs_B * gains[:, None], self.max_torque_nm)
        return self._allocators[key]

    def reset_rows(self, index) -> None:
        super().reset_rows(index)
        self.accommodation.reset_rows(index)

    def observe(self, obs: Measurement) -> None:
        """The fault handling of a new measurement: FDIR update, accommodation samples, declarations (``fdir``)
        or the truth (``oracle``)."""
        Omega = np.atleast_2d(obs.Omega)
        acc = self.accommodation
        blocked = acc.blocked(Omega, self.fdir.max_speed_rads)
        declared = self.fdir.update(obs.t_s, obs.omega_BN_B, obs.Omega)  # the estimates, in both modes
        if self.fdir.has_estimates:
            acc.record(self.fdir.expected_nm, self.fdir.delivered_nm, blocked)
        if self.mode == "fdir":
            acc.refine(self.available)
            T = self.period_s
            for k, wheel in declared:
                n_suspect = int(round((obs.t_s - self.fdir.suspect_since[k, wheel]) / T))
                gain, bias = acc.declare(k, wheel, n_suspect)
                self._accommodate(k, wheel, gain, bias, obs.t_s)
        else:
            self._oracle(obs.t_s, Omega)

    def command(self, obs: Measurement) -> np.ndarray:
        """Wheel torques (n, n_wheels) for measurement ``obs`` after :meth:`observe` (a second call at the same
        time gives the same torques: the integral advances by the time since the last call)."""
        Omega = np.atleast_2d(obs.Omega)
        acc = self.accommodation
        sigma = np.atleast_2d(obs.sigma_BN)
        omega = np.atleast_2d(obs.omega_BN_B)
        err = self.guidance.error(obs.t_s, sigma, omega)
        Lr = self.law.torque(obs.t_s, err, omega, Omega, self.available)
        Lr = Lr + acc.feed_forward_B(self.gs_B, acc.blocked(Omega, self.fdir.max_speed_rads))
        u = np.empty((self.n, len(self.gs_B)))
        groups: dict[bytes, list[int]] = {}
        for k in range(self.n):  # one allocation per set of wheel gains (row by row: the same numbers)
            groups.setdefault(acc.gain[k].tobytes(), []).append(k)
        for rows in groups.values():
            u[rows] = self._allocator(acc.gain[rows[0]])(Lr[rows], self.available[rows])
        if self.null is not None:  # rwNullSpace over the wheels in use: no body torque, within the limits
            u = add_within_limits(u, self.null.torque(Omega, self.available), self.max_torque_nm)
        return self.dump_momentum(obs, u)

    def predict(self, obs: Measurement, state=None, episode_start=None, deterministic: bool = True):
        one = np.ndim(obs.omega_BN_B) == 1
        self.observe(obs)
        u = self.command(obs)
        self.fdir.commanded(u)
        return (u[0] if one else u), None


CONTROLLER_MODES = {"pd": "none", "pd-fdir": "fdir", "pd-oracle": "oracle", "pid-fdir": "fdir",
                    "pid-oracle": "oracle"}


def make_controller(sc: Scenario | Sequence[Scenario], kind: str | None = None) -> PDController:
    """The classical controller named ``kind`` (default: the scenario's ``controller.kind``) for one scenario
    or a batch."""
    kind = kind or as_scenarios(sc)[0].controller.kind
    if kind not in CONTROLLER_MODES:
        raise ValueError(f"unknown controller {kind!r}; allowed: {', '.join(CONTROLLER_MODES)}")
    if kind.startswith("pid-"):
        return PIDController(sc, CONTROLLER_MODES[kind])
    return PDController(sc, CONTROLLER_MODES[kind])
