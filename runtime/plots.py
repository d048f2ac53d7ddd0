"""The thesis's figures 39-51, redrawn from fivebar's runs (matplotlib).

Every function takes SI data (rad, m, s), draws degrees and millimetres, and returns a
:class:`matplotlib.figure.Figure`; nothing here selects a backend, saves or closes a
figure -- the caller (a notebook, or :mod:`fivebar.runtime.demo`) does. Each figure is on
its own scale; the joint symbols are mathtext (``$\\psi_{11}$``).

- :func:`configurations`: fig. 39, the mechanism at the inverse kinematics' solutions.
- :func:`ultimate_gain_runs`: fig. 42, P-only runs below, at and above the ultimate gain.
- :func:`joint_responses`: figs 43 and 44, one panel per joint.
- :func:`model_vs_rig`: figs 46-51, model simulation and emulated rig overlaid, with an
  error panel where the steady-state error (and the thesis's) can be read.
"""
from __future__ import annotations

import numpy as np

from .units import m_to_mm, rad_to_deg

__all__ = ["JOINT_LABELS", "configurations", "ultimate_gain_runs", "joint_responses", "model_vs_rig", "save"]

#: Axis labels of the two active joints (mathtext).
JOINT_LABELS = (r"$\psi_{11}$ (°)", r"$\psi_{21}$ (°)")
_JOINT = (r"$\psi_{11}$", r"$\psi_{21}$")
_MODEL_COLOR, _RIG_COLOR = "tab:red", "tab:blue"  # the thesis: simulated red, empirical blue


def _subplots(*args, **kwargs):
    import matplotlib.pyplot as plt  # pyplot for notebooks; the backend is the caller's
    return plt.subplots(*args, **kwargs)


def save(fig, stem, formats=("png", "svg"), dpi=150):
    """Write ``fig`` as ``stem.png`` and ``stem.svg``; returns the paths written."""
    from pathlib import Path
    paths = []
    for ext in formats:
        path = Path(f"{stem}.{ext}")
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
        paths.append(path)
    return paths


def _legend_below(ax, ncol=3):
    """The legend under the axes, outside the data (figs 42-44 oscillate across the whole panel)."""
    return ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=ncol, frameon=False)


def _mechanism_points(P, qt):
    """Bases, elbows, closure point and tool (m) of the full coordinates qt (4,)."""
    q11, q21, q12, q22 = qt
    b1, b2 = np.array([P.a11, 0.0]), np.array([P.a21, 0.0])
    e1 = b1 + P.a12 * np.array([np.cos(q11), np.sin(q11)])
    e2 = b2 + P.a22 * np.array([np.cos(q21), np.sin(q21)])
    c = e1 + P.a13 * np.array([np.cos(q11 + q12), np.sin(q11 + q12)])
    tool = c + P.b * np.array([np.cos(q11 + q12), np.sin(q11 + q12)])
    return b1, b2, e1, e2, c, tool


def configurations(robot, full_coordinates, titles, suptitle="Fig. 39: configurations from the inverse kinematics"):
    """Fig. 39: the mechanism drawn at each full coordinate vector q~ = (psi11, psi21, psi12, psi22) (rad).

    One panel per configuration, all on the same x-y scale (mm), fitted to the mechanism
    (never clipped); the joints are labelled with their angle.
    """
    P = robot.parameters
    qts = [np.asarray(q, float) for q in full_coordinates]
    n = len(qts)
    pts = [_mechanism_points(P, qt) for qt in qts]
    allxy = m_to_mm(np.concatenate([np.array(p) for p in pts]))
    lo, hi = allxy.min(axis=0), allxy.max(axis=0)
    pad = 0.12 * (hi - lo).max()
    cols = 2 if n == 4 else n
    rows = int(np.ceil(n / cols))
    fig, axes = _subplots(rows, cols, figsize=(4.6 * cols, 4.0 * rows), squeeze=False)
    flat = axes.ravel()
    for ax, qt, (b1, b2, e1, e2, c, tool), title in zip(flat, qts, pts, titles):
        chain1 = m_to_mm(np.array([b1, e1, c, tool]))
        chain2 = m_to_mm(np.array([b2, e2, c]))
        ax.plot(chain1[:, 0], chain1[:, 1], "-o", color="tab:blue", ms=3, label="chain 1: links 12, 13 and the tool")
        ax.plot(chain2[:, 0], chain2[:, 1], "-o", color="tab:orange", ms=3, label="chain 2: links 22, 23")
        ax.plot(*m_to_mm(tool), "r*", ms=10, label="tool point")
        base = m_to_mm(np.array([b1, b2]))
        ax.plot(base[:, 0], base[:, 1], "k-", lw=2.5)
        deg = rad_to_deg(qt)
        # Labels point into the mechanism so they never leave the axes.
        for xy, text, ha, dy in ((b1, rf"$\psi_{{11}}$ = {deg[0]:.2f}°", "right", -12), (b2, rf"$\psi_{{21}}$ = {deg[1]:.2f}°", "left", -12),
                                 (e1, rf"$\psi_{{12}}$ = {deg[2]:.2f}°", "left", 0), (e2, rf"$\psi_{{22}}$ = {deg[3]:.2f}°", "right", 0)):
            x, y = m_to_mm(xy)
            ax.annotate(text, (x, y), xytext=(6 if ha == "left" else -6, dy), textcoords="offset points", fontsize=8,
                        ha=ha, va="center")
        ax.set_aspect("equal")
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - 2 * pad, hi[1] + pad)
        ax.grid(alpha=0.3)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    for ax in flat[n:]:
        ax.set_visible(False)
    handles, labels = flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8)
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def ultimate_gain_runs(t, responses, setpoints, gains, kcr, tcr, thesis=None,
                       suptitle="Fig. 42: P-only runs around the ultimate gain"):
    """Fig. 42: per joint, the P-only responses for several proportional gains.

    t (n,) s; responses: per joint an array (n, G) of that joint's angle (rad) for the G
    gains in ``gains[j]`` (N m/rad, motor side); setpoints[j] (rad); kcr, tcr per joint
    (the measured ultimate gain and period); thesis: optional per-joint (Kcr, Tcr).
    """
    fig, axes = _subplots(1, len(responses), figsize=(6.0 * len(responses), 4.6), squeeze=False)
    for j, ax in enumerate(axes[0]):
        q = rad_to_deg(np.asarray(responses[j], float))
        for g, kp in enumerate(gains[j]):
            ratio = rf" ({kp / kcr[j]:.2f} $K_{{cr}}$)" if np.isfinite(kcr[j]) else ""
            ax.plot(t, q[:, g], lw=1.0, label=rf"$K_p$ = {kp:.3g}{ratio}")
        ax.axhline(rad_to_deg(setpoints[j]), color="k", lw=0.6, ls="--", label="set-point")
        found = rf"$K_{{cr}}$ = {kcr[j]:.3g}, $T_{{cr}}$ = {tcr[j]:.3f} s" if np.isfinite(kcr[j]) else "no ultimate gain found"
        title = rf"({'ab'[j]}) joint {('11', '21')[j]}: {found}"
        if thesis is not None:
            title += f"\n(thesis: $K_{{cr}}$ = {thesis[j][0]:g}, $T_{{cr}}$ = {thesis[j][1]:g} s)"
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(JOINT_LABELS[j])
        ax.grid(alpha=0.3)
        _legend_below(ax)
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    return fig


def joint_responses(t, q, setpoint, labels, suptitle):
    """Figs 43/44: one panel per joint, one line per batch member, set-point dashed.

    t (n,) s; q (n, 2) or (n, B, 2) rad; setpoint (2,) or (B, 2) rad; labels: B names.
    """
    q = np.asarray(q, float)
    if q.ndim == 2:
        q = q[:, None, :]
    sp = np.broadcast_to(np.asarray(setpoint, float), q.shape[1:])
    fig, axes = _subplots(1, 2, figsize=(11, 4.4), squeeze=False)
    for j, ax in enumerate(axes[0]):
        for b, label in enumerate(labels):
            ax.plot(t, rad_to_deg(q[:, b, j]), lw=1.1, label=label)
        for s in np.unique(np.round(rad_to_deg(sp[:, j]), 6)):
            ax.axhline(s, color="k", lw=0.6, ls="--", label=f"set-point {s:g}°")
        ax.set_title(f"({'ab'[j]}) joint {('11', '21')[j]}", fontsize=9)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(JOINT_LABELS[j])
        ax.grid(alpha=0.3)
        _legend_below(ax)
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    return fig


def model_vs_rig(t_model, q_model, t_rig, q_rig, setpoint, suptitle, thesis_error_deg=None, readout=None,
                 thesis_label="thesis (real robot)"):
    """Figs 46-51: model simulation (red) and emulated rig (blue) for one set-point.

    Top row: the joint angles (°) with the set-point dashed; bottom row: the error
    set-point - angle (°), zoomed so that the steady-state error shows, with the thesis's
    error (``thesis_error_deg``, 2 values) dotted and the read-out window shaded
    (``readout`` = (t0, t1) s). t_* (n,), q_* (n, 2) rad, setpoint (2,) rad.
    """
    sp = np.asarray(setpoint, float)
    qm, qr = rad_to_deg(np.asarray(q_model, float)), rad_to_deg(np.asarray(q_rig, float))
    spd = rad_to_deg(sp)
    fig, axes = _subplots(2, 2, figsize=(11, 6.2), sharex="col", gridspec_kw={"height_ratios": [3, 2]})
    for j in range(2):
        top, bottom = axes[0, j], axes[1, j]
        top.plot(t_model, qm[:, j], color=_MODEL_COLOR, lw=1.1, label="model simulation (ideal torques)")
        top.plot(t_rig, qr[:, j], color=_RIG_COLOR, lw=1.1, label="emulated rig")
        top.axhline(spd[j], color="k", lw=0.6, ls="--", label=f"set-point {spd[j]:g}°")
        top.set_ylabel(JOINT_LABELS[j])
        top.set_title(f"({'ab'[j]}) joint {('11', '21')[j]}", fontsize=9)
        top.grid(alpha=0.3)
        top.legend(fontsize=7)
        em, er = spd[j] - qm[:, j], spd[j] - qr[:, j]
        bottom.plot(t_model, em, color=_MODEL_COLOR, lw=1.1, label="model")
        bottom.plot(t_rig, er, color=_RIG_COLOR, lw=1.1, label=f"rig (final {er[-1]:+.2f}°)")
        shown = [er[-len(er) // 3:], em[-len(em) // 3:], [0.0]]
        if thesis_error_deg is not None:
            bottom.axhline(thesis_error_deg[j], color="k", lw=1.0, ls=":", label=f"{thesis_label} {thesis_error_deg[j]:+.2f}°")
            shown.append([thesis_error_deg[j]])
        if readout is not None:
            bottom.axvspan(*readout, color="0.85", zorder=0, label="read-out window")
        span = np.concatenate([np.ravel(s) for s in shown])
        lo, hi = float(span.min()), float(span.max())
        pad = max(0.25 * (hi - lo), 0.1)
        bottom.set_ylim(lo - pad, hi + pad)
        bottom.set_ylabel(f"error {_JOINT[j]} (°)")
        bottom.set_xlabel("t (s)")
        bottom.grid(alpha=0.3)
        bottom.legend(fontsize=7)
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    return fig
