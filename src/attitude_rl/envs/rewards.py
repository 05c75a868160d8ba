"""Rewards of the attitude task, vectorised over a leading batch axis. Each returns ``(reward, terms)`` with
``reward`` exactly the sum of the terms in their listed order (tests check it bit for bit).

``paper`` (eq. 8-11, units made explicit): ``e`` = principal-angle pointing error in degrees,
``r1 = e_prev - e``; ``r2 = rate_penalty`` (-10) if ``|omega_BR| > rate_limit_deg_s`` (1 deg/s: well above the
rates of a settled pointing, below where the paper's 5 mN m wheels can still stop the body within a few tens
of seconds) else 0; ``r3 = +bonus`` (0.01) if ``e < accuracy_deg`` (0.25) else ``-bonus``.

``fine_pointing``: ``r_point = -log10(1 + e / 0.01 deg) / 4`` (keeps a gradient down to 0.01 deg where the
paper's r1 vanishes), ``r_rate = -0.1 |omega| / rate_limit``, ``r_effort = -effort_weight mean(a^2)``.
"""

from __future__ import annotations

import numpy as np

from attitude_rl.config.env import RewardConfig


def paper_reward(e_prev_deg, e_deg, rate_deg_s, action, cfg: RewardConfig):
    r1 = np.asarray(e_prev_deg, float) - np.asarray(e_deg, float)
    r2 = np.where(np.asarray(rate_deg_s) > cfg.rate_limit_deg_s, cfg.rate_penalty, 0.0)
    r3 = np.where(np.asarray(e_deg) < cfg.accuracy_deg, cfg.accuracy_bonus, -cfg.accuracy_bonus)
    return r1 + r2 + r3, {"r1_error_reduction": r1, "r2_rate_penalty": r2, "r3_accuracy": r3}


def fine_pointing_reward(e_prev_deg, e_deg, rate_deg_s, action, cfg: RewardConfig):
    r_point = -np.log10(1.0 + np.asarray(e_deg, float) / 0.01) / 4.0
    r_rate = -0.1 * np.asarray(rate_deg_s, float) / cfg.rate_limit_deg_s
    a = np.asarray(action, float)
    r_effort = -cfg.effort_weight * np.mean(a * a, axis=-1)
    return r_point + r_rate + r_effort, {"r_point": r_point, "r_rate": r_rate, "r_effort": r_effort}


REWARDS = {"paper": paper_reward, "fine_pointing": fine_pointing_reward}


def compute_reward(e_prev_deg, e_deg, rate_deg_s, action, cfg: RewardConfig):
    return REWARDS[cfg.kind](e_prev_deg, e_deg, rate_deg_s, action, cfg)
