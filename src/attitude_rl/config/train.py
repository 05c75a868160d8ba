"""Training configuration files (``configs/*.yaml``): algorithm, task, hyperparameters, schedule."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import Field, ValidationError, model_validator

from attitude_rl.config.base import StrictModel
from attitude_rl.config.loading import ScenarioError, _describe, read_yaml

Algo = Literal["ppo", "a2c", "td3", "td3hd"]
ALGOS: tuple[str, ...] = get_args(Algo)  # the one list of algorithm names


# Limits on what a config may ask for, so that a typo (an extra digit or three) is refused with the key named
# before anything is built, instead of a MemoryError or the kernel killing the process: generous for this task
# (the committed configs use 64 envs, 256 units, batches of 128-512).
MAX_ENVS = 4096
MAX_UNITS = 4096
MAX_LAYERS = 8
MAX_BATCH = 65_536
MAX_STEPS = 10**10

Hidden = Annotated[list[Annotated[int, Field(gt=0, le=MAX_UNITS)]], Field(max_length=MAX_LAYERS)]


class PolicyConfig(StrictModel):
    """``actor`` / ``critic`` hidden sizes (for TD3-HD ``actor`` is each wheel's sub-network); ``net_arch`` for
    PPO/A2C (shared by policy and value function)."""

    actor: Hidden = [256, 256]
    critic: Hidden = [256, 256]
    net_arch: Hidden = [64, 64]
    shared_actor: bool = False  # TD3-HD ablation: one actor network for all wheels


class HerConfig(StrictModel):
    enabled: bool = True
    n_sampled_goal: Annotated[int, Field(gt=0)] = 4
    goal_selection_strategy: Literal["future", "final", "episode"] = "future"


class DwcConfig(StrictModel):
    enabled: bool = True
    eps: Annotated[float, Field(gt=0)] = 0.2
    alpha_is: Annotated[float, Field(gt=0)] = 1.0
    penalty_target: Annotated[float, Field(gt=0)] = 0.1
    reference: Literal["snapshot", "target"] = "snapshot"
    # gradient steps between refreshes of the snapshot reference; null: at every training round (Algorithm 1)
    reference_refresh: Annotated[int, Field(gt=0)] | None = None


class GuideConfig(StrictModel):
    """A guided start for TD3 / TD3-HD (docs/td3hd.md, "Guided start"; PID-guided exploration, Zhang et al. 2020,
    with a behaviour-cloning warm start): the ``learning_starts`` warm-up steps are flown by the rate-limited PD of
    ``check-task`` (its slews at ``max_rate_deg_s``) plus Gaussian noise instead of uniform random actions; at the
    first update the actor is cloned from the guide's noise-free actions (``bc_steps`` Adam steps, batch 256), then
    held for ``critic_warmup_steps`` gradient steps while the critic learns its value."""

    controller: Literal["pd-rate-limited"] = "pd-rate-limited"
    max_rate_deg_s: Annotated[float, Field(gt=0)] = 0.8
    noise_std: Annotated[float, Field(ge=0, le=1)] = 0.1
    bc_steps: Annotated[int, Field(ge=0, le=1_000_000)] = 2000
    critic_warmup_steps: Annotated[int, Field(ge=0, le=100_000_000)] = 5000
    # TD3-HD only: the DWC reference is the clone for the whole run (each actor update stays within DWC's eps of
    # the cloned controller, per wheel), not a lagging snapshot of the actor
    anchor: bool = False


class PointingTrimConfig(StrictModel):
    """Integral action around the trained policy (:mod:`attitude_rl.policy.trim`): its time constant in settling
    times ``4 P / K`` of the training vehicle's attitude loop."""

    settling_times: Annotated[float, Field(gt=0, le=1.0e4)] = 40.0


class FlightConfig(StrictModel):
    """Flight software around the trained policy that its training episodes do not see (docs/policies.md,
    "Pointing trim"); recorded in the manifest (``flight_as_trained``) and flown wherever the policy is."""

    pointing_trim: PointingTrimConfig | None = None  # None: off


class TrainingConfig(StrictModel):
    steps: Annotated[int, Field(gt=0, le=MAX_STEPS)] = 200_000
    checkpoint_every: Annotated[int, Field(gt=0)] = 10_000
    eval_every: Annotated[int, Field(gt=0)] = 10_000
    # the periodic evaluation flies the config's scenario over this horizon; None: the scenario's own
    eval_duration_s: Annotated[float, Field(gt=0)] | None = None
    action_noise_std: Annotated[float, Field(ge=0)] = 0.1  # TD3 / TD3-HD exploration
    guide: GuideConfig | None = None  # TD3 / TD3-HD only; null: the plain learner


class FleetConfig(StrictModel):
    """A policy for a fleet (``td3hd`` only; docs/policies.md, "One policy for the fleet"): the training episodes
    are spread over ``vehicles`` (scenario files) and, around each, ``drawn_per_vehicle`` vehicles drawn by
    :func:`attitude_rl.config.vehicle_distribution.draw_vehicle` (inertia per axis, wheel torque and spin inertia each
    scaled by a factor within ``spread`` of 1, the wheel axes turned by up to ``rotation_deg``), ``n_envs`` spread
    evenly over them; every vehicle's task in its own units (``env.in_reference_units``). The observation must
    read ``wheel_geometry`` (what each wheel does on its vehicle) and the actor is one network for every wheel."""

    vehicles: Annotated[list[str], Field(min_length=1, max_length=64)]
    drawn_per_vehicle: Annotated[int, Field(ge=0, le=64)] = 1
    spread: Annotated[float, Field(ge=1.0, le=4.0)] = 1.5
    rotation_deg: Annotated[float, Field(ge=0.0, le=45.0)] = 10.0
    wheel_slots: Annotated[int, Field(ge=3, le=16)] = 6  # the most wheels a vehicle of the fleet may have


class TrainConfig(StrictModel):
    algo: Algo
    source: str = ""  # where the hyperparameters come from
    scenario: str = "scenarios/paper.yaml"
    env: dict[str, Any] = {}
    n_envs: Annotated[int, Field(gt=0, le=MAX_ENVS)] = 1
    hyperparameters: dict[str, Any] = {}  # passed to the SB3 class; numbers checked against HYPERPARAMETER_*
    policy: PolicyConfig = PolicyConfig()
    her: HerConfig = HerConfig()
    dwc: DwcConfig = DwcConfig()
    training: TrainingConfig = TrainingConfig()
    flight: FlightConfig = FlightConfig()
    fleet: FleetConfig | None = None  # one policy for several vehicles (td3hd); None: the scenario's vehicle

    @model_validator(mode="after")
    def _fleet_for_td3hd(self):
        if self.fleet is None:
            return self
        if self.algo != "td3hd" or not self.her.enabled:
            raise ValueError(f"fleet: a fleet-wide policy is TD3-HD with HER (algo td3hd, her.enabled), "
                             f"not {self.algo}")
        features = (self.env.get("observation") or {}).get("features", [])
        if "wheel_geometry" not in features:
            raise ValueError("fleet: the observation must read what each wheel does on its vehicle: add "
                             "wheel_geometry to env.observation.features")
        if not self.env.get("in_reference_units", False):
            raise ValueError("fleet: every vehicle's task in its own units: set env.in_reference_units: true")
        if self.n_envs % (len(self.fleet.vehicles) * (1 + self.fleet.drawn_per_vehicle)):
            raise ValueError(f"fleet: n_envs ({self.n_envs}) must split evenly over the "
                             f"{len(self.fleet.vehicles) * (1 + self.fleet.drawn_per_vehicle)} vehicles "
                             "(fleet.vehicles x (1 + fleet.drawn_per_vehicle))")
        return self

    @model_validator(mode="after")
    def _trim_for_direct(self):
        if self.flight.pointing_trim is not None and self.env.get("action_mode", "direct") != "direct":
            raise ValueError("flight.pointing_trim: for direct actions; a residual's base is the loop (and pid-fdir "
                             "has its own integral): leave flight.pointing_trim out")
        return self

    @model_validator(mode="after")
    def _guide_for_td3(self):
        if self.training.guide is not None:
            if self.algo not in ("td3", "td3hd"):
                raise ValueError(f"training.guide: for td3 and td3hd only, not {self.algo}")
            if self.training.guide.anchor and self.algo != "td3hd":
                raise ValueError("training.guide.anchor: a DWC reference, td3hd only")
            if int(self.hyperparameters.get("learning_starts", 100)) < 1:
                raise ValueError("training.guide: needs hyperparameters.learning_starts >= 1 (its warm-up steps)")
        return self

    @model_validator(mode="after")
    def _hyperparameters_in_range(self):
        for key, v in self.hyperparameters.items():
            if key in HYPERPARAMETERS_SET_ELSEWHERE:
                raise ValueError(f"hyperparameters.{key}: set by this file's {HYPERPARAMETERS_SET_ELSEWHERE[key]}, "
                                 "not here")
            if key in HYPERPARAMETER_INTS:
                low, top = HYPERPARAMETER_INTS[key]
                if isinstance(v, float) and v.is_integer() and abs(v) <= MAX_STEPS:  # `buffer_size: 1e6`
                    v = self.hyperparameters[key] = int(v)  # as pydantic reads a whole float for an int key
                if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= top or (
                        key == "gradient_steps" and v == 0):
                    raise ValueError(f"hyperparameters.{key}: a whole number from {low} to {top:,} expected"
                                     f"{' (not 0)' if key == 'gradient_steps' else ''}, got {v!r}")
            elif key in HYPERPARAMETER_FLOATS:
                low, top, open_low = HYPERPARAMETER_FLOATS[key]
                ok = (not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)
                      and (low < v if open_low else low <= v) and v <= top)
                if not ok:
                    interval = f"{'(' if open_low else '['}{low:g}, {top:g}]"
                    raise ValueError(f"hyperparameters.{key}: a number in {interval} expected, got {v!r}")
        return self


# SB3 arguments that the model factory builds from other sections (given here too, one would be overridden)
HYPERPARAMETERS_SET_ELSEWHERE = {
    "policy": "policy section (and the algorithm)", "policy_kwargs": "policy section",
    "action_noise": "training.action_noise_std", "replay_buffer_class": "her section",
    "replay_buffer_kwargs": "her section", "env": "scenario and env sections", "seed": "--seed option",
    "tensorboard_log": "output folder", "verbose": "command line"}
# The SB3 hyperparameters that are numbers, with their ranges (other keys go to SB3 as they are and SB3 checks
# them). Integers: (lowest, highest); gradient_steps -1 is SB3's "as many as env steps collected".
HYPERPARAMETER_INTS = {"batch_size": (1, MAX_BATCH), "n_steps": (1, MAX_BATCH), "n_epochs": (1, MAX_BATCH),
                       "gradient_steps": (-1, MAX_BATCH), "policy_delay": (1, MAX_BATCH),
                       "buffer_size": (1, MAX_STEPS), "learning_starts": (0, MAX_STEPS)}
# Floats: (lowest, highest, lowest excluded)
HYPERPARAMETER_FLOATS = {"learning_rate": (0.0, 1.0, True), "gamma": (0.0, 1.0, False), "tau": (0.0, 1.0, True),
                         "gae_lambda": (0.0, 1.0, False), "clip_range": (0.0, 10.0, True),
                         "ent_coef": (0.0, 1e3, False), "vf_coef": (0.0, 1e3, False),
                         "max_grad_norm": (0.0, 1e6, True), "target_policy_noise": (0.0, 10.0, False),
                         "target_noise_clip": (0.0, 10.0, False), "rms_prop_eps": (0.0, 1.0, True)}


WHAT = "training config"


MAX_BASE_DEPTH = 8


def merged(base: dict, over: dict) -> dict:
    """``over`` on top of ``base``, two levels deep: a top-level section (``env``, ``hyperparameters``, ``training``,
    ...) is merged key by key; anything below it (``env.reward``, ``env.observation``, ``training.guide``) is
    replaced whole, so a derived config states a sub-section exactly as it means it."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            out[key] = {**base[key], **value}
        else:
            out[key] = value
    return out


def read_train_config(path: Path, chain: tuple[Path, ...] = ()) -> dict:
    """A training config file as data, with its ``base:`` (a config it states its differences from, a path relative
    to its own folder) resolved: the base's data with this file's on top (:func:`merged`)."""
    data = read_yaml(path, WHAT)
    if not isinstance(data, dict):
        raise ScenarioError(str(path), [f"the top level must be a mapping of keys, got {type(data).__name__}"],
                            WHAT)
    if "base" not in data:
        return data
    ref = data.pop("base")
    if not isinstance(ref, str) or not ref.strip():
        raise ScenarioError(str(path), [f"base: must be the path of a training config (relative to {path.parent}), "
                                        f"got {ref!r}"], WHAT)
    base = (path.parent / ref).resolve()
    here = path.resolve()
    if base in chain or base == here:
        raise ScenarioError(str(path), [f"base: {ref} leads back to {base.name}: configs based on each other in a "
                                        "circle"], WHAT)
    if len(chain) >= MAX_BASE_DEPTH:
        raise ScenarioError(str(path), [f"base: more than {MAX_BASE_DEPTH} configs deep"], WHAT)
    if not base.is_file():
        raise ScenarioError(str(path), [f"base: file {ref} not found (relative to the config's folder)"], WHAT)
    return merged(read_train_config(base, (*chain, here)), data)


def load_train_config(path: str | Path) -> TrainConfig:
    path = Path(path)
    data = read_train_config(path)
    try:
        cfg = TrainConfig.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(str(path), [_describe(e, TrainConfig) for e in exc.errors()], WHAT) from None
    if cfg.fleet is not None:  # the fleet's vehicles as written (a manifest keeps them so), each one found
        from attitude_rl.resources import SCENARIO_DIR, locate

        for i, v in enumerate(cfg.fleet.vehicles):
            if not locate(v, SCENARIO_DIR).is_file():
                raise ScenarioError(str(path), [f"fleet.vehicles.{i}: scenario file {v} not found (a path from the "
                                                "working directory, or a shipped scenario: scenarios/...)"], WHAT)
    # a relative scenario path: from the working directory, else from the config's folder or the one above it
    scenario = Path(cfg.scenario)
    for base in (Path.cwd(), path.parent, path.parent.parent):
        if (base / scenario).exists():
            return cfg.model_copy(update={"scenario": str((base / scenario).resolve())})
    from attitude_rl.resources import SCENARIO_DIR, locate

    if (shipped := locate(scenario, SCENARIO_DIR)).exists():  # a shipped scenario, from any directory
        return cfg.model_copy(update={"scenario": str(shipped)})
    raise ScenarioError(str(path), [f"scenario: file {cfg.scenario} not found"], WHAT)
