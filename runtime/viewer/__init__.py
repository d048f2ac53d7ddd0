"""The browser viewer: one self-contained HTML page of a robot and its runs.

    from fivebar.runtime import Robot
    from fivebar.runtime.viewer import view
    page = view(Robot.default(), runs=["out/demo/rig_horizontal_thesis.csv", "out/demo/drawing/trace.csv"])
    page.save("view.html")          # or display `page` in Jupyter (robot.view(...) does the same)

The page's kinematics are generated (generated/js/<variant>_kinematics.js, from the same
derivation as the NumPy, C and MATLAB code); the page's skeleton is generated/js/viewer.html.
No server, no network: everything is inlined. See docs/viewer.md.
"""
from .page import DATA_FORMAT, Viewer, view
from .runs import Run, RunFormatError, load_runs, runs_from_trajectory

__all__ = ["Viewer", "view", "Run", "RunFormatError", "load_runs", "runs_from_trajectory", "DATA_FORMAT"]
