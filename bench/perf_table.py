"""The README's issue-21 performance table, rendered from its record bench/perf.json.

    python bench/perf_table.py           # rewrite the block between the markers in README.md
    python bench/perf_table.py --check   # exit 1 when README.md's block differs (make check-perf-doc)

The record is written by ``make perf-record`` (bench/run.py --only perf_*; bench/perf.py):
every figure there is measured against its alternative in the same process, with the load
average before and after, so the table states ratios first.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from fivebar.runtime.docblock import rewrite_block

ROOT = Path(__file__).resolve().parent.parent
RECORD = ROOT / "bench" / "perf.json"
README = ROOT / "README.md"
BEGIN = "<!-- perf-table:begin (rendered by `make perf-doc` from bench/perf.json; do not edit) -->"
END = "<!-- perf-table:end -->"


def _load(r: dict) -> str:
    return f"{r.get('load_before')}–{r.get('load_after')}"


def _met(target: str, ok) -> str:
    """A target cell: the target, then whether this record meets it."""
    return target if ok is None else f"{target} ({'met' if ok else 'missed'})"


def render(record: dict) -> str:
    """The markdown block (markers included) for ``record`` (bench/perf.json's contents)."""
    res = record["results"]
    cores = record.get("machine", {}).get("cores")
    s, b, g, c = (res.get(k) for k in ("perf_single_call", "perf_batch", "perf_rig_threads", "perf_cold_start"))
    yes = {True: "yes", False: "NO"}
    rows = ["| figure (one process, interleaved) | fivebar now | against | speed-up | target | load |",
            "|---|---:|---:|---:|---:|---:|"]
    if s:
        rows.append(f"| one `forward_dynamics` call, C entry point | {s['entry_point_us']} µs | cffi path "
                    f"{s['cffi_path_us']} µs | {s['speedup_over_cffi']}× | {_met(str(s['target_us']) + ' µs', s.get('ok'))} | {_load(s)} |")
        rows.append(f"| the same, against an empty Python call of 3 arguments | {s['entry_point_us']} µs | "
                    f"{s['empty_python_call_us']} µs | {s['entry_point_over_empty_call']}× | | {_load(s)} |")
    if b:
        rows.append(f"| batch forward dynamics (10⁵ states), `Robot.forward_dynamics`, 1 thread | "
                    f"{b['robot_1_thread_ns']} ns/state | the bare kernel call {b['kernel_call_1_thread_ns']} ns/state | "
                    f"{b['robot_overhead_over_kernel']}× | | {_load(b)} |")
        rows.append(f"| the same, {b['threads_default']} threads (bit-identical: {yes[b['identical_across_threads']]}) | "
                    f"{b['robot_default_threads_ns']} ns/state | 1 thread | {b['thread_speedup']}× | "
                    f"{_met(str(b['target_ns']) + ' ns/state', b.get('ok'))} | {_load(b)} |")
        if "machine_two_thread_capacity" in b:
            rows.append(f"| what the machine gave two threads then (the kernel, the same work twice at once) | "
                        f"{b['machine_two_thread_capacity']}× | 2.0× on two free cores | | | {_load(b)} |")
    if g:
        for label in ("friction", "frictionless"):
            rows.append(f"| batch of {g['runs']} thesis loops ({label}), per run, {g['threads_default']} threads "
                        f"(bit-identical: {yes[g[f'{label}_identical_across_threads']]}) | "
                        f"{g[f'{label}_default_threads_per_run_rtf']}× real time | 1 thread "
                        f"{g[f'{label}_1_thread_per_run_rtf']}× | {g[f'{label}_thread_speedup']}× | "
                        f"{_met(str(g['targets_per_run_rtf'][label]) + '×', g.get('targets_met', {}).get(label))} | {_load(g)} |")
    r1 = res.get("perf_single_run")
    if r1:
        for label in ("friction", "frictionless"):
            rows.append(f"| one thesis loop ({label}), 3 s at 0.1 ms substeps | {r1[f'{label}_real_time_factor']}× "
                        f"real time | | | {_met(str(r1['targets_real_time_factor'][label]) + '×', r1['targets_met'][label])} | "
                        f"{_load(r1)} |")
    peers = res.get("perf_peers") or {}
    for name, label, note in (("pinocchio", "Pinocchio `constraintDynamics`", "rounding"),
                              ("mujoco", "MuJoCo `mj_forward` (equality `connect`)", "its soft constraint")):
        r = peers.get(name)
        if not r or "skipped" in r or not r.get("agree"):
            continue
        rows.append(f"| one state, {label}, agreeing to {r['max_abs_difference_rad_s2']:g} rad/s² ({note}) | fivebar "
                    f"{r['fivebar_single_call_us']} µs single call, {r['fivebar_batch_us_per_state']} µs in a batch of "
                    f"{r['states']} | {r[f'{name}_us_per_state']} µs | {r[f'{name}_over_single_call']}×, "
                    f"{r[f'{name}_over_batch']}× | | {peers.get('load_average_at_start')} |")
    f = res.get("perf_fma")
    if f:
        rows.append(f"| the batch kernel, default build (FMA contraction) | {f['fma_ns']} ns/state | unfused "
                    f"(`FIVEBAR_FMA=0`) {f['unfused_ns']} ns/state | {f['fma_speedup']}× | | {_load(f)} |")
    if c:
        rows.append(f"| first use in a fresh interpreter, built at install | {c['first_use_prebuilt_s']} s | compiling "
                    f"into an empty cache {c['first_use_compiling_s']} s | {c['prebuilt_speedup']}× | "
                    f"{_met('no compile at first use', c.get('ok'))} | {_load(c)} |")
        rows.append(f"| later uses (the cache filled) | {c['warm_cache_s']} s | the install-time build, one variant "
                    f"{c['install_time_build_one_variant_s']} s | | | {_load(c)} |")
    notes = []
    if f:
        notes.append(f"Against the unfused build (`FIVEBAR_FMA=0`) the accelerations of the batch kernel move by at most {f['max_abs_difference_rad_s2']:g} rad/s² "
                     f"({f['max_relative_difference']:g} relative, at accelerations near zero); "
                     f"{100 * f['bit_equal_fraction']:.0f} % of them keep every bit"
                     + (f" (accelerations up to {f['max_abs_acceleration_rad_s2']:g} rad/s²)" if "max_abs_acceleration_rad_s2" in f else "")
                     + ".")
        if "lanes_vs_scalar_max_abs_difference_rad_s2" in f:
            notes.append(f"Batches (the lanes kernels) against single calls (the scalar functions), both of the "
                         f"default build: at most {f['lanes_vs_scalar_max_abs_difference_rad_s2']:g} rad/s² apart; "
                         f"{100 * f['lanes_vs_scalar_bit_equal_fraction']:.0f} % bit-equal.")
    head = (f"Measured by `make perf-record` on {cores} cores shared with other sessions (the load average "
            "before–after each figure in the last column; wall-clock figures move with it, the ratios much less).")
    spaced = [line for note in notes for line in ("", note)]  # one paragraph each
    return "\n".join([BEGIN, head, "", *rows, *spaced, END])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when README.md's block differs from the record")
    args = parser.parse_args(argv)
    block = render(json.loads(RECORD.read_text(encoding="utf-8")))
    return rewrite_block(README, BEGIN, END, block, args.check,
                         "README.md's performance table differs from bench/perf.json: run `make perf-doc`")


if __name__ == "__main__":
    raise SystemExit(main())
