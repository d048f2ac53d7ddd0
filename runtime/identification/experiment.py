"""Running an excitation through a HIL board and the raw log it leaves.

The client speaks only the HIL API (``fivebar.runtime.quarc`` by default, or
``quanser.hardware`` on the real card): it zeroes the encoders at the calibration pose,
reads them in a hardware-clocked task at the description's sample rate, computes a
stabilising tracking controller -- the nominal model's torque along the reference
(feed-forward) plus a PD on the joint error -- and writes the two analog outputs, each
voltage rounded to the DAC's code first so that the log holds exactly what the drives
received. It logs the board's raw I/O per sample k: ``t, volts_1, volts_2, counts_1,
counts_2`` (the counts read at t_k, unwrapped from the card's 24-bit counters; the volts
held over [t_k, t_k+1)), with a JSON
sidecar ``<log>.json``: board, sample rate, counts per revolution, calibration pose, DAC,
the description used (its text and SHA-256) and the excitation.
"""
from __future__ import annotations

import csv
import hashlib
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FivebarError
from .excitation import Excitation, drive_torque_model

__all__ = ["LOG_COLUMNS", "ExperimentLog", "run_excitation", "write_log", "read_log", "LogError", "sidecar_path",
           "tracking_gains"]

LOG_COLUMNS = ("t", "volts_1", "volts_2", "counts_1", "counts_2")
BOARD_TYPES = ("q4", "q8_usb", "q2_usb")
#: Half the range of the cards' encoder counters (24 bit): the client unwraps the counts it
#: reads, so that an encoder finer than 2^24 counts per revolution can be logged (a joint
#: moves far less than 2^23 counts in one sample).
COUNTER_HALF = 1 << 23


class LogError(FivebarError, ValueError):
    """A log (CSV or its sidecar) that cannot be identified from: says what is wrong."""


@dataclass
class ExperimentLog:
    """Raw board I/O: t (n,) s, volts (n, 2) V, counts (n, 2) int; ``meta`` the sidecar."""

    t: np.ndarray
    volts: np.ndarray
    counts: np.ndarray
    meta: dict


def sidecar_path(path) -> Path:
    path = Path(path)
    return path.with_name(path.name + ".json") if path.suffix != ".csv" else path.with_suffix(".json")


def tracking_gains(robot, natural_frequency: float = 40.0, damping: float = 0.8):
    """Joint-side PD gains (Kp N m/rad, Kd N m s/rad) per joint from the nominal inertia at
    the calibration pose (the reduced M's diagonal plus the reflected rotor)."""
    P = robot.parameters
    J = np.diag(robot.reduced_inertia(P.calibration_pose)) + P.gear_ratio**2 * P.rotor_inertia
    return J * natural_frequency**2, 2 * damping * natural_frequency * J


def run_excitation(robot, excitation: Excitation, board: str = "q4", hil_module=None, card_id: str = "0",
                   velocity_cutoff: float = 50.0, progress=None) -> ExperimentLog:
    """Track ``excitation`` through a HIL board; the raw log (the board's I/O at its sample rate).

    ``robot``: the nominal description (feed-forward, gains, DAC, encoder resolution). The
    emulated board simulates whatever ``fivebar.runtime.quarc.configure`` set up.
    """
    if board not in BOARD_TYPES:
        raise ValueError(f"board must be one of {', '.join(BOARD_TYPES)}, got {board!r}")
    if hil_module is None:
        from .. import quarc as hil_module
    HIL, HILError, Clock = hil_module.HIL, hil_module.HILError, hil_module.Clock
    P = robot.parameters
    fs = float(P.sample_rate)
    dt = 1.0 / fs
    n = int(round(excitation.duration * fs))
    t = np.arange(n) * dt
    q_ref, qd_ref, qdd_ref = excitation.reference(t)
    tau_ff = drive_torque_model(robot, q_ref, qd_ref, qdd_ref)
    kp, kd = tracking_gains(robot)
    N, ktt, vmax = P.gear_ratio, P.torque_to_voltage, P.dac_range
    lsb = 2 * vmax / 2**P.dac_bits
    code_lo, code_hi = -(2 ** (P.dac_bits - 1)), 2 ** (P.dac_bits - 1) - 1
    cpr = P.counts_per_rev
    q_cal = np.asarray(P.calibration_pose, float)
    alpha = 1.0 - math.exp(-2 * math.pi * velocity_cutoff * dt)
    volts_log = np.zeros((n, 2))
    counts_log = np.zeros((n, 2), dtype=np.int64)
    card = HIL(board, card_id)
    channels = np.array([0, 1], dtype=np.uint32)
    counts = np.zeros(2, dtype=np.int32)
    volts = np.zeros(2, dtype=np.float64)
    task = None
    k = 0
    failure = None
    try:
        card.write_analog(channels, 2, volts)
        card.set_encoder_counts(channels, 2, np.zeros(2, dtype=np.int32))
        task = card.task_create_encoder_reader(max(1, int(fs / 10)), channels, 2)
        card.task_start(task, Clock.HARDWARE_CLOCK_0, fs, n)
        prev_e = np.zeros(2)
        d_f = np.zeros(2)
        worst = (0.0, 0.0)  # (|error| rad, t s)
        step = max(1, n // 10)
        total = np.zeros(2, dtype=np.int64)   # the counts unwrapped (the card's counters wrap)
        last = np.zeros(2, dtype=np.int64)
        while k < n and card.task_read_encoder(task, 1, counts) > 0:
            step_counts = counts.astype(np.int64) - last
            last = counts.astype(np.int64)
            total += (step_counts + COUNTER_HALF) % (2 * COUNTER_HALF) - COUNTER_HALF
            q = q_cal + total.astype(float) * (2 * np.pi / cpr)
            e = q_ref[k] - q
            d_f += alpha * ((e - prev_e) / dt - d_f) if k else 0.0
            tau = tau_ff[k] + kp * e + kd * d_f
            code = np.clip(np.round(tau / N * ktt / lsb), code_lo, code_hi)
            volts[:] = code * lsb
            card.write_analog(channels, 2, volts)
            prev_e = e
            if np.abs(e).max() > worst[0]:
                worst = (float(np.abs(e).max()), k * dt)
            volts_log[k] = volts
            counts_log[k] = total
            k += 1
            if progress and k % step == 0:
                progress(f"excite: {k * dt:5.1f} / {n * dt:.1f} s, tracking error "
                         f"{np.degrees(np.abs(e)).max():.2f} deg")
    except HILError as exc:
        failure = f"the board reported HIL error {exc.error_code}: {exc.get_error_message()}"
    finally:
        if task is not None:
            card.task_stop(task)
            card.task_delete(task)
        card.write_analog(channels, 2, np.zeros(2, dtype=np.float64))
        card.close()
    meta = {"board": board, "sample_rate_hz": fs, "counts_per_rev": int(cpr), "calibration_pose_rad": q_cal.tolist(),
            "dac_range_v": float(vmax), "dac_bits": int(P.dac_bits), "samples": k,
            "controller": {"kind": "nominal-model feed-forward + joint PD", "kp_nm_per_rad": kp.tolist(),
                           "kd_nms_per_rad": kd.tolist(), "velocity_cutoff_hz": velocity_cutoff},
            "excitation": excitation.as_dict(), "failure": failure,
            "max_tracking_error_rad": worst[0], "max_tracking_error_at_s": worst[1]}
    return ExperimentLog(t[:k], volts_log[:k], counts_log[:k], meta)


def _description_record(robot) -> dict:
    src = getattr(robot.parameters, "source_path", "") or ""
    path = Path(src) if src and Path(src).is_file() else None
    if path is None:
        from ..description import default_description_path
        path = Path(default_description_path()) if not src or src.endswith("quanser_2dof.toml") else None
    text = path.read_text(encoding="utf-8") if path is not None else None
    return {"path": str(path) if path else src, "sha256": hashlib.sha256(text.encode()).hexdigest() if text else None,
            "toml": text, "model": robot.model}


def write_log(path, log: ExperimentLog, robot) -> Path:
    """Write the CSV (LOG_COLUMNS) and its sidecar; returns the sidecar's path."""
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(LOG_COLUMNS)
        for k in range(len(log.t)):
            w.writerow([repr(float(log.t[k])), repr(float(log.volts[k, 0])), repr(float(log.volts[k, 1])),
                        int(log.counts[k, 0]), int(log.counts[k, 1])])
    meta = dict(log.meta, columns=list(LOG_COLUMNS), description=_description_record(robot))
    side = sidecar_path(path)
    side.write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
    return side


def read_log(path, min_seconds: float = 2.0) -> ExperimentLog:
    """Read and check a log and its sidecar; LogError naming what is wrong.

    Refused: a missing or unreadable file or sidecar, other columns than LOG_COLUMNS,
    non-numeric or non-finite entries, counts that are not whole numbers, a time column
    that is not uniform at the sidecar's sample rate, fewer than ``min_seconds`` of data,
    constant signals (a joint that never moved, or volts that never changed).
    """
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such log file")
    side = sidecar_path(path)
    if not side.is_file():
        raise LogError(f"{path}: its sidecar {side.name} is missing (board, sample rate, counts per revolution and "
                       "calibration pose are needed; `fivebar excite` writes it)")
    try:
        meta = json.loads(side.read_text(encoding="utf-8"))
        for key in ("board", "sample_rate_hz", "counts_per_rev", "calibration_pose_rad"):
            meta[key]
    except (OSError, ValueError) as exc:
        raise LogError(f"{side}: not a readable JSON sidecar ({exc})") from None
    except (KeyError, TypeError) as exc:
        raise LogError(f"{side}: missing key {exc} (needs board, sample_rate_hz, counts_per_rev, "
                       "calibration_pose_rad)") from None
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise LogError(f"{path}: cannot be read as a CSV text file ({exc})") from None
    if not rows:
        raise LogError(f"{path}: empty file (expected the header {','.join(LOG_COLUMNS)})")
    header = tuple(c.strip() for c in rows[0])
    if header != LOG_COLUMNS:
        raise LogError(f"{path}: columns must be {', '.join(LOG_COLUMNS)} (in this order), got {', '.join(header)}")
    body = rows[1:]
    try:
        data = np.array([[float(v) for v in r] for r in body], dtype=float) if body else np.zeros((0, 5))
    except ValueError as exc:
        raise LogError(f"{path}: a non-numeric entry ({exc})") from None
    if data.ndim != 2 or data.shape[1] != 5:
        bad = next(i for i, r in enumerate(body) if len(r) != 5)
        raise LogError(f"{path}: line {bad + 2} has {len(body[bad])} entries, expected 5")
    if not np.all(np.isfinite(data)):
        i, j = np.argwhere(~np.isfinite(data))[0]
        raise LogError(f"{path}: line {i + 2}, column {LOG_COLUMNS[j]}: {data[i, j]} (every entry must be finite)")
    fs = float(meta["sample_rate_hz"])
    if not (math.isfinite(fs) and fs > 0):
        raise LogError(f"{side}: sample_rate_hz must be a positive number, got {meta['sample_rate_hz']!r}")
    n = len(data)
    if n < min_seconds * fs:
        raise LogError(f"{path}: too short: {n} samples ({n / fs:.3g} s at {fs:g} Hz); at least {min_seconds:g} s "
                       "are needed")
    t = data[:, 0]
    step = np.diff(t)
    if np.any(np.abs(step - 1.0 / fs) > 1e-6 / fs + 1e-9 * np.abs(t[1:])):
        i = int(np.argmax(np.abs(step - 1.0 / fs)))
        raise LogError(f"{path}: the time column is not uniform at the sidecar's {fs:g} Hz (line {i + 3}: step "
                       f"{step[i]:.6g} s, expected {1 / fs:.6g} s)")
    counts = data[:, 3:]
    if np.any(counts != np.round(counts)):
        i, j = np.argwhere(counts != np.round(counts))[0]
        raise LogError(f"{path}: line {i + 2}, column {LOG_COLUMNS[3 + j]}: {counts[i, j]} is not a whole number of "
                       "encoder counts")
    for j in range(2):
        if np.ptp(counts[:, j]) < 20:
            raise LogError(f"{path}: {LOG_COLUMNS[3 + j]} is (nearly) constant ({int(np.ptp(counts[:, j]))} counts of "
                           "travel): joint {j + 1} was not excited")
        if np.ptp(data[:, 1 + j]) == 0:
            raise LogError(f"{path}: {LOG_COLUMNS[1 + j]} is constant: no drive signal")
    return ExperimentLog(t, data[:, 1:3].copy(), counts.astype(np.int64), meta)


def _same_file(a, b) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False
