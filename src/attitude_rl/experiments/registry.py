"""The one controller factory: a controller named by a classical kind (``pd``, ``pd-fdir``, ``pd-oracle``,
``pid-fdir``, ``pid-oracle``), by a shipped policy (``ppo``, ``a2c``, ``td3``, ``td3hd``: residual over the PD;
``td3hd-flight``: over pid-fdir, ``td3hd-flight-mtb`` the same trained with torque bars; ``ALGO-direct``: the
paper's direct-torque MDP) or by a policy file path. Used by the closed loop
(:mod:`~attitude_rl.experiments.simulate`), ``evaluate``, ``paper`` and ``campaign``; it imports neither of them."""

from __future__ import annotations

from pathlib import Path

from attitude_rl.config.train import ALGOS
from attitude_rl.control.classical import CONTROLLER_MODES, make_controller
from attitude_rl.resources import POLICY_DIR

LEARNED = ALGOS  # a shipped policy per algorithm (residual over the fault-unaware PD)
FLIGHT = {"td3hd-flight": "flight/td3hd"}  # flight mode: residual over pid-fdir (configs/flight/)
# the paper's own MDP: direct wheel torques (configs/direct/, or configs/direct-guided/ where the manifest says so)
DIRECT = {f"{a}-direct": f"direct/{a}" for a in ("td3hd", "td3", "ppo", "a2c")}
# the same MDP learned with the guided start (configs/direct-guided/, docs/td3hd.md): beside the plain ones
DIRECT_GUIDED = {f"{a}-direct-guided": f"direct-guided/{a}" for a in ("td3hd", "td3")}
# flight mode trained with torque bars in the loop (configs/flight-mtb/): for the scenarios/mtb/ spacecraft, so not
# in the paper's comparison (its spacecraft has no bars)
FLIGHT_MTB = {"td3hd-flight-mtb": "flight-mtb/td3hd"}
SHIPPED = (*LEARNED, *FLIGHT, *FLIGHT_MTB, *DIRECT, *DIRECT_GUIDED)


def controller_names() -> list[str]:
    return [*CONTROLLER_MODES, *SHIPPED]


def policy_file(name: str) -> Path:
    """The package's policy file of shipped controller ``name``."""
    return POLICY_DIR / f"{({**FLIGHT, **FLIGHT_MTB, **DIRECT, **DIRECT_GUIDED}).get(name, name)}.npz"


def make_any_controller(name: str | Path, sc, trust_zip: bool = False):
    """The controller called ``name`` for scenario ``sc`` or a batch of them (raises ``ValueError`` naming the
    allowed ones): the one controller factory of the closed loop, the CLI, paper and campaign. ``trust_zip``: an
    SB3 ``.zip`` may be loaded with SB3's unpickling loader (else it is refused)."""
    from attitude_rl.policy.flight import PolicyController

    key = str(name)
    if key in CONTROLLER_MODES:
        return make_controller(sc, key)
    if key in SHIPPED:
        return PolicyController.from_file(policy_file(key), sc, name=key)
    p = Path(key)
    if p.suffix in (".zip", ".npz") or p.is_dir():
        if trust_zip:  # an SB3 zip the user trusts: SB3's loader and torch (agents), else data only
            from attitude_rl.agents.trusted import load_trusted_actor

            actor, manifest = load_trusted_actor(p, trust_zip=True)
            return PolicyController(actor, manifest, sc, name=p.stem)
        return PolicyController.from_file(p, sc)
    raise ValueError(f"unknown controller {key!r}; allowed: {', '.join(controller_names())} or a policy file "
                     "NAME.npz (with its NAME.json manifest)")
