"""The ``env`` section of a scenario file: observation, reward, episodes and action layer of the RL tasks.

Every key has the paper's value as its default, so ``scenarios/paper.yaml`` without an ``env`` section is the
paper's MDP (state ``[MRP_error, omega]``, four wheel torques, reward eq. 8-11, trajectories of 100 steps). The
vehicle-sized keys (rates, rate resolutions, wheel speeds, the episode length, the null-space gain) left out are
derived from the scenario's vehicle when it is loaded, the paper's numbers scaled by the rule of
:mod:`attitude_rl.config.vehicle` (exactly the paper's numbers on the paper vehicle; docs/envs.md).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from attitude_rl.config.base import StrictModel
from attitude_rl.config.vehicle import MAX_ACTION_HOLD_STEPS

REWARDS = ("paper", "fine_pointing")


class ObservationConfig(StrictModel):
    """``features``: extra observation parts, in this order, after ``[sigma_BR, omega_BR]``."""

    # wheel_geometry: what each wheel does to the body and its share of the inverse (policy/wheel_geometry.py)
    features: list[Literal["wheel_speeds", "wheel_availability", "previous_action", "wheel_geometry"]] = []
    sigma_resolution: Annotated[float, Field(gt=0)] = 4.363e-5  # MRP of 0.01 deg: tan(0.01 deg / 4)
    # None: derived from the vehicle (1e-4 deg/s and 0.1 rad/s on the paper's; config/vehicle.py TASK_KEYS)
    omega_resolution_rads: Annotated[float, Field(gt=0)] | None = None
    omega_full_scale_rads: Annotated[float, Field(gt=0)] | None = None


class RewardConfig(StrictModel):
    """``paper``: eq. 8-11 with the error ``e`` in degrees; ``fine_pointing``: log-precision + rate + effort."""

    kind: Literal["paper", "fine_pointing"] = "paper"
    rate_limit_deg_s: Annotated[float, Field(gt=0)] | None = None  # None: derived (1 deg/s on the paper vehicle)
    rate_penalty: float = -10.0
    accuracy_deg: Annotated[float, Field(gt=0)] = 0.25
    accuracy_bonus: Annotated[float, Field(ge=0)] = 0.01
    effort_weight: Annotated[float, Field(ge=0)] = 0.01  # fine_pointing only
    # fine_pointing only: a temporal smoothness cost (the action-rate penalty of CAPS, Mysore et al. 2021),
    # -action_rate_weight mean((a_t - a_(t-1))^2), added to r_effort (both depend on the actions only, not on the
    # goal, so HER relabelling keeps them); a_(-1) = 0 at an episode's first step
    action_rate_weight: Annotated[float, Field(ge=0)] = 0.0
    # fine_pointing only: the body rate's charge r_rate, ``linear`` (-0.1 |omega| / rate_limit_deg_s) or ``log``
    # (-log10(1 + |omega| / rate_resolution_deg_s) / 4, the error's own scale: an oscillation of 1 deg/s costs what an
    # error of 1 deg does, where the linear term charges it 0.1; the direct-torque configs, docs/envs.md)
    rate_term: Literal["linear", "log"] = "linear"
    rate_resolution_deg_s: Annotated[float, Field(gt=0)] | None = None  # None: derived (0.01 deg/s on the paper's)
    # paid on every step (``r_alive``), so that ending the episode forfeits what staying in control earns (the
    # paper leaves termination unpriced: without it every term is a charge and losing control early is the best
    # policy, docs/envs.md "Termination"); null: ``ALIVE_MARGIN`` x the worst charge of the other terms on a step
    # that keeps control (:func:`worst_step_charge`), so every such step is worth more than the episode's end;
    # a number below that charge (0: no bonus, an unpriced end) may pay for losing control, which
    # `attitude-rl check-task` (and `train`, `sweep`) then refuses
    alive_bonus: Annotated[float, Field(ge=0)] | None = None


class EpisodeConfig(StrictModel):
    """``train``: each reset draws from the distribution below (``self.np_random`` only); ``eval``: the
    scenario's own initial state, faults and duration (the paper's 8000 s case)."""

    mode: Literal["train", "eval"] = "train"
    steps: Annotated[int, Field(gt=0)] | None = None  # None: derived (100 on the paper vehicle)
    max_initial_angle_deg: Annotated[float, Field(ge=0, le=180)] = 30.0
    # ``uniform`` on [0, max] (the paper's), or ``log_uniform`` on [min, max]: as many episodes start within
    # 0.1 deg as within 10 deg, so fine pointing is trained as much as slewing; the rate bound then scales
    # with angle / max_initial_angle_deg (an episode that starts near the goal starts near rest)
    initial_angle_distribution: Literal["uniform", "log_uniform"] = "uniform"
    min_initial_angle_deg: Annotated[float, Field(gt=0)] = 0.01
    max_initial_rate_deg_s: Annotated[float, Field(ge=0)] | None = None  # None: derived (0.2 on the paper's)
    max_initial_wheel_speed_rpm: Annotated[float, Field(ge=0)] | None = None  # None: derived (300 on the paper's)
    fault_probability: Annotated[float, Field(ge=0, le=1)] = 0.5
    fault_kinds: list[Literal["unresponsive", "degraded", "stuck_torque", "friction"]] = ["unresponsive"]
    fault_time_fraction: Annotated[list[Annotated[float, Field(ge=0, le=1)]], Field(min_length=2, max_length=2)] = [
        0.0, 1.0]
    random_orbit_phase: bool = True
    # sensor noise (domain randomisation; 0: ideal sensors, the default): each episode draws its own star-tracker
    # noise U(0, max) arcsec (1 sigma per axis), gyro white noise U(0, max) rad/s and a constant gyro bias U(-max,
    # max) rad/s per axis; the policy, its base controller and the FDIR see the measurement, the reward the truth
    max_star_tracker_noise_arcsec: Annotated[float, Field(ge=0)] = 0.0
    max_gyro_noise_rad_s: Annotated[float, Field(ge=0)] = 0.0
    max_gyro_bias_rad_s: Annotated[float, Field(ge=0)] = 0.0
    # the truth's physical parameters (domain randomisation; the flight software keeps the data sheet): principal
    # moments of inertia x U(1 - v, 1 + v), principal axes turned by a random rotation of U(0, max) deg (products
    # of inertia), each wheel's torque limit x U(1 - v, 1 + v), the constant disturbance torque x U(lo, hi)
    inertia_variation: Annotated[float, Field(ge=0, le=0.5)] = 0.0
    inertia_axis_deg: Annotated[float, Field(ge=0, le=45)] = 0.0
    torque_limit_variation: Annotated[float, Field(ge=0, le=0.5)] = 0.0
    disturbance_scale: Annotated[list[Annotated[float, Field(ge=0)]], Field(min_length=2, max_length=2)] = [1.0, 1.0]


class TerminationConfig(StrictModel):
    """Loss of control: body rate above ``max_rate_deg_s``. A wheel at its speed limit is an actuator limit (the
    wheel model stops accelerating it), not an end of the episode: the policy must live with what it did."""

    max_rate_deg_s: Annotated[float, Field(gt=0)] | None = None  # None: derived (10 deg/s on the paper vehicle)
    # null (the default): no end at the wheel-speed limit. A fraction of the limit ends the episode there (0.999: a
    # task that pays a policy for spinning the wheels up, docs/envs.md "Termination"), for studies of such a task
    wheel_speed_fraction: Annotated[float, Field(gt=0, le=1)] | None = None


ALIVE_MARGIN = 1.1  # the default alive bonus over the worst per-step charge

# the paper vehicle's numbers of the vehicle-sized keys (a section used on its own, outside a scenario, has no
# vehicle to derive them from: it gets these; inside a scenario they are scaled, config/vehicle.py TASK_KEYS)
PAPER_VEHICLE_VALUES = {
    "ObservationConfig": {"omega_resolution_rads": 1.745e-6, "omega_full_scale_rads": 0.1},
    "RewardConfig": {"rate_limit_deg_s": 1.0, "rate_resolution_deg_s": 0.01},
    "TerminationConfig": {"max_rate_deg_s": 10.0},
    "EpisodeConfig": {"max_initial_rate_deg_s": 0.2, "max_initial_wheel_speed_rpm": 300.0, "steps": 100},
}


def filled(section):
    """``section`` (an observation, reward, termination or episode config) with the vehicle-sized keys it leaves
    None set to the paper vehicle's numbers: what a section used outside a scenario means."""
    values = PAPER_VEHICLE_VALUES.get(type(section).__name__, {})
    missing = {k: v for k, v in values.items() if getattr(section, k) is None}
    return section.model_copy(update=missing) if missing else section


def worst_step_charge(reward: RewardConfig, termination: TerminationConfig) -> float:
    """The largest charge the reward's state and action terms can make on one step that does not end the episode
    (rate <= ``termination.max_rate_deg_s``, actions in [-1, 1]). ``paper``: ``|r2| + r3`` (r1 = e_prev - e is not
    counted: it telescopes, its sum over any episode is e_0 - e_end, so ending early gains nothing from it);
    ``fine_pointing``: ``r_point`` at 180 deg + ``r_rate`` at the rate limit + the effort terms at full scale."""
    reward, termination = filled(reward), filled(termination)
    if reward.kind == "paper":
        return abs(min(reward.rate_penalty, 0.0)) + reward.accuracy_bonus
    rate = (math.log10(1.0 + termination.max_rate_deg_s / reward.rate_resolution_deg_s) / 4.0
            if reward.rate_term == "log" else 0.1 * termination.max_rate_deg_s / reward.rate_limit_deg_s)
    return (math.log10(1.0 + 180.0 / 0.01) / 4.0 + rate + reward.effort_weight + 4.0 * reward.action_rate_weight)


def alive_bonus(reward: RewardConfig, termination: TerminationConfig | None = None) -> float:
    """The per-step alive bonus in force: the configured one, else ``ALIVE_MARGIN`` x :func:`worst_step_charge`."""
    if reward.alive_bonus is not None:
        return reward.alive_bonus
    return ALIVE_MARGIN * worst_step_charge(reward, termination or TerminationConfig())


class EnvConfig(StrictModel):
    observation: ObservationConfig = ObservationConfig()
    reward: RewardConfig = RewardConfig()
    episode: EpisodeConfig = EpisodeConfig()
    termination: TerminationConfig = TerminationConfig()
    redistribution: bool = False  # paper eq. 7 torque redistribution (on for TD3-HD)
    # with redistribution, while a backup is switched in for a flagged wheel: ``failed_torque``, the body torque
    # the flagged wheel was commanded is carried by the wheels in use (minimum norm; the backup's own action is not
    # used), or ``own_action``, the backup is driven by the policy's action for it (eq. 7 read literally); docs/envs.md
    # "Torque redistribution (eq. 7)"
    backup_handover: Literal["failed_torque", "own_action"] = "failed_torque"
    # Basilisk rwNullSpace gain on the action layer (0: off, the paper's MDP); see control/null_space.py
    null_space_gain_nms: Annotated[float, Field(ge=0)] | None = None  # None: 0 (off)
    # the vehicle-sized numbers given in this section (TASK_KEYS of config/vehicle.py) are the paper vehicle's, to be
    # scaled to the scenario's vehicle by the rule (docs/envs.md): a config written for the paper vehicle then
    # means the same task on any other; false: they are this vehicle's own numbers, used as given
    in_reference_units: bool = False
    # normalised action -> torque fraction: ``linear`` (the paper's) or ``cubic`` (the odd power sign(a)|a|^p:
    # resolution near zero)
    action_map: Literal["linear", "cubic"] = "linear"
    # ``cubic``'s exponent p (None: 3, the cubic); a vehicle-derived exponent measured worse: docs/envs.md
    action_map_exponent: Annotated[float, Field(ge=1, le=9)] | None = None
    # direct actions: the fraction of each wheel's torque limit a full action commands (None: derived, 1 on the
    # paper vehicle; below 1 on a vehicle whose wheels out-accelerate its body beyond the paper vehicle's per
    # control period, docs/envs.md "Task quantities in vehicle units"); a residual's base always has the full limit
    torque_authority: Annotated[float, Field(gt=0, le=1)] | None = None
    # direct actions: each action is held for this many control periods (None: derived, 1 on the paper vehicle: a
    # decision every period; a vehicle much slower than the paper's decides on its own time scale, docs/envs.md "The
    # decision interval"); a residual is re-decided every period with its base
    action_hold_steps: Annotated[int, Field(ge=1, le=MAX_ACTION_HOLD_STEPS)] | None = None
    # direct actions: disturbance rejection under the policy (control/torque_observer.py): the torque the body feels
    # beyond the command, observed from the measured rates and low-passed with this time constant (s), is cancelled
    # by the wheels in use (None: off, the paper's MDP; docs/envs.md "Disturbance rejection")
    disturbance_rejection_s: Annotated[float, Field(gt=0, le=1.0e5)] | None = None
    # ``direct``: the action is the wheel torques (the paper's); ``residual``: the torques of the fault-unaware PD
    # (the scenario's K, P; minimum-norm allocation over the nominal wheels) plus ``residual_scale`` x the
    # mapped action (residual RL, docs/envs.md)
    action_mode: Literal["direct", "residual"] = "direct"
    # the controller under the residual (policy/action_layer.py): ``pd``, the fault-unaware PD (the scenario's K, P;
    # the residual in fractions of the torque limit, added before eq. 7), or ``pid-fdir`` (flight mode: the
    # strongest classical controller, the scenario's ``controller.pid``; the residual on the wheels it uses)
    residual_base: Literal["pd", "pid-fdir"] = "pd"
    residual_scale: Annotated[float, Field(gt=0, le=2)] = 0.25
    # pid-fdir base only: the residual's authority scheduled on the measured pointing error, 0 below the first angle
    # (deg; pid-fdir alone, to the last bit), full above the second, linear between (null: always full)
    residual_gate_deg: Annotated[list[Annotated[float, Field(ge=0)]], Field(min_length=2, max_length=2)] | None = None

    @model_validator(mode="after")
    def _direct_only(self):
        """Keys of direct actions only, refused (or left at their residual value) for a residual task."""
        if self.action_mode != "residual":
            return self
        if self.torque_authority not in (None, 1.0):
            raise ValueError(f"torque_authority {self.torque_authority:g} applies to direct actions; a residual and "
                             "its base command the full torque limit (leave torque_authority out, or set 1)")
        if self.action_hold_steps not in (None, 1):
            raise ValueError(f"action_hold_steps {self.action_hold_steps} applies to direct actions; a residual is "
                             "re-decided every control period with its base (leave action_hold_steps out, or set 1)")
        if self.disturbance_rejection_s is not None:
            raise ValueError("disturbance_rejection_s applies to direct actions; a residual's base is the loop (and "
                             "pid-fdir has its own integral): leave disturbance_rejection_s out")
        return self

    @model_validator(mode="after")
    def _fault_window(self):
        lo, hi = self.episode.fault_time_fraction
        if lo > hi:
            raise ValueError("episode.fault_time_fraction must be [earliest, latest] with earliest <= latest")
        lo, hi = self.episode.disturbance_scale
        if lo > hi:
            raise ValueError("episode.disturbance_scale must be [lowest, highest] with lowest <= highest")
        if self.action_map_exponent is not None and self.action_map != "cubic":
            raise ValueError("action_map_exponent needs action_map: cubic (the linear map has no exponent)")
        if self.residual_gate_deg is not None:
            if self.residual_base != "pid-fdir":
                raise ValueError("residual_gate_deg needs residual_base: pid-fdir")
            if not self.residual_gate_deg[0] < self.residual_gate_deg[1]:
                raise ValueError("residual_gate_deg must be [zero below, full above] with zero below < full above")
        if self.residual_base == "pid-fdir":
            if self.action_mode != "residual":
                raise ValueError("residual_base pid-fdir needs action_mode: residual")
            if self.redistribution:
                raise ValueError("residual_base pid-fdir allocates over the wheels its own FDIR keeps: set "
                                 "redistribution: false (eq. 7 is for policies without a fault-aware base)")
        return self
