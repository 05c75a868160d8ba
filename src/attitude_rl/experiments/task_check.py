"""Does a task reward what we want? Fly, over the same sampled training episodes, a reference controller and a set
of degenerate policies through the task's own action layer and reward, and compare their returns.

A task whose best return goes to a policy that does nothing useful (zero action, full torque on every wheel in a
fixed sign pattern, a null-space spin-up of the wheels, uniform noise) teaches that policy, however long it is
trained: a direct-torque task without a price on its end pays for ending the episode by tumbling (docs/envs.md,
"Termination"). Passing is necessary, not
sufficient: the check guards against the hole; training shows the rest.

The reference is the best of three controllers, on the same episodes (the episode draws do not depend on the
action layer): the scenario's fault-unaware PD and ``pid-fdir``, each flown as the task with a zero residual over
it (``action_mode: residual``) and charged what the task charges for its torques (a zero residual over ``pd``
credits the PD's torque fractions, as a direct task does; over ``pid-fdir`` it credits nothing, so the task's effort
and action-rate terms for ``pid-fdir``'s torques are added: :class:`ActionCharge`),
and the same PD with its slew rate limited to ``RATE_LIMIT_FRACTION`` of the
reward's rate limit (the proportional term saturated, a standard rate-limited eigenaxis slew: a reward that charges
slews above a rate is asking for one), given to the task's own action layer as its action (the action map
inverted; over a residual base, the residual that takes the base's torques to it, within the residual's
authority). For a residual task the zero action is not a degenerate policy: it is the base controller.
Returns are undiscounted sums until the episode ends (loss
of control or its step limit).

Trained policies (``check-task --policy FILE``) can be flown on the same episodes beside them, deterministically:
how much of the reference's margin over doing nothing a learner captured shows whether it learned the task it was
paid for, or a task that pays too little for control (the paper's reward: docs/policies.md). They take no part in
the verdict.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.control.rate_limited_pd import FaultUnawarePdActions, RateLimitedPd  # noqa: F401  (re-exported)
from attitude_rl.policy.action_layer import ActionLayer

REFERENCES = ("pd", "pid-fdir", "pd-rate-limited")  # --reference: one of these, or "best" (the default)
DEFAULT_EPISODES = 64
RATE_LIMIT_FRACTION = 0.8


@dataclass(frozen=True)
class PolicyReturn:
    """One policy's returns over the check's episodes."""

    name: str
    role: str  # "reference", "degenerate" or "trained"
    mean_return: float
    median_steps: float
    lost_fraction: float  # episodes ended by loss of control
    # the return discounted at the learner's gamma from each episode's start, the mean (what its critic values)
    discounted_return: float = float("nan")

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class TaskCheck:
    """The check's verdict: ``passed`` when every degenerate policy earns less than the best reference."""

    source: str
    reward: str
    n_episodes: int
    returns: list[PolicyReturn] = field(default_factory=list)
    gamma: float = 0.99  # the discount of ``PolicyReturn.discounted_return``

    @property
    def discounted_margin(self) -> float:
        """The reference's discounted return over the best degenerate one's, as a fraction of the reference's: the
        signal a learner of the task is given for control from where its episodes start (0.28 on the paper
        vehicle's direct task; not part of the verdict)."""
        ref = self.reference.discounted_return
        bad = max(r.discounted_return for r in self.returns if r.role == "degenerate")
        return (ref - bad) / abs(ref) if ref else float("nan")

    @property
    def reference(self) -> PolicyReturn:
        return max((r for r in self.returns if r.role == "reference"), key=lambda r: r.mean_return)

    @property
    def best_degenerate(self) -> PolicyReturn:
        return max((r for r in self.returns if r.role == "degenerate"), key=lambda r: r.mean_return)

    @property
    def trained(self) -> list[PolicyReturn]:
        return [r for r in self.returns if r.role == "trained"]

    def captured(self, r: PolicyReturn) -> float:
        """How far ``r``'s return is from the best degenerate policy's towards the reference's (0: no better than
        the best degenerate policy, 1: as good as the reference; > 1 better)."""
        lo, hi = self.best_degenerate.mean_return, self.reference.mean_return
        return (r.mean_return - lo) / (hi - lo) if hi != lo else float("nan")

    @property
    def offenders(self) -> list[PolicyReturn]:
        ref = self.reference.mean_return
        return [r for r in self.returns if r.role == "degenerate" and r.mean_return >= ref]

    @property
    def passed(self) -> bool:
        return not self.offenders

    def message(self) -> str:
        ref, bad = self.reference, self.best_degenerate
        verdict = "passes" if self.passed else "FAILS"
        text = (f"{self.source} ({self.reward} reward, {self.n_episodes} training episodes): task check {verdict}: "
                f"reference {ref.name} return {ref.mean_return:.4g} vs best degenerate policy {bad.name} "
                f"{bad.mean_return:.4g} ({bad.lost_fraction:.0%} of its episodes end in loss of control)")
        if not self.passed:
            text += ("; degenerate policies earning at least the reference: "
                     + ", ".join(f"{r.name} {r.mean_return:.4g}" for r in self.offenders)
                     + ". A learner of this task is paid for that behaviour, not for control (docs/envs.md, "
                       "'Termination')")
        text += (f"; discounted at gamma {self.gamma:g} from the episodes' start the reference's margin is "
                 f"{self.discounted_margin:.1%} of its return")
        for r in self.trained:
            text += (f"; trained {r.name}: return {r.mean_return:.4g} ({self.captured(r):.0%} of the way from the "
                     f"best degenerate policy to the reference, {r.lost_fraction:.0%} lost control)")
        return text

    def as_dict(self) -> dict:
        return {"source": self.source, "reward": self.reward, "n_episodes": self.n_episodes, "passed": self.passed,
                "reference": self.reference.name, "gamma": self.gamma, "discounted_margin": self.discounted_margin,
                "returns": [r.as_dict() for r in self.returns]}


def null_space_direction(torque_axes: np.ndarray) -> np.ndarray | None:
    """A unit-max normalised action with no body torque, or None for a wheel set without a null space.

    :param torque_axes: (n_wheels, 3) each wheel's spin axis times its torque limit (action -> body torque)
    """
    G = np.asarray(torque_axes, float).T  # (3, n_wheels)
    if G.shape[1] <= np.linalg.matrix_rank(G):
        return None
    v = np.linalg.svd(G)[2][-1]
    return v / np.abs(v).max()


def degenerate_policies(n_wheels: int, torque_axes: np.ndarray, seed: int = 0) -> dict:
    """Name -> action function ``f(step, rows) -> (rows, n_wheels)`` of each degenerate policy (none looks at the
    state, so all are flown side by side in one batch)."""
    out = {"zero action": lambda k, rows: np.zeros((rows, n_wheels))}
    for signs in itertools.product((1.0, -1.0), repeat=n_wheels):
        a = np.array(signs)
        out["full torque [" + ", ".join("+1" if s > 0 else "-1" for s in signs) + "]"] = (
            lambda k, rows, a=a: np.broadcast_to(a, (rows, n_wheels)))
    v = null_space_direction(torque_axes)
    if v is not None:
        out["null-space spin-up +"] = lambda k, rows, v=v: np.broadcast_to(v, (rows, n_wheels))
        out["null-space spin-up -"] = lambda k, rows, v=v: np.broadcast_to(-v, (rows, n_wheels))
    rng = np.random.default_rng(seed)
    out["uniform random"] = lambda k, rows: rng.uniform(-1.0, 1.0, (rows, n_wheels))
    return out


class ActionCharge:
    """What a task whose action is the wheel torques (``direct``, or ``residual`` over ``pd``: both credit the
    applied torque fractions) charges for the torques of the ``pid-fdir`` base of a zero-residual flight, which
    itself credits nothing: the effort and action-rate terms of ``reward`` for the credited action
    ``clip(u / action_torque_nm, -1, 1)`` (the torque a full action of the task commands), step by step (the
    previous action 0 at the start, as the task's)."""

    def __init__(self, reward, action_torque_nm: np.ndarray):
        self.effort = float(reward.effort_weight) if reward.kind == "fine_pointing" else 0.0
        self.rate = float(reward.action_rate_weight) if reward.kind == "fine_pointing" else 0.0
        self.action_torque_nm = np.asarray(action_torque_nm, float)
        self.prev = None

    def __call__(self, venv) -> np.ndarray:
        """The charge (<= 0) of the step about to be taken, one per env (call before ``venv.step``)."""
        u = venv.task.base_torque_nm
        a = np.clip(np.asarray(u, float) / self.action_torque_nm, -1.0, 1.0).astype(np.float32).astype(float)
        prev = np.zeros_like(a) if self.prev is None else self.prev
        self.prev = a
        charge = -self.effort * np.mean(a * a, axis=1)
        if self.rate > 0.0:
            charge = charge - self.rate * np.mean((a - prev) ** 2, axis=1)
        return charge


def fly(scenario: Scenario, actions, n_episodes: int, seed: int, copies: int = 1,
        charge: ActionCharge | None = None, gamma: float = 0.99) -> list[PolicyReturn]:
    """Mean undiscounted return over the first episode of ``n_episodes`` envs (env ``i`` seeded ``seed + i``) of
    ``actions(step, venv)`` -> (copies x n_episodes, n_wheels): ``copies`` policies flown side by side in one batch,
    each on the same episodes (block ``p`` of the rows is policy ``p``). One result per copy. ``charge``: added to
    each step's reward (:class:`ActionCharge`: the action charge of the task the flight stands for); ``gamma``: the
    discount of ``discounted_return``."""
    from attitude_rl.envs import make_vec

    n = n_episodes * copies
    venv = make_vec(n, scenario=scenario)
    venv.seed(seed)
    venv._seeds = [seed + i for _ in range(copies) for i in range(n_episodes)]  # the same episodes in each block
    venv.reset()
    total, steps, discounted = np.zeros(n), np.zeros(n), np.zeros(n)
    lost = np.zeros(n, bool)
    live = np.ones(n, bool)
    for k in range(scenario.env.episode.steps):
        extra = charge(venv) if charge is not None else 0.0
        _, reward, dones, infos = venv.step(np.asarray(actions(k, venv), np.float32))
        reward = reward + extra
        total[live] += reward[live]
        discounted[live] += gamma ** k * reward[live]
        steps[live] += 1
        for i in np.flatnonzero(live & dones):
            lost[i] = not infos[i].get("TimeLimit.truncated", False)
        live &= ~dones
        if not live.any():
            break
    blocks = [slice(p * n_episodes, (p + 1) * n_episodes) for p in range(copies)]
    return [PolicyReturn("", "", float(total[b].mean()), float(np.median(steps[b])), float(lost[b].mean()),
                         float(discounted[b].mean())) for b in blocks]


class PolicyActions:
    """A policy's deterministic action as the task's action, from what the task's flight software observes: its
    observation, or for a goal-conditioned (HER) policy the goal env's rows (the previous and the current
    measured attitude, as the batched goal env keeps them)."""

    def __init__(self, actor):
        self.actor = actor
        self._sigma_prev = None

    def __call__(self, k: int, venv) -> np.ndarray:
        task = venv.task
        if not self.actor.goal:
            return self.actor.act(task.observation())
        from attitude_rl.envs.goal_env import goal_observation

        sigma = task.measurement.sigma_BN.copy()
        prev = sigma if k == 0 or self._sigma_prev is None else self._sigma_prev
        self._sigma_prev = sigma
        return self.actor.act(goal_observation(task, prev))


# what a policy reads and what its action means: a policy flown on a task that differs in one of these is not flown
# as it was trained (the reward, the episodes and the termination may differ: that is what the check compares)
POLICY_TASK_KEYS = ("observation", "action_mode", "action_map", "residual_base", "residual_scale", "redistribution")


def load_policy(path: str | Path, scenario: Scenario):
    """``(actor, mismatch)`` of a policy file for flying it on ``scenario``'s task: ``mismatch`` names the env keys
    (:data:`POLICY_TASK_KEYS`) whose value differs between the policy's own training task (its manifest's config)
    and this one, with both values; empty when it can be flown as trained. Raises ``PolicyError`` for a file that
    is not a policy."""
    from attitude_rl.policy.flight import load_actor
    from attitude_rl.policy.manifest import PolicyError, policy_scenario

    actor, manifest = load_actor(path)
    try:
        own = policy_scenario(manifest, scenario, evaluation=False).env
    except (KeyError, TypeError, ValueError) as exc:
        raise PolicyError(f"{path}: its manifest holds no valid training config (key 'config'): {exc}") from None
    if actor.action_dim != scenario.wheels.n_wheels:
        raise PolicyError(f"{path}: the policy commands {actor.action_dim} wheels; the task has "
                          f"{scenario.wheels.n_wheels}")
    mismatch = [f"{k}: the policy's {getattr(own, k)!r}, the task's {getattr(scenario.env, k)!r}"
                for k in POLICY_TASK_KEYS if getattr(own, k) != getattr(scenario.env, k)]
    return actor, mismatch


def _with_env(scenario: Scenario, **update) -> Scenario:
    env = scenario.env.model_copy(update=update)
    return scenario.model_copy(update={"env": type(scenario.env).model_validate(env.model_dump())})


def _base_references(scenario: Scenario, reference: str, n_episodes: int, seed: int, gamma: float) -> list:
    """The returns of the ``pd`` and ``pid-fdir`` references that ``reference`` asks for, each flown as the task
    credits and charges it."""
    env = scenario.env
    direct = env.action_mode == "direct"
    held = direct and (env.action_hold_steps or 1) != 1
    returns = []
    for ref in REFERENCES[:2]:
        if reference not in ("best", ref):
            continue
        if ref == "pd" and direct and (env.torque_authority != 1.0 or held or env.disturbance_rejection_s is not None):
            # a zero residual over pd credits fractions of the whole limit and decides every control period: the
            # direct task's action is a fraction of its authority, held for its decision interval, and its layer
            # may add the disturbance rejection, so the PD flies as that action (clipped to what the task can
            # command, held as the task holds it, under the task's own layer)
            r, = fly(scenario, FaultUnawarePdActions(scenario), n_episodes, seed, gamma=gamma)
            returns.append(replace(r, name="pd (as the task's action)", role="reference"))
            continue
        if ref == "pid-fdir" and held:  # it decides every period: its returns would count other steps than the task's
            if reference == ref:
                raise ValueError(f"reference: pid-fdir decides every control period; this task holds each action "
                                 f"for {env.action_hold_steps} (env.action_hold_steps): allowed: best, pd, "
                                 "pd-rate-limited")
            continue
        # (a residual's layer has no disturbance rejection: pid-fdir integrates, and pd is its own loop)
        update = {"action_mode": "residual", "residual_base": ref, "residual_gate_deg": None, "torque_authority": 1.0,
                  "disturbance_rejection_s": None}
        charge = None
        if ref == "pid-fdir":
            update["redistribution"] = False
            # its zero residual credits nothing; a task that credits torques charges them (pd's zero residual
            # credits its torque fractions already: the direct task's credit)
            if not (env.action_mode == "residual" and env.residual_base == "pid-fdir"):
                charge = ActionCharge(env.reward, ActionLayer.from_scenario(scenario).action_torque_nm)
        r, = fly(_with_env(scenario, **update), lambda k, venv: np.zeros((venv.num_envs, scenario.wheels.n_wheels)),
                 n_episodes, seed, charge=charge, gamma=gamma)
        returns.append(replace(r, name=f"{ref} (zero residual)", role="reference"))
    return returns


def check_scenario(scenario: Scenario, n_episodes: int = DEFAULT_EPISODES, seed: int = 0,
                   source: str | None = None, reference: str = "best", policies=None,
                   gamma: float = 0.99) -> TaskCheck:
    """The check of the task ``scenario`` defines (its ``env`` section: training episodes, action layer, reward);
    ``gamma``: the learner's discount, for each policy's discounted return (reported, not part of the verdict);
    ``reference``: the controller the degenerate policies are held against (``best``: the best of
    :data:`REFERENCES` that the task can fly); ``policies``: name -> actor (:func:`load_policy`) of trained
    policies flown beside them (role ``trained``, not part of the verdict)."""
    if isinstance(n_episodes, bool) or not isinstance(n_episodes, int) or n_episodes < 1:
        raise ValueError(f"n_episodes: a whole number >= 1 expected, got {n_episodes!r}")
    if reference not in ("best", *REFERENCES):
        raise ValueError(f"reference: unknown {reference!r}; allowed: best, {', '.join(REFERENCES)}")
    env = scenario.env
    if env.episode.mode != "train":
        scenario = _with_env(scenario, episode=env.episode.model_copy(update={"mode": "train"}))
    returns = _base_references(scenario, reference, n_episodes, seed, gamma)
    if reference in ("best", "pd-rate-limited"):
        limit = RATE_LIMIT_FRACTION * env.reward.rate_limit_deg_s
        r, = fly(scenario, RateLimitedPd(scenario, limit), n_episodes, seed, gamma=gamma)
        returns.append(replace(r, name=f"pd rate-limited to {limit:g} deg/s", role="reference"))
    w = scenario.wheels
    torque_axes = np.asarray(w.gs_B, float) * np.asarray(w.per_wheel("max_torque_nm"), float)[:, None]
    degenerate = {name: f for name, f in degenerate_policies(w.n_wheels, torque_axes, seed).items()
                  # a zero residual is the base controller, one of the references
                  if not (name == "zero action" and env.action_mode == "residual")}
    batch = fly(scenario, lambda k, venv: np.concatenate([f(k, n_episodes) for f in degenerate.values()]),
                n_episodes, seed, copies=len(degenerate), gamma=gamma)
    for name, r in zip(degenerate, batch, strict=True):
        returns.append(replace(r, name=name, role="degenerate"))
    for name, actor in (policies or {}).items():
        r, = fly(scenario, PolicyActions(actor), n_episodes, seed, gamma=gamma)
        returns.append(replace(r, name=name, role="trained"))
    return TaskCheck(source or scenario.name, env.reward.kind, n_episodes, returns, gamma)


def train_config_scenario(cfg, reward: str | None = None, ablations=None) -> Scenario:
    """The task of a training config (its scenario with its ``env`` section, as training flies it); ``reward``:
    this reward kind instead of its own (the other reward's defaults)."""
    from attitude_rl.config.loading import resolve_scenario
    from attitude_rl.policy.manifest import Ablations, env_overrides

    env = env_overrides(cfg, ablations or Ablations(), evaluation=False)
    if reward is not None:
        env["reward"] = {"kind": reward}
    return resolve_scenario(cfg.scenario, env)


def check_train_config(cfg, n_episodes: int = DEFAULT_EPISODES, seed: int = 0, source: str | Path | None = None,
                       reward: str | None = None, reference: str = "best", ablations=None,
                       policies=None) -> TaskCheck:
    """The check of a training config's task (:func:`train_config_scenario`); ``reward``: fly it with this reward
    kind instead of its own (the other reward's defaults); ``policies`` as :func:`check_scenario`."""
    return check_scenario(train_config_scenario(cfg, reward, ablations), n_episodes, seed,
                          source=str(source or cfg.scenario), reference=reference, policies=policies,
                          gamma=learner_gamma(cfg))


def learner_gamma(cfg) -> float:
    """The discount a training config's learner uses (``hyperparameters.gamma``; Stable-Baselines3's 0.99)."""
    return float(cfg.hyperparameters.get("gamma", 0.99))
