"""Figures of a drawing (millimetres): the still (drawing.png) and the animation (drawing.gif).

The still shows the usable workspace (shaded), the drawing, the traced path (pen down
solid, travel moves dashed) and the mechanism at its start pose; the animation is the
kinematic preview of the thesis's fig. 41: the five-bar drawing it, links from the full
coordinates of the traced (or planned) joint angles.
"""
from __future__ import annotations

import numpy as np

from ..units import m_to_mm

__all__ = ["mechanism_points", "save_still", "save_animation", "terminal_sketch"]


def mechanism_points(robot, q) -> np.ndarray:
    """(..., 2) active angles -> (..., 6, 2) m: base 11, elbow 11, closure, tool, closure, elbow 21, base 21
    minus the repeated closure: [base1, elbow1, tool, closure, elbow2, base2]."""
    P = robot.parameters
    qt = robot.full_coordinates(q)
    p11, p21, p12, p22 = (qt[..., i] for i in range(4))
    b1 = np.stack([np.full_like(p11, P.a11), np.zeros_like(p11)], -1)
    b2 = np.stack([np.full_like(p11, P.a21), np.zeros_like(p11)], -1)
    e1 = b1 + P.a12 * np.stack([np.cos(p11), np.sin(p11)], -1)
    e2 = b2 + P.a22 * np.stack([np.cos(p21), np.sin(p21)], -1)
    c = e1 + P.a13 * np.stack([np.cos(p11 + p12), np.sin(p11 + p12)], -1)
    tool = c + P.b * np.stack([np.cos(p11 + p12), np.sin(p11 + p12)], -1)
    return np.stack([b1, e1, tool, c, e2, b2], -2)


def _workspace(ax, robot, strokes_m, min_conditioning):
    from .fit import workspace_grid
    xs, ys, ok = workspace_grid(robot, 2e-3, min_conditioning,
                                start_xy=robot.tool_position(robot.parameters.calibration_pose))
    ax.contourf(m_to_mm(xs), m_to_mm(ys), ok.astype(float), levels=[0.5, 1.5], colors=["#e8f0e0"])
    ax.contour(m_to_mm(xs), m_to_mm(ys), ok.astype(float), levels=[0.5], colors=["#9bb88a"], linewidths=0.8)


def _draw_mechanism(ax, pts, **kw):
    pts = m_to_mm(pts)
    ax.plot(pts[[0, 1, 2], 0], pts[[0, 1, 2], 1], "-o", color=kw.get("color", "0.3"), lw=2, ms=3)
    ax.plot(pts[[3, 4, 5], 0], pts[[3, 4, 5], 1], "-o", color=kw.get("color", "0.3"), lw=2, ms=3)


def save_still(path, robot, strokes_m, plan, traced_xy, min_conditioning, title=""):
    """drawing.png: workspace, drawing, traced path and the start pose, in mm."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.2), dpi=100)
    tr = m_to_mm(np.asarray(traced_xy))
    pen = plan.pen[:len(tr)]
    down = np.where(pen == 1, tr[:, 1], np.nan)
    up = np.where(pen == 0, tr[:, 1], np.nan)
    for n, ax in enumerate(axes):
        _workspace(ax, robot, strokes_m, min_conditioning)
        for i, s in enumerate(strokes_m):
            s = m_to_mm(s)
            ax.plot(s[:, 0], s[:, 1], color="k", lw=2.5 if n == 0 else 4, alpha=0.3, label="drawing" if i == 0 else None)
        ax.plot(tr[:, 0], down, color="tab:red", lw=0.9, label="traced (pen down)")
        ax.plot(tr[:, 0], up, color="tab:blue", lw=0.7, ls="--", label="traced travel (pen up)")
        if n == 0:
            _draw_mechanism(ax, mechanism_points(robot, plan.q[0]))
            ax.set_title("usable workspace, drawing, start pose", fontsize=9)
            ax.legend(loc="lower left", fontsize=7)
        else:
            allp = m_to_mm(np.concatenate(strokes_m))
            lo, hi = allp.min(0), allp.max(0)
            pad = 0.08 * (hi - lo).max() + 1.0
            ax.set_xlim(lo[0] - pad, hi[0] + pad)
            ax.set_ylim(lo[1] - pad, hi[1] + pad)
            ax.set_title(title, fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def save_animation(path, robot, strokes_m, plan, q_traced, frames=60, fps=12):
    """drawing.gif: the mechanism drawing it (``frames`` frames over the whole run).

    The static part (the drawing, axes, labels) is rendered once by matplotlib; each frame
    adds the ink drawn so far (accumulated on one image) and the links, drawn with PIL in
    the axes' pixel coordinates: a frame costs milliseconds, not a matplotlib redraw."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image, ImageDraw
    q_traced = np.asarray(q_traced)
    idx = np.unique(np.linspace(0, len(q_traced) - 1, frames).astype(int))
    mech = mechanism_points(robot, q_traced[idx])
    tool = m_to_mm(robot.tool_position(q_traced))
    fig, ax = plt.subplots(figsize=(5.5, 4.2), dpi=80)
    for s in strokes_m:
        s = m_to_mm(s)
        ax.plot(s[:, 0], s[:, 1], color="k", lw=2, alpha=0.25)
    allp = np.concatenate([m_to_mm(mech.reshape(-1, 2)), tool])
    lo, hi = allp.min(0) - 10, allp.max(0) + 10
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("kinematic preview (fig. 41)", fontsize=9)
    fig.tight_layout()
    fig.canvas.draw()
    background = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    height = background.shape[0]

    def pixels(xy_mm):
        d = ax.transData.transform(xy_mm)
        return np.stack([d[:, 0], height - d[:, 1]], -1)

    tool_px = pixels(tool)
    mech_px = pixels(m_to_mm(mech.reshape(-1, 2))).reshape(mech.shape)
    plt.close(fig)
    pen = plan.pen[:len(tool)]
    ink = Image.fromarray(background)
    ink_draw = ImageDraw.Draw(ink)
    images = []
    done = 0
    for f, k in enumerate(idx):
        # The ink between the last frame and this one, pen-down runs only.
        seg = np.arange(done, k)
        down = seg[(pen[seg] == 1) & (pen[np.minimum(seg + 1, len(pen) - 1)] == 1)]
        if len(down):
            breaks = np.flatnonzero(np.diff(down) > 1) + 1
            for run in np.split(down, breaks):
                pts = tool_px[np.append(run, run[-1] + 1)]
                ink_draw.line([tuple(p) for p in pts], fill=(214, 39, 40), width=1)
        done = max(done, int(k))
        frame = ink.copy()
        d = ImageDraw.Draw(frame)
        p = mech_px[f]
        for chain in ((0, 1, 2), (3, 4, 5)):
            pts = [tuple(p[i]) for i in chain]
            d.line(pts, fill=(77, 77, 77), width=3)
            for x, y in pts:
                d.ellipse([x - 2.5, y - 2.5, x + 2.5, y + 2.5], fill=(77, 77, 77))
        images.append(frame.convert("P", palette=Image.ADAPTIVE, colors=64))
    images[0].save(str(path), save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)


def terminal_sketch(strokes_m, plan=None, width=72, height=None) -> str:
    """The planned drawing as Unicode braille (2 x 4 dots a character), ``width`` characters
    wide, for the terminal: strokes as dots, travel moves left out."""
    allp = np.concatenate(strokes_m)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    span = np.maximum(hi - lo, 1e-12)
    W = 2 * width
    # Terminal cells are about twice as tall as wide: 4 dots down per 2 across keeps the aspect.
    H = height * 4 if height else max(4, int(round(W * span[1] / span[0])) if span[0] > 0 else 40)
    H = min(H, 4 * 24)
    k = min((W - 1) / span[0] if span[0] > 0 else np.inf, (H - 1) / span[1] if span[1] > 0 else np.inf)
    from .fit import densify
    grid = np.zeros((H, W), bool)
    for s in strokes_m:
        d = densify(s, 0.5 / k)
        c = np.clip(np.round((d[:, 0] - lo[0]) * k).astype(int), 0, W - 1)
        r = np.clip(H - 1 - np.round((d[:, 1] - lo[1]) * k).astype(int), 0, H - 1)
        grid[r, c] = True
    bits = ((0, 0, 0x01), (1, 0, 0x02), (2, 0, 0x04), (0, 1, 0x08), (1, 1, 0x10), (2, 1, 0x20), (3, 0, 0x40),
            (3, 1, 0x80))
    rows = []
    for r0 in range(0, H, 4):
        line = []
        for c0 in range(0, W, 2):
            code = 0
            for dr, dc, b in bits:
                if r0 + dr < H and c0 + dc < W and grid[r0 + dr, c0 + dc]:
                    code |= b
            line.append(chr(0x2800 + code))
        rows.append("".join(line).rstrip("\u2800"))
    return "\n".join(rows)
