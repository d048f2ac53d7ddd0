"""The rig's substep written once (derive/rig_laws.py): the NumPy rig, the scalar C loop and the
lane C loop run the same program, and none of them carries its own sticking, stops or stages."""
from pathlib import Path

import numpy as np
import pytest

import fivebar
from fivebar.generated import laws
from fivebar.runtime.control import PID
from fivebar.runtime.engine import CRigEngine
from fivebar.runtime.experiment import run_on_rig
from fivebar.runtime.rig import Rig

ROOT = Path(fivebar.__file__).resolve().parent
#: Words of the rig's laws that only the program may spell out (derive/laws.py prints them).
LAW_WORDS = ("need", "_law_drive_torque(", "_law_friction_torque(", "lim_lo", "only1", "CROSSED", "STIC")


def _source(rel: str) -> str:
    for base in (ROOT, ROOT.parent):
        if (base / rel).is_file():
            return (base / rel).read_text()
    raise FileNotFoundError(rel)


def test_the_rig_laws_are_written_only_in_the_derivation():
    """rig.py and the loop template keep the skeleton (samples, substeps, skips, layout) and call
    the printed program; the sticking, stop and drive arithmetic is nowhere else."""
    template = _source("templates/loop.c.j2")
    rig = _source("runtime/rig.py")
    for word in LAW_WORDS:
        assert word not in template, word
    for word in ("friction_torque(", "np.clip(self.q", "need =", "q_new", "rk4_combine("):
        assert word not in rig, word
    for block in ("slow", "stick", "nostick", "rk4", "contact"):
        assert f"laws.rig_{block}(" in rig
        assert f"{{{{ prefix }}}}_rig_{block}(" in template and f"{{{{ prefix }}}}_rig_{block}_lanes(" in template
    assert laws.RIG_BLOCKS == ("slow", "stick", "nostick", "rk4", "contact")
    loop = _source("generated/physical_loop.c")
    # Each block printed twice in C (one run, the lanes), from the one program.
    for block in laws.RIG_BLOCKS:
        assert loop.count(f"void fivebar_physical_rig_{block}(") == 1
        assert loop.count(f"void fivebar_physical_rig_{block}_lanes(") == 1


def _rigs(robot, lanes: bool):
    # 11 runs: a short last group of lanes; breakaway torques high enough that joints stick.
    stiction = np.linspace(0.0, 0.06, 11)[:, None] * [1.0, 1.3]
    rig = Rig(robot, batch=(11,), substeps=4, engine="c", stiction=stiction, coulomb=0.5 * stiction)
    rig._engine.lanes = lanes
    return rig


def test_lanes_and_one_run_at_a_time_agree_with_sticking_and_stops(robot):
    """The lane print and the scalar print of the program: the same runs, the same stops and
    sticking. Set-points across the workspace drive some runs into the singularity stop."""
    sp = np.radians(np.stack([np.linspace(60, 175, 11), np.linspace(120, 5, 11)], axis=-1))
    kp = np.linspace(0.2, 2.5, 11)[:, None] * [1.0, 1.0]
    out = {}
    for lanes in (True, False):
        rig = _rigs(robot, lanes)
        pid = PID(kp, 0.5 * kp, 0.02 * kp, dt=1.0 / rig.sample_rate)
        traj = run_on_rig(rig, pid, sp, 0.4)
        out[lanes] = (traj, rig.stop_hits.copy(), rig.stuck.copy())
    (a, hits_a, stuck_a), (b, hits_b, stuck_b) = out[True], out[False]
    # Equal but for rounding: the fused multiply-adds the compiler places differently in the lane
    # loops and the scalar block, and the scalar block's RK4 stages taking sin and cos by rotation
    # from the substep's start (sincos_step, within 1.6e-16 of sin/cos). Runs sliding along the
    # singularity stop carry that rounding for 0.4 s: 1.6e-12 rad measured with FMA alone,
    # 1.4e-11 rad with the rotation too.
    assert np.abs(a.q - b.q).max() <= 1e-10 and np.abs(a.u - b.u).max() <= 1e-10
    assert np.array_equal(hits_a, hits_b) and np.array_equal(stuck_a, stuck_b)
    assert hits_a.max() > 0  # the stop was met
    assert stuck_a.any() or np.any(np.all(a.qd[-50:] == 0.0, axis=0))  # and joints stuck


def test_the_numpy_rig_runs_the_same_program_as_the_c_loop(robot):
    """Rig.step in NumPy (generated/laws.py rig_*) against the C loop on a short run with
    sticking, a stop and joint limits (the stops of the description and the singularity)."""
    states = []
    for engine in ("numpy", "c"):
        rig = Rig(robot, batch=(3,), substeps=3, engine=engine, stiction=[[0.0, 0.0], [0.03, 0.03], [0.08, 0.08]],
                  coulomb=[[0.0, 0.0], [0.01, 0.01], [0.01, 0.01]])
        rig.joint_limits = np.radians([[100.0, 160.0], [10.0, 80.0]])
        for k in range(250):
            rig.write_volts(np.array([[8.0, -6.0], [0.3, 0.2], [-8.0, 8.0]]) * (1.0 if k < 180 else np.cos(k / 10.0)))
            rig.step()
        states.append((rig.q.copy(), rig.qd.copy(), rig.stop_hits.copy(), rig.stuck.copy()))
    (q1, v1, h1, s1), (q2, v2, h2, s2) = states
    assert np.abs(q1 - q2).max() <= 1e-9 and np.abs(v1 - v2).max() <= 1e-7
    assert np.array_equal(h1, h2) and np.array_equal(s1, s2)
    assert h1.max() > 0
    lo, hi = np.radians([100.0, 10.0]), np.radians([160.0, 80.0])
    assert np.all(q1 >= lo - 1e-12) and np.all(q1 <= hi + 1e-12)


@pytest.mark.parametrize("block", ["slow", "stick", "nostick", "rk4", "contact"])
def test_each_block_is_printed_branch_free_for_the_lanes(block):
    """The lane print has no if: selects only (what lets the compiler vectorise it)."""
    loop = _source("generated/thesis_loop.c")
    start = loop.index(f"void fivebar_thesis_rig_{block}_lanes(")
    body = loop[start:loop.index("\n}\n", start)]
    assert " if (" not in body and "?" in body or block == "nostick"
    assert CRigEngine.lanes is True


@pytest.mark.parametrize("engine, lanes", [("numpy", False), ("c", False), ("c", True)])
def test_a_decimated_rig_log_keeps_the_rows_of_the_full_one(robot, engine, lanes):
    """run_on_rig(log_every=k): the rows of samples 0, k, 2k, ... and the last of the full log,
    in NumPy, the scalar C loop and the lanes (ideal_pid's log_every rule)."""
    def run(log_every):
        rig = Rig(robot, batch=(3,), engine=engine)
        if rig._engine is not None:
            rig._engine.lanes = lanes
        pid = PID(*(np.full((3, 2), g) for g in (1.7, 5.0, 0.1)), dt=1e-3)
        return run_on_rig(rig, pid, np.radians([[140.0, 40.0], [133.4, 41.7], [120.0, 60.0]]), 0.057,
                          log_every=log_every)
    full, part = run(1), run(10)
    rows = list(range(0, 58, 10)) + [57]
    assert part.q.shape == (len(rows), 3, 2) and np.allclose(part.t, np.array(rows) * 1e-3)
    for name in ("q", "qd", "u"):
        assert np.array_equal(getattr(part, name), getattr(full, name)[rows]), name


def test_run_size_accounts_for_the_decimation(robot):
    from fivebar.runtime import validation
    from fivebar.runtime.errors import RunTooLargeError
    rig = Rig(robot, batch=(1000,), engine="numpy")
    pid = PID(np.ones((1000, 2)), np.zeros((1000, 2)), np.zeros((1000, 2)), dt=1e-3)
    sp = np.full((1000, 2), 2.0)
    budget = validation.run_bytes(10_001, (1000,), 4)
    saved = validation.MEMORY_BUDGET
    validation.MEMORY_BUDGET = int(budget * 0.5)
    try:
        with pytest.raises(RunTooLargeError, match=r"log_every >= 3 fits"):
            validation.rig_run_arguments(rig, pid, sp, 10.0, 50.0, 1)
        validation.rig_run_arguments(rig, pid, sp, 10.0, 50.0, 4)  # 2501 rows fit
    finally:
        validation.MEMORY_BUDGET = saved


def test_the_readme_states_the_measured_counts():
    """README's #15 figures: the widest loop entry point (from the one field list) and the lane
    loops vectorised (bench/lane_vectorisation.json), not typed by hand."""
    import json
    import re

    from fivebar.generated import loop_abi
    readme = _source("README.md")
    widest = max(len(args) for _, args in loop_abi.ENTRY_POINTS.values())
    assert re.search(rf"Widest loop entry point: {widest} arguments", readme)
    record = json.loads((ROOT.parent / "bench" / "lane_vectorisation.json").read_text()) \
        if (ROOT.parent / "bench" / "lane_vectorisation.json").is_file() else None
    if record is None:
        pytest.skip("bench/ is not installed with the package")
    after, before = record["after"], record["before"]
    assert after["vectorised"] == sum(r["vectorised"] for r in after["loops"])
    assert (f"{after['vectorised']} of {after['lane_loops']}\n  lane loops vectorised, was "
            f"{before['vectorised']} of {before['lane_loops']}") in readme


def test_the_rk4_stage_order_is_written_once():
    """The ideal loop (simulate.integrate and the C ideal_run) and the rig's substep evaluate
    their stages from derive/laws.py's RK4_NODES through rk4_stage / the node table; none
    spells a stage point (q + dt / 2 qd, ...) of its own."""
    template = _source("templates/loop.c.j2")
    simulate = _source("runtime/simulate.py")
    for text in (template, simulate, _source("derive/rig_laws.py")):
        assert "dt / 2" not in text and "h / 2" not in text
    assert "laws.RK4_NODES" in simulate and simulate.count("laws.rk4_stage(") == 3
    assert "{{ rk4_nodes" in template and template.count("_law_rk4_stage(") == 3
    assert "RK4_NODES" in _source("derive/rig_laws.py")
    assert laws.RK4_NODES == (0.0, 0.5, 0.5, 1.0)
    loop = _source("generated/physical_loop.c")
    assert all(f"Stage {i + 1}, node {c!r}." in loop for i, c in enumerate(laws.RK4_NODES) if i)
