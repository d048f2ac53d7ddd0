"""Batches split over threads (runtime/threads.py): lane-aligned groups, identical results
whatever the thread count, a pinned count by FIVEBAR_THREADS."""
import numpy as np
import pytest

from fivebar.runtime import InputError
from fivebar.runtime import backend as bk
from fivebar.runtime.threads import LANE_ALIGN, lane_groups, thread_count


@pytest.mark.parametrize("count", [1, 7, 8, 9, 1000, 8193, 100_001])
@pytest.mark.parametrize("threads", [1, 2, 3, 16])
def test_groups_cover_the_batch_once_on_lane_boundaries(count, threads):
    groups = lane_groups(count, threads, min_per_thread=64)
    assert groups[0][0] == 0 and groups[-1][1] == count
    assert all(a[1] == b[0] for a, b in zip(groups, groups[1:]))
    assert all(s % LANE_ALIGN == 0 and e > s for s, e in groups)
    assert len(groups) <= threads and (len(groups) == 1 or all(e - s >= 8 for s, e in groups))


def test_batch_results_are_identical_whatever_the_thread_count(robot, rng, monkeypatch):
    n = 2 * bk.THREADED_MIN_STATES + 13  # threaded, with a short last lane group
    pts = np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.2, n)])
    q = robot.inverse_kinematics(pts)
    qd, tau = rng.normal(size=q.shape), 0.01 * rng.normal(size=q.shape)
    results = {}
    for threads in ("1", "2", "3"):
        monkeypatch.setenv("FIVEBAR_THREADS", threads)
        results[threads] = robot.forward_dynamics(q, qd, tau)
    assert results["1"].tobytes() == results["2"].tobytes() == results["3"].tobytes()
    # a failed state in the second group is still reported as the first failure
    bad = q.copy()
    bad[n - 5] = np.radians([180.0, 0.0])
    monkeypatch.setenv("FIVEBAR_THREADS", "2")
    from fivebar.runtime import ClosureError
    with pytest.raises(ClosureError) as err:
        robot.forward_dynamics(bad, qd, tau)
    assert str(n - 5) in str(err.value)


def test_thread_count_setting(monkeypatch):
    monkeypatch.setenv("FIVEBAR_THREADS", "3")
    assert thread_count() == 3 and thread_count(1) == 1
    monkeypatch.delenv("FIVEBAR_THREADS")
    assert thread_count() >= 1
    for wrong in ("0", "two", "-1", "1.5"):
        monkeypatch.setenv("FIVEBAR_THREADS", wrong)
        with pytest.raises(InputError, match="FIVEBAR_THREADS"):
            thread_count()


def test_rig_batch_is_identical_whatever_the_thread_count(robot, monkeypatch):
    """A batch of 20 PID runs on the rig (lanes) in groups of runs on 1, 2 and 3 threads."""
    from fivebar.runtime.control import PID
    from fivebar.runtime.experiment import run_on_rig
    from fivebar.runtime.rig import Rig
    from fivebar.runtime.tuning import TABLE13_GAINS
    sps = np.radians([[90, 90], [120, 60], [145, 35], [148, 32], [100, 80]])
    got = {}
    for threads in ("1", "2", "3"):
        monkeypatch.setenv("FIVEBAR_THREADS", threads)
        rig = Rig(robot, batch=(20,), substeps=10)
        traj = run_on_rig(rig, PID(*(np.asarray(g, float) for g in TABLE13_GAINS), dt=1e-3), np.tile(sps, (4, 1)), 0.2)
        got[threads] = b"".join(a.tobytes() for a in (traj.q, traj.qd, traj.u, rig.q, rig.qd, rig.stuck, rig.volts))
    assert got["1"] == got["2"] == got["3"]


def test_a_forked_child_gets_its_own_pool(robot, rng, monkeypatch):
    """The pool's threads do not survive a fork: a child's threaded batch must not wait on them."""
    import os
    if not hasattr(os, "fork"):
        pytest.skip("no fork on this platform")
    monkeypatch.setenv("FIVEBAR_THREADS", "2")
    n = 2 * bk.THREADED_MIN_STATES
    q = robot.inverse_kinematics(np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.2, n)]))
    z = np.zeros_like(q)
    parent = robot.forward_dynamics(q, z, z)  # the pool exists now
    pid = os.fork()
    if pid == 0:  # the child: a threaded batch, then leave at once
        ok = robot.forward_dynamics(q, z, z).tobytes() == parent.tobytes()
        os._exit(0 if ok else 1)
    import time
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            assert os.waitstatus_to_exitcode(status) == 0
            return
        time.sleep(0.05)
    os.kill(pid, 9)
    os.waitpid(pid, 0)
    pytest.fail("the forked child's threaded batch hung on the parent's pool")


def test_run_groups_hands_out_lane_aligned_chunks_once_each_in_order(monkeypatch):
    """More chunks than threads, each computed once, results in chunk order; a worker's
    exception reaches the caller."""
    import threading
    from fivebar.runtime.threads import run_groups
    monkeypatch.setenv("FIVEBAR_THREADS", "2")
    seen, who = [], set()

    def fn(s, e):
        seen.append((s, e))
        who.add(threading.get_ident())
        return s

    out = run_groups(fn, 100_001, min_per_thread=4096)
    chunks = sorted(seen)
    assert len(chunks) > 2 and out == [s for s, _ in chunks]  # in order, once each
    assert chunks[0][0] == 0 and chunks[-1][1] == 100_001
    assert all(a[1] == b[0] and b[0] % LANE_ALIGN == 0 for a, b in zip(chunks, chunks[1:]))

    def fails(s, e):
        if s > 0:
            raise ValueError(f"chunk at {s}")
        return s

    with pytest.raises(ValueError, match="chunk at"):
        run_groups(fails, 100_001, min_per_thread=4096)
