"""The truth model as an object: a batch of N spacecraft built from a scenario, stepped by the compiled kernel.

>>> plant = SpacecraftPlant.from_scenario(load_scenario("scenarios/paper.yaml"), n=1)
>>> plant.step(u_cmd_nm=np.zeros((1, 4)))          # one control period, 10 RK4 steps
>>> plant.sigma_BN, plant.omega_BN_B, plant.Omega   # (N, 3), (N, 3), (N, n_wheels)

The plant owns the true state; controllers only ever see :meth:`measure` (ideal sensors here) and never the
fault schedule.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from attitude_rl.config.scenario import MAX_FAULTS, FaultConfig, Scenario
from attitude_rl.dynamics import kernel as kn
from attitude_rl.dynamics.linalg import inv3, matmul
from attitude_rl.dynamics.orbit import MU_EARTH, elements_to_rv
from attitude_rl.units import RPM

PARALLEL_MIN_BATCH = 64  # two chunks or more: both cores pay off (measured: 64 spacecraft 1.0M vs 0.6M steps/s)

_KIND_CODES = {
    "unresponsive": kn.KIND_UNRESPONSIVE,
    "degraded": kn.KIND_DEGRADED,
    "stuck_torque": kn.KIND_STUCK,
    "friction": kn.KIND_FRICTION,
}


class SimulationDiverged(RuntimeError):
    """The integration produced NaN or inf; the message carries the time and the last finite state."""


@dataclass(frozen=True)
class PlantParams:
    """Physical parameters of the plant in SI units (what :func:`pack_params` compiles)."""

    inertia_kgm2: np.ndarray  # (3, 3), whole spacecraft
    gs_B: np.ndarray  # (n_wheels, 3)
    js_kgm2: np.ndarray
    max_torque_nm: np.ndarray
    min_torque_nm: np.ndarray
    max_speed_rads: np.ndarray
    coulomb_nm: np.ndarray
    viscous_nms: np.ndarray
    constant_torque_nm: np.ndarray
    gravity_gradient: bool
    mu_m3s2: float = MU_EARTH
    mtb_gt_B: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (n_bars, 3): no bars by default
    max_dipole_Am2: np.ndarray = field(default_factory=lambda: np.zeros(0))
    field_dipole_T: np.ndarray = field(default_factory=lambda: np.zeros(3))  # (g11, h11, g10)
    field_radius_m: float = 0.0

    @property
    def n_bars(self) -> int:
        return len(self.max_dipole_Am2)

    @property
    def n_wheels(self) -> int:
        return len(self.js_kgm2)

    @classmethod
    def from_scenario(cls, sc: Scenario) -> PlantParams:
        w = sc.wheels
        n = w.n_wheels
        return cls(
            inertia_kgm2=np.asarray(sc.spacecraft.inertia_kgm2, float),
            gs_B=w.gs_B,
            js_kgm2=w.per_wheel("js_kgm2"),
            max_torque_nm=w.per_wheel("max_torque_nm"),
            min_torque_nm=w.per_wheel("min_torque_nm"),
            max_speed_rads=w.per_wheel("max_speed_rpm") * RPM,
            coulomb_nm=np.full(n, w.friction.coulomb_nm),
            viscous_nms=np.full(n, w.friction.viscous_nms),
            constant_torque_nm=np.asarray(sc.disturbances.constant_torque_nm, float),
            gravity_gradient=sc.disturbances.gravity_gradient,
            **_bar_params(sc),
        )


def _bar_params(sc: Scenario) -> dict:
    """The torque bars and field model of ``sc`` (none: the defaults, no bars)."""
    if sc.magnetorquers is None:
        return {}
    f = sc.magnetic_field
    return dict(mtb_gt_B=sc.magnetorquers.gt_B, max_dipole_Am2=sc.magnetorquers.max_dipoles_Am2,
                field_dipole_T=np.array([f.g11_nT, f.h11_nT, f.g10_nT]) * 1e-9, field_radius_m=f.radius_km * 1e3)


def centered_dipole_N(r_N: np.ndarray, dipole_T: np.ndarray, radius_m: float) -> np.ndarray:
    """Basilisk's ``magneticFieldCenteredDipole`` at positions ``r_N`` (..., 3) in m: the field in T in N
    (no planet rotation), ``(R/r)^3 (3 rhat (rhat . m) - m)`` with ``m = (g11, h11, g10)``."""
    r_N = np.asarray(r_N, float)
    r = np.linalg.norm(r_N, axis=-1, keepdims=True)
    rhat = r_N / r
    return (radius_m / r) ** 3 * (3.0 * rhat * (rhat @ dipole_T)[..., None] - dipole_T)


def pack_params(p: PlantParams) -> np.ndarray:
    """The flat parameter vector the kernel reads (offsets in :mod:`attitude_rl.dynamics.kernel`)."""
    if p.n_wheels > kn.MAX_WHEELS:
        raise ValueError(f"at most {kn.MAX_WHEELS} wheels are supported, got {p.n_wheels}")
    P = np.zeros(kn.N_PARAMS)
    inertia = p.inertia_kgm2
    gs = p.gs_B
    mass_matrix = inertia - matmul(gs.T * p.js_kgm2, gs)
    P[kn.P_I : kn.P_I + 9] = inertia.ravel()
    P[kn.P_MINV : kn.P_MINV + 9] = inv3(mass_matrix).ravel()
    P[kn.P_LEXT : kn.P_LEXT + 3] = p.constant_torque_nm
    P[kn.P_MU] = p.mu_m3s2
    P[kn.P_GG] = 1.0 if p.gravity_gradient else 0.0
    P[kn.P_NW] = p.n_wheels
    for j in range(kn.MAX_WHEELS):
        o = kn.P_WHEELS + kn.W_STRIDE * j
        if j < p.n_wheels:
            P[o + kn.W_GX : o + kn.W_GZ + 1] = gs[j]
            P[o + kn.W_JS] = p.js_kgm2[j]
            P[o + kn.W_INVJS] = 1.0 / p.js_kgm2[j]
            P[o + kn.W_UMAX] = p.max_torque_nm[j]
            P[o + kn.W_UMIN] = p.min_torque_nm[j]
            P[o + kn.W_OMAX] = p.max_speed_rads[j]
            P[o + kn.W_FC] = p.coulomb_nm[j]
            P[o + kn.W_CV] = p.viscous_nms[j]
        else:  # inert padding wheel: no axis, unit inertia, never commanded
            P[o + kn.W_JS] = 1.0
            P[o + kn.W_INVJS] = 1.0
    if p.n_bars > kn.MAX_MTB:
        raise ValueError(f"at most {kn.MAX_MTB} torque bars are supported, got {p.n_bars}")
    P[kn.P_NMTB] = p.n_bars
    if p.n_bars:
        P[kn.P_FIELD : kn.P_FIELD + 3] = p.field_dipole_T
        P[kn.P_FIELD + 3] = p.field_radius_m**3
        for b in range(p.n_bars):
            o = kn.P_MTB + kn.M_STRIDE * b
            P[o + kn.M_GX : o + kn.M_GZ + 1] = p.mtb_gt_B[b]
            P[o + kn.M_MAX] = p.max_dipole_Am2[b]
    return P


def pack_faults(faults: list[FaultConfig], n: int, dt_s: float) -> np.ndarray:
    """Fault slots ``F[MAX_FAULTS, FAULT_FIELDS, n]``, the same schedule for every satellite."""
    if len(faults) > MAX_FAULTS:
        raise ValueError(f"at most {MAX_FAULTS} faults, got {len(faults)}")
    F = np.zeros((MAX_FAULTS, kn.FAULT_FIELDS, n))
    eps = 1e-6 * dt_s  # integration-step start times are k * dt_s; guard their rounding
    for k, f in enumerate(faults):
        F[k, kn.F_WHEEL] = f.wheel
        F[k, kn.F_KIND] = _KIND_CODES[f.kind]
        F[k, kn.F_START] = f.start_s - eps
        F[k, kn.F_END] = np.inf if f.end_s is None else f.end_s - eps
        if f.kind == "degraded":
            F[k, kn.F_P1] = f.factor
        elif f.kind == "stuck_torque":
            F[k, kn.F_P1] = f.torque_nm
        elif f.kind == "friction":
            F[k, kn.F_P1] = f.coulomb_nm or 0.0
            F[k, kn.F_P2] = f.viscous_nms or 0.0
    return F


class SpacecraftPlant:
    """N spacecraft, each with its own state, commands and faults, and one set of physical parameters that
    :meth:`set_params` can vary per spacecraft.

    :param params: physical parameters
    :param n: number of spacecraft in the batch
    :param dt_s: RK4 step
    :param control_period_s: period over which a wheel command is held (a whole number of ``dt_s``)
    """

    def __init__(self, params: PlantParams, n: int = 1, dt_s: float = 0.1, control_period_s: float = 1.0):
        self.params = params
        self.n = int(n)
        self.dt_s = float(dt_s)
        self.n_sub = int(round(control_period_s / dt_s))
        self.P = pack_params(params)  # shared by every spacecraft (the fast path: one kernel call for all)
        self._P_own: np.ndarray | None = None  # (n, N_PARAMS) once :meth:`set_params` gives some their own
        self.X = np.zeros((kn.NX, self.n))
        self._work = kn.workspace(self.n)  # kernel scratch, allocated once
        self.F = np.zeros((MAX_FAULTS, kn.FAULT_FIELDS, self.n))
        self._ucmd = np.zeros((kn.N_CMD, self.n))  # wheel torques, then bar dipoles
        self._uapp = np.zeros((kn.N_CMD, self.n))
        self._ucmd_in = self._ucmd[: params.n_wheels].T  # (N, n_wheels) view the commands are written into
        self._kernel = kn.advance_parallel if self.n >= PARALLEL_MIN_BATCH else kn.advance_serial
        self.step_count = 0  # integration steps taken; t = step_count * dt_s (no drift)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_ucmd_in"]  # a view of _ucmd: pickle would make it a separate array
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._ucmd_in = self._ucmd[: self.params.n_wheels].T

    @classmethod
    def from_scenario(cls, sc: Scenario, n: int = 1) -> SpacecraftPlant:
        plant = cls(PlantParams.from_scenario(sc), n=n, dt_s=sc.simulation.dt_s,
                    control_period_s=sc.simulation.control_period_s)
        r_N, v_N = elements_to_rv(sc.orbit)
        w0 = sc.wheels.initial_speed_rpm
        Omega0 = np.zeros(plant.params.n_wheels) if w0 is None else np.asarray(w0, float) * RPM
        plant.set_state(sc.initial.sigma_BN, sc.initial.omega_BN_B_rads, Omega0, r_N, v_N)
        plant.set_faults(sc.faults)
        return plant

    # --- state access -------------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        return self.step_count * self.dt_s

    @property
    def nx(self) -> int:
        """Number of state rows in use: sigma (3), omega (3), r (3), v (3), one per wheel."""
        return kn.WHEEL + self.params.n_wheels

    def state_vector(self) -> np.ndarray:
        """A copy of the whole state, shape (N, nx): ``[sigma_BN, omega_BN_B, r_BN_N, v_BN_N, Omega]``."""
        return self.X[: self.nx].T.copy()

    @property
    def sigma_BN(self) -> np.ndarray:
        return self.X[kn.SIGMA : kn.SIGMA + 3].T.copy()

    @property
    def omega_BN_B(self) -> np.ndarray:
        return self.X[kn.OMEGA : kn.OMEGA + 3].T.copy()

    @property
    def Omega(self) -> np.ndarray:
        """Wheel speeds relative to the body, rad/s, shape (N, n_wheels)."""
        return self.X[kn.WHEEL : kn.WHEEL + self.params.n_wheels].T.copy()

    @property
    def r_BN_N(self) -> np.ndarray:
        return self.X[kn.R : kn.R + 3].T.copy()

    @property
    def v_BN_N(self) -> np.ndarray:
        return self.X[kn.V : kn.V + 3].T.copy()

    def set_state(self, sigma_BN, omega_BN_B, Omega, r_N, v_N, index=slice(None)) -> None:
        """Set the state of the satellites in ``index`` (arrays broadcast over them)."""
        nw = self.params.n_wheels
        self.X[kn.SIGMA : kn.SIGMA + 3, index] = np.asarray(sigma_BN, float).T.reshape(3, -1)
        self.X[kn.OMEGA : kn.OMEGA + 3, index] = np.asarray(omega_BN_B, float).T.reshape(3, -1)
        self.X[kn.WHEEL : kn.WHEEL + nw, index] = np.asarray(Omega, float).T.reshape(nw, -1)
        self.X[kn.R : kn.R + 3, index] = np.asarray(r_N, float).T.reshape(3, -1)
        self.X[kn.V : kn.V + 3, index] = np.asarray(v_N, float).T.reshape(3, -1)

    def set_params(self, params: PlantParams, index=slice(None)) -> None:
        """Give the spacecraft in ``index`` their own physical parameters (domain randomisation of the truth; the
        flight software keeps the data sheet). ``self.params`` stays the nominal set; the wheel count and axes
        must not change."""
        if params.n_wheels != self.params.n_wheels:
            raise ValueError(f"{params.n_wheels} wheels given, the plant has {self.params.n_wheels}")
        if self._P_own is None:
            self._P_own = np.repeat(self.P[None], self.n, axis=0)
            self._work_one = kn.workspace(1)
        self._P_own[index] = pack_params(params)

    def params_of(self, k: int) -> np.ndarray:
        """The packed parameters spacecraft ``k`` is flown with (:func:`pack_params`)."""
        return self.P if self._P_own is None else self._P_own[k]

    def set_faults(self, faults: list[FaultConfig], index=slice(None)) -> None:
        n = len(range(self.n)[index]) if isinstance(index, slice) else np.size(index)
        self.F[:, :, index] = pack_faults(faults, n, self.dt_s)

    # --- stepping -----------------------------------------------------------------------------------
    def advance(self, u_cmd_nm: np.ndarray, n_sub: int | None = None, dipole_Am2: np.ndarray | None = None) -> None:
        """Hold ``u_cmd_nm`` (N, n_wheels) and, with torque bars, ``dipole_Am2`` (N, n_bars; None: the last
        dipoles commanded, 0 at first) for ``n_sub`` RK4 steps (default: one control period).

        ``u_applied_nm`` then holds each wheel's mean motor torque over those steps, after saturation,
        minimum torque, faults and the speed limit (``dipole_applied_Am2`` the clamped dipoles). Raises
        :class:`SimulationDiverged` on NaN/inf.
        """
        n_sub = self.n_sub if n_sub is None else n_sub
        self._ucmd_in[...] = u_cmd_nm
        if dipole_Am2 is not None:
            if self.params.n_bars == 0:
                raise ValueError("dipole commands given to a plant without torque bars")
            nb = self.params.n_bars
            self._ucmd[kn.MAX_WHEELS : kn.MAX_WHEELS + nb] = np.asarray(dipole_Am2, float).reshape(self.n, nb).T
        t0 = self.step_count * self.dt_s
        if self._P_own is None:
            bad = self._kernel(self.X, self._work, t0, self.dt_s, n_sub, self._ucmd, self.F, self.P, self._uapp)
        else:  # each spacecraft with its own parameters: one kernel call each, the same arithmetic as in a batch
            bad = -1
            for k in range(self.n):
                one = slice(k, k + 1)
                if kn.advance_serial(self.X[:, one], self._work_one, t0, self.dt_s, n_sub, self._ucmd[:, one],
                                     self.F[:, :, one], self._P_own[k], self._uapp[:, one]) >= 0 and bad < 0:
                    bad = k
        if bad >= 0:  # the kernel left that spacecraft at its last finite state
            raise SimulationDiverged(self._divergence_message(bad, t0, n_sub, self.X[:, bad]))
        self.step_count += n_sub

    step = advance

    @property
    def u_applied_nm(self) -> np.ndarray:
        """Mean motor torque of each wheel over the last :meth:`advance`, shape (N, n_wheels)."""
        return self._uapp[: self.params.n_wheels].T.copy()

    @property
    def dipole_applied_Am2(self) -> np.ndarray:
        """The bars' dipoles over the last :meth:`advance` (clamped), shape (N, n_bars)."""
        return self._uapp[kn.MAX_WHEELS : kn.MAX_WHEELS + self.params.n_bars].T.copy()

    @property
    def has_bars(self) -> bool:
        return self.params.n_bars > 0

    def magnetic_field_N(self, index: int | None = None) -> np.ndarray:
        """The field model at each spacecraft's position now, T in N, shape (N, 3), or (3,) for spacecraft ``index``
        (zeros without bars: the field is only modelled for a spacecraft that can use it)."""
        p = self.params
        r_N = self.X[kn.R : kn.R + 3].T if index is None else self.X[kn.R : kn.R + 3, index]
        if not p.n_bars:
            return np.zeros(r_N.shape)
        return centered_dipole_N(r_N, p.field_dipole_T, p.field_radius_m)

    def magnetic_field_B(self, index: int | None = None) -> np.ndarray:
        """The field in body axes now, T, shape (N, 3), or (3,) for spacecraft ``index`` (what an ideal
        magnetometer reads)."""
        from attitude_rl.dynamics.mrp import mrp_to_dcm

        if index is not None:
            return mrp_to_dcm(self.X[kn.SIGMA : kn.SIGMA + 3, index].copy()) @ self.magnetic_field_N(index)
        B_N = self.magnetic_field_N()
        sig = self.sigma_BN
        return np.stack([mrp_to_dcm(sig[i]) @ B_N[i] for i in range(self.n)]) if self.n else B_N

    def _divergence_message(self, idx: int, t0: float, n_sub: int, x: np.ndarray) -> str:
        nw = self.params.n_wheels
        return (
            f"simulation diverged (NaN/inf) in spacecraft {idx} between t = {t0:.3f} s and "
            f"t = {t0 + n_sub * self.dt_s:.3f} s; state at t = {t0:.3f} s: "
            f"sigma_BN={x[kn.SIGMA:kn.SIGMA + 3].tolist()}, omega_BN_B={x[kn.OMEGA:kn.OMEGA + 3].tolist()} rad/s, "
            f"Omega={x[kn.WHEEL:kn.WHEEL + nw].tolist()} rad/s"
        )

    # --- invariants (for tests and diagnostics) ------------------------------------------------------
    def angular_momentum_N(self) -> np.ndarray:
        """Total angular momentum about the centre of mass in N, shape (N, 3)."""
        from attitude_rl.dynamics.mrp import mrp_to_dcm

        out = np.empty((self.n, 3))
        inertia, gs, js = self.params.inertia_kgm2, self.params.gs_B, self.params.js_kgm2
        for i in range(self.n):
            H_B = inertia @ self.omega_BN_B[i] + gs.T @ (js * self.Omega[i])
            out[i] = mrp_to_dcm(self.sigma_BN[i]).T @ H_B
        return out

    def kinetic_energy(self) -> np.ndarray:
        """Rotational kinetic energy (Basilisk's ``rotEnergy`` for balanced wheels), shape (N,)."""
        inertia, gs, js = self.params.inertia_kgm2, self.params.gs_B, self.params.js_kgm2
        w, Om = self.omega_BN_B, self.Omega
        hub = 0.5 * np.einsum("ni,ij,nj->n", w, inertia, w)
        wheels = 0.5 * (js * Om**2).sum(1) + ((js * Om) * (w @ gs.T)).sum(1)
        return hub + wheels
