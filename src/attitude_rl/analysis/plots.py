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


def render_history(history, max_torque_nm) -> np.ndarray:
    """RGB frame (H, W, 3) of an env's pointing-error and wheel-torque history (``render_mode="rgb_array"``)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(5, 4), dpi=80, sharex=True)
    t = np.array([h[0] for h in history])
    a1.semilogy(t, np.maximum([h[1] for h in history], 1e-6), color="k")
    a1.axhline(0.25, color="gray", ls=":")
    a1.set_ylabel("error [deg]")
    u = np.array([h[2] for h in history]) * np.asarray(max_torque_nm) * 1e3
    for j in range(u.shape[1]):
        a2.step(t, u[:, j], where="post", label=f"RW{j}")
    a2.set_ylabel("torque [mN m]")
    a2.set_xlabel("t [s]")
    fig.tight_layout()
    fig.canvas.draw()
    frame = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return frame
