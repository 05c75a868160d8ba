"""A policy's manifest: the JSON beside a policy file that says what it was trained on (the training config, which
defines its observation and action layer), the switches it was trained with (:class:`Ablations`) and the policy
file's sha256. Reading one needs neither torch nor Stable-Baselines3."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields
from pathlib import Path

from attitude_rl.config.loading import resolve_scenario

MAX_MANIFEST_BYTES = 4 * 2**20


def config_sha256(config: dict) -> str:
    """The SHA-256 of a training config by content: its canonical JSON (keys sorted, no whitespace), with the
    scenario named as the manifest names it. The same for a config file and its ``base:``-resolved form, and for
    the config embedded in a manifest, so a manifest's ``config_sha256`` identifies the committed file it was
    trained from whatever its formatting."""
    import hashlib

    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class Ablations:
    """TD3-HD switches (``--no-her``, ``--no-dwc``, ``--shared-actor``, ``--no-redistribution``)."""

    no_her: bool = False
    no_dwc: bool = False
    shared_actor: bool = False
    no_redistribution: bool = False


def env_overrides(cfg, ablations: Ablations, evaluation: bool) -> dict:
    """The ``env`` keys a training config ``cfg`` sets, with the ablations' (``evaluation``: the scenario's own case,
    ``episode.mode: eval``)."""
    env = {k: (dict(v) if isinstance(v, dict) else v) for k, v in cfg.env.items()}
    if ablations.no_redistribution:
        env["redistribution"] = False
    if evaluation:
        env["episode"] = {**env.get("episode", {}), "mode": "eval"}
    return env


class PolicyError(ValueError):
    """A policy file that cannot be used (missing, no manifest, untrusted, wrong number of wheels)."""


def manifest_path(policy: str | Path) -> Path:
    p = Path(policy)
    return p.with_suffix(".json") if p.suffix in (".zip", ".npz") else p / "manifest.json"


def read_manifest(path: Path) -> dict:
    """A policy manifest: a JSON object with a valid training ``config`` (else :class:`PolicyError`)."""
    from pydantic import ValidationError

    from attitude_rl.config.train import ALGOS, TrainConfig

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
    if algo not in ALGOS:
        raise PolicyError(f"{path}: key 'algo' is {algo!r}; allowed: {', '.join(ALGOS)}")
    if not isinstance(manifest.get("config"), dict):
        raise PolicyError(f"{path}: key 'config' (the training config, a mapping) is missing")
    try:
        TrainConfig.model_validate(manifest["config"])
    except (ValidationError, ValueError) as exc:
        first = exc.errors()[0] if isinstance(exc, ValidationError) else {"loc": (), "msg": str(exc)}
        key = ".".join(str(p) for p in first["loc"])
        raise PolicyError(f"{path}: key 'config.{key}': {first['msg']}") from None
    _check_flight(manifest.get("flight_as_trained"), path)
    abl = manifest.get("ablations", {})
    if not isinstance(abl, dict) or not all(isinstance(v, bool) for v in abl.values()):
        raise PolicyError(f"{path}: key 'ablations' must map switch names to true/false")
    switches = [f.name for f in fields(Ablations)]
    if unknown := sorted(set(abl) - set(switches)):
        raise PolicyError(f"{path}: key 'ablations.{unknown[0]}' is unknown; allowed: {', '.join(switches)}")
    return manifest


def _check_flight(flight, path: Path) -> None:
    """A manifest's ``flight_as_trained`` (policy/trim.py): null, or the resolved trim as ``train`` writes it."""
    if flight is None:
        return
    trim = flight.get("pointing_trim") if isinstance(flight, dict) else "?"
    keys = ("time_constant_s", "band_deg", "limit_deg")
    if not isinstance(flight, dict) or set(flight) - {"pointing_trim"} or (trim is not None and not (
            isinstance(trim, dict) and set(trim) == set(keys) and all(
                isinstance(trim[k], (int, float)) and not isinstance(trim[k], bool) and math.isfinite(trim[k])
                and trim[k] > 0 for k in keys) and trim["limit_deg"] < 360.0)):
        raise PolicyError(f"{path}: key 'flight_as_trained' is {flight!r}: expected null or "
                          "{'pointing_trim': null or {'time_constant_s': s, 'band_deg': deg, 'limit_deg': deg}} "
                          "with positive numbers (limit below 360 deg), as `attitude-rl train` writes it")


def policy_scenario(manifest: dict, sc, evaluation: bool = True):
    """``sc`` with its ``env`` section replaced by the policy's training env settings (its manifest's config and
    ablations; ``evaluation``: the settings its evaluation flew, else its training episodes'), every vehicle-sized
    number as it was on the vehicle the policy was trained for (:func:`trained_env`): a policy flies another
    vehicle with the observation scale and action layer it learned, not with ones derived for that vehicle."""
    from attitude_rl.config.train import TrainConfig

    tcfg = TrainConfig.model_validate(manifest["config"])
    abl = Ablations(**manifest.get("ablations", {}))
    if tcfg.fleet is not None:  # a fleet-wide policy flies every vehicle in that vehicle's own units
        return resolve_scenario(sc.model_copy(update={"env": type(sc.env)()}), env_overrides(tcfg, abl, evaluation))
    env = trained_env(manifest, tcfg, abl)
    if env is None:  # the training vehicle's scenario is not at hand: the config's own keys, derived here
        out = resolve_scenario(sc.model_copy(update={"env": type(sc.env)()}), env_overrides(tcfg, abl, evaluation))
        return out.model_copy(update={"env": out.env.model_copy(update=_predating_defaults(tcfg))})
    if evaluation:
        env = {**env, "episode": {**env.get("episode", {}), "mode": "eval"}}
    return resolve_scenario(sc.model_copy(update={"env": type(sc.env)()}), env)


def trained_env(manifest: dict, tcfg, abl: Ablations) -> dict | None:
    """The env section a policy was trained with, every vehicle-sized key as its training vehicle derived it
    (``in_reference_units`` then off: the numbers are final): the manifest's ``env_as_trained`` where it has one,
    else the training config's env resolved on the scenario it names (a shipped one by its package name); None
    when that scenario cannot be found. A policy whose manifest has no ``torque_authority`` in its
    ``env_as_trained`` commanded the full torque limit, one with no ``action_hold_steps`` (there, or in a manifest
    without ``env_as_trained``) decided every control period, and one with no ``backup_handover`` drove a
    switched-in backup by its own action: they fly so, whatever the vehicle derives or the default is."""
    if isinstance(manifest.get("env_as_trained"), dict):
        return {"torque_authority": 1.0, "action_hold_steps": 1, "backup_handover": "own_action",
                **manifest["env_as_trained"]}
    from attitude_rl.config.loading import ScenarioError
    from attitude_rl.resources import SCENARIO_DIR, locate

    file = locate(tcfg.scenario, SCENARIO_DIR)
    if not file.is_file():
        return None
    try:
        sc = resolve_scenario(file, env_overrides(tcfg, abl, False))
    except ScenarioError:
        return None
    return {**explicit_env(sc), **_predating_defaults(tcfg)}


def _predating_defaults(tcfg) -> dict:
    """What a manifest without ``env_as_trained`` flies beside its config's env: it predates the decision interval
    and the backup's hand-over, so its policy decided every control period unless its config set
    ``action_hold_steps``, and drove a switched-in backup by its own action."""
    return {**({} if "action_hold_steps" in tcfg.env else {"action_hold_steps": 1}),
            **({} if "backup_handover" in tcfg.env else {"backup_handover": "own_action"})}


def explicit_env(sc) -> dict:
    """``sc.env`` with every derived key written out (what its vehicle derived) and ``in_reference_units`` off."""
    env = sc.env.model_dump(mode="json")
    env["in_reference_units"] = False
    return env
