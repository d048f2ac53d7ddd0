"""The README's Performance table (`make bench`), rendered from its record bench/results.json.

    python bench/results_table.py           # rewrite the block between the markers in README.md
    python bench/results_table.py --check   # exit 1 when README.md's block differs (make check-perf-doc)

The record is written by ``make bench-record`` (``bench/run.py --out bench/results.json`` (every benchmark, or some
with ``--only``); each entry keeps the load average at its start). Every figure of the table
is read from it; a benchmark missing from the record leaves its row out.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from fivebar.runtime.docblock import rewrite_block

ROOT = Path(__file__).resolve().parent.parent
RECORD = ROOT / "bench" / "results.json"
README = ROOT / "README.md"
BEGIN = "<!-- results-table:begin (rendered by `python bench/results_table.py` from bench/results.json; do not edit) -->"
END = "<!-- results-table:end -->"


def _g(x, digits=3) -> str:
    """A figure to ``digits`` significant digits (whole numbers from 10**digits up)."""
    x = float(x)
    return f"{x:.0f}" if abs(x) >= 10 ** digits else f"{x:.{digits}g}"


def _met(target: str, ok) -> str:
    return target if ok is None else f"{target} ({'met' if ok else 'missed'})"


def rows(res: dict) -> list[str]:
    """The table's rows (figure, now, target, peer, load) for the benchmarks in ``res``."""
    out = []
    pydy = res.get("pydy_peer")

    def row(label, now, target, ok, peer, r):
        out.append(f"| {label} | {now} | {_met(target, ok) if target else ''} | {peer} | {r.get('load_average_at_start')} |")

    if r := res.get("thesis_loop_rig"):
        peer = f"PyDy's Python loop {_g(pydy['python_loop_real_time_factor'], 2)}×" if pydy else ""
        row("the thesis's loop on the rig (3 s, PID at 1 kHz, RK4 0.1 ms), one run, with friction",
            f"{_g(r['batch_1_per_run_real_time_factor'])}× real time", None, None, peer, r)
        row("the same without friction, one run", f"{_g(r['frictionless_one_run_real_time_factor'])}×",
            f"{r['target_one_run']}×", r["frictionless_one_run_real_time_factor"] >= r["target_one_run"], "", r)
        row("the same with friction, per run in a batch of 64", f"{_g(r['batch_64_per_run_real_time_factor'])}×",
            f"{r['target_per_run_of_64']}×", r["batch_64_per_run_real_time_factor"] >= r["target_per_run_of_64"],
            f"the NumPy reference {_g(r['numpy_reference_real_time_factor'], 2)}×", r)
    if r := res.get("thesis_loop_ideal"):
        row("`ideal_pid`, 3 s at 0.1 ms", f"{_g(r['real_time_factor'])}×", f"{r['target']}×", r.get("ok"), "", r)
    if r := res.get("thesis_loop_hil"):
        row("through the emulated HIL board (task-paced PD client), lockstep / auto",
            f"{_g(r['real_time_factor'])}× / {_g(r['auto_real_time_factor'])}×", f"{r['target']}×", r.get("ok"),
            "runs identical: " + ("yes" if r.get("identical_runs") else "NO"), r)
    if r := res.get("single_call"):
        peer = f"PyDy rhs {_g(pydy['rhs_us'], 2)} µs" if pydy else ""
        row("one `forward_dynamics` call from Python, C backend", f"{_g(r['us_per_call'], 2)} µs",
            f"{r['target_us']} µs", r.get("ok"), peer, r)
    if r := res.get("forward_dynamics_batch"):
        peer = f"PyDy rhs ÷ fivebar: {_g(pydy['rhs_us'] * 1e3 / r['c_ns_per_state'])}×" if pydy else ""
        row("C batch forward dynamics (10⁵ states)", f"{_g(r['c_ns_per_state'])} ns/state (NumPy "
            f"{_g(r['numpy_ns_per_state'])})", f"{r['target_c_ns_per_state']} ns", r.get("ok"), peer, r)
    if r := res.get("regressor_batch"):
        row("C batch identification regressor (10⁵ states)", f"{_g(r['c_ns_per_state'])} ns/state",
            f"{r['target_c_ns_per_state']} ns", r.get("ok"), "", r)
    if r := res.get("operations"):
        peer = f"PyDy {pydy['ops_with_solve']} (with the solve)" if pydy else ""
        row("operations after CSE, forward dynamics", f"{r['forward_dynamics_after_cse']}", f"{r['target']}",
            r.get("ok"), peer, r)
    if r := res.get("regenerate"):
        peer = f"PyDy derive + codegen {_g(pydy['derive_codegen_s'], 2)} s" if pydy else ""
        row("`make regenerate`", f"{_g(r['seconds'], 2)} s", f"{r['target_seconds']} s", r.get("ok"), peer, r)
    if r := res.get("tuning_time"):
        row("Ziegler–Nichols + fine tuning (the demo's)", f"{_g(r['total_seconds'], 2)} s", f"{r['target_seconds']} s",
            r.get("ok"), "", r)
    if r := res.get("crossing"):
        row("full-coordinate loop through the singularity (3 s at 0.1 ms), one run / per run of 64 in lanes",
            f"{_g(r['real_time_per_run_1'])}× / {_g(r['real_time_per_run_64'])}×", f"{_g(r['target_real_time'])}×",
            r.get("ok"), "", r)
    if r := res.get("drawing"):
        row("20 s of robot time drawing (plan + stream)", f"{_g(r['wall_s_for_20_s_robot'], 2)} s",
            f"{_g(r['target_wall_s_for_20_s_robot'], 2)} s", r.get("meets_target_20_s"), "", r)
        if s := r.get("long_stream"):
            row("3 minutes of robot time streamed through the board (lockstep); peak memory 3 min − 30 s",
                f"{_g(s['speedup_over_real_time'])}× real time; {_g(s['peak_growth_3_min_minus_30_s_MB'], 2)} MB",
                f"{_g(s['target_speedup'], 2)}×", s.get("meets_target"), "", r)
        if c := r.get("cli_memory"):
            row("`fivebar draw` (every output), peak memory above a 30 s drawing's: 3 min / 10 min of robot time",
                f"{_g(c['cli_peak_growth_MB'], 2)} MB / {_g(c['cli_peak_growth_10_min_MB'], 2)} MB "
                f"({_g(c['bytes_per_extra_sample_10_min'], 2)} B per extra sample)", None, None, "", r)
        if o := r.get("ordering"):
            row(f"ordering a {o['lines']:,}-line sheet (k-d tree + work-bounded 2-opt; same order twice: "
                f"{'yes' if o['same_order_twice'] else 'NO'})", f"{_g(o['order_wall_s'], 2)} s",
                f"{_g(o['target_order_s'], 2)} s", o.get("meets_target"), "", r)
    return out


def render(record: dict) -> str:
    """The markdown block (markers included) for ``record`` (bench/results.json's contents)."""
    cores = record.get("machine", {}).get("cores")
    head = (f"Measured by `make bench-record` (bench/run.py) on {cores} cores shared with other sessions; the last "
            "column is the load average when each figure was taken (wall-clock figures move with it).")
    table = ["| figure | now | target | peer / reference | load |", "|---|---:|---:|---:|---:|", *rows(record["results"])]
    return "\n".join([BEGIN, head, "", *table, END])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when README.md's block differs from the record")
    args = parser.parse_args(argv)
    block = render(json.loads(RECORD.read_text(encoding="utf-8")))
    return rewrite_block(README, BEGIN, END, block, args.check,
                         "README.md's Performance table differs from bench/results.json: run `python bench/results_table.py`")


if __name__ == "__main__":
    raise SystemExit(main())
