"""The crossing drawn: the mechanism before, at and after the parallel singularity (both
assembly modes), the assembly measure over time, and a planned crossing's torques against
the quintic's (matplotlib; returns a Figure, selects no backend)."""
from __future__ import annotations

import numpy as np

from ..units import m_to_mm

__all__ = ["draw_mechanism", "crossing_figure"]

_MODE_COLOR = {1: "tab:blue", -1: "tab:orange", 0: "tab:red"}


def draw_mechanism(ax, robot, qt, tool=None, color="k", label=None):
    """The five-bar at full coordinates qt (rad) on ``ax``, in millimetres."""
    P = robot.parameters
    for base_x, l2, l3, q1, q2 in ((P.a11, P.a12, P.a13, qt[0], qt[2]), (P.a21, P.a22, P.a23, qt[1], qt[3])):
        b = np.array([base_x, 0.0])
        e = b + l2 * np.array([np.cos(q1), np.sin(q1)])
        p = e + l3 * np.array([np.cos(q1 + q2), np.sin(q1 + q2)])
        xy = m_to_mm(np.array([b, e, p]))
        ax.plot(xy[:, 0], xy[:, 1], "-o", color=color, lw=2, ms=4, label=label)
        label = None
    ax.plot(m_to_mm(np.array([P.a11, P.a21])), [0, 0], "s", color="0.3", ms=7)
    if tool is not None:
        ax.plot(*m_to_mm(np.asarray(tool)), "x", color=color, ms=8)


def crossing_figure(robot, run, plan=None, refused=None):
    """``run``: the FullTrajectory of a free crossing; ``plan`` (optional) a Plan, drawn with
    its torque; ``refused`` (optional) the UnboundedTorqueError of the quintic on its path."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(12, 7.5), layout="constrained")
    grid = fig.add_gridspec(2, 3)
    t_s = run.mode_changes[0][0] if len(run.mode_changes[0]) else run.t[len(run.t) // 2]
    picks = [("before", t_s - 0.05), ("at the singularity", t_s), ("after", t_s + 0.05)]
    first = None
    for col, (name, t) in enumerate(picks):
        ax = fig.add_subplot(grid[0, col], sharex=first, sharey=first)
        first = first or ax
        k = int(np.argmin(np.abs(run.t - t)))
        mode = int(np.sign(run.assembly_measure[k])) if abs(run.assembly_measure[k]) > 1e-3 else 0
        draw_mechanism(ax, robot, run.qt[k], run.tool[k], color=_MODE_COLOR[mode],
                       label=f"assembly {mode:+d}" if mode else "singular")
        ax.set_title(f"{name}: t = {run.t[k]:.4f} s")
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.legend(loc="lower left", fontsize=8)
        ax.grid(alpha=0.3)
    ax = fig.add_subplot(grid[1, 0:2])
    ax.plot(run.t, run.assembly_measure, color="k", lw=1)
    ax.axhline(0, color="0.6", lw=0.8)
    for t in run.mode_changes[0]:
        ax.axvline(t, color="tab:red", lw=0.8, ls="--")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$\sin(\psi_{21}+\psi_{22}-\psi_{11}-\psi_{12})$")
    ax.set_title("free motion under gravity: the assembly measure changes sign at the crossing (dashed)")
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(grid[1, 2])
    if plan is not None:
        t = np.linspace(0, plan.duration, 801)
        tau = plan.torque(t)
        ax.plot(t, tau[:, 0] * 1e3, label=r"$\tau_{11}$ planned")
        ax.plot(t, tau[:, 1] * 1e3, label=r"$\tau_{21}$ planned")
        ax.axvline(plan.t_singular, color="tab:red", lw=0.8, ls="--")
        if refused is not None:
            growth = np.array(refused.growth)
            ax.plot(refused.t_s + growth[:, 0], np.minimum(growth[:, 1] * 1e3, 50), "v", color="tab:red",
                    label="quintic: |τ| needed (clipped)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("torque (mN m)")
        ax.set_title("a planned crossing, horizontal robot")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    return fig
