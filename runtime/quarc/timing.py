"""How the emulated board keeps time, measured: call latency, task pacing, overflows, lockstep speed.

Used by ``bench/hil.py`` (the record behind docs/hil.md) and, in short runs, by the tests.
Each function opens its own card and closes it; the figures are wall-clock on whatever
machine runs them (the bench records the machine's load with them). Measurements, not
tests: nothing here asserts.
"""
from __future__ import annotations

import math
import os
import statistics
import time
import warnings

import numpy as np

from . import HIL, Clock, HILError, PlantStopWarning, configure

__all__ = ["latency", "pacing", "sleep_paced", "overflows", "writer_underflows", "lockstep", "load"]

CH = np.array([0, 1], dtype=np.uint32)
#: Open-loop voltages of the three states the latencies are measured in.
STATES = {"rest": (0.0, 0.0), "moving": (1.5, 1.5), "stop": (8.0, -8.0)}


def load() -> dict:
    """The machine: cores and load averages (1, 5, 15 min)."""
    one, five, fifteen = os.getloadavg()
    return {"cores": os.cpu_count(), "load_1min": round(one, 2), "load_5min": round(five, 2),
            "load_15min": round(fifteen, 2)}


def _percentiles(samples_s) -> dict:
    a = np.asarray(samples_s) * 1e6
    return {"median_us": round(float(np.median(a)), 2), "p99_us": round(float(np.percentile(a, 99)), 2),
            "max_us": round(float(a.max()), 1), "calls": int(a.size)}


class _Card:
    """A card opened under ``configure(**config)`` and closed (and the configuration reset) after."""

    def __init__(self, board="q4", **config):
        self.board, self.config = board, config

    def __enter__(self):
        configure(**self.config)
        self.card = HIL(self.board, "0")
        return self.card

    def __exit__(self, *exc):
        self.card.close()
        configure()


def latency(calls: int = 2000, settle: float = 0.3, pace: float = 5e-4) -> dict:
    """Median and p99 (us) of read_encoder, write_analog, task_read_encoder and watchdog_reload,
    wall-clock timing, with the robot at rest, moving and pushed into a stop.

    Immediate calls are spaced by ``pace`` s of sleep (a client doing other work meanwhile),
    so the plant clock has integrated a sample or so between two calls. task_read_encoder
    is timed on a sample that is due (the call itself, not the wait for the next sample).
    """
    out = {}
    counts = np.zeros(2, np.int32)
    with warnings.catch_warnings(), _Card(timing="realtime") as card:
        warnings.simplefilter("ignore", PlantStopWarning)
        for state, volts in STATES.items():
            v = np.array(volts)
            card.write_analog(CH, 2, v)
            time.sleep(settle)
            rows = {}

            def timed(fn, n=calls, gap=pace):
                spans = []
                for _ in range(n):
                    t = time.perf_counter()
                    fn()
                    spans.append(time.perf_counter() - t)
                    if gap:
                        time.sleep(gap)
                return _percentiles(spans)

            rows["read_encoder"] = timed(lambda: card.read_encoder(CH, 2, counts))
            rows["write_analog"] = timed(lambda: card.write_analog(CH, 2, v))
            card.watchdog_start(10.0)
            rows["watchdog_reload"] = timed(card.watchdog_reload)
            card.watchdog_stop()
            task = card.task_create_encoder_reader(1000, CH, 2)
            card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, HIL.INFINITE)
            spans = []
            for _ in range(max(calls // 200, 2)):
                time.sleep(0.25)  # ~250 samples due in the task's buffer
                for _ in range(200):
                    t = time.perf_counter()
                    card.task_read_encoder(task, 1, counts)
                    spans.append(time.perf_counter() - t)
            rows["task_read_encoder"] = _percentiles(spans)
            card.task_stop(task)
            card.task_delete(task)
            out[state] = rows
        out["stop_events"] = card.plant.stops
    return out


def pacing(seconds: float, volts=(0.0, 0.0), frequency: float = 1000.0, buffer: int = 100) -> dict:
    """A client reading a hardware-clocked encoder task one sample at a time, as Quanser's
    examples do: samples per wall second over ``seconds``, how late each sample came after its
    due time (median, p99, ms), its -111 count and the stop events on the way."""
    n = int(round(seconds * frequency))
    counts = np.zeros(2, np.int32)
    late = []
    errors = 0
    with warnings.catch_warnings(), _Card(timing="realtime") as card:
        warnings.simplefilter("ignore", PlantStopWarning)
        card.write_analog(CH, 2, np.array(volts, float))
        task = card.task_create_encoder_reader(buffer, CH, 2)
        card.task_start(task, Clock.HARDWARE_CLOCK_0, frequency, n)
        board = card._board
        t0_wall = time.monotonic() - (board.wall_plant_time() - task.t0)  # wall time of the task's origin
        got, gap, last = 0, 0.0, time.monotonic()
        while True:
            try:
                r = card.task_read_encoder(task, 1, counts)
            except HILError:
                errors += 1
                break
            now = time.monotonic()
            gap, last = max(gap, now - last), now
            if r == 0:
                break
            got += 1
            late.append(now - (t0_wall + got / frequency))
        wall = time.monotonic() - t0_wall
        stops = card.plant.stops
    late_ms = np.asarray(late) * 1e3
    return {"seconds": seconds, "samples": got, "real_time_factor": round(got / frequency / wall, 4),
            "late_median_ms": round(float(np.median(late_ms)), 3) if got else None,
            "late_p99_ms": round(float(np.percentile(late_ms, 99)), 3) if got else None,
            "overflow_errors": errors, "longest_gap_between_reads_ms": round(gap * 1e3, 1),
            "buffer_ms": round(buffer / frequency * 1e3, 1), "stop_events": stops, "volts": list(volts)}


def sleep_paced(seconds: float = 2.0, rate: float = 500.0) -> dict:
    """A client paced by ``time.sleep`` at ``rate`` Hz (read the encoders, write two outputs,
    reload the watchdog, sleep until the next period): the rate it reaches and how old the
    robot's state is when it reads (wall clock minus plant time at the read, median and max, ms)."""
    counts = np.zeros(2, np.int32)
    volts = np.zeros(2)
    age = []
    with warnings.catch_warnings(), _Card(timing="realtime") as card:
        warnings.simplefilter("ignore", PlantStopWarning)
        board = card._board
        card.watchdog_start(0.1)
        t0 = time.monotonic()
        n = 0
        while time.monotonic() - t0 < seconds:
            card.read_encoder(CH, 2, counts)
            age.append(board.wall_plant_time() - board.plant.t)
            volts[0] = volts[1] = 1e-3 * (200 - counts[0])
            card.write_analog(CH, 2, volts)
            card.watchdog_reload()
            n += 1
            pause = t0 + n / rate - time.monotonic()
            if pause > 0:
                time.sleep(pause)
        wall = time.monotonic() - t0
        expired = card.watchdog_is_expired()
    age_ms = np.asarray(age) * 1e3
    return {"seconds": seconds, "rate_hz": rate, "loops": n, "reached_hz": round(n / wall, 1),
            "state_age_median_ms": round(float(np.median(age_ms)), 3), "state_age_max_ms": round(float(age_ms.max()), 3),
            "watchdog_expired": bool(expired)}


def overflows(seconds: float = 2.0, stall: float = 0.0, every: int = 500, buffer: int = 100) -> dict:
    """-111 errors of a 1 kHz reader client: one that keeps up (``stall`` 0) and one that stops
    reading for ``stall`` s every ``every`` samples (longer than its buffer of ``buffer`` samples)."""
    n = int(seconds * 1000)
    counts = np.zeros(2, np.int32)
    errors, got, gap = 0, 0, 0.0
    with _Card(timing="realtime") as card:
        task = card.task_create_encoder_reader(buffer, CH, 2)
        card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, n)
        last = time.monotonic()
        while True:
            now = time.monotonic()
            if not (stall and got % every == 0):  # the client's own stalls are not counted
                gap = max(gap, now - last)
            last = now
            try:
                r = card.task_read_encoder(task, 1, counts)
            except HILError as e:
                if e.error_code != -111:
                    raise
                errors += 1
                card.task_stop(task)  # as a client does after the error: start again
                card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, n - got)
                continue
            if r == 0:
                break
            got += 1
            if stall and got % every == 0:
                time.sleep(stall)
    return {"seconds": seconds, "stall_s": stall, "buffer_samples": buffer, "samples": got, "overflow_errors": errors,
            "longest_other_gap_ms": round(gap * 1e3, 1)}


def writer_underflows(samples: int = 1000, stall: float = 0.0, buffer: int = 100) -> dict:
    """-111 errors of a 1 kHz analog-writer client shaped like Quanser's task-write example
    (started empty, then one sample per ``task_write``, which blocks while the buffer is full),
    and with ``stall`` s without writing once halfway (longer than the buffer lasts: underflow)."""
    volts = np.zeros(2)
    errors = written = 0
    with _Card(timing="realtime") as card:
        task = card.task_create_analog_writer(buffer, CH, 2)
        card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, samples)
        try:
            while written < samples:
                volts[:] = 0.5 * np.sin(written / 100.0)
                written += card.task_write_analog(task, 1, volts)
                if stall and written == samples // 2:
                    time.sleep(stall)
            card.task_flush(task)
        except HILError as e:
            if e.error_code != -111:
                raise
            errors += 1
    return {"samples": samples, "written": written, "stall_s": stall, "buffer_samples": buffer,
            "underflow_errors": errors}


#: The thesis loop's rig: RK4 at 0.1 ms (10 substeps of the 1 kHz sample), as the rig benches run it.
THESIS_SUBSTEPS = 10


def thesis_loop(card, samples: int) -> list:
    """The thesis's loop shape through the card, as examples/hil_position_control.py writes it:
    a 1 kHz encoder-reader task read one sample at a time, Table 13's Kp and Kd on both joints
    in plain floats (calibration pose to 120 deg, 60 deg), motor torque to volts by Table 9's
    K_tt, two analog outputs written per sample. Returns the counts read, sample by sample."""
    counts = np.zeros(2, np.int32)
    volts = np.zeros(2)
    log = []
    rig = card.rig
    cpr, ktt, zero = rig.counts_per_rev, rig.ktt, [float(z) for z in rig.zero]
    target = [math.radians(120.0), math.radians(60.0)]
    kp, kd, dt = (1.7, 2.3), (0.1, 0.1), 1e-3
    previous = None
    task = card.task_create_encoder_reader(100, CH, 2)
    card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, samples)
    while card.task_read_encoder(task, 1, counts) > 0:
        log.append(counts.tolist())
        err = [target[j] - (zero[j] + counts[j] * (2 * math.pi / cpr)) for j in range(2)]
        previous = previous or err
        for j in range(2):
            u = kp[j] * err[j] + kd[j] * (err[j] - previous[j]) / dt
            volts[j] = max(-10.0, min(10.0, u * ktt))
        previous = err
        card.write_analog(CH, 2, volts)
    card.task_delete(task)
    return log


def lockstep(samples: int = 3000, repeats: int = 3, timing: str = "lockstep") -> dict:
    """Real-time factor of the thesis loop through the board in ``timing`` (best of ``repeats``,
    wall and the client thread's CPU time) and whether repeated runs log identical counts."""
    logs, wall, cpu = [], [], []
    for _ in range(repeats):
        with _Card(timing=timing, substeps=THESIS_SUBSTEPS) as card:
            w, c = time.perf_counter(), time.thread_time()
            logs.append(thesis_loop(card, samples))
            wall.append(time.perf_counter() - w)
            cpu.append(time.thread_time() - c)
    identical = all(other == logs[0] for other in logs[1:])
    return {"timing": timing, "samples": samples, "repeats": repeats, "substeps": THESIS_SUBSTEPS,
            "real_time_factor_wall": round(samples / 1000.0 / min(wall), 1),
            "real_time_factor_cpu": round(samples / 1000.0 / min(cpu), 1),
            "us_per_sample_wall": round(min(wall) / samples * 1e6, 1),
            "median_wall_factor": round(samples / 1000.0 / statistics.median(wall), 1),
            "identical_runs": bool(identical), "moved_counts": logs[0][-1]}
