"""Rewards of the attitude task, vectorised over a leading batch axis. Each returns ``(reward, terms)`` with
``reward`` exactly the sum of the terms in their listed order (tests check it bit for bit).

``paper`` (eq. 8-11, units made explicit): ``e`` = principal-angle pointing error in degrees,
``r1 = e_prev - e``; ``r2 = rate_penalty`` (-10) if ``|omega_BR| > rate_limit_deg_s`` (1 deg/s: the paper gives
no unit; in deg/s it separates settled pointing and moderate slews from tumbling, see docs/envs.md) else 0;
``r3 = +bonus`` (0.01) if ``e < accuracy_deg`` (0.25) else ``-bonus``.

``fine_pointing``: ``r_point = -log10(1 + e / 0.01 deg) / 4`` (keeps a gradient down to 0.01 deg where the
paper's r1 vanishes), ``r_rate = -0.1 |omega| / rate_limit`` (``rate_term: linear``, the default) or
``-log10(1 + |omega| / rate_resolution) / 4`` (``rate_term: log``: the rate seen on the same log scale as the error,
so that an oscillation of 1 deg/s costs as much as an error of 1 deg, docs/envs.md),
``r_effort = -effort_weight mean(a^2) - action_rate_weight mean((a - a_prev)^2)`` (the action's cost: its size
and its rate of change).

Both: ``r_alive`` = the alive bonus (``reward.alive_bonus``; by default 1.1 x the worst charge the other terms can
make on a step that keeps control), paid on every step, so that losing control forfeits it (docs/envs.md).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from attitude_rl.config.env import REWARDS, RewardConfig, TerminationConfig, alive_bonus, filled

REWARD_TERMS = list(REWARDS)  # kind codes of the compiled kernel
_TERM_NAMES = {"paper": ("r1_error_reduction", "r2_rate_penalty", "r3_accuracy", "r_alive"),
               "fine_pointing": ("r_point", "r_rate", "r_effort", "r_alive")}
N_TERMS = 4


def reward_terms(kind: str) -> tuple[str, ...]:
    """Names of the reward terms of ``kind``, in summation order."""
    return _TERM_NAMES[kind]


@njit(cache=True)
def terms_kernel(e_prev, e, rate, action, prev_action, kind, rate_limit, penalty, accuracy, bonus, effort_weight,
                 rate_weight, rate_resolution, alive, out):
    """``out[i] = (term_1, term_2, term_3, r_alive)`` of transition ``i``; the one implementation of both
    rewards. ``rate_resolution`` > 0: fine_pointing's log rate term, else its linear one."""
    for i in range(e.shape[0]):
        out[i, 3] = alive
        if kind == 0:
            out[i, 0] = e_prev[i] - e[i]
            out[i, 1] = penalty if rate[i] > rate_limit else 0.0
            out[i, 2] = bonus if e[i] < accuracy else -bonus
        else:
            out[i, 0] = -np.log10(1.0 + e[i] / 0.01) / 4.0
            if rate_resolution > 0.0:
                out[i, 1] = -np.log10(1.0 + rate[i] / rate_resolution) / 4.0
            else:
                out[i, 1] = -0.1 * rate[i] / rate_limit
            a2 = 0.0
            for j in range(action.shape[1]):
                a2 += float(action[i, j]) * float(action[i, j])
            out[i, 2] = -effort_weight * (a2 / action.shape[1])
            if rate_weight > 0.0:
                d2 = 0.0
                for j in range(action.shape[1]):
                    d = float(action[i, j]) - float(prev_action[i, j])
                    d2 += d * d
                out[i, 2] -= rate_weight * (d2 / action.shape[1])


def kernel_args(cfg: RewardConfig, termination: TerminationConfig | None = None) -> tuple:
    cfg = filled(cfg)  # a reward config outside a scenario: the paper vehicle's rates
    return (REWARD_TERMS.index(cfg.kind), cfg.rate_limit_deg_s, cfg.rate_penalty, cfg.accuracy_deg,
            cfg.accuracy_bonus, cfg.effort_weight, cfg.action_rate_weight,
            cfg.rate_resolution_deg_s if cfg.rate_term == "log" else 0.0, alive_bonus(cfg, termination))


def compute_reward(e_prev_deg, e_deg, rate_deg_s, action, cfg: RewardConfig,
                   termination: TerminationConfig | None = None):
    """``(reward, terms)`` for arrays of transitions (any leading shape); ``reward`` is the sum of the terms in
    order, exactly."""
    e = np.asarray(e_deg, float)
    shape = e.shape
    flat = lambda x: np.ascontiguousarray(np.broadcast_to(np.asarray(x, float), shape).reshape(-1))  # noqa: E731
    n = int(np.prod(shape))
    a = np.zeros((n, 1)) if action is None else np.asarray(action, float).reshape(n, -1)
    out = np.empty((n, N_TERMS))
    kind, *rest = kernel_args(cfg, termination)  # no previous action: the action-only terms come from the step's info
    terms_kernel(flat(e_prev_deg), flat(e), flat(rate_deg_s), a, np.zeros_like(a), kind, *rest, out)
    reward = (out[:, 0] + out[:, 1] + out[:, 2] + out[:, 3]).reshape(shape)
    return reward, {k: out[:, m].reshape(shape) for m, k in enumerate(reward_terms(cfg.kind))}
