"""The same scenario built in Basilisk itself (optional ``[basilisk]`` extra), for cross-validation and for
training or evaluating exactly where the source paper did.

Two ways to drive it:

- :func:`run_closed_loop_basilisk`: the whole loop inside Basilisk: ``spacecraft.Spacecraft`` +
  ``reactionWheelStateEffector`` (BalancedWheels) + ``GravityGradientEffector`` + ``extForceTorque`` on a
  dynamics task at ``dt_s``; ``simpleNav`` -> ``inertial3D`` -> ``attTrackingError`` -> ``mrpFeedback`` ->
  ``rwMotorTorque`` on a flight-software task at ``control_period_s`` (``pd``; ``pd-oracle`` adds an
  ``RWAvailabilityMsg`` switched at the fault time).
- :class:`BasiliskPlant`: RL-style stepping: write the wheel command, advance one control period, read state.

Timing matches the project's truth model: the dynamics process has the higher priority, so at a control
time the flight software sees the state at ``t`` and its command acts from ``t`` on; inside the dynamics
task the wheel effector runs before the spacecraft, so each integration step uses the latest command.
Torque bars (a scenario's ``magnetorquers``): ``MtbEffector`` fed by ``magneticFieldCenteredDipole`` (no planet
ephemeris: the dipole fixed in N), the field module ahead of the spacecraft in the dynamics task so that each
integration step sees the field at its start position, as the truth model computes it.
Faults: ``unresponsive`` is injected as Basilisk allows it, by raising that wheel's ``u_min`` to a huge value
(its motor torque becomes 0); other fault kinds have no Basilisk equivalent and are refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.dynamics.orbit import MU_EARTH, elements_to_rv

_HUGE_TORQUE = 1.0e12


def require_basilisk():
    """Import Basilisk or raise an ImportError that says how to get it."""
    try:
        import Basilisk  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the Basilisk backend needs the 'bsk' package: pip install 'attitude_rl[basilisk]'"
        ) from exc


@dataclass
class BasiliskRun:
    t_s: np.ndarray
    sigma_BN: np.ndarray
    omega_BN_B: np.ndarray
    Omega: np.ndarray


class _BasiliskModel:
    """Spacecraft, wheels and disturbances of ``sc`` in a Basilisk simulation (dynamics task only)."""

    DYN_PRIORITY, FSW_PRIORITY = 200, 100

    def __init__(self, sc: Scenario, r_N=None, v_N=None):
        require_basilisk()
        from Basilisk.architecture import messaging
        from Basilisk.simulation import (
            GravityGradientEffector,
            extForceTorque,
            reactionWheelStateEffector,
            spacecraft,
        )
        from Basilisk.utilities import SimulationBaseClass, macros, simIncludeGravBody, simIncludeRW

        unsupported = [f.kind for f in sc.faults if f.kind != "unresponsive"]
        if unsupported:
            raise ValueError(f"the Basilisk backend models only 'unresponsive' faults, not {unsupported}")
        self.sc = sc
        self.macros = macros
        self.messaging = messaging
        sim_cfg = sc.simulation
        self.sim = SimulationBaseClass.SimBaseClass()
        dyn = self.sim.CreateNewProcess("dynProcess", self.DYN_PRIORITY)
        self.sim.dynTask = "dynTask"
        dyn.addTask(self.sim.CreateNewTask("dynTask", macros.sec2nano(sim_cfg.dt_s)))

        scobj = spacecraft.Spacecraft()
        scobj.ModelTag = "spacecraft"
        scobj.hub.mHub = float(sc.spacecraft.mass_kg)
        scobj.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
        scobj.hub.IHubPntBc_B = np.asarray(sc.spacecraft.inertia_kgm2, float).tolist()
        scobj.hub.sigma_BNInit = [[float(x)] for x in sc.initial.sigma_BN]
        scobj.hub.omega_BN_BInit = [[float(x)] for x in sc.initial.omega_BN_B_rads]
        if r_N is None or v_N is None:
            r_N, v_N = elements_to_rv(sc.orbit)
        scobj.hub.r_CN_NInit = [[float(x)] for x in r_N]
        scobj.hub.v_CN_NInit = [[float(x)] for x in v_N]

        grav = simIncludeGravBody.gravBodyFactory()
        earth = grav.createEarth()
        earth.isCentralBody = True
        earth.mu = MU_EARTH
        grav.addBodiesTo(scobj)
        self._grav = grav

        w = sc.wheels
        factory = simIncludeRW.rwFactory()
        js, umax, umin = w.per_wheel("js_kgm2"), w.per_wheel("max_torque_nm"), w.per_wheel("min_torque_nm")
        omax = w.per_wheel("max_speed_rpm")
        speed0 = np.zeros(w.n_wheels) if w.initial_speed_rpm is None else np.asarray(w.initial_speed_rpm, float)
        friction = w.friction.coulomb_nm > 0 or w.friction.viscous_nms > 0
        self.rws = []
        for j, g in enumerate(w.gs_B):
            kwargs = dict(Js=float(js[j]), u_max=float(umax[j]), Omega_max=float(omax[j]),
                          Omega=float(speed0[j]), useMaxTorque=True, RWModel=messaging.BalancedWheels,
                          useRWfriction=bool(friction), fCoulomb=float(w.friction.coulomb_nm),
                          cViscous=float(w.friction.viscous_nms))
            if umin[j] > 0:
                kwargs.update(u_min=float(umin[j]), useMinTorque=True)
            self.rws.append(factory.create("custom", [float(x) for x in g], **kwargs))
        self.rwEffector = reactionWheelStateEffector.ReactionWheelStateEffector()
        factory.addToSpacecraft("rwArray", self.rwEffector, scobj)
        self.fswRwParamMsg = factory.getConfigMessage()
        self.rwFactory = factory

        if sc.disturbances.gravity_gradient:
            self.gg = GravityGradientEffector.GravityGradientEffector()
            self.gg.ModelTag = "gravityGradient"
            self.gg.addPlanetName(earth.planetName)
            scobj.addDynamicEffector(self.gg)
            self.sim.AddModelToTask("dynTask", self.gg, 50)
        self.ext = extForceTorque.ExtForceTorque()
        self.ext.ModelTag = "constantTorque"
        self.ext.extTorquePntB_B = [[float(x)] for x in sc.disturbances.constant_torque_nm]
        scobj.addDynamicEffector(self.ext)

        self.mtb = None
        if sc.magnetorquers is not None:
            self._add_bars(sc, scobj)
        # the wheel effector reads its command before the spacecraft integrates
        self.sim.AddModelToTask("dynTask", self.rwEffector, 150)
        self.sim.AddModelToTask("dynTask", scobj, 100)
        self.scobj = scobj
        self.faults_applied: set[int] = set()

    def _add_bars(self, sc: Scenario, scobj) -> None:
        from Basilisk.simulation import MtbEffector, magneticFieldCenteredDipole

        messaging = self.messaging
        f, bars = sc.magnetic_field, sc.magnetorquers
        mag = magneticFieldCenteredDipole.MagneticFieldCenteredDipole()
        mag.ModelTag = "centeredDipole"
        mag.g10, mag.g11, mag.h11 = f.g10_nT * 1e-9, f.g11_nT * 1e-9, f.h11_nT * 1e-9
        mag.planetRadius = f.radius_km * 1e3
        mag.addSpacecraftToModel(scobj.scStateOutMsg)
        self.sim.AddModelToTask("dynTask", mag, 170)  # before the spacecraft: the field at the step's start
        params = messaging.MTBArrayConfigMsgPayload()
        params.numMTB = bars.n_bars
        params.GtMatrix_B = bars.gt_B.T.ravel().tolist()  # row major, 3 x numMTB
        params.maxMtbDipoles = bars.max_dipoles_Am2.tolist()
        self.mtbParamsMsg = messaging.MTBArrayConfigMsg().write(params)
        self.mtbCmd = messaging.MTBCmdMsgPayload()
        self.mtbCmd.mtbDipoleCmds = [0.0] * bars.n_bars
        self.mtbCmdMsg = messaging.MTBCmdMsg().write(self.mtbCmd)
        mtb = MtbEffector.MtbEffector()
        mtb.ModelTag = "mtb"
        mtb.mtbCmdInMsg.subscribeTo(self.mtbCmdMsg)
        mtb.mtbParamsInMsg.subscribeTo(self.mtbParamsMsg)
        mtb.magInMsg.subscribeTo(mag.envOutMsgs[0])
        scobj.addDynamicEffector(mtb)
        self.sim.AddModelToTask("dynTask", mtb, 160)
        self.mag, self.mtb = mag, mtb

    def set_unresponsive(self, wheel: int) -> None:
        self.rws[wheel].u_min = _HUGE_TORQUE
        self.faults_applied.add(wheel)

    def run_to(self, t_s: float) -> None:
        self.sim.ConfigureStopTime(self.macros.sec2nano(t_s))
        self.sim.ExecuteSimulation()


def run_closed_loop_basilisk(sc: Scenario, kind: str = "pd", duration_s: float | None = None) -> BasiliskRun:
    """Run ``sc`` with Basilisk's own mrpFeedback + rwMotorTorque (``pd`` or ``pd-oracle``)."""
    if kind not in ("pd", "pd-oracle"):
        raise ValueError(f"Basilisk closed loop supports pd and pd-oracle, not {kind!r}")
    m = _BasiliskModel(sc)
    from Basilisk.fswAlgorithms import attTrackingError, inertial3D, mrpFeedback, rwMotorTorque
    from Basilisk.simulation import simpleNav

    macros, messaging, sim = m.macros, m.messaging, m.sim
    cfg = sc.simulation
    fsw = sim.CreateNewProcess("fswProcess", m.FSW_PRIORITY)
    fsw.addTask(sim.CreateNewTask("fswTask", macros.sec2nano(cfg.control_period_s)))

    nav = simpleNav.SimpleNav()
    nav.ModelTag = "nav"
    nav.scStateInMsg.subscribeTo(m.scobj.scStateOutMsg)
    ref = inertial3D.inertial3D()
    ref.ModelTag = "inertial3D"
    ref.sigma_R0N = [float(x) for x in sc.target.sigma_RN]
    if sc.target.schedule:
        raise ValueError("the Basilisk closed loop does not model re-target schedules")
    att = attTrackingError.attTrackingError()
    att.ModelTag = "attError"
    att.attRefInMsg.subscribeTo(ref.attRefOutMsg)
    att.attNavInMsg.subscribeTo(nav.attOutMsg)

    veh = messaging.VehicleConfigMsgPayload()
    veh.ISCPntB_B = np.asarray(sc.spacecraft.inertia_kgm2, float).ravel().tolist()
    vehMsg = messaging.VehicleConfigMsg().write(veh)
    ctrl = mrpFeedback.mrpFeedback()
    ctrl.ModelTag = "mrpFeedback"
    ctrl.K = float(sc.controller.K_nm)
    ctrl.P = float(sc.controller.P_nms)
    ctrl.Ki = float(sc.controller.Ki) if sc.controller.Ki else -1.0
    ctrl.integralLimit = float(sc.controller.integral_limit)
    ctrl.guidInMsg.subscribeTo(att.attGuidOutMsg)
    ctrl.vehConfigInMsg.subscribeTo(vehMsg)
    ctrl.rwParamsInMsg.subscribeTo(m.fswRwParamMsg)
    ctrl.rwSpeedsInMsg.subscribeTo(m.rwEffector.rwSpeedOutMsg)

    alloc = rwMotorTorque.rwMotorTorque()
    alloc.ModelTag = "rwMotorTorque"
    alloc.controlAxes_B = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    alloc.vehControlInMsg.subscribeTo(ctrl.cmdTorqueOutMsg)
    alloc.rwParamsInMsg.subscribeTo(m.fswRwParamMsg)
    m.rwEffector.rwMotorCmdInMsg.subscribeTo(alloc.rwMotorTorqueOutMsg)

    n = sc.wheels.n_wheels
    avail = [messaging.UNAVAILABLE if j in sc.wheels.backup else messaging.AVAILABLE for j in range(n)]
    availPayload = messaging.RWAvailabilityMsgPayload()
    availPayload.wheelAvailability = avail
    availMsg = messaging.RWAvailabilityMsg().write(availPayload)
    if kind == "pd-oracle" or sc.wheels.backup:
        ctrl.rwAvailInMsg.subscribeTo(availMsg)
        alloc.rwAvailInMsg.subscribeTo(availMsg)

    for obj, prio in ((nav, 40), (ref, 30), (att, 20), (ctrl, 10), (alloc, 5)):
        sim.AddModelToTask("fswTask", obj, prio)

    log_ns = macros.sec2nano(cfg.log_period_s)
    stateRec = m.scobj.scStateOutMsg.recorder(log_ns)
    speedRec = m.rwEffector.rwSpeedOutMsg.recorder(log_ns)
    sim.AddModelToTask("dynTask", stateRec)
    sim.AddModelToTask("dynTask", speedRec)
    sim.InitializeSimulation()

    duration = cfg.duration_s if duration_s is None else duration_s
    events = sorted({f.start_s for f in sc.faults if f.start_s < duration})
    for t_f in events:
        if kind == "pd-oracle":  # the FSW at t_f must already see the new availability
            m.run_to(t_f - cfg.dt_s)
            spares = [j for j in sc.wheels.backup if avail[j] == messaging.UNAVAILABLE]
            for f in sc.faults:
                if f.start_s == t_f and avail[f.wheel] == messaging.AVAILABLE:
                    avail[f.wheel] = messaging.UNAVAILABLE
                    if spares:
                        avail[spares.pop(0)] = messaging.AVAILABLE
            availPayload.wheelAvailability = avail
            availMsg.write(availPayload, macros.sec2nano(t_f - cfg.dt_s))
        m.run_to(t_f)
        for f in sc.faults:
            if f.start_s == t_f:
                m.set_unresponsive(f.wheel)
    m.run_to(duration)
    t = np.asarray(stateRec.times()) * macros.NANO2SEC
    return BasiliskRun(t_s=t, sigma_BN=np.asarray(stateRec.sigma_BN), omega_BN_B=np.asarray(stateRec.omega_BN_B),
                       Omega=np.asarray(speedRec.wheelSpeeds)[:, :n])


class BasiliskPlant:
    """Basilisk stepped the way an RL environment steps: write the wheel command, advance, read the state.

    ``r_N``, ``v_N`` override the orbit's initial position and velocity (m, m/s)."""

    def __init__(self, sc: Scenario, r_N=None, v_N=None):
        self.m = _BasiliskModel(sc, r_N=r_N, v_N=v_N)
        messaging = self.m.messaging
        self.n_wheels = sc.wheels.n_wheels
        self._cmd = messaging.ArrayMotorTorqueMsgPayload()
        self._cmdMsg = messaging.ArrayMotorTorqueMsg().write(self._cmd)
        self.m.rwEffector.rwMotorCmdInMsg.subscribeTo(self._cmdMsg)
        self._state = self.m.scobj.scStateOutMsg
        self._speeds = self.m.rwEffector.rwSpeedOutMsg
        self.control_period_s = sc.simulation.control_period_s
        self._pending_faults = sorted((f.start_s, f.wheel) for f in sc.faults)
        self.m.sim.InitializeSimulation()
        self.m.run_to(0.0)  # publish the initial state
        self.t_s = 0.0

    def step(self, u_cmd_nm, dipole_Am2=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hold ``u_cmd_nm`` (and, with torque bars, ``dipole_Am2``) for one control period; return
        ``(sigma_BN, omega_BN_B, Omega)``."""
        self._cmd.motorTorque = [float(x) for x in u_cmd_nm]
        self._cmdMsg.write(self._cmd, self.m.macros.sec2nano(self.t_s))
        if dipole_Am2 is not None:
            if self.m.mtb is None:
                raise ValueError("dipole commands given to a spacecraft without torque bars")
            self.m.mtbCmd.mtbDipoleCmds = [float(x) for x in dipole_Am2]
            self.m.mtbCmdMsg.write(self.m.mtbCmd, self.m.macros.sec2nano(self.t_s))
        self.t_s += self.control_period_s
        self.m.run_to(self.t_s)
        while self._pending_faults and self._pending_faults[0][0] <= self.t_s + 1e-9:
            self.m.set_unresponsive(self._pending_faults.pop(0)[1])
        return self.state

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(sigma_BN, omega_BN_B, Omega)`` now."""
        s = self._state.read()
        return np.asarray(s.sigma_BN), np.asarray(s.omega_BN_B), np.asarray(self._speeds.read().wheelSpeeds)[
            : self.n_wheels]

    @property
    def r_BN_N(self) -> np.ndarray:
        return np.asarray(self._state.read().r_BN_N)

    @property
    def magnetic_field_N(self) -> np.ndarray:
        """Basilisk's field message now (T, in N)."""
        if self.m.mtb is None:
            raise ValueError("no field model without torque bars")
        return np.asarray(self.m.mag.envOutMsgs[0].read().magField_N)
