"""A trained policy as flight software: :class:`PolicyController` has the classical controllers' interface
(``predict(Measurement) -> (torques_nm, None)``, ``reset()``, ``detections``) so the same closed loop
(:func:`attitude_rl.experiments.simulate.run_closed_loop`) runs PD and learned controllers on any scenario file:
its sensors, guidance schedule (re-targets), inertia, wheels and faults.

What the policy sees is built exactly as in its training env (:func:`attitude_rl.envs.task.build_observation`,
the goal env's Dict layout for HER policies) from the measurement, the guidance and the controller's own wheel
FDIR (the same detector as ``pd-fdir``); its action goes through the torque redistribution of eq. 7 when the
policy was trained with it. A policy file ``NAME.zip`` comes with its manifest ``NAME.json`` (what
``attitude-rl train`` writes as ``manifest.json``), which holds the training config.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch as th
from gymnasium import spaces

from attitude_rl.config.scenario import Scenario
from attitude_rl.control.fdir import Detection, WheelFaultDetector
from attitude_rl.control.guidance import InertialGuidance
from attitude_rl.control.sensors import Measurement
from attitude_rl.envs.attitude_env import resolve_scenario
from attitude_rl.envs.goal_env import OMEGA_BOUND
from attitude_rl.envs.redistribution import ActionLayer
from attitude_rl.envs.task import build_observation, residual_gains

RPM = 2.0 * np.pi / 60.0


class PolicyError(ValueError):
    """A policy file that cannot be used (missing, no manifest, wrong number of wheels)."""


def manifest_path(policy: str | Path) -> Path:
    p = Path(policy)
    return p.with_suffix(".json") if p.suffix == ".zip" else p / "manifest.json"


def load_policy(path: str | Path):
    """``(model, manifest)`` of a policy file ``NAME.zip`` with its ``NAME.json`` (or a training run folder
    holding ``model.zip`` and ``manifest.json``)."""
    from attitude_rl.agents.factory import ALGO_CLASSES

    path = Path(path)
    zip_path = path / "model.zip" if path.is_dir() else path
    man = manifest_path(path)
    if not zip_path.exists():
        raise PolicyError(f"{zip_path}: no such policy file")
    if not man.exists():
        raise PolicyError(f"{zip_path}: its manifest {man} is missing (it holds the training config)")
    manifest = json.loads(man.read_text())
    algo = manifest.get("algo")
    if algo not in ALGO_CLASSES:
        raise PolicyError(f"{man}: key 'algo' is {algo!r}; allowed: {', '.join(ALGO_CLASSES)}")
    return ALGO_CLASSES[algo].load(zip_path, device="cpu", custom_objects=_inference_objects(algo)), manifest


def _inference_objects(algo: str) -> dict:
    """For flying a policy, not training it: a one-transition replay buffer (no HER, which would need the
    training env to be rebuilt)."""
    if algo in ("ppo", "a2c"):
        return {}
    from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer

    return {"buffer_size": 1, "replay_buffer_kwargs": {},
            "replay_buffer_class": DictReplayBuffer if algo == "td3hd" else ReplayBuffer}


class PolicyController:
    """:param model: a trained SB3 model; :param manifest: its training manifest; :param sc: the scenario it
    flies (its ``env`` section is replaced by the policy's training env settings)."""

    def __init__(self, model, manifest: dict, sc: Scenario, name: str | None = None):
        from attitude_rl.agents.factory import Ablations, _env_overrides
        from attitude_rl.config.train import TrainConfig

        tcfg = TrainConfig.model_validate(manifest["config"])
        abl = Ablations(**manifest.get("ablations", {}))
        self.sc = resolve_scenario(sc.model_copy(update={"env": type(sc.env)()}), _env_overrides(tcfg, abl, True))
        self.model = model
        self.name = name or manifest.get("name") or tcfg.algo
        self.goal = isinstance(model.observation_space, spaces.Dict)
        w = self.sc.wheels
        n_act = model.action_space.shape[0]
        if n_act != w.n_wheels:
            raise PolicyError(f"the policy commands {n_act} wheels; the scenario {sc.name!r} has {w.n_wheels}")
        self.max_torque_nm = w.per_wheel("max_torque_nm")
        self.max_speed_rads = w.per_wheel("max_speed_rpm") * RPM
        self.backup = list(w.backup)
        self.guidance = InertialGuidance.from_scenario(self.sc)
        self.action_layer = ActionLayer(w.gs_B, self.max_torque_nm, self.backup, self.sc.env.redistribution,
                                        self.sc.env.null_space_gain_nms, self.sc.env.action_map,
                                        residual_pd=residual_gains(self.sc), residual_scale=self.sc.env.residual_scale)
        # a policy that neither reads the FDIR flags nor redistributes is fault-unaware: no detections reported
        self.uses_fdir = self.sc.env.redistribution or "wheel_availability" in self.sc.env.observation.features
        self.fdir = WheelFaultDetector.from_scenario(self.sc)
        self.reset()

    @classmethod
    def from_file(cls, path: str | Path, sc: Scenario, name: str | None = None) -> PolicyController:
        model, manifest = load_policy(path)
        return cls(model, manifest, sc, name=name or Path(path).stem)

    def reset(self) -> None:
        self.fdir.reset()
        self.prev_action = np.zeros((1, len(self.max_torque_nm)), np.float32)
        self._sigma_prev: np.ndarray | None = None
        self.detections: list[Detection] = []

    def observe(self, m: Measurement, err=None):
        """What the policy sees at measurement ``m`` (after the FDIR update); ``err``: the guidance's error."""
        err = err if err is not None else self.guidance.error(m.t_s, m.sigma_BN, m.omega_BN_B)
        obs = build_observation(self.sc.env.observation, err.sigma_BR, m.omega_BN_B, m.Omega,
                                self.max_speed_rads, self.fdir.failed, self.prev_action)[0]
        if not self.goal:
            return obs
        sigma_RN = self.guidance.sigma_RN(m.t_s)
        prev = m.sigma_BN if self._sigma_prev is None else self._sigma_prev
        achieved = np.concatenate([prev, m.sigma_BN, np.clip(m.omega_BN_B, -OMEGA_BOUND, OMEGA_BOUND)])
        desired = np.concatenate([sigma_RN, sigma_RN, np.zeros(3)])
        return {"observation": obs[3:], "achieved_goal": achieved.astype(np.float32),
                "desired_goal": desired.astype(np.float32)}

    def _act(self, obs) -> np.ndarray:
        """The deterministic action, as ``model.predict(obs, deterministic=True)`` computes it (the policy's
        ``_predict`` on the observation as a batch of one) without SB3's per-call conversions."""
        with th.no_grad():
            if isinstance(obs, dict):
                t = {k: th.as_tensor(v).unsqueeze(0) for k, v in obs.items()}
            else:
                t = th.as_tensor(obs).unsqueeze(0)
            a = self.model.policy._predict(t, deterministic=True).numpy()
        if self.model.policy.squash_output:  # as BasePolicy.predict: tanh output mapped onto the action box
            a = self.model.policy.unscale_action(a)
        return a.astype(np.float32)

    def predict(self, m: Measurement, state=None, episode_start=None, deterministic: bool = True):
        for _, wheel in self.fdir.update(m.t_s, m.omega_BN_B, m.Omega) if self.uses_fdir else ():
            backup = self.backup[0] if self.sc.env.redistribution and self.backup and not self.detections else None
            self.detections.append(Detection(wheel=wheel, t_s=m.t_s, backup_activated=backup))
        err = self.guidance.error(m.t_s, m.sigma_BN, m.omega_BN_B)
        obs = self.observe(m, err)
        a, u = self.action_layer(self._act(obs).reshape(1, -1), self.fdir.failed, m.Omega[None], err.sigma_BR[None],
                                 np.asarray(m.omega_BN_B, float)[None])
        self.fdir.commanded(u)
        u = u[0].astype(float)
        self.prev_action = a
        self._sigma_prev = np.asarray(m.sigma_BN, float).copy()
        return u, None
