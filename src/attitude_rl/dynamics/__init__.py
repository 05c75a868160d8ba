"""Truth model: MRP algebra, orbit, faults and the compiled spacecraft + reaction-wheel dynamics."""

from attitude_rl.dynamics.plant import PlantParams, SimulationDiverged, SpacecraftPlant

__all__ = ["PlantParams", "SimulationDiverged", "SpacecraftPlant"]
