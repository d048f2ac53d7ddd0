"""Batches over both cores: lane-aligned groups of states (or runs) on a small thread pool.

The compiled kernels and loops are called through ctypes, which releases the GIL, so groups
of a batch run truly in parallel. Groups start at multiples of :data:`LANE_ALIGN` (the
library's lane width, FIVEBAR_LANES = 8, or a multiple of it), so every state is computed
by the same lane code in the same lane position whatever the thread count: the results are
identical, bit for bit, for 1, 2 or 16 threads (tests/test_threads.py).

The count: ``FIVEBAR_THREADS`` (an integer >= 1) pins it; else the cores this process may
run on. Batches below ``min_per_thread`` items per thread run on the calling thread; above,
the batch is cut into about four lane-aligned chunks per thread, handed out as threads come
free (a thread held back by another process then delays one chunk, not half the batch).
"""
from __future__ import annotations

import itertools
import os
from concurrent.futures import ThreadPoolExecutor

from .errors import InputError

__all__ = ["thread_count", "lane_groups", "run_groups", "LANE_ALIGN"]

#: Group boundaries fall on multiples of this (FIVEBAR_LANES of the generated loop is 8).
LANE_ALIGN = 8

_pools: dict[int, ThreadPoolExecutor] = {}
if hasattr(os, "register_at_fork"):  # a forked child has none of the parent's pool threads
    os.register_at_fork(after_in_child=_pools.clear)


def thread_count(threads=None) -> int:
    """``threads`` when given, else $FIVEBAR_THREADS, else the usable cores (>= 1)."""
    value = threads if threads is not None else os.environ.get("FIVEBAR_THREADS")
    if value is None or value == "":
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except (AttributeError, OSError):
            return max(1, os.cpu_count() or 1)
    try:
        n = int(value)
    except (TypeError, ValueError):
        n = 0
    if isinstance(value, bool) or n < 1 or (isinstance(value, float) and value != n):
        raise InputError(f"threads (or FIVEBAR_THREADS) must be an integer >= 1, got {value!r}")
    return n


def lane_groups(count: int, threads: int, min_per_thread: int) -> list[tuple[int, int]]:
    """[(start, stop)] covering range(count): at most ``threads`` groups of at least
    ``min_per_thread`` items, every start a multiple of LANE_ALIGN."""
    groups = max(1, min(threads, count // max(1, min_per_thread)))
    if groups == 1:
        return [(0, count)]
    lanes = -(-count // LANE_ALIGN)
    per = -(-lanes // groups) * LANE_ALIGN
    return [(s, min(s + per, count)) for s in range(0, count, per)]


def run_groups(fn, count: int, threads=None, min_per_thread: int = 4096, chunks_per_thread: int = 4) -> list:
    """``[fn(start, stop) for each chunk]``, in chunk order: lane-aligned chunks (about
    ``chunks_per_thread`` per thread) taken in turn by the pool's threads and this one.

    More chunks than threads, handed out as threads come free, so that a thread the machine
    holds back (another process on its core) delays only its current chunk: with one group
    per thread a descheduled thread made the whole batch wait for its half (two threads then
    ran slower than one). Which thread computes a chunk does not change its bits."""
    n = len(lane_groups(count, thread_count(threads), min_per_thread))
    if n == 1:
        return [fn(0, count)]
    chunks = lane_groups(count, n * chunks_per_thread, max(LANE_ALIGN, min_per_thread // chunks_per_thread))
    pool = _pools.get(n)
    if pool is None:
        pool = _pools[n] = ThreadPoolExecutor(max_workers=n - 1, thread_name_prefix="fivebar")
    results = [None] * len(chunks)
    taken = itertools.count()  # next() on it is atomic under the GIL: each chunk goes to one thread

    def drain():
        for k in iter(taken.__next__, None):
            if k >= len(chunks):
                return
            results[k] = fn(*chunks[k])

    futures = [pool.submit(drain) for _ in range(n - 1)]
    try:
        drain()
    finally:
        for f in futures:
            f.result()  # (re-raises a worker's exception)
    return results
