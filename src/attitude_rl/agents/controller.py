"""A trained policy as flight software: :class:`PolicyController` has the classical controllers' interface
(``predict(Measurement) -> (torques_nm, None)``, ``reset()``, ``detections``) so the same closed loop
(:func:`attitude_rl.experiments.simulate.run_closed_loop`) runs PD and learned controllers on any scenario file:
its sensors, guidance schedule (re-targets), inertia, wheels and faults.

What the policy sees is built exactly as in its training env (:func:`attitude_rl.envs.task.build_observation`,
the goal env's Dict layout for HER policies) from the measurement, the guidance and the controller's own wheel
FDIR (the same detector as ``pd-fdir``); its action goes through the torque redistribution of eq. 7 when the
policy was trained with it.

A policy is a data-only file ``NAME.npz`` (:mod:`attitude_rl.agents.inference`, written by ``attitude-rl
export``) with its manifest ``NAME.json`` (what ``attitude-rl train`` writes as ``manifest.json``: the training
config, which defines the observation scaling and the action layer), flown by the compiled deterministic
forward pass. An SB3 ``.zip`` is flown only when the caller says it trusts the file (``trust_zip=True``,
``--trust-policy-file``): SB3's loader unpickles objects stored in it, i.e. runs code from the file.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from attitude_rl.agents.inference import CompiledPolicy, PolicyFileError, file_sha256
from attitude_rl.control.action_layer import ActionLayer
from attitude_rl.control.controllers import active_wheels
from attitude_rl.control.fdir import Detection, WheelFaultDetector
from attitude_rl.control.guidance import BatchGuidance
from attitude_rl.control.sensors import Measurement
from attitude_rl.dynamics.mrp import error_angle_deg
from attitude_rl.envs.attitude_env import resolve_scenario
from attitude_rl.envs.goal_env import OMEGA_BOUND
from attitude_rl.envs.spaces import OBS_CLIP
from attitude_rl.envs.task import build_observation, pid_base
from attitude_rl.units import RPM

MAX_MANIFEST_BYTES = 4 * 2**20


class PolicyError(ValueError):
    """A policy file that cannot be used (missing, no manifest, untrusted, wrong number of wheels)."""


def manifest_path(policy: str | Path) -> Path:
    p = Path(policy)
    return p.with_suffix(".json") if p.suffix in (".zip", ".npz") else p / "manifest.json"


def read_manifest(path: Path) -> dict:
    """A policy manifest: a JSON object with a valid training ``config`` (else :class:`PolicyError`)."""
    from pydantic import ValidationError

    from attitude_rl.agents.factory import ALGO_CLASSES
    from attitude_rl.config.train import TrainConfig

    path = Path(path)
    if not path.is_file():
        raise PolicyError(f"{path}: the policy's manifest is missing (it holds the training config)")
    if path.stat().st_size > MAX_MANIFEST_BYTES:
        raise PolicyError(f"{path}: {path.stat().st_size} bytes, over the {MAX_MANIFEST_BYTES} a manifest may have")
    try:
        manifest = json.loads(path.read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PolicyError(f"{path}: not a JSON manifest ({exc})") from None
    except ValueError:  # Python's limit on the digits of an integer (a crafted 5000-digit number)
        raise PolicyError(f"{path}: not a manifest of this project (a number with thousands of digits)") from None
    except RecursionError:
        raise PolicyError(f"{path}: not a manifest of this project (JSON nested too deeply)") from None
    if not isinstance(manifest, dict):
        raise PolicyError(f"{path}: a manifest is a JSON object, this is a {type(manifest).__name__}")
    algo = manifest.get("algo")
    if algo not in ALGO_CLASSES:
        raise PolicyError(f"{path}: key 'algo' is {algo!r}; allowed: {', '.join(ALGO_CLASSES)}")
    if not isinstance(manifest.get("config"), dict):
        raise PolicyError(f"{path}: key 'config' (the training config, a mapping) is missing")
    try:
        TrainConfig.model_validate(manifest["config"])
    except (ValidationError, ValueError) as exc:
        first = exc.errors()[0] if isinstance(exc, ValidationError) else {"loc": (), "msg": str(exc)}
        key = ".".join(str(p) for p in first["loc"])
        raise PolicyError(f"{path}: key 'config.{key}': {first['msg']}") from None
    abl = manifest.get("ablations", {})
    if not isinstance(abl, dict) or not all(isinstance(v, bool) for v in abl.values()):
        raise PolicyError(f"{path}: key 'ablations' must map switch names to true/false")
    from dataclasses import fields

    from attitude_rl.agents.factory import Ablations

    switches = [f.name for f in fields(Ablations)]
    if unknown := sorted(set(abl) - set(switches)):
        raise PolicyError(f"{path}: key 'ablations.{unknown[0]}' is unknown; allowed: {', '.join(switches)}")
    return manifest


class TorchActor:
    """A trusted SB3 model's deterministic action, as ``model.predict(obs, deterministic=True)`` computes it
    (the policy's ``_predict`` on a batch, then SB3's unscaling of a squashed output or clipping to the action
    box) without the per-call conversions. Only for files the user trusts (``--trust-policy-file``) and for
    the parity tests."""

    def __init__(self, model):
        from gymnasium import spaces

        self.model = model
        self.goal = isinstance(model.observation_space, spaces.Dict)
        self.action_dim = model.action_space.shape[0]

    def act(self, obs) -> np.ndarray:
        import torch as th

        with th.no_grad():
            if isinstance(obs, dict):
                t = {k: th.as_tensor(np.atleast_2d(v)) for k, v in obs.items()}
            else:
                t = th.as_tensor(np.atleast_2d(obs))
            a = self.model.policy._predict(t, deterministic=True).numpy()
        if self.model.policy.squash_output:
            return self.model.policy.unscale_action(a)
        return np.clip(a, self.model.action_space.low, self.model.action_space.high)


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


def load_actor(path: str | Path, trust_zip: bool = False):
    """``(actor, manifest)`` of a policy: ``NAME.npz`` with ``NAME.json``, a training run folder (its
    ``policy.npz``), or, with ``trust_zip``, an SB3 ``NAME.zip`` / a run's ``model.zip``."""
    path = Path(path)
    if path.is_dir():
        if not (path / "policy.npz").exists() and (path / "model.zip").exists() and not trust_zip:
            raise PolicyError(f"{path}: a training run without its data-only policy file; write it with "
                              f"`attitude-rl export {path}` (reads only the weights of model.zip), or pass "
                              "--trust-policy-file to fly model.zip as it is")
        path = path / "policy.npz" if (path / "policy.npz").exists() or not trust_zip else path / "model.zip"
    if path.suffix == ".zip":
        if not path.is_file():
            raise PolicyError(f"{path}: no such policy file")
        if not trust_zip:
            raise PolicyError(_trust_hint(path))
        manifest = read_manifest(manifest_path(path))
        return TorchActor(load_trusted_zip(path, manifest["algo"])), manifest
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


def load_trusted_zip(zip_path: Path, algo: str):
    """SB3's own loader (unpickles: only for trusted files)."""
    from attitude_rl.agents.factory import ALGO_CLASSES

    try:
        return ALGO_CLASSES[algo].load(zip_path, device="cpu", custom_objects=_inference_objects(algo))
    except Exception as exc:  # SB3's loader fails in many ways on a foreign zip (assertions, pickle, keys)
        raise PolicyError(f"{zip_path}: not a Stable-Baselines3 {algo} model ({type(exc).__name__}: {exc})") from None


def load_policy(path: str | Path):
    """``(model, manifest)``: the SB3 model of a trusted ``NAME.zip`` (or run folder's ``model.zip``)."""
    path = Path(path)
    zip_path = path / "model.zip" if path.is_dir() else path
    if not zip_path.is_file():
        raise PolicyError(f"{zip_path}: no such policy file")
    manifest = read_manifest(manifest_path(path))
    return load_trusted_zip(zip_path, manifest["algo"]), manifest


def _inference_objects(algo: str) -> dict:
    """For flying a policy, not training it: a one-transition replay buffer (no HER, which would need the
    training env to be rebuilt)."""
    if algo in ("ppo", "a2c"):
        return {}
    from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer

    return {"buffer_size": 1, "replay_buffer_kwargs": {},
            "replay_buffer_class": DictReplayBuffer if algo == "td3hd" else ReplayBuffer}


def residual_monitor(sc, cfg, n: int):
    """The flight-mode residual's :class:`~attitude_rl.control.residual_monitor.ResidualMonitor` for ``n``
    spacecraft (``cfg``: the scenario's ``controller.residual_monitor``), None if it has no trip level."""
    from attitude_rl.control.residual_monitor import ResidualMonitor

    if cfg.max_action_rate is None:
        return None
    gate = sc.env.residual_gate_deg
    rearm = cfg.rearm_deg if cfg.rearm_deg is not None else (gate[0] if gate is not None else 0.0)
    return ResidualMonitor(n, cfg.max_action_rate, cfg.time_s, sc.simulation.control_period_s, rearm)


def policy_scenario(manifest: dict, sc, evaluation: bool = True):
    """``sc`` with its ``env`` section replaced by the policy's training env settings (its manifest's config and
    ablations; ``evaluation``: the settings its evaluation flew, else its training episodes')."""
    from attitude_rl.agents.factory import Ablations, _env_overrides
    from attitude_rl.config.train import TrainConfig

    tcfg = TrainConfig.model_validate(manifest["config"])
    abl = Ablations(**manifest.get("ablations", {}))
    return resolve_scenario(sc.model_copy(update={"env": type(sc.env)()}), _env_overrides(tcfg, abl, evaluation))


class PolicyController:
    """:param actor: a :class:`CompiledActor` (or a trusted :class:`TorchActor`, or an SB3 model); :param manifest:
    its training manifest; :param sc: the scenario it flies, or a batch of them
    (:func:`attitude_rl.control.controllers.as_scenarios`: one actor call per step for all); the scenario's
    ``env`` section is replaced by the policy's training env settings."""

    def __init__(self, actor, manifest: dict, sc, name: str | None = None):
        from attitude_rl.control.controllers import as_scenarios

        if not hasattr(actor, "act"):
            actor = TorchActor(actor)
        scs = as_scenarios(sc)
        self.n = len(scs)
        sc = scs[0]
        self.sc = policy_scenario(manifest, sc)
        self.actor = actor
        self.name = name or manifest.get("name") or manifest["config"]["algo"]
        self.goal = actor.goal
        w = self.sc.wheels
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
        self.pid_base = pid_base(self.sc, scs)  # flight mode: pid-fdir under the residual, for the scenario's batch
        # a policy that neither reads the FDIR flags nor redistributes is fault-unaware: no detections reported
        # (flight mode: pid-fdir's own FDIR, updated and reported by it)
        self.uses_fdir = self.sc.env.redistribution or "wheel_availability" in self.sc.env.observation.features
        self.fdir = self.pid_base.fdir if self.pid_base is not None else WheelFaultDetector.from_scenario(self.sc,
                                                                                                         n=self.n)
        self.monitor = residual_monitor(self.sc, scs[0].controller.residual_monitor, self.n) \
            if self.pid_base is not None else None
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
    def from_file(cls, path: str | Path, sc, name: str | None = None, trust_zip: bool = False) -> PolicyController:
        actor, manifest = load_actor(path, trust_zip=trust_zip)
        return cls(actor, manifest, sc, name=name or Path(path).stem)

    def reset(self) -> None:
        self.fdir.reset()
        self.prev_action = np.zeros((self.n, len(self.max_torque_nm)), np.float32)
        self._sigma_prev: np.ndarray | None = None
        self.detections: list[list[Detection]] = [[] for _ in range(self.n)]
        if self.monitor is not None:
            self.monitor.reset()
        if self.pid_base is not None:
            self.pid_base.reset()
            self.detections = self.pid_base.detections  # its declarations (and accommodations) are the policy's

    def observe(self, m: Measurement, err=None):
        """What the policy sees at measurement ``m`` (rows (n, ...), after the FDIR update), as a batch;
        ``err``: the guidance's error."""
        sigma = np.atleast_2d(np.asarray(m.sigma_BN, float))
        omega = np.atleast_2d(np.asarray(m.omega_BN_B, float))
        err = err if err is not None else self.guidance.error(m.t_s, sigma, omega)
        obs = build_observation(self.sc.env.observation, err.sigma_BR, omega, np.atleast_2d(m.Omega),
                                self.max_speed_rads, self.fdir.failed, self.prev_action)
        if not self.goal:
            return obs
        sigma_RN = self.guidance.sigma_RN(m.t_s)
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
        obs = self.observe(m, err)
        action = self._act(obs)
        if not np.all(np.isfinite(action)):  # flight software does not command what it cannot read
            k = int(np.flatnonzero(~np.all(np.isfinite(action), axis=1))[0])
            raise PolicyError(f"{self.name}: the policy's action is not finite ({action[k].tolist()}) at t = "
                              f"{float(np.atleast_1d(m.t_s)[0]):.3f} s in spacecraft {k}; its weights overflow "
                              "(a policy file of this project gives finite actions for every observation)")
        if self.monitor is not None:  # a tripped monitor withdraws the residual: pid-fdir alone
            action = np.where(self.monitor.enabled[:, None], action, np.float32(0.0))
        a, u = self.action_layer(action, self.fdir.failed, Omega, err.sigma_BR, omega, m.t_s, u_base,
                                 None if self.pid_base is None else self.pid_base.available)
        if self.monitor is not None:
            self.monitor.update(float(np.atleast_1d(m.t_s)[0]), a, error_angle_deg(err.sigma_BR))
        self.fdir.commanded(u)
        u = np.asarray(u, float)
        self.prev_action = a
        self._sigma_prev = sigma.copy()
        return (u[0] if one else u), None
