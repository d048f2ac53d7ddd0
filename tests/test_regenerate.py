"""`make regenerate`'s driver: the job count, and a worker's failure reaching the caller.

The byte-identity of one and two jobs is asserted by
tests/test_codegen.py::test_generation_is_deterministic_under_any_hash_seed, which shares its
two regenerations with the hash-seed check. Here the per-variant work is replaced by stubs
(forked workers inherit the patch), so no derivation runs.
"""
import multiprocessing

import pytest

from fivebar.derive import regenerate
from fivebar.derive.dynamics import VARIANTS
from fivebar.errors import FivebarError


@pytest.fixture(autouse=True)
def forked(monkeypatch):
    """Fork the workers even if an earlier test left a thread running (regenerate would then
    spawn them, and a spawned worker does not see the stubs)."""
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("the stubs reach the workers only through fork")
    monkeypatch.setattr(regenerate, "_pool_context", lambda: multiprocessing.get_context("fork"))


def _stub(fail_variant, exc, fail_part="companions"):
    def part_files(part, variant, common, params, quiet, start):
        if (part, variant) == (fail_part, fail_variant):
            raise exc
        return {f"{part}-{variant}.txt": variant}, [], f"{variant}: 0 constants" if part == "model" else None
    return part_files


@pytest.mark.parametrize("value, message", [("0", "jobs=0"), ("two", "FIVEBAR_REGEN_JOBS='two'")])
def test_bad_job_count_is_a_typed_error(monkeypatch, value, message):
    monkeypatch.setenv("FIVEBAR_REGEN_JOBS", value)
    with pytest.raises(regenerate.RegenerationError, match=message) as info:
        regenerate.generate(quiet=True)
    assert isinstance(info.value, FivebarError) and "whole number >= 1" in str(info.value)


def test_job_count_defaults_and_caps(monkeypatch):
    monkeypatch.delenv("FIVEBAR_REGEN_JOBS", raising=False)
    tasks = len(regenerate.PARTS) * len(VARIANTS)
    assert 1 <= regenerate._jobs(None) <= tasks
    assert regenerate._jobs(64) == tasks  # no idle workers
    monkeypatch.setenv("FIVEBAR_REGEN_JOBS", "1")
    assert regenerate._jobs(None) == 1
    assert regenerate._jobs(2) == 2  # an explicit count wins over the environment


def test_lanes_cover_every_task_once():
    for jobs in range(1, len(regenerate._tasks()) + 1):
        lanes = regenerate._lanes(jobs)
        assert len(lanes) == jobs and all(lanes)
        assert [t for lane in lanes for t in lane] == regenerate._tasks()
    # Two processes: the models in this one, their companions in the worker.
    assert [{part for part, _ in lane} for lane in regenerate._lanes(2)] == [{"model"}, {"companions"}]


@pytest.mark.parametrize("jobs, part", [(1, "companions"), (2, "model"), (2, "companions")])
def test_a_failing_part_raises_its_own_error(monkeypatch, capsys, jobs, part):
    """The exception raised while generating one part reaches the caller with its type and
    message, from the worker process (the companions with 2 jobs) as from this one, with a
    note naming the part and the variant."""
    variant = VARIANTS[-1]
    monkeypatch.setattr(regenerate, "_part_files", _stub(variant, ValueError("closure lost in stage r13x"), part))
    with pytest.raises(ValueError, match="closure lost in stage r13x") as info:
        regenerate.generate(quiet=True, jobs=jobs)
    assert f"while generating the {part} of the {variant} variant" in info.value.__notes__
    if (jobs, part) == (2, "companions"):
        err = capsys.readouterr().err
        assert f"a worker failed while generating the companions of the {variant} variant: ValueError: closure lost" in err


def test_an_unpicklable_worker_error_keeps_its_type_and_message(monkeypatch):
    class LocalError(Exception):  # a local class cannot be pickled back to the parent
        pass
    monkeypatch.setattr(regenerate, "_part_files", _stub(VARIANTS[0], LocalError("bad guard on det_jp")))
    with pytest.raises(regenerate.RegenerationError,
                       match=f"companions of the {VARIANTS[0]} variant: LocalError: bad guard on det_jp"):
        regenerate.generate(quiet=True, jobs=2)


@pytest.mark.parametrize("jobs", [2, 4])
def test_files_assemble_in_variant_order_whatever_the_job_count(monkeypatch, jobs):
    monkeypatch.setattr(regenerate, "_part_files", _stub(None, None))
    one = regenerate.generate(quiet=True, jobs=1)
    more = regenerate.generate(quiet=True, jobs=jobs)
    assert one == more and list(one) == list(more)
    assert [f"{p}-{v}.txt" for v in VARIANTS for p in regenerate.PARTS] == [n for n in one if n.endswith(".txt")]
    assert "; ".join(f"{v}: 0 constants" for v in VARIANTS) in one["opcount.md"]


_POOL_CONTEXT = regenerate._pool_context  # before the fixture replaces it


def test_no_fork_while_another_thread_runs():
    import threading
    if threading.active_count() == 1:
        assert _POOL_CONTEXT().get_start_method() == "fork"
    release = threading.Event()
    thread = threading.Thread(target=release.wait)
    thread.start()
    try:
        assert _POOL_CONTEXT().get_start_method() in ("forkserver", "spawn")
    finally:
        release.set()
        thread.join()
