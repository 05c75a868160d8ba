"""``attitude-rl export``: an SB3 policy (``model.zip`` of a run, or a shipped ``NAME.zip``) -> a data-only policy
file (:mod:`attitude_rl.policy.compiled`) and, optionally, an ONNX model of the same observation -> action map.

Reading the zip runs no code from it: SB3's own loader unpickles objects stored in the zip's ``data`` entry
(spaces, schedules, classes), so a crafted file could execute anything. Here the network is rebuilt from the
training config in the manifest (:func:`attitude_rl.agents.factory.make_model`) and only its weights are read,
from ``policy.pth``, with ``torch.load(weights_only=True)`` (tensors and plain containers only).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from attitude_rl.files import write_atomic
from attitude_rl.policy.compiled import FORMAT, MAX_FILE_BYTES, PolicyArrays, PolicyFileError, file_sha256

ACT_NAMES = {"ReLU": "relu", "Tanh": "tanh", "Identity": "identity"}


def build_model_from_weights(zip_path: Path, manifest: dict):
    """The SB3 model described by ``manifest['config']`` with the weights of ``zip_path``'s ``policy.pth``."""
    import torch as th

    from attitude_rl.agents.factory import make_env, make_model
    from attitude_rl.config.train import TrainConfig
    from attitude_rl.policy.manifest import Ablations
    from attitude_rl.resources import SCENARIO_DIR, locate

    cfg = TrainConfig.model_validate(manifest["config"])
    cfg = cfg.model_copy(update={"scenario": str(locate(cfg.scenario, SCENARIO_DIR))})  # trained elsewhere
    abl = Ablations(**manifest.get("ablations", {}))
    try:
        with zipfile.ZipFile(zip_path) as z:
            if "policy.pth" not in z.namelist():
                raise PolicyFileError(f"{zip_path}: not an SB3 model (no policy.pth inside)")
            if z.getinfo("policy.pth").file_size > MAX_FILE_BYTES:  # as unpacked: a few MB compress to little
                raise PolicyFileError(f"{zip_path}: its policy.pth unpacks to over {MAX_FILE_BYTES // 2**20} MiB; "
                                      "a policy of this project is a few MB")
            with z.open("policy.pth") as fh:
                state = th.load(fh, map_location="cpu", weights_only=True)
    except (zipfile.BadZipFile, OSError) as exc:
        raise PolicyFileError(f"{zip_path}: not an SB3 model zip ({exc})") from None
    except PolicyFileError:
        raise
    except Exception as exc:  # torch's safe unpickler refuses anything but tensors: say so, never run it
        raise PolicyFileError(f"{zip_path}: its policy.pth is not a plain state dict ({type(exc).__name__}: "
                              f"{str(exc)[:200]})") from None
    import warnings

    env = make_env(cfg, abl, seed=0, evaluation=True)
    with warnings.catch_warnings():  # PPO's batch-size advice for a one-env rollout buffer that is never filled
        warnings.simplefilter("ignore", UserWarning)
        model = make_model(cfg, env, seed=0, ablations=abl, steps=1000)
    try:
        model.policy.load_state_dict(state, strict=True)
    except (RuntimeError, TypeError, AttributeError) as exc:
        raise PolicyFileError(f"{zip_path}: its weights do not fit the network of its manifest's config "
                              f"({str(exc)[:300]})") from None
    model.policy.set_training_mode(False)
    return model


def _sequential_layers(seq) -> list[list]:
    from torch import nn

    layers: list[list] = []
    for m in seq:
        if isinstance(m, nn.Linear):
            layers.append([m.weight.detach().double().numpy().T[None].copy(),
                           m.bias.detach().double().numpy()[None].copy(), "identity"])
        elif type(m).__name__ in ACT_NAMES and layers and layers[-1][2] == "identity":
            layers[-1][2] = ACT_NAMES[type(m).__name__]
        else:
            raise PolicyFileError(f"cannot export a {type(m).__name__} layer; allowed: Linear, ReLU, Tanh")
    return layers


def arrays_from_model(model) -> PolicyArrays:
    """The deterministic actor of an SB3 model (PPO/A2C ``MlpPolicy``, TD3 ``MlpPolicy``, TD3-HD's per-wheel
    policies) as a :class:`PolicyArrays`."""
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor

    from attitude_rl.agents.features import GoalErrorExtractor
    from attitude_rl.agents.policies import PerWheelMLP, SharedWheelMLP

    p = model.policy
    low = np.asarray(model.action_space.low, np.float64)
    high = np.asarray(model.action_space.high, np.float64)
    if isinstance(p, ActorCriticPolicy):
        fe, layers, output = p.pi_features_extractor, _sequential_layers(p.mlp_extractor.policy_net), "clip"
        layers += _sequential_layers([p.action_net])
    else:
        fe, mu, output = p.actor.features_extractor, p.actor.mu, "unscale"
        if isinstance(mu, PerWheelMLP):
            act = ACT_NAMES[type(mu.activation).__name__]
            ws, bs = list(mu.weights), list(mu.biases)
            layers = [[w.detach().double().numpy().copy(), b.detach().double().numpy().copy(), act]
                      for w, b in zip(ws, bs, strict=True)]
            layers[-1][2] = "tanh"
        elif isinstance(mu, SharedWheelMLP):  # one head: the network every wheel slot applies (flight expands it)
            layers = _sequential_layers(mu.net)
            layers[-1][2] = "tanh"
            low, high = low[:1], high[:1]
        else:
            layers = _sequential_layers(mu)
    if isinstance(fe, GoalErrorExtractor):
        features, res = "goal_error", fe.sigma_resolution
    elif isinstance(fe, FlattenExtractor):
        features, res = "flat", 4.363e-5
    else:
        raise PolicyFileError(f"cannot export features extractor {type(fe).__name__}; allowed: flatten, goal error")
    return PolicyArrays(features=features, layers=tuple(tuple(x) for x in layers), output=output,
                        action_low=low, action_high=high, sigma_resolution=float(res)).validate()


def export_path(source: str | Path, out: str | Path | None = None) -> Path:
    """Where :func:`export_policy` writes: ``out`` (as ``.npz``), else ``NAME.npz`` beside a ``NAME.zip``, or
    ``RUN/policy.npz`` for a training run folder."""
    source = Path(source)
    dest = Path(out) if out is not None else (source / "policy.npz" if source.is_dir() else source)
    return dest.with_suffix(".npz")


def export_policy(source: str | Path, out: str | Path | None = None, onnx: str | Path | None = None) -> dict:
    """Export ``source`` (a ``NAME.zip`` with ``NAME.json``, or a run folder) to ``out`` (``.npz``, default beside
    the source) with its manifest ``out.json``; returns the written manifest."""
    from attitude_rl.policy.manifest import PolicyError, read_manifest

    source = Path(source)
    zip_path = source / "model.zip" if source.is_dir() else source
    man_path = source / "manifest.json" if source.is_dir() else source.with_suffix(".json")
    if zip_path.suffix != ".zip" or not zip_path.is_file():
        raise PolicyError(f"{zip_path}: no such SB3 policy file (a NAME.zip or a training run folder)")
    manifest = read_manifest(man_path)
    if onnx is not None and manifest["config"].get("fleet") is not None:
        raise PolicyError(f"{source}: a fleet-wide policy is one network for every wheel, expanded to a vehicle's "
                          "wheels when it flies; its ONNX model would be one wheel's: export the data-only file "
                          "without --onnx")
    out = export_path(source, out)
    model = build_model_from_weights(zip_path, manifest)
    arrays = arrays_from_model(model)
    arrays.to_npz(out)
    manifest = dict(manifest)
    manifest["policy_file"] = {"format": FORMAT, "file": out.name, "sha256": file_sha256(out),
                               "exported_from": zip_path.name, "exported_from_sha256": file_sha256(zip_path)}
    write_atomic(out.with_suffix(".json"), json.dumps(manifest, indent=2, default=str).encode())
    if onnx is not None:
        from attitude_rl.agents.onnx_export import write_onnx

        write_onnx(arrays, onnx)
    return manifest
