"""Logged closed-loop telemetry as an object (like python-control's ``TimeResponseData``)."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from attitude_rl.files import write_text_atomic


@dataclass
class Trajectory:
    """Time histories at the log period.

    ``u_cmd`` is the torque commanded at ``t`` (from the state at ``t``, held until the next control time);
    ``u_app`` the motor torque each wheel actually applied (mean over the interval ending at ``t``, after
    saturation, faults and the speed limit); ``Omega`` wheel speeds in rad/s; ``dipole_Am2`` the torque bars'
    dipole commands (clamped) on a spacecraft with bars, else None.
    """

    t_s: np.ndarray
    sigma_BR: np.ndarray
    omega_BR_B: np.ndarray
    sigma_BN: np.ndarray
    sigma_RN: np.ndarray
    u_cmd: np.ndarray
    u_app: np.ndarray
    Omega: np.ndarray
    scenario_name: str = ""
    controller: str = ""
    fault_times_s: list[float] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    dipole_Am2: np.ndarray | None = None

    @property
    def err_deg(self) -> np.ndarray:
        """Pointing error: principal angle of ``sigma_BR``, ``4 atan |sigma_BR|`` in degrees."""
        from attitude_rl.dynamics.mrp import error_angle_deg

        return error_angle_deg(self.sigma_BR)

    @property
    def n_wheels(self) -> int:
        return self.u_cmd.shape[1]

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns in order: ``t_s, sigma_BR_1..3, omega_BR_1..3, err_deg, u_cmd_*, u_app_*, Omega_*``
        (then ``dipole_*`` with torque bars)."""
        cols: dict[str, np.ndarray] = {"t_s": self.t_s}
        for k in range(3):
            cols[f"sigma_BR_{k + 1}"] = self.sigma_BR[:, k]
        for k in range(3):
            cols[f"omega_BR_{k + 1}"] = self.omega_BR_B[:, k]
        cols["err_deg"] = self.err_deg
        for name, arr in (("u_cmd", self.u_cmd), ("u_app", self.u_app), ("Omega", self.Omega)):
            for j in range(self.n_wheels):
                cols[f"{name}_{j}"] = arr[:, j]
        if self.dipole_Am2 is not None:  # only a spacecraft with bars has these columns
            for b in range(self.dipole_Am2.shape[1]):
                cols[f"dipole_{b}"] = self.dipole_Am2[:, b]
        return cols

    def to_csv(self, path: str | Path) -> Path:
        cols = self.columns()
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(cols)
        for row in zip(*cols.values(), strict=True):
            w.writerow([repr(float(x)) for x in row])
        return write_text_atomic(path, buf.getvalue())  # a kill mid-write leaves no half telemetry

    @classmethod
    def from_csv(cls, path: str | Path) -> Trajectory:
        data = np.genfromtxt(path, delimiter=",", names=True)
        names = data.dtype.names
        nw = sum(1 for n in names if n.startswith("u_cmd_"))
        nb = sum(1 for n in names if n.startswith("dipole_"))
        stack = lambda prefix, idx: np.column_stack([data[f"{prefix}{i}"] for i in idx])  # noqa: E731
        sig = stack("sigma_BR_", (1, 2, 3))
        return cls(t_s=data["t_s"], sigma_BR=sig, omega_BR_B=stack("omega_BR_", (1, 2, 3)),
                   sigma_BN=np.full_like(sig, np.nan), sigma_RN=np.full_like(sig, np.nan),
                   u_cmd=stack("u_cmd_", range(nw)), u_app=stack("u_app_", range(nw)),
                   Omega=stack("Omega_", range(nw)), dipole_Am2=stack("dipole_", range(nb)) if nb else None)

    def plot(self, path: str | Path | None = None):
        from attitude_rl.analysis.plots import plot_trajectory

        return plot_trajectory(self, path)
