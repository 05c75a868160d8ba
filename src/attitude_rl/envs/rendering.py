"""How an attitude env draws itself (``render_mode="rgb_array"``): a frame of its pointing-error and wheel-torque
history. The env owns its picture; the report's figures (``analysis/plots.py``) are of finished trajectories."""

from __future__ import annotations

import numpy as np


def render_history(history, max_torque_nm, accuracy_deg: float) -> np.ndarray:
    """RGB frame (H, W, 3) of an env's history: ``(t_s, error_deg, normalised wheel torques)`` per step, with the
    reward's accuracy band (``accuracy_deg``) drawn as a guide."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5, 4), dpi=80)  # its own Agg canvas: no pyplot state, the user's backend untouched
    canvas = FigureCanvasAgg(fig)
    a1, a2 = fig.subplots(2, 1, sharex=True)
    t = np.array([h[0] for h in history])
    a1.semilogy(t, np.maximum([h[1] for h in history], 1e-6), color="k")
    a1.axhline(accuracy_deg, color="gray", ls=":")
    a1.set_ylabel("error [deg]")
    u = np.array([h[2] for h in history]) * np.asarray(max_torque_nm) * 1e3
    for j in range(u.shape[1]):
        a2.step(t, u[:, j], where="post", label=f"RW{j}")
    a2.set_ylabel("torque [mN m]")
    a2.set_xlabel("t [s]")
    fig.tight_layout()
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
