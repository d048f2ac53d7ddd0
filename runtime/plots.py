"""Figures of the main job (matplotlib, Agg): step responses and robot configurations.

Degrees at this edge; the data arrive in SI.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .units import m_to_mm, rad_to_deg


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def step_responses(path: Path, title: str, t, q, setpoint, labels):
    """q (n, B, 2) in rad against t (s): one panel per joint, one line per batch member."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharex=True)
    for j, ax in enumerate(axes):
        for b, label in enumerate(labels):
            ax.plot(t, rad_to_deg(q[:, b, j]), label=label, lw=1.2)
        for s in np.unique(np.round(rad_to_deg(np.asarray(setpoint)[..., j]), 6)):
            ax.axhline(s, color="k", lw=0.6, ls="--")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"psi{j + 1}1 (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def configurations(path: Path, robot, full_coordinates, titles):
    """Draw the mechanism at each q~ (rad), like the thesis's fig. 39."""
    plt = _plt()
    P = robot.parameters
    n = len(full_coordinates)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.4))
    axes = np.atleast_1d(axes)
    for ax, qt, title in zip(axes, full_coordinates, titles):
        q11, q21, q12, q22 = qt
        b1, b2 = np.array([P.a11, 0.0]), np.array([P.a21, 0.0])
        e1 = b1 + P.a12 * np.array([np.cos(q11), np.sin(q11)])
        e2 = b2 + P.a22 * np.array([np.cos(q21), np.sin(q21)])
        p = e1 + P.a13 * np.array([np.cos(q11 + q12), np.sin(q11 + q12)])
        tool = p + P.b * np.array([np.cos(q11 + q12), np.sin(q11 + q12)])
        for pts, color in (([b1, e1, p, tool], "tab:blue"), ([b2, e2, p], "tab:orange")):
            xy = m_to_mm(np.array(pts))
            ax.plot(xy[:, 0], xy[:, 1], "-o", color=color, ms=3)
        ax.plot(*m_to_mm(tool), "r*", ms=9)
        ax.set_aspect("equal")
        ax.set_xlim(-150, 150)
        ax.set_ylim(-40, 260)
        ax.grid(alpha=0.3)
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("x (mm)")
    axes[0].set_ylabel("y (mm)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
