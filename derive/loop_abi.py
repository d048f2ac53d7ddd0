"""The interface of the generated closed loop (<variant>_loop.c): one field list.

Every C entry point of the loop takes a few pointers to the structs below instead of dozens
of positional arguments. From this one list are emitted: the C typedefs and a layout
function (``<prefix>_loop_layout``: each struct's size and each field's offset) in
<variant>_loop.c, and the Python declaration beside them (generated/loop_abi.py: ctypes
structures, the functions' signatures, the cffi cdef). The runtime compares the compiled
layout with the declared one when it loads the library, so a field added, removed or
swapped on one side only is a load error, never a silently wrong argument.

Plain data, no SymPy: a field is (name, C type, meaning); C types are ``double``, ``int``,
``long``, ``double[n]`` and pointers to ``double``, ``int``, ``long`` (const when the loop
only reads through them). Arrays behind the pointers are run-major (run r, joint j at
[2 r + j]); logs sample-major ([(i B + r) 2 + j]).
"""
from __future__ import annotations

from .controllers import CONTROLLERS, gain_names, sampled_fields

__all__ = ["STRUCTS", "ENTRY_POINTS", "abi_data", "FULLCOORD_STRUCTS", "FULLCOORD_ENTRY_POINTS", "fullcoord_abi_data"]

#: struct name -> [(field, C type, meaning)]
STRUCTS = {
    "ideal_config": [
        ("p", "const double *", "extended parameter vector"),
        ("assembly", "double", "assembly mode (+1 or -1)"),
        ("tol", "double", "singular_tol"),
        ("gravity_on", "int", "1 when gravity is not zero (the energy guard counts its work)"),
        ("ideal", "int", "1: the ideal PID tau = tau0 + N (kp e + ki z - kd q'); 0: free motion under tau0"),
        ("N", "double", "gear ratio (motor-side gains to joint torque)"),
        ("dt", "double", "step (s)"),
        ("steps", "long", "number of RK4 steps"),
        ("log_every", "long", "log every this many steps (and the last)"),
        ("n_log", "long", "log rows"),
        ("guard", "int", "1: the energy step guard is on"),
        ("energy_atol", "double", "the guard's absolute tolerance (J)"),
        ("energy_rtol", "double", "the guard's relative tolerance"),
    ],
    "ideal_io": [
        ("q0", "const double *", "initial active angles (B x 2, rad)"),
        ("qd0", "const double *", "initial rates (B x 2, rad/s)"),
        ("sp", "const double *", "set-points (B x 2, rad)"),
        ("kp", "const double *", "gains (B x 2, motor side)"),
        ("ki", "const double *", ""),
        ("kd", "const double *", ""),
        ("tau0", "const double *", "constant torque (B x 2, N m)"),
        ("q_log", "double *", "out: n_log x B x 2"),
        ("qd_log", "double *", "out: n_log x B x 2"),
        ("tau_log", "double *", "out: n_log x B x 2"),
        ("status", "int *", "out: per run (FIVEBAR_STATUS_*)"),
        ("failed_at", "long *", "out: per run, the failed step (-1 ok)"),
        ("last_row", "long *", "out: per run, the last log row written while integrating"),
    ],
    "rig_config": [
        ("p", "const double *", "extended parameter vector"),
        ("assembly", "double", "assembly mode"),
        ("stop_margin", "double", "singularity margin of the stops (|sin| below it is a stop)"),
        ("drive", "int", "0 thesis relation, 1 VoltPAQ + DC motor"),
        ("N", "double", "gear ratio"),
        ("ktt", "double", "torque-to-voltage constant (V/(N m))"),
        ("amp_gain", "double", "amplifier gain"),
        ("amp_limit", "double", "amplifier output limit (V)"),
        ("kt", "double", "motor torque constant (N m/A)"),
        ("R", "double", "motor resistance (ohm)"),
        ("rest_rate", "double", "below this rate (rad/s) a joint may stick"),
        ("has_limits", "int", "1 when limits holds joint limits"),
        ("limits", "double[4]", "lo11, hi11, lo21, hi21 (rad)"),
        ("sample_rate", "double", "Hz"),
        ("substeps", "int", "RK4 substeps per sample"),
        ("dac_lsb", "double", "DAC step (V)"),
        ("dac_code_lo", "double", "lowest DAC code"),
        ("dac_code_hi", "double", "highest DAC code"),
        ("cpr", "double", "encoder counts per revolution"),
    ],
    "rig_io": [
        ("q", "double *", "in/out: true angles (B x 2, rad)"),
        ("qd", "double *", "in/out: true rates"),
        ("q_safe", "double *", "in/out: the last pose known clear of the stop (a failed contact returns there)"),
        ("volts", "double *", "in/out: the held DAC output (V)"),
        ("viscous", "const double *", "per run and joint (N m s/rad)"),
        ("coulomb", "const double *", "(N m)"),
        ("stiction", "const double *", "breakaway (N m)"),
        ("reflected", "const double *", "reflected rotor inertia N^2 J_m (kg m^2)"),
        ("zero", "const double *", "encoder zero (rad)"),
        ("stuck", "int *", "in/out: joint stuck"),
        ("stop_hits", "long *", "in/out: per run, stop events"),
    ],
    # The gain and per-sample fields are the registry's (derive/controllers.py): every registered gain, B x 2.
    "controller": [
        ("ctrl", "int", "the registered controller's code: " + ", ".join(f"{c.code} {c.name}" for c in CONTROLLERS)),
        *((g, "const double *", "gains (B x 2)" if i == 0 else "") for i, g in enumerate(gain_names())),
        *sampled_fields(),  # the registry's per-sample inputs (the feed-forward ff, n_ff)
        ("alpha", "double", "PID derivative filter coefficient"),
        ("c_ktt", "double", "the controller's torque-to-voltage constant"),
        ("c_N", "double", "the controller's gear ratio (model-based)"),
        ("v_limit", "double", "output limit (V)"),
        ("ctrl_reflected", "const double *", "the model-based controller's reflected inertia (B x 2)"),
        ("singular_tol", "double", "the model-based controller's singular_tol"),
        ("velocity_alpha", "double", "the velocity estimate's filter coefficient"),
    ],
    "run_log": [
        ("n", "long", "samples"),
        ("n_sp", "long", "set-point rows (row min(k, n_sp - 1) at sample k)"),
        ("sp", "const double *", "set-points (n_sp x B x 2)"),
        ("log_every", "long", "log every this many samples (and the last): runs.log_steps"),
        ("n_log", "long", "log rows (len(log_steps(n, log_every)))"),
        ("q_log", "double *", "out: n_log x B x 2"),
        ("qd_log", "double *", "out"),
        ("u_log", "double *", "out: the DAC's output"),
        ("status", "int *", "out: per run"),
        ("failed_at", "long *", "out: per run (-1 ok)"),
    ],
    # The emulated HIL board's sample (templates/board_step.c.j2, fivebar.runtime.quarc.plant).
    "board_io": [
        ("ao", "const double *", "the analog outputs the card drives (B x 2, V), before the DAC"),
        ("counts", "long *", "out: encoder counts since the start pose (B x 2)"),
    ],
}

#: entry point (after the prefix) -> (return type, [(argument, struct name or C type)])
ENTRY_POINTS = {
    "ideal_run": ("long", [("B", "long"), ("cfg", "ideal_config"), ("io", "ideal_io")]),
    "rig_step": ("void", [("B", "long"), ("cfg", "rig_config"), ("io", "rig_io"), ("n_samples", "long")]),
    "rig_run": ("long", [("B", "long"), ("cfg", "rig_config"), ("io", "rig_io"), ("ctl", "controller"),
                         ("record", "run_log")]),
    "rig_run_lanes": ("long", [("B", "long"), ("cfg", "rig_config"), ("io", "rig_io"), ("ctl", "controller"),
                               ("record", "run_log")]),
    "board_sample": ("long", [("B", "long"), ("cfg", "rig_config"), ("io", "rig_io"), ("board", "board_io"),
                              ("n_samples", "long")]),
}

_SCALARS = {"double", "int", "long"}


def _field(name: str, ctype: str, meaning: str) -> dict:
    if ctype in _SCALARS:
        return {"name": name, "c_decl": f"{ctype} {name}", "local": f"const {ctype} {name}", "ctypes": f"ctypes.c_{ctype}",
                "meaning": meaning}
    if ctype.endswith("]"):
        base, count = ctype[:-1].split("[")
        return {"name": name, "c_decl": f"{base} {name}[{count}]", "local": f"const {base} *{name}",
                "ctypes": f"ctypes.c_{base} * {count}", "meaning": meaning}
    assert ctype.endswith("*"), ctype
    return {"name": name, "c_decl": f"{ctype}{name}", "local": f"{ctype}{name}", "ctypes": "ctypes.c_void_p",
            "meaning": meaning}


def abi_data(prefix: str, struct_list: dict = STRUCTS, entry_points: dict = ENTRY_POINTS) -> dict:
    """Template data: structs (C typedef name, Python class name, fields) and entry points
    (of the reduced loop unless ``struct_list`` and ``entry_points`` name another loop's)."""
    structs = []
    for name, fields in struct_list.items():
        structs.append({"name": name, "c_type": f"{prefix}_{name}_t",
                        "py_name": "".join(part.capitalize() for part in name.split("_")),
                        "fields": [_field(*f) for f in fields]})
    by_name = {s["name"]: s for s in structs}
    entries = []
    for name, (ret, args) in entry_points.items():
        c_args, cdef_args, ctypes_args = [], [], []
        for arg, kind in args:
            if kind in by_name:
                c_args.append(f"const {by_name[kind]['c_type']} *{arg}")
                cdef_args.append("const void *")
                ctypes_args.append("ctypes.c_void_p")
            else:
                c_args.append(f"{kind} {arg}")
                cdef_args.append(kind)
                ctypes_args.append(f"ctypes.c_{kind}")
        entries.append({"name": name, "c_name": f"{prefix}_{name}", "ret": ret, "c_args": ", ".join(c_args),
                        "cdef": f"{ret} {prefix}_{name}({', '.join(cdef_args)});", "ctypes_args": ctypes_args,
                        "ctypes_ret": "None" if ret == "void" else f"ctypes.c_{ret}", "n_args": len(args)})
    n_layout = sum(1 + len(s["fields"]) for s in structs)
    return {"structs": structs, "entries": entries, "n_layout": n_layout,
            "widest_entry": max(e["n_args"] for e in entries)}


# --- the full-coordinate loop (<variant>_fullcoord_loop.c, templates/fullcoord_loop.c.j2) ----------
# Its own structs (a library of its own, generated/fullcoord_abi.py its declaration), the same
# rules: run r's inputs at qt0 + 4 r, qtd0 + 4 r, tab + 2 n_tab r, viscous/coulomb/reflected
# + 2 r; its outputs at log + r n_log LOG_WIDTH, cert + 4 r, crossings + r max_cross.

#: struct name -> [(field, C type, meaning)]
FULLCOORD_STRUCTS = {
    "sim_config": [
        ("n_runs", "long", "independent runs"),
        ("lanes", "int", "1: FIVEBAR_FULL_LANES runs at a time across lanes (the same numbers)"),
        ("rig", "int", "0: tab holds joint torques (N m); 1: the DAC's volts through drive and friction"),
        ("dt", "double", "RK4 step (s)"),
        ("steps", "long", "number of steps"),
        ("log_every", "long", "log every this many steps (and the last)"),
        ("alpha", "double", "Baumgarte gain in the dynamics (1/s; 0 with the projection)"),
        ("beta", "double", "the second Baumgarte gain (1/s)"),
        ("ptol", "double", "projection tolerance on |Phi|_inf (m)"),
        ("vtol", "double", "projection tolerance on |A q~'|_inf (m/s)"),
        ("max_newton", "int", "most projection steps per step and level (else status 7)"),
        ("thesis", "double", "rig drive law: 1 the thesis's relation, 0 amplifier and DC motor"),
        ("N", "double", "rig: gear ratio"),
        ("ktt", "double", "rig: torque-to-voltage constant (V/(N m))"),
        ("amp_gain", "double", "rig: amplifier gain"),
        ("amp_limit", "double", "rig: amplifier output limit (V)"),
        ("kt", "double", "rig: motor torque constant (N m/A)"),
        ("R", "double", "rig: motor resistance (ohm)"),
        ("max_cross", "long", "mode-change instants kept per run"),
    ],
    "sim_io": [
        ("pk", "const double *", "extended parameter vector of the full-coordinate model"),
        ("qt0", "const double *", "initial full coordinates (n_runs x 4, rad)"),
        ("qtd0", "const double *", "initial rates (n_runs x 4, rad/s)"),
        ("tab", "const double *", "per run n_tab samples x 2: torques (N m) or volts (V, rig)"),
        ("n_tab", "long", "samples per run in tab"),
        ("hold", "long", "steps each sample of tab acts (the last one beyond)"),
        ("viscous", "const double *", "rig: per run and joint (N m s/rad); NULL: 0"),
        ("coulomb", "const double *", "rig: (N m); NULL: 0"),
        ("reflected", "const double *", "rig: reflected rotor inertia N^2 J_m (kg m^2); NULL: 0"),
        ("log", "double *", "out: n_runs x n_log x LOG_WIDTH"),
        ("cert", "double *", "out: n_runs x 4 certificates"),
        ("status", "int *", "out: per run"),
        ("failed_at", "long *", "out: per run, the failed step (-1 ok)"),
        ("crossings", "double *", "out: n_runs x max_cross mode-change instants (s)"),
        ("n_cross", "long *", "out: per run, mode changes (may exceed max_cross)"),
    ],
}

#: entry point (after the prefix) -> (return type, [(argument, struct name or C type)])
FULLCOORD_ENTRY_POINTS = {
    "simulate": ("long", [("cfg", "sim_config"), ("io", "sim_io")]),
}


def fullcoord_abi_data(prefix: str) -> dict:
    """Template data of the full-coordinate loop's interface (as :func:`abi_data`)."""
    return abi_data(prefix, FULLCOORD_STRUCTS, FULLCOORD_ENTRY_POINTS)
