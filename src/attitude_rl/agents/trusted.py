"""Flying a Stable-Baselines3 ``.zip`` as it is: only for files the user trusts (``--trust-policy-file``), as SB3's
loader unpickles objects stored in the file (runs code from it), and for the parity tests of the compiled forward
pass. A data-only policy file (:mod:`attitude_rl.policy.flight`) needs none of this."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from attitude_rl.policy.flight import load_actor, trusted_zip_path
from attitude_rl.policy.manifest import PolicyError, manifest_path, read_manifest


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


def load_trusted_actor(path: str | Path, trust_zip: bool = False):
    """``(actor, manifest)``: a data-only policy as :func:`attitude_rl.policy.flight.load_actor` flies it, or, with
    ``trust_zip``, an SB3 ``NAME.zip`` (or a run folder with only ``model.zip``) by its torch forward pass."""
    zip_path = trusted_zip_path(path, trust_zip)
    if zip_path is None:
        return load_actor(path)
    manifest = read_manifest(manifest_path(Path(path)))
    return TorchActor(load_trusted_zip(zip_path, manifest["algo"])), manifest
