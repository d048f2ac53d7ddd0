"""The contract between the derivation, the generated code and the runtime: one definition.

Light on purpose (no NumPy, no SymPy): ``derive/`` reads it to emit the generated modules,
``runtime/`` reads it (directly or through the generated modules, which carry the same
values) to interpret what the generated code returns. It is one of the inputs the
generated files are hashed from (:mod:`fivebar.provenance`), so editing it marks them stale.
"""
from __future__ import annotations

import math

__all__ = ["PARAMETER_ORDER", "STATUS", "MODEL_STATUS", "RUN_STATUS", "STATUS_TEXT", "DEFAULT_SINGULAR_TOL", "SINGULAR_TOL_MIN", "ASSUMED_JOINT_LIMITS", "STOP_MARGIN"]

#: Order of the physical parameter vector handed to the generated code (eq 5.31's links,
#: chain 1 then chain 2, then the tool offset b, masses, centres of mass, inertias, gravity).
PARAMETER_ORDER = (
    "a11", "a12", "a13", "a21", "a22", "a23", "b",
    "m12", "m13", "m22", "m23",
    "a12g", "a13g", "a22g", "a23g",
    "I12", "I13", "I22", "I23",
    "gx", "gy",
)

#: Status of one evaluated state, as every generated model function returns it (0 is ok).
MODEL_STATUS = {"ok": 0, "no_closure": 1, "singular": 2, "unreachable": 3, "nonfinite": 4}

#: Further statuses of one simulated run (the closed loops, NumPy and C).
RUN_STATUS = {
    "step_rejected": 5,      # the energy step guard refused an RK4 step
    "torque_error": 6,       # the torque (controller) could not be computed: a callable raised, or a model-based
                             # controller's model failed at the measured pose
}

#: Every status code by name.
STATUS = {**MODEL_STATUS, **RUN_STATUS}

#: What each code means, for messages and generated comments.
STATUS_TEXT = {
    0: "ok", 1: "no closure", 2: "singular", 3: "unreachable", 4: "non-finite",
    5: "step rejected by the energy guard", 6: "controller failure",
}

#: |sin| of the angle between links 13 and 23 below which a configuration counts as
#: singular (type II) by default (Robot's ``singular_tol``).
DEFAULT_SINGULAR_TOL = 1e-4
#: The smallest singular_tol accepted (every backend, MATLAB included): below it the model's
#: rounding error near the singularity (growing as 1/sin^2) makes the C and NumPy engines disagree.
SINGULAR_TOL_MIN = 1e-5

#: Joint ranges (rad) the emulated board's rig uses when the description gives none: each
#: proximal link stays on the workspace side of the base line. An assumption from link
#: interference -- the thesis prints no joint ranges (docs/hil.md). Read by the board, the
#: drawing planner and the viewer.
ASSUMED_JOINT_LIMITS = ((0.0, math.pi), (0.0, math.pi))
#: |sin(angle between links 13 and 23)| at which the emulated mechanism meets its stop (the
#: rig's default; read by the viewer too). The thesis's poses have 0.56 (90 deg, 90 deg) to
#: 0.99 (120 deg, 60 deg).
STOP_MARGIN = 0.05
