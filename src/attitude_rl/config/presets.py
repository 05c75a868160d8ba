"""Reaction-wheel presets.

``honeywell-hr16-{50,75,100}`` reproduce Basilisk's ``simIncludeRW.rwFactory`` ``Honeywell_HR16`` type
(6000 rpm, 0.2 N m, minimum torque 1e-5 N m, Coulomb friction 5e-4 N m, Js = maxMomentum / Omega_max).
``paper-cubesat`` is the wheel the source paper quotes (Js = 4.67e-4 kg m^2, +-1500 rpm); the paper does not
give its torque, 5 mN m is our documented choice (see docs/truth-model.md).
"""

from __future__ import annotations

from attitude_rl.units import RPM as _RPM


def _hr16(max_momentum_nms: float) -> dict:
    return {
        "js_kgm2": max_momentum_nms / (6000.0 * _RPM),
        "max_speed_rpm": 6000.0,
        "max_torque_nm": 0.200,
        "min_torque_nm": 1.0e-5,
        "friction": {"coulomb_nm": 5.0e-4, "viscous_nms": 0.0},
    }


WHEEL_PRESETS: dict[str, dict] = {
    "honeywell-hr16-50": _hr16(50.0),
    "honeywell-hr16-75": _hr16(75.0),
    "honeywell-hr16-100": _hr16(100.0),
    "paper-cubesat": {
        "js_kgm2": 4.67e-4,
        "max_speed_rpm": 1500.0,
        "max_torque_nm": 0.005,
        "min_torque_nm": 0.0,
        "friction": {"coulomb_nm": 0.0, "viscous_nms": 0.0},
    },
}
