"""The emulated HIL board's clock, measured (issue 17): ``python bench/hil.py [--out FILE] [--quick]``.

- call latency (median, p99) of read_encoder, write_analog, task_read_encoder and
  watchdog_reload with the robot at rest, moving and pushed into a stop [p99 <= 0.2 ms];
- a 1 kHz encoder-reader client paced by the task for 60 s at rest and 60 s at a stop
  [1.00x real time, no -111];
- -111 counts of a reader client that keeps up (0) and one that stalls past its buffer (> 0),
  of a writer shaped like Quanser's example (0) and one that stalls (> 0);
- the thesis's loop through the board in lockstep and auto [>= 50x], run to run identical, and
  where its CPU time per sample goes (the board's C call, the client, the board's Python).

Writes the record (default docs/hil_timing.json, which docs/hil.md quotes through
``python -m fivebar.runtime.quarc.timingdoc``); also called by ``bench/run.py`` (``hil_timing``).
``--lockstep-only`` re-measures just the lockstep / auto figures (seconds, not minutes) into
the record, with their own date and load.
All figures are wall-clock on the machine that runs them; its load is recorded with them.
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

from fivebar.runtime.quarc import overhead, timing

ROOT = Path(__file__).resolve().parent.parent
RECORD = ROOT / "docs" / "hil_timing.json"
TARGETS = {"latency_p99_us": 200.0, "pacing_real_time_factor": (0.995, 1.005), "lockstep_real_time_factor": 50.0}


def _say(what: str) -> None:
    print(f"hil bench: {what}", file=sys.stderr, flush=True)


def measure(seconds: float = 60.0, calls: int = 2000) -> dict:
    """Every figure of the module doc; ``seconds`` per pacing run."""
    rec = {"machine": {**timing.load(), "python": platform.python_version(), "platform": platform.platform()},
           "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime())}
    _say("latency at rest, moving and at a stop")
    rec["latency"] = timing.latency(calls)
    rec["pacing"] = {}
    for state in ("rest", "stop"):
        _say(f"1 kHz reader for {seconds:g} s, {state}")
        rec["pacing"][state] = timing.pacing(seconds, timing.STATES[state])
    _say("a client paced by time.sleep at 500 Hz")
    rec["sleep_paced"] = timing.sleep_paced(min(seconds, 10.0), 500.0)
    _say("-111: readers and writers that keep up and that do not")
    rec["overflows"] = {"reader_keeps_up": timing.overflows(10.0),
                        "reader_stalls": timing.overflows(5.0, stall=0.3, every=1000),
                        "writer_keeps_up": timing.writer_underflows(5000, buffer=1000),
                        "writer_stalls": timing.writer_underflows(2000, stall=0.3, buffer=100)}
    measure_lockstep(rec)
    rec["machine_after"] = timing.load()
    rec["targets"] = TARGETS
    rec["ok"] = _targets_met(rec)
    return rec


def measure_lockstep(rec: dict) -> dict:
    """The lockstep and auto figures of ``rec`` (the thesis loop through the board, where its
    time goes), measured now, with the machine's load at their start."""
    _say("lockstep and auto")
    rec["lockstep_machine"] = {**timing.load(), "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime())}
    rec["lockstep"] = {mode: timing.lockstep(3000, 5, mode) for mode in ("lockstep", "auto")}
    rec["lockstep_breakdown"] = overhead.breakdown(3000, 5)
    return rec


def _targets_met(rec: dict) -> dict:
    worst = max(row["p99_us"] for state in ("rest", "moving", "stop") for row in rec["latency"][state].values())
    lo, hi = TARGETS["pacing_real_time_factor"]
    return {"latency": worst <= TARGETS["latency_p99_us"],
            "pacing": all(lo <= p["real_time_factor"] <= hi and p["overflow_errors"] == 0 for p in rec["pacing"].values()),
            "overflows": (rec["overflows"]["reader_keeps_up"]["overflow_errors"] == 0
                          and rec["overflows"]["reader_stalls"]["overflow_errors"] > 0
                          and rec["overflows"]["writer_keeps_up"]["underflow_errors"] == 0
                          and rec["overflows"]["writer_stalls"]["underflow_errors"] > 0),
            "lockstep": rec["lockstep"]["lockstep"]["real_time_factor_wall"] >= TARGETS["lockstep_real_time_factor"],
            "identical_runs": all(r["identical_runs"] for r in rec["lockstep"].values())}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=RECORD)
    parser.add_argument("--quick", action="store_true", help="5 s pacing runs and fewer calls (a smoke run)")
    parser.add_argument("--lockstep-only", action="store_true",
                        help="re-measure only the lockstep / auto figures (a few seconds) into the record --out names")
    args = parser.parse_args(argv)
    if args.lockstep_only:
        rec = measure_lockstep(json.loads(args.out.read_text()))
        rec["ok"] = _targets_met(rec)
    else:
        rec = measure(5.0, 500) if args.quick else measure()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rec, indent=1) + "\n")
    _say(f"written to {args.out}: {json.dumps(rec['ok'])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
