"""What a wheel is on its vehicle: the ``wheel_geometry`` observation feature, which lets one per-wheel network fly
any number and arrangement of wheels (the fleet-wide policy, docs/policies.md "One policy for the fleet").

For wheel ``i`` with the flight software's failure flags, the feature is ``in_use_i`` (the action layer uses the
wheel: its eq. 7 weight ``lambda_i > 0``), then seven numbers:

- ``b_i`` (3): the body-rate change, in the observation's rate unit, that a full action on the wheel makes over one
  decision, ``lambda_i a_max,i T_dec J^-1 (-g_i) / omega_0`` (``a_max,i`` the torque of a full action,
  ``env.torque_authority`` included; ``T_dec`` the decision period; ``omega_0`` the observation's rate resolution,
  ``env.observation.omega_resolution_rads``), divided by ``B_REF``;
- ``p_i`` (3): the wheel's row of the minimum-norm inverse of the wheels in use, ``pinv([b_j])``: the action share
  (before the cubic map) that gives a unit rate change along each body axis;
- ``c``: the vehicle's rate-to-attitude unit, ``log10(omega_0 T_dec / (4 sigma_0))`` (``sigma_0`` the attitude
  resolution), less the paper vehicle's (0 there): how far the body turns, in attitude units, at one rate unit
  over one decision.

A wheel out of use (flagged and retired, an idle backup, or a slot no wheel fills) reads zeros. The numbers are
the vehicle's own (its inertia, wheels, torque authority and observation scales, all derived from it): one
network reading them sees every vehicle in the same units.
"""

from __future__ import annotations

import math

import numpy as np

from attitude_rl.control.redistribution import redistribution_weights

PER_WHEEL = 7  # b (3), p (3), c
B_REF = 10.0  # the rate change of a full action per decision, in rate units, that reads 1 (paper vehicle: ~1)
C_REF = math.log10(1.0e-3 * 1.0 / (4.0 * 1.0e-3))  # the paper vehicle's direct task: omega_0 1e-3, T 1 s, sigma_0 1e-3


def feature_size(n_wheels: int) -> int:
    return n_wheels * (1 + PER_WHEEL)


class WheelGeometry:
    """The ``wheel_geometry`` feature of one vehicle (:meth:`features` for rows of failure flags)."""

    def __init__(self, inertia_kgm2, gs_B, action_torque_nm, backup: list[int], redistribution: bool,
                 decision_period_s: float, omega_resolution_rads: float, sigma_resolution: float):
        self.gs_B = np.asarray(gs_B, float)
        self.n = len(self.gs_B)
        self.backup = list(backup)
        self.redistribution = bool(redistribution)
        J_inv = np.linalg.inv(np.asarray(inertia_kgm2, float))
        # rate change of a full action per decision, in rate units / B_REF, per wheel (3, n)
        self._b = (J_inv @ (-self.gs_B.T)) * (np.asarray(action_torque_nm, float) * decision_period_s
                                              / (omega_resolution_rads * B_REF))
        self.c = math.log10(omega_resolution_rads * decision_period_s / (4.0 * sigma_resolution)) - C_REF
        self._cache: dict[bytes, np.ndarray] = {}

    @classmethod
    def from_scenario(cls, sc) -> WheelGeometry:
        """The feature of scenario ``sc``'s vehicle with its (derived) ``env`` section."""
        from attitude_rl.config.scenario import ensure_derived

        sc = ensure_derived(sc)
        w, env = sc.wheels, sc.env
        authority = 1.0 if env.torque_authority is None else env.torque_authority
        hold = env.action_hold_steps or 1
        return cls(sc.spacecraft.inertia_kgm2, w.gs_B, w.per_wheel("max_torque_nm") * authority, list(w.backup),
                   env.redistribution, sc.simulation.control_period_s * hold, env.observation.omega_resolution_rads,
                   env.observation.sigma_resolution)

    def _row(self, failed: np.ndarray) -> np.ndarray:
        key = failed.tobytes()
        row = self._cache.get(key)
        if row is None:
            if self.redistribution:
                lam = redistribution_weights(failed, self.backup, self.gs_B)
            else:  # the layer keeps every nominal wheel, no backup
                lam = np.ones(self.n)
                lam[self.backup] = 0.0
            used = lam > 0
            b = self._b * lam
            p = np.zeros((self.n, 3))
            if used.any():
                p[used] = np.linalg.pinv(b[:, used])
            row = np.zeros(feature_size(self.n))
            row[:self.n] = used
            blocks = row[self.n:].reshape(self.n, PER_WHEEL)
            blocks[:, 0:3] = b.T
            blocks[:, 3:6] = p
            blocks[:, 6] = self.c
            blocks[~used] = 0.0
            row.setflags(write=False)
            self._cache[key] = row
        return row

    def features(self, failed) -> np.ndarray:
        """``[in_use (n), per wheel (b, p, c) (7 n)]`` for each row of failure flags, (rows, 8 n)."""
        failed = np.atleast_2d(np.asarray(failed, bool))
        return np.stack([self._row(f) for f in failed])


def padded_observation(obs: np.ndarray, n_wheels: int, slots: int) -> np.ndarray:
    """A vehicle's ``observation`` rows ``[omega (3), in_use (n), blocks (7 n)]`` on ``slots`` wheels."""
    rows = obs.shape[0]
    out = np.zeros((rows, 3 + slots * (1 + PER_WHEEL)), np.float32)
    out[:, :3] = obs[:, :3]
    out[:, 3:3 + n_wheels] = obs[:, 3:3 + n_wheels]
    out[:, 3 + slots:3 + slots + PER_WHEEL * n_wheels] = obs[:, 3 + n_wheels:3 + n_wheels * (1 + PER_WHEEL)]
    return out


class PaddedActor:
    """A fleet-wide SB3 actor (trusted, or a model in training) flying an ``n_wheels`` vehicle: its goal
    observation laid out on the policy's wheel slots, its first ``n_wheels`` actions the vehicle's."""

    def __init__(self, actor, n_wheels: int):
        self.actor, self.n_wheels = actor, int(n_wheels)
        self.slots = actor.action_dim
        self.goal = actor.goal
        self.action_dim = self.n_wheels

    def act(self, obs) -> np.ndarray:
        ob = np.atleast_2d(obs["observation"])
        obs = {**obs, "observation": padded_observation(ob, self.n_wheels, self.slots)}
        return np.asarray(self.actor.act(obs))[:, :self.n_wheels]


def expand_shared(arrays, n_wheels: int):
    """The :class:`~attitude_rl.policy.compiled.PolicyArrays` of a fleet-wide policy (one head over a wheel's 14
    inputs, ``[sigma_BR, omega (6), in_use, b, p, c]``) as one head per wheel of an ``n_wheels`` vehicle reading
    its unpadded goal features ``[sigma_BR (3), omega (3), in_use (n), blocks (7 n)]``: head ``d``'s first layer
    has the shared weights on its own inputs and zeros elsewhere, its deeper layers are the shared ones. The same
    function, and the same actions to the last bit (an input with a zero weight adds nothing to a sum)."""
    from attitude_rl.policy.compiled import PolicyArrays, PolicyFileError

    W0, b0, act0 = arrays.layers[0]
    if arrays.n_heads != 1 or arrays.action_dim != 1 or W0.shape[1] != 6 + 1 + PER_WHEEL:
        raise PolicyFileError(f"a fleet-wide policy file has one head over {6 + 1 + PER_WHEEL} inputs and one "
                              f"output; this one has {arrays.n_heads} heads over {W0.shape[1]} inputs")
    n = int(n_wheels)
    W = np.zeros((n, 6 + n * (1 + PER_WHEEL), W0.shape[2]))
    for d in range(n):
        W[d, :6] = W0[0, :6]
        W[d, 6 + d] = W0[0, 6]
        W[d, 6 + n + PER_WHEEL * d:6 + n + PER_WHEEL * (d + 1)] = W0[0, 7:]
    layers = [(W, np.repeat(b0, n, axis=0), act0)]
    layers += [(np.repeat(Wl, n, axis=0), np.repeat(bl, n, axis=0), a) for Wl, bl, a in arrays.layers[1:]]
    return PolicyArrays(features=arrays.features, layers=tuple(layers), output=arrays.output,
                        action_low=np.repeat(arrays.action_low, n), action_high=np.repeat(arrays.action_high, n),
                        sigma_resolution=arrays.sigma_resolution, obs_clip=arrays.obs_clip).validate()
