"""The viewer page: generated/js/viewer.html with the robot, its kinematics and its runs inlined.

``make regenerate`` renders the page's skeleton (templates/viewer.html.j2: markup, style and
the application script) into ``generated/js/viewer.html`` and the robot's kinematics into
``generated/js/<variant>_kinematics.js``. Here both are read (each checked against
generated/MANIFEST.json) and the data are put in: the description's numbers in SI, the
modes, the joint limits, the rig's stop and the runs (float32, base64). The result is one
self-contained HTML file: no external URL, no server, opens from disk.
"""
from __future__ import annotations

import base64
import html
import json
import os
from importlib import resources
from pathlib import Path

import numpy as np

from ..provenance import verify_generated
from .runs import Run, load_runs, runs_from_trajectory, typical_step

__all__ = ["Viewer", "view", "KINEMATICS_SLOT", "DATA_SLOT", "DATA_FORMAT"]

KINEMATICS_SLOT = "/*@FIVEBAR_KINEMATICS@*/"
DATA_SLOT = "@FIVEBAR_DATA@"
#: Version of the data block the page reads (its script checks it).
DATA_FORMAT = 1


def _generated_text(name: str) -> str:
    if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1":
        verify_generated(name)
    return resources.files("fivebar.generated").joinpath(name).read_text(encoding="utf-8")


def _f32(a) -> str:
    """An array as base64 of little-endian float32 (the page decodes it into a Float32Array)."""
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def _limits(robot):
    """The joint ranges the rig stops at: the description's [limits], else the emulated board's."""
    limits = robot.parameters.joint_limits
    if limits is not None:
        return [list(map(float, limits[0])), list(map(float, limits[1]))], "the description's [limits]"
    from fivebar.contract import ASSUMED_JOINT_LIMITS
    return [list(map(float, r)) for r in ASSUMED_JOINT_LIMITS], "the emulated board's stops (no [limits] in the description)"


def _run_data(run: Run) -> dict:
    d = {"name": run.name, "source": run.source, "kind": run.kind, "n": int(len(run.t)),
         "t0": float(run.t[0]), "duration": run.duration, "step": typical_step(run.t),
         "t": _f32(run.t - run.t[0]), "q": _f32(run.q), "notes": list(run.notes)}
    if run.qt is not None:
        d["qt"] = _f32(run.qt)
    if run.kind == "drawing":
        err = np.hypot(*(run.traced - run.target).T)
        d.update(target=_f32(run.target), traced=_f32(run.traced), pen=base64.b64encode(
            np.asarray(run.pen, np.uint8).tobytes()).decode("ascii"), error=_f32(err),
            max_error=float(err[run.pen > 0].max()) if np.any(run.pen > 0) else float(err.max()))
    return d


def page_data(robot, runs) -> dict:
    """The page's data block (plain JSON) for ``robot`` and a list of :class:`Run`."""
    from fivebar.contract import STOP_MARGIN
    P = robot.parameters
    limits, limits_source = _limits(robot)
    return {
        "format": DATA_FORMAT,
        "robot": {
            "name": P.name, "source": P.source_path or "embedded Quanser 2-DOF description", "variant": robot.model,
            "parameters": P.vector(), "assembly": robot.assembly, "working_mode": list(robot.working_mode),
            "singular_tol": robot.singular_tol, "stop_margin": STOP_MARGIN,
            "joint_limits": limits, "joint_limits_source": limits_source,
            "calibration_pose": list(map(float, P.calibration_pose)), "sample_rate": float(P.sample_rate),
            "lengths": {k: float(getattr(P, k)) for k in ("a11", "a12", "a13", "a21", "a22", "a23", "b")},
        },
        "runs": [_run_data(r) for r in runs],
    }


def _json_for_script(data) -> str:
    # Inside <script type="application/json">: no "</" may appear (it could close the tag).
    return json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


class Viewer:
    """A viewer page for one robot and its runs: ``save(path)``, ``html``, and inline display
    in Jupyter (``_repr_html_``: the page in an iframe)."""

    def __init__(self, robot, runs=(), title: str | None = None):
        self.robot = robot
        self.runs: list[Run] = []
        for r in runs:
            self.add(r)
        self.title = title or f"fivebar viewer: {robot.parameters.name}"

    def add(self, run, name: str | None = None) -> "Viewer":
        """Add a run: a path (see :mod:`fivebar.runtime.viewer.runs`), a Trajectory or a Run."""
        if isinstance(run, Run):
            self.runs.append(run)
        elif isinstance(run, (str, os.PathLike)):
            self.runs.extend(load_runs(run, self.robot))
        elif hasattr(run, "t") and hasattr(run, "q"):
            self.runs.extend(runs_from_trajectory(run, name or f"run {len(self.runs) + 1}"))
        else:
            raise TypeError(f"a run is a file path, a Trajectory or a viewer Run, got {type(run).__name__}")
        return self

    @property
    def html(self) -> str:
        """The whole page (one self-contained HTML document)."""
        page = _generated_text("js/viewer.html")
        kin = _generated_text(f"js/{self.robot.model}_kinematics.js")
        if KINEMATICS_SLOT not in page or DATA_SLOT not in page:
            raise RuntimeError("generated/js/viewer.html has no slot for the kinematics or the data")
        if "</script" in kin.lower():
            raise RuntimeError("the generated kinematics contain '</script' and cannot be inlined")
        data = page_data(self.robot, self.runs)
        data["title"] = self.title
        # str.replace with plain strings: nothing in the data is read as a pattern.
        return (page.replace("@FIVEBAR_TITLE@", html.escape(self.title), 1)
                .replace(KINEMATICS_SLOT, kin, 1)
                .replace(DATA_SLOT, _json_for_script(data), 1))

    def save(self, path) -> Path:
        """Write the page to ``path`` (returns it)."""
        path = Path(path)
        path.write_text(self.html, encoding="utf-8")
        return path

    def _repr_html_(self) -> str:
        doc = html.escape(self.html, quote=True)
        return (f'<iframe srcdoc="{doc}" style="width:100%;height:780px;border:1px solid #ccc" '
                f'title="{html.escape(self.title)}"></iframe>')

    def __repr__(self) -> str:
        return f"Viewer({self.robot.parameters.name!r}, runs={[r.name for r in self.runs]})"


def view(robot, runs=(), title: str | None = None) -> Viewer:
    """A :class:`Viewer` of ``robot`` with ``runs`` (paths, Trajectories or Runs)."""
    return Viewer(robot, runs, title)
