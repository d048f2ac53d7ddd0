"""docs/rig.md, generated: the rig document's text filled with a demo run's numbers.

Every number in docs/rig.md comes from a ``summary.json`` written by ``fivebar demo``
(committed as docs/rig_summary.json), through templates/rig.md.j2, so none can go stale:

    python -m fivebar.runtime.rigdoc --from out/demo/summary.json   # adopt a demo run
    python -m fivebar.runtime.rigdoc --check                        # CI: docs/rig.md is what the summary gives

Adopting a run leaves out its wall-clock fields (:data:`WALL_CLOCK_FIELDS`): a rerun of the
same demo leaves the tree clean.

Jinja2 renders it (a derive/test dependency; the runtime does not need it otherwise).
"""
from __future__ import annotations

import argparse
import json
import sys
from importlib import resources
from pathlib import Path

import numpy as np

__all__ = ["render_rig_doc", "main"]

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "rig.md"
SUMMARY = ROOT / "docs" / "rig_summary.json"


def _fmt(x, digits=2, sign=False):
    """A number as text; None (a run that never settles) as "never"."""
    if x is None:
        return "never"
    if isinstance(x, (list, tuple)):
        return ", ".join(_fmt(v, digits, sign) for v in x)
    return f"{x:+.{digits}f}" if sign else f"{x:.{digits}f}"


def _sig(x, digits=3):
    return "never" if x is None else f"{x:.{digits}g}"


def _context(s: dict) -> dict:
    """Derived figures the text quotes (ranges, ratios), all computed from the summary."""
    from .tuning import TABLE11, TABLE12_GAINS, TABLE13_GAINS
    d = s["description"]
    N = d["drive.gear_ratio"]["value"]
    horizontal = s["rig"]["horizontal"]
    t13 = horizontal["thesis (Table 13)"]
    tuned = horizontal["auto-tuned"]
    settle = [v for r in tuned for v in r["settling_time_s"] if v is not None]
    over = [v for r in tuned for v in r["overshoot_pct"]]
    # Ideal loop with ZN-shaped gains: M s^3 + N Kd s^2 + N Kp s + N Ki is stable while
    # (N Kd)(N Kp) > M N Ki, i.e. M < N Kp Tcr^2 / 16 with Ki = 2 Kp / Tcr, Kd = Kp Tcr / 8.
    zn_limit = {j: N * TABLE12_GAINS[0][k] * TABLE11[j][1] ** 2 / 16 for k, j in enumerate(("11", "21"))}
    stab = s["stability"]
    unstable13 = [e for e in stab if e["gains"] == "table13" and not e["stable_without_friction"]]
    worst = max(stab, key=lambda e: e["spectral_radius"] if e["gains"] == "table13" else 0)
    at90 = next(e for e in stab if e["gains"] == "table13" and e["pose_deg"] == [90.0, 90.0] and e["mounting"] == "horizontal")
    count_all = {g: sum(e["gains"] == g for e in stab) for g in ("table13", "table12", "tuned")}
    count_unstable = {g: sum(e["gains"] == g and not e["stable_without_friction"] for e in stab) for g in count_all}
    count_held = {g: sum(e["gains"] == g and not e["stable_without_friction"] and e["settles_with_friction"] for e in stab)
                  for g in count_all}
    fr = s["friction"]
    near = min(fr["coulomb_fraction_of_max"] + fr["stiction_fraction_of_max"]) > 0.8
    best = min((o["rms_deg"] for o in s.get("holdout_orientations", [])), default=0.0)
    readings = [(v, f"g = ({o['gravity_m_s2'][0]:g}, {o['gravity_m_s2'][1]:g}) m/s², {name}")
                for o in s.get("holdout_orientations", []) for name, v in o["rms_by_reading_deg"].items()]
    best_any = min(readings, default=(0.0, ""))
    cells = [c for t in s.get("percent_columns", {}).values() for r in t for c in r["consistent"]]
    return {"s": s, "d": d, "count_all": count_all, "count_unstable": count_unstable, "count_held": count_held, "friction_near_bound": near,
            "holdout_best_rms": best, "holdout_best_any": best_any[0], "holdout_best_name": best_any[1],
            "holdout_readings": len(readings), "percent_consistent": sum(cells), "percent_total": len(cells), "N": N, "t13_rows": t13, "tuned_settle": (min(settle), max(settle)) if settle else None,
            "tuned_overshoot": (min(over), max(over)), "zn_limit": zn_limit, "unstable13": unstable13, "worst13": worst,
            "at90": at90, "table13_gains": TABLE13_GAINS, "table11": TABLE11,
            "lsb_mV": 2 * d["rig.dac_range"]["value"] / 2 ** d["rig.dac_bits"]["value"] * 1e3,
            "reflected": N**2 * d["rig.rotor_inertia"]["value"], "deg": lambda r: float(np.degrees(r))}


#: Fields of a demo's summary that measure the machine, not the model (wall-clock times):
#: left out of the committed record, so that adopting an identical run leaves the tree clean.
WALL_CLOCK_FIELDS = frozenset({"seconds", "wall_time_s"})


def without_wall_clock(value, fields=WALL_CLOCK_FIELDS):
    """``value`` (a parsed summary) without the wall-clock ``fields`` (default
    :data:`WALL_CLOCK_FIELDS`), at any depth."""
    if isinstance(value, dict):
        return {k: without_wall_clock(v, fields) for k, v in value.items() if k not in fields}
    if isinstance(value, list):
        return [without_wall_clock(v, fields) for v in value]
    return value


def record_text(summary: dict) -> str:
    """The committed record's text for a demo ``summary``: deterministic for a deterministic run."""
    return json.dumps(without_wall_clock(summary), indent=1) + "\n"


def render_rig_doc(summary: dict) -> str:
    """docs/rig.md's text for a demo ``summary`` (the dict written to summary.json)."""
    import jinja2
    loader = jinja2.FunctionLoader(
        lambda name: resources.files("fivebar.templates").joinpath(name).read_text(encoding="utf-8"))
    env = jinja2.Environment(loader=loader, undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True)
    env.filters["f"] = _fmt
    env.filters["g"] = _sig
    return env.get_template("rig.md.j2").render(**_context(summary))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fivebar.runtime.rigdoc", description=__doc__.split("\n\n")[0])
    parser.add_argument("--from", dest="source", type=Path, default=None,
                        help="a demo's summary.json to adopt as docs/rig_summary.json first")
    parser.add_argument("--check", action="store_true", help="exit 1 when docs/rig.md is not what docs/rig_summary.json gives")
    args = parser.parse_args(argv)
    if args.source is not None:
        if args.check:
            parser.error("--from and --check exclude each other")
        SUMMARY.write_text(record_text(json.loads(args.source.read_text(encoding="utf-8"))), encoding="utf-8")
    record = SUMMARY.read_text(encoding="utf-8")
    text = render_rig_doc(json.loads(record))
    if args.check:
        if record != record_text(json.loads(record)):
            print(f"stale: {SUMMARY.name} holds wall-clock fields ({', '.join(sorted(WALL_CLOCK_FIELDS))}) or is not in "
                  "its canonical form; adopt the run with `python -m fivebar.runtime.rigdoc --from SUMMARY`", file=sys.stderr)
            return 1
        if not DOC.exists() or DOC.read_text(encoding="utf-8") != text:
            print("stale: docs/rig.md differs from what docs/rig_summary.json gives; run "
                  "`python -m fivebar.runtime.rigdoc` (after `make demo`: --from out/demo/summary.json) and commit both",
                  file=sys.stderr)
            return 1
        print("fresh: docs/rig.md", file=sys.stderr)
        return 0
    DOC.write_text(text, encoding="utf-8")
    print(f"wrote {DOC}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
