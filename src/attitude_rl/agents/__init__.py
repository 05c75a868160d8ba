"""RL agents: SB3 baselines (PPO, A2C, TD3) and TD3-HD (TD3 + HER + dimension-wise clipping + per-wheel actor)."""

from attitude_rl.agents.policies import PerWheelMlpPolicy, PerWheelMultiInputPolicy
from attitude_rl.agents.td3hd import TD3HD, FastTD3, dwc_actor_loss

__all__ = ["TD3HD", "FastTD3", "PerWheelMlpPolicy", "PerWheelMultiInputPolicy", "dwc_actor_loss"]
