"""The policy interface: what a trained policy sees and commands, and how it is flown, in one home below both the
environments and the agents (``envs`` and ``agents`` import it; it imports neither).

- :mod:`~attitude_rl.policy.observation`: the observation builder (scaling, features, the goal's bounds);
- :mod:`~attitude_rl.policy.action_layer`: normalised action -> wheel torques (action map, residual base, eq. 7,
  null-motion damping) and the ``pid-fdir`` base of flight mode;
- :mod:`~attitude_rl.policy.manifest`: the manifest schema (training config, switches, the file's sha256);
- :mod:`~attitude_rl.policy.compiled`: the data-only policy file and its compiled deterministic forward pass;
- :mod:`~attitude_rl.policy.monitor`: the runtime monitor of a flight-mode residual;
- :mod:`~attitude_rl.policy.flight`: :class:`~attitude_rl.policy.flight.PolicyController`, a policy file as flight
  software.

Flying a data-only policy file imports numpy, numba and pydantic, never torch or Stable-Baselines3."""
