"""Figures of trajectories (matplotlib, Agg backend: no screen needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from attitude_rl.files import savefig_atomic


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
        savefig_atomic(fig, path, dpi=110)
        plt.close(fig)
    return fig


def _save(fig, path):
    if path is not None:
        savefig_atomic(fig, path, dpi=100)
        plt.close(fig)
    return fig


def plot_error_metrics(traj, path: str | Path | None = None):
    """The paper's "error metrics" figure: desired vs actual attitude (MRP components of R and B in N), attitude
    error per axis, angular velocity, error angle (log); fault times marked."""
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    t = traj.t_s
    colors = ("tab:blue", "tab:orange", "tab:green")
    for k in range(3):
        axes[0].plot(t, traj.sigma_BN[:, k], color=colors[k], label=f"actual sigma_BN_{k + 1}")
        axes[0].plot(t, traj.sigma_RN[:, k], color=colors[k], ls="--", label=f"desired sigma_RN_{k + 1}")
        axes[1].plot(t, traj.sigma_BR[:, k], color=colors[k], label=f"sigma_BR_{k + 1}")
        axes[2].plot(t, np.degrees(traj.omega_BR_B[:, k]), color=colors[k], label=f"omega_BR_{k + 1}")
    axes[0].set_ylabel("attitude (MRP)")
    axes[0].legend(loc="upper right", ncol=2, fontsize=7)
    axes[1].set_ylabel("attitude error (MRP)")
    axes[1].set_yscale("symlog", linthresh=1e-4)
    axes[1].legend(loc="upper right", fontsize=7)
    axes[2].set_ylabel("angular velocity [deg/s]")
    axes[2].set_yscale("symlog", linthresh=1e-3)
    axes[2].legend(loc="upper right", fontsize=7)
    axes[3].semilogy(t, np.maximum(traj.err_deg, 1e-5), color="k", label="error angle")
    axes[3].axhline(0.25, color="gray", ls=":", label="0.25 deg")
    axes[3].set_ylabel("error angle [deg]")
    axes[3].set_xlabel("t [s]")
    for ax in axes:
        _mark_faults(ax, traj)
    axes[3].legend(loc="upper right", fontsize=7)
    axes[0].set_title(f"error metrics - {traj.controller} ({traj.scenario_name})")
    # fixed margins: tight_layout's measuring of the symlog axes' ticks was half of this figure's time (make run)
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.05, top=0.97, hspace=0.12)
    return _save(fig, path)


def plot_torque_history(traj, path: str | Path | None = None):
    """The paper's "torque history" figure: each wheel's applied (and commanded, dotted) motor torque."""
    n = traj.n_wheels
    fig, axes = plt.subplots(n, 1, figsize=(9, 2.0 * n + 1), sharex=True)
    axes = np.atleast_1d(axes)
    for j, ax in enumerate(axes):
        ax.plot(traj.t_s, traj.u_app[:, j] * 1e3, color="tab:blue", lw=0.8, label="applied")
        ax.plot(traj.t_s, traj.u_cmd[:, j] * 1e3, color="tab:orange", lw=0.6, ls=":", label="commanded")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.set_ylabel(f"RW{j} [mN m]")
        _mark_faults(ax, traj)
    axes[0].legend(loc="upper right", fontsize=7, ncol=3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"torque history - {traj.controller} ({traj.scenario_name})")
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.07, top=0.95, hspace=0.12)  # as plot_error_metrics
    return _save(fig, path)


def plot_comparison(trajs, path: str | Path | None = None, title: str = "pointing error"):
    """Error angle of several controllers on one log axis, fault marked."""
    fig, ax = plt.subplots(figsize=(10, 5))
    for tr in trajs:
        ax.semilogy(tr.t_s, np.maximum(tr.err_deg, 1e-5), lw=0.9, label=tr.controller)
    ax.axhline(0.25, color="gray", ls=":", label="0.25 deg")
    if trajs:
        _mark_faults(ax, trajs[0])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("error angle [deg]")
    ax.set_title(title)
    ax.legend(loc="upper right", ncol=2, fontsize=8)
    fig.tight_layout()
    return _save(fig, path)
