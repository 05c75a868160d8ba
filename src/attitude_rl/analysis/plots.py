"""Figures of trajectories (matplotlib, Agg backend: no screen needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _mark_faults(ax, traj):
    for tf in traj.fault_times_s:
        ax.axvline(tf, color="crimson", ls="--", lw=1.0, label="fault")


def plot_trajectory(traj, path: str | Path | None = None):
    """Error angle (log), attitude error per axis, wheel torques (commanded vs applied), wheel speeds."""
    fig, axes = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    t = traj.t_s
    ax = axes[0]
    ax.semilogy(t, np.maximum(traj.err_deg, 1e-6), color="k")
    ax.axhline(0.25, color="gray", ls=":", label="0.25 deg")
    _mark_faults(ax, traj)
    ax.set_ylabel("pointing error [deg]")
    ax.legend(loc="upper right")
    ax.set_title(f"{traj.scenario_name} - {traj.controller}")
    for k in range(3):
        axes[1].plot(t, traj.sigma_BR[:, k], label=f"sigma_BR_{k + 1}")
    axes[1].set_ylabel("MRP error")
    axes[1].legend(loc="upper right")
    for j in range(traj.n_wheels):
        line, = axes[2].plot(t, traj.u_app[:, j] * 1e3, label=f"RW{j} applied")
        axes[2].plot(t, traj.u_cmd[:, j] * 1e3, ls=":", color=line.get_color())
    axes[2].set_ylabel("wheel torque [mN m]\n(dotted: commanded)")
    axes[2].legend(loc="upper right", ncol=2)
    for j in range(traj.n_wheels):
        axes[3].plot(t, traj.Omega[:, j] * 60 / (2 * np.pi), label=f"RW{j}")
    axes[3].set_ylabel("wheel speed [rpm]")
    axes[3].set_xlabel("t [s]")
    for ax in axes[1:]:
        _mark_faults(ax, traj)
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig
