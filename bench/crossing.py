"""The full-coordinate simulation (issue 18): speed, and the record behind docs/singularity.md.

    python bench/crossing.py                       # the speed benchmark alone, JSON to stdout
    python bench/crossing.py --record docs/singularity.json [--figure docs/singularity_crossing.png]

:func:`bench_crossing` (registered in bench/run.py as ``crossing``): the free five-bar under
gravity from (120, 60) deg at (1, -0.5) rad/s -- it crosses the parallel singularity and
changes assembly mode again and again -- in the generated C loop, 3 s at 0.1 ms steps, one
run and a batch of 64 across the lanes [both >= 100x real time per run], the same batch one
run after the other, beside the NumPy reference.

``--record`` writes what docs/singularity.md quotes (``make singularity-doc``): the
certificates of the issue's case (0.3 s), the energy drift against the step, the instant
of the mode change, the agreement with Pinocchio (when installed), the crossing planner's
plans (feasible and refused) checked in the simulator and tracked on the emulated rig
without its stops; ``--figure`` the crossing drawn.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

TARGET_REAL_TIME = 100.0
Q0_DEG = (120.0, 60.0)
QD0 = (1.0, -0.5)
GRAVITY = (0.0, -9.81)


def _best_of(fn, repeat: int, clock=time.perf_counter) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = clock()
        fn()
        best = min(best, clock() - t)
    return best


def bench_crossing() -> dict:
    """Real-time factor of the generated full-coordinate loop (3 s at 0.1 ms), one run and 64."""
    from fivebar.runtime import Robot
    from fivebar.runtime.fullcoord import lane_width, simulate_full

    robot = Robot.default(backend="c", gravity=GRAVITY)
    q0 = np.radians(Q0_DEG)
    duration, dt = 3.0, 1e-4
    steps = int(round(duration / dt))
    result = {"duration_s": duration, "step_ms": dt * 1e3, "target_real_time": TARGET_REAL_TIME,
              "load_average_before": round(os.getloadavg()[0], 2)}
    first = simulate_full(robot, q0, QD0, dt=dt, steps=steps, log_every=10, engine="c")  # compiles once
    result["mode_changes_in_run"] = int(len(first.mode_changes[0]))
    result["certificates_3s"] = {k: float(v) for k, v in first.certificates.items()}
    result["lanes"] = lane_width(robot.model)
    for batch, lanes, tag in ((1, True, "1"), (64, True, "64"), (64, False, "64_serial")):
        starts = q0 + np.zeros((batch, 2)) + np.linspace(0.0, 0.05, batch)[:, None] * [1.0, -1.0]

        def run(s=starts, lanes=lanes, batch=batch):
            simulate_full(robot, s if batch > 1 else q0, QD0, dt=dt, steps=steps, log_every=10, engine="c", lanes=lanes)

        repeat = 9 if batch == 1 else 3  # one run takes tens of ms: more tries against a busy machine
        wall = _best_of(run, repeat)
        cpu = _best_of(run, repeat, time.process_time)
        result[f"wall_s_{tag}"] = round(wall, 4)
        result[f"real_time_per_run_{tag}"] = round(duration * batch / wall, 1)
        # On a loaded machine the process's CPU time says what the loop costs when it runs.
        result[f"cpu_s_{tag}"] = round(cpu, 4)
        result[f"real_time_per_run_{tag}_cpu"] = round(duration * batch / max(cpu, 1e-9), 1)
    short = 300
    wall_np = _best_of(lambda: simulate_full(robot, q0, QD0, dt=dt, steps=short, log_every=10, engine="numpy"), 1)
    result["numpy_reference_real_time"] = round(short * dt / wall_np, 3)
    result["load_average_after"] = round(os.getloadavg()[0], 2)
    result["ok"] = min(result["real_time_per_run_1"], result["real_time_per_run_64"]) >= TARGET_REAL_TIME
    return result


def record(figure: Path | None = None) -> dict:
    """Everything docs/singularity.md quotes, measured now."""
    from fivebar.runtime import Robot
    from fivebar.runtime.fullcoord import simulate_full

    robot = Robot.default(backend="c", gravity=GRAVITY)
    q0 = np.radians(Q0_DEG)
    out = {"case": {"gravity_m_s2": list(GRAVITY), "q0_deg": list(Q0_DEG), "qd0_rad_s": list(QD0), "duration_s": 0.3}}
    per_dt = []
    for dt in (1e-4, 5e-5, 2.5e-5, 1e-5):
        steps = int(round(0.3 / dt))
        t = time.perf_counter()
        run = simulate_full(robot, q0, QD0, dt=dt, steps=steps, log_every=max(1, steps // 3000), engine="c")
        wall = time.perf_counter() - t
        per_dt.append({"dt_s": dt, "wall_s": round(wall, 4), "mode_changes_s": [float(x) for x in run.mode_changes[0]],
                       **{k: float(v) for k, v in run.certificates.items()}})
        if dt == 1e-5:
            case = run
    out["per_step"] = per_dt
    out["case"]["mode_change_s"] = float(case.mode_changes[0][0])
    out["case"]["kinetic_max_J"] = float(np.max(case.kinetic))
    out["case"]["rate_max_rad_s"] = float(np.max(np.abs(case.qtd)))
    out["case"]["closure_force_max_N"] = float(np.max(np.abs(case.lam)))
    out["pinocchio"] = _pinocchio_agreement(robot, case)
    out["speed"] = bench_crossing()
    out["planner"] = _planner_record(robot)
    out["machine"] = {"cores": os.cpu_count(), "load_average": round(os.getloadavg()[0], 2),
                      "python": platform.python_version(), "platform": platform.platform()}
    if figure is not None:
        _figure(robot, case, figure)
        out["figure"] = figure.name
    return out


def _pinocchio_agreement(robot, case) -> dict:
    """Pinocchio's constrained dynamics, integrated by DOP853, against the record's run."""
    try:
        import pinocchio as pin
    except ImportError:
        return {"skipped": "pinocchio not installed (pip install -e '.[peers]')"}
    from scipy.integrate import solve_ivp
    from pinocchio_peer import build  # the same Pinocchio five-bar as the perf peer
    accel = build(robot.parameters)
    tau = np.zeros(2)

    def rhs(t, y):
        return np.concatenate([y[4:], accel(y[:4], y[4:], tau)])

    every = max(1, len(case.t) // 300)
    sol = solve_ivp(rhs, (0.0, case.t[-1]), np.concatenate([case.qt[0], case.qtd[0]]), method="DOP853",
                    rtol=1e-12, atol=1e-13, t_eval=case.t[::every])
    return {"version": pin.__version__, "integrator": "scipy DOP853, rtol 1e-12, atol 1e-13",
            "max_difference_rad": float(np.max(np.abs(sol.y[:4].T - case.qt[::every]))), "evaluations": int(sol.nfev)}


def _planner_record(robot) -> dict:
    from fivebar.runtime.crossing import plan_crossing_record
    return plan_crossing_record(robot)


def _figure(robot, case, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    from fivebar.runtime import Robot
    from fivebar.runtime.crossing import UnboundedTorqueError, check_crossing, plan_crossing, quintic
    from fivebar.runtime.crossing.figure import crossing_figure
    from fivebar.runtime.crossing.record import issue_singular_configuration
    horizontal = Robot.default(backend="c")
    plan = plan_crossing(horizontal, issue_singular_configuration(robot), half_length=0.01)
    try:
        check_crossing(horizontal, plan.path, quintic(plan.duration))
        refused = None
    except UnboundedTorqueError as exc:
        refused = exc
    fig = crossing_figure(robot, case, plan, refused)
    fig.savefig(path, dpi=100)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--record", type=Path, help="write the docs record (JSON) here")
    parser.add_argument("--figure", type=Path, help="and the crossing figure (PNG) here")
    args = parser.parse_args(argv)
    if args.record is None:
        print(json.dumps(bench_crossing(), indent=2))
        return 0
    print("recording the crossing (about a minute) ...", file=sys.stderr, flush=True)
    data = record(args.figure)
    data["generated_by"] = "make singularity-doc (python bench/crossing.py --record ...): do not edit"
    args.record.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {args.record}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
