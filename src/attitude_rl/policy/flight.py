"""A trained policy as flight software: :class:`PolicyController` has the classical controllers' interface
(``predict(Measurement) -> (torques_nm, None)``, ``reset()``, ``detections``) so the same closed loop
(:func:`attitude_rl.experiments.simulate.run_closed_loop`) runs PD and learned controllers on any scenario file:
its sensors, guidance schedule (re-targets), inertia, wheels and faults.

What the policy sees is built exactly as in its training env (:func:`attitude_rl.policy.observation.build_observation`,
the goal env's Dict layout for HER policies) from the measurement, the guidance and the controller's own wheel
FDIR (the same detector as ``pd-fdir``); its action goes through the torque redistribution of eq. 7 when the
policy was trained with it.

A policy is a data-only file ``NAME.npz`` (:mod:`attitude_rl.policy.compiled`, written by ``attitude-rl
export``) with its manifest ``NAME.json`` (what ``attitude-rl train`` writes as ``manifest.json``: the training
config, which defines the observation scaling and the action layer), flown by the compiled deterministic
forward pass. An SB3 ``.zip`` is flown only when the caller says it trusts the file (``trust_zip=True``,
``--trust-policy-file``, :mod:`attitude_rl.agents.trusted`): SB3's loader unpickles objects stored in it, i.e.
runs code from the file. Flying a data-only file imports neither torch nor Stable-Baselines3.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from attitude_rl.control.classical import active_wheels
from attitude_rl.control.fdir import Detection, WheelFaultDetector
from attitude_rl.control.guidance import BatchGuidance
from attitude_rl.control.sensors import Measurement
from attitude_rl.dynamics.mrp import error_angle_deg
from attitude_rl.policy.action_layer import ActionLayer, pid_base
from attitude_rl.policy.compiled import CompiledPolicy, PolicyFileError, file_sha256
from attitude_rl.policy.manifest import PolicyError, manifest_path, policy_scenario, read_manifest
from attitude_rl.policy.monitor import residual_monitor
from attitude_rl.policy.observation import OBS_CLIP, OMEGA_BOUND, build_observation
from attitude_rl.policy.trim import PointingTrim, flight_as_trained
from attitude_rl.policy.wheel_geometry import PaddedActor, WheelGeometry, expand_shared
from attitude_rl.units import RPM


class CompiledActor:
    """A data-only policy file flown by the compiled deterministic forward pass."""

    def __init__(self, policy: CompiledPolicy):
        self.policy = policy
        self.goal = policy.arrays.features == "goal_error"
        self.action_dim = policy.action_dim

    def act(self, obs) -> np.ndarray:
        return self.policy.act(obs)


def _trust_hint(zip_path: Path) -> str:
    return (f"{zip_path} is a Stable-Baselines3 zip: loading it unpickles objects stored in it, which can run "
            f"code from the file. Export it to a data-only policy file with `attitude-rl export {zip_path}` "
            f"(reads only its weights) and fly {zip_path.with_suffix('.npz')}, or, if you trust the file, "
            "pass --trust-policy-file")


def trusted_zip_path(path: str | Path, trust_zip: bool) -> Path | None:
    """The SB3 zip that ``path`` names (a ``NAME.zip``, or a run folder with only ``model.zip``) when the caller
    trusts it; None when ``path`` is a data-only policy; :class:`PolicyError` (how to export it) when it is a zip
    the caller does not trust."""
    path = Path(path)
    if path.is_dir():
        if (path / "policy.npz").exists() or not (path / "model.zip").exists():
            return None
        if not trust_zip:
            raise PolicyError(f"{path}: a training run without its data-only policy file; write it with "
                              f"`attitude-rl export {path}` (reads only the weights of model.zip), or pass "
                              "--trust-policy-file to fly model.zip as it is")
        return path / "model.zip"
    if path.suffix != ".zip":
        return None
    if not path.is_file():
        raise PolicyError(f"{path}: no such policy file")
    if not trust_zip:
        raise PolicyError(_trust_hint(path))
    return path


def load_actor(path: str | Path):
    """``(actor, manifest)`` of a data-only policy: ``NAME.npz`` with ``NAME.json``, or a training run folder (its
    ``policy.npz``). An SB3 zip is refused with how to export it (a trusted one:
    :func:`attitude_rl.agents.trusted.load_trusted_actor`)."""
    path = Path(path)
    trusted_zip_path(path, trust_zip=False)
    if path.is_dir():
        path = path / "policy.npz"
    if path.suffix != ".npz":
        raise PolicyError(f"{path}: a policy file is NAME.npz (with NAME.json), a training run folder, or a "
                          "trusted NAME.zip")
    if not path.is_file():
        raise PolicyError(f"{path}: no such policy file")
    manifest = read_manifest(manifest_path(path))
    try:
        policy = CompiledPolicy.from_file(path)
    except PolicyFileError as exc:
        raise PolicyError(str(exc)) from None
    pf = manifest.get("policy_file")
    if not isinstance(pf, dict) or not isinstance(pf.get("sha256"), str) or len(pf["sha256"]) != 64:
        raise PolicyError(f"{manifest_path(path)}: key 'policy_file' must be a mapping with the policy file's "
                          "'sha256' (64 hex digits): without it the weights cannot be checked against the "
                          "manifest; export again")
    want = pf["sha256"]
    if want != file_sha256(path):
        raise PolicyError(f"{path}: its sha256 differs from the one in {manifest_path(path)} (key "
                          "'policy_file.sha256'): the two files do not belong together; export again")
    return CompiledActor(policy), manifest


class PolicyController:
    """:param actor: a :class:`CompiledActor` (or a trusted :class:`~attitude_rl.agents.trusted.TorchActor`);
    :param manifest: its training manifest; :param sc: the scenario it flies, or a batch of them
    (:func:`attitude_rl.control.classical.as_scenarios`: one actor call per step for all); the scenario's
    ``env`` section is replaced by the policy's training env settings."""

    def __init__(self, actor, manifest: dict, sc, name: str | None = None):
        from attitude_rl.control.classical import as_scenarios

        if not hasattr(actor, "act"):
            raise TypeError("PolicyController flies an actor with act(obs): a CompiledActor, or an SB3 model wrapped "
                            "in attitude_rl.agents.trusted.TorchActor")
        scs = as_scenarios(sc)
        self.n = len(scs)
        sc = scs[0]
        self.sc = policy_scenario(manifest, sc)
        self.actor = actor
        self.name = name or manifest.get("name") or manifest["config"]["algo"]
        self.goal = actor.goal
        w = self.sc.wheels
        if manifest["config"].get("fleet") is not None:  # one network for every wheel: one head per wheel here
            actor = self.actor = (CompiledActor(CompiledPolicy(expand_shared(actor.policy.arrays, w.n_wheels)))
                                  if isinstance(actor, CompiledActor) else PaddedActor(actor, w.n_wheels))
        n_act = actor.action_dim
        if n_act != w.n_wheels:
            raise PolicyError(f"the policy commands {n_act} wheels; the scenario {sc.name!r} has {w.n_wheels}")
        if isinstance(actor, CompiledActor):  # what the file says of its spaces must be what its env had
            arrays = actor.policy.arrays
            if not (np.all(arrays.action_low == -1.0) and np.all(arrays.action_high == 1.0)):
                raise PolicyError(f"the policy file's action bounds are {arrays.action_low.tolist()} to "
                                  f"{arrays.action_high.tolist()}; the env's action space is -1 to 1 per wheel "
                                  "(the file was not exported from a policy of this project)")
            if arrays.obs_clip != OBS_CLIP:
                raise PolicyError(f"the policy file's key 'obs_clip' is {arrays.obs_clip}; the env clips its "
                                  f"observation to +-{OBS_CLIP}")
        self.max_torque_nm = w.per_wheel("max_torque_nm")
        self.max_speed_rads = w.per_wheel("max_speed_rpm") * RPM
        self.backup = list(w.backup)
        self.guidance = BatchGuidance.from_scenarios(scs)
        self.action_layer = ActionLayer.from_scenario(self.sc)
        self.hold_steps = self.sc.env.action_hold_steps or 1  # control periods per decision (the training env's)
        self.pid_base = pid_base(self.sc, scs)  # flight mode: pid-fdir under the residual, for the scenario's batch
        # a policy that neither reads the FDIR flags nor redistributes is fault-unaware: no detections reported
        # (flight mode: pid-fdir's own FDIR, updated and reported by it)
        features = self.sc.env.observation.features
        self.uses_fdir = self.sc.env.redistribution or "wheel_availability" in features or "wheel_geometry" in features
        self.geometry = WheelGeometry.from_scenario(self.sc) if "wheel_geometry" in features else None
        self.fdir = self.pid_base.fdir if self.pid_base is not None else WheelFaultDetector.from_scenario(self.sc,
                                                                                                         n=self.n)
        self.monitor = residual_monitor(self.sc, scs[0].controller.residual_monitor, self.n) \
            if self.pid_base is not None else None
        # integral action around the policy (policy/trim.py), as its training config and vehicle resolved it
        # (a fleet-wide policy's: resolved on the vehicle flown, as its task is)
        if manifest["config"].get("fleet") is not None:
            from attitude_rl.config.train import TrainConfig

            manifest = {"flight_as_trained": flight_as_trained(TrainConfig.model_validate(manifest["config"]), self.sc)}
        self.trim = PointingTrim.from_manifest(manifest, self.n, self.hold_steps * self.sc.simulation.control_period_s)
        self.reset()

    @property
    def dipole_Am2(self) -> np.ndarray:
        """The torque bars' command of the last :meth:`predict`: the ``pid-fdir`` base's momentum management in
        flight mode; a direct or ``pd``-residual policy leaves the bars off."""
        if self.pid_base is not None:
            return self.pid_base.dipole_Am2
        bars = self.sc.magnetorquers
        return np.zeros((self.n, 0 if bars is None else bars.n_bars))

    @classmethod
    def from_file(cls, path: str | Path, sc, name: str | None = None) -> PolicyController:
        """The data-only policy file (or run folder) ``path`` flying ``sc``."""
        actor, manifest = load_actor(path)
        return cls(actor, manifest, sc, name=name or Path(path).stem)

    def reset(self) -> None:
        self.fdir.reset()
        self.action_layer.reset_rows()
        self.prev_action = np.zeros((self.n, len(self.max_torque_nm)), np.float32)
        self._sigma_prev: np.ndarray | None = None
        self._periods = 0  # control periods flown since the reset
        self._held: np.ndarray | None = None  # the action of the last decision
        self.detections: list[list[Detection]] = [[] for _ in range(self.n)]
        if self.monitor is not None:
            self.monitor.reset()
        if self.trim is not None:
            self.trim.reset()
        if self.pid_base is not None:
            self.pid_base.reset()
            self.detections = self.pid_base.detections  # its declarations (and accommodations) are the policy's

    def observe(self, m: Measurement, err=None):
        """What the policy sees at measurement ``m`` (rows (n, ...), after the FDIR update), as a batch;
        ``err``: the guidance's error."""
        sigma = np.atleast_2d(np.asarray(m.sigma_BN, float))
        omega = np.atleast_2d(np.asarray(m.omega_BN_B, float))
        err = err if err is not None else self.guidance.error(m.t_s, sigma, omega)
        sigma_RN = self.guidance.sigma_RN(m.t_s)
        sigma_BR = err.sigma_BR
        if self.trim is not None:  # the policy is asked for the trimmed target (integrated in predict)
            sigma_RN = self.trim.target(sigma_RN)
            sigma_BR = self.trim.error(sigma, sigma_RN)
        obs = build_observation(self.sc.env.observation, sigma_BR, omega, np.atleast_2d(m.Omega),
                                self.max_speed_rads, self.fdir.failed, self.prev_action, self.geometry)
        if not self.goal:
            return obs
        prev = sigma if self._sigma_prev is None else self._sigma_prev
        achieved = np.concatenate([prev, sigma, np.clip(omega, -OMEGA_BOUND, OMEGA_BOUND)], axis=1)
        desired = np.concatenate([sigma_RN, sigma_RN, np.zeros(sigma.shape)], axis=1)
        return {"observation": obs[:, 3:], "achieved_goal": achieved.astype(np.float32),
                "desired_goal": desired.astype(np.float32)}

    def _act(self, obs) -> np.ndarray:
        """The deterministic actions of the policy for a batch of observations, float32 (as the env's)."""
        return np.asarray(self.actor.act(obs), np.float32).reshape(self.n, -1)

    def predict(self, m: Measurement, state=None, episode_start=None, deterministic: bool = True):
        one = np.ndim(m.omega_BN_B) == 1
        sigma = np.atleast_2d(np.asarray(m.sigma_BN, float))
        omega = np.atleast_2d(np.asarray(m.omega_BN_B, float))
        Omega = np.atleast_2d(np.asarray(m.Omega, float))
        before = self.fdir.failed.copy()
        u_base = None
        if self.pid_base is not None:
            self.pid_base.observe(m)
            u_base = self.pid_base.command(m)
        for k, wheel in self.fdir.update(m.t_s, omega, Omega) if self.uses_fdir and self.pid_base is None else ():
            backup = None  # with eq. 7 on, the action layer switches in a backup (control.active_wheels)
            if self.sc.env.redistribution:
                after = before[k].copy()
                after[wheel] = True
                new = np.flatnonzero(active_wheels(after, self.backup) & ~active_wheels(before[k], self.backup))
                backup = int(new[0]) if len(new) else None
                before[k] = after
            self.detections[k].append(Detection(wheel=wheel, t_s=m.t_s, backup_activated=backup))
        err = self.guidance.error(m.t_s, sigma, omega)
        decide = self._periods % self.hold_steps == 0  # a decision every hold_steps periods, as in training
        self._periods += 1
        if decide:
            if self.trim is not None:  # one integration of the trim per decision
                self.trim.update(err.sigma_BR)
            action = self._act(self.observe(m, err))
            if not np.all(np.isfinite(action)):  # flight software does not command what it cannot read
                k = int(np.flatnonzero(~np.all(np.isfinite(action), axis=1))[0])
                raise PolicyError(f"{self.name}: the policy's action is not finite ({action[k].tolist()}) at t = "
                                  f"{float(np.atleast_1d(m.t_s)[0]):.3f} s in spacecraft {k}; its weights overflow "
                                  "(a policy file of this project gives finite actions for every observation)")
            self._held = action
            self._sigma_prev = sigma.copy()  # the goal's attitude at the previous decision
        action = self._held
        if self.monitor is not None:  # a tripped monitor withdraws the residual: pid-fdir alone
            action = np.where(self.monitor.enabled[:, None], action, np.float32(0.0))
        a, u = self.action_layer(action, self.fdir.failed, Omega, err.sigma_BR, omega, m.t_s, u_base,
                                 None if self.pid_base is None else self.pid_base.available)
        if self.monitor is not None:
            self.monitor.update(float(np.atleast_1d(m.t_s)[0]), a, error_angle_deg(err.sigma_BR))
        self.fdir.commanded(u)
        u = np.asarray(u, float)
        self.prev_action = a
        return (u[0] if one else u), None
