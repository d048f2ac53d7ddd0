"""Measured numbers in docs/ and the README, from committed records (`make docs`, `make check-docs`).

Every measured number the documentation quotes comes from a JSON record committed beside
it, which a make target regenerates, and the text quoting it is rendered from that record,
so that CI can tell when either is stale (as docs/rig.md does with docs/rig_summary.json,
:mod:`fivebar.runtime.rigdoc`):

- docs/python_control.json: the ultimate gains of docs/python-control.md (python-control on
  the held-joint loop, the one-joint formula, the rig's bisection), computed here; the
  section between the ``numbers`` markers of docs/python-control.md is rendered from it;
- docs/drawing_house.json (+ docs/drawing_house.png): the house of ``make demo``
  (``--true-size``), adopted from its output folder; the README's sentence on it is
  rendered from it;
- bench/first_run.json: a fresh clone's ``make demo`` and ``make test`` (bench/first_run.py,
  ``make first-run``); the README's times are rendered from it.

    python -m fivebar.runtime.docrecords --write [--house out/demo/drawing]   # make docs
    python -m fivebar.runtime.docrecords --check                              # make check-docs

Wall-clock fields are left out of the records (only bench/first_run.json, which is about
time, keeps them): a rerun of the same computation leaves the tree clean.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np

from .rigdoc import WALL_CLOCK_FIELDS, without_wall_clock
from .docblock import report, splice

__all__ = ["python_control_record", "render_python_control", "render_house_sentence", "render_first_run",
           "check", "write", "main"]

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PYTHON_CONTROL_DOC = DOCS / "python-control.md"
PYTHON_CONTROL_RECORD = DOCS / "python_control.json"
HOUSE_RECORD = DOCS / "drawing_house.json"
HOUSE_PICTURE = DOCS / "drawing_house.png"
#: A drawing summary's wall-clock fields besides the demo's: the ordering's times.
HOUSE_WALL_CLOCK = WALL_CLOCK_FIELDS | {"wall_s", "two_opt_s"}
FIRST_RUN_RECORD = ROOT / "bench" / "first_run.json"
README = ROOT / "README.md"

BEGIN = "<!-- numbers: rendered from docs/python_control.json by `make docs`; do not edit by hand -->"
END = "<!-- end of the rendered numbers -->"
FIRST_RUN_BEGIN = "<!-- first-run times: rendered from bench/first_run.json (`make first-run`, then `make docs`) -->"
FIRST_RUN_END = "<!-- end of the first-run times -->"
#: Table 10's pose (deg), where docs/python-control.md linearises.
TABLE10_POSE_DEG = (133.4, 41.7)


def _text(record) -> str:
    return json.dumps(record, indent=1, sort_keys=True) + "\n"


# --- docs/python-control.md ------------------------------------------------------------------

def python_control_record() -> dict:
    """The cross-check numbers of docs/python-control.md, computed now (needs python-control).

    Per joint at Table 10's pose, 1 kHz, the description's viscous friction: the ultimate
    gain and period from python-control on the sampled loop with the other joint held by
    its Table 13 PID, from the one-joint formula, and from the rig's bisection; and the
    growth per period of the linear loop's dominant pole at the bisection's gain.
    """
    import control

    from .linear import held_joint_loop, linearize
    from .robot import Robot
    from .tuning import TABLE13_GAINS, linearised_ultimate_gain, ultimate_gain
    robot = Robot.default()
    P = robot.parameters
    T = 1.0 / P.sample_rate
    pose = np.radians(TABLE10_POSE_DEG)
    lin = linearize(robot, pose, viscous=P.viscous, input="motor_torque")
    joints = {}
    for joint, name in enumerate(("11", "21")):
        loop = held_joint_loop(lin, joint, T, TABLE13_GAINS)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # margin's note on its numerical method
            gm, _, wpc, _ = control.margin(loop)
        kf, tf = linearised_ultimate_gain(lin.inertia[joint, joint], P.viscous[joint], T, P.gear_ratio)
        rig = ultimate_gain(robot, joint, pose)
        poles = control.feedback(rig["kcr"] * loop, 1).poles()
        k = int(np.argmax(np.abs(poles)))
        period = 2 * np.pi / abs(np.angle(poles[k])) * T
        joints[name] = {
            "kcr_control": round(float(gm), 6), "tcr_control_s": round(float(2 * np.pi / wpc), 6),
            "kcr_one_joint": round(float(kf), 6), "tcr_one_joint_s": round(float(tf), 6),
            "kcr_rig": round(float(rig["kcr"]), 6), "tcr_rig_s": round(float(rig["tcr"]), 6),
            "growth_per_period_at_rig_kcr": round(float(np.abs(poles[k]) ** (period / T)), 6),
            "period_at_rig_kcr_s": round(float(period), 6),
        }
    return {"pose_deg": list(TABLE10_POSE_DEG), "sample_rate_hz": P.sample_rate, "viscous": list(P.viscous),
            "units": {"kcr": "N m/rad, motor side", "tcr": "s"}, "joints": joints}


def _pct(a, b) -> float:
    return 100.0 * (a / b - 1.0)


def _span(values, digits=0) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.{digits}f}" if round(lo, digits) == round(hi, digits) else f"{lo:.{digits}f}–{hi:.{digits}f}"


def render_python_control(record: dict) -> str:
    """The numbers section of docs/python-control.md, markers included."""
    j = record["joints"]
    rows = "\n".join(
        f"| {n} | {v['kcr_control']:.3f}, {v['tcr_control_s']:.4f} s | {v['kcr_one_joint']:.3f}, "
        f"{v['tcr_one_joint_s']:.4f} s | {v['kcr_rig']:.3f}, {v['tcr_rig_s']:.4f} s |" for n, v in j.items())
    rig_above = _span([_pct(v["kcr_rig"], v["kcr_control"]) for v in j.values()])
    held_above = _span([_pct(v["kcr_control"], v["kcr_one_joint"]) for v in j.values()])
    growth = " and ".join(f"{v['growth_per_period_at_rig_kcr']:.3f}" for v in j.values())
    period = _span([100 * abs(v["period_at_rig_kcr_s"] / v["tcr_rig_s"] - 1) for v in j.values()], 1)
    pose = record["pose_deg"]
    return f"""{BEGIN}
What the cross-checks find (Table 10's pose ({pose[0]:g}°, {pose[1]:g}°), {record['sample_rate_hz']:g} Hz, the
description's viscous friction; Kcr in N m/rad motor side; `docs/python_control.json`):

| joint | Kcr, Tcr: python-control, held loop | one-joint formula | rig bisection |
|---|---|---|---|
{rows}

- The rig's bisection is {rig_above} % above python-control's ultimate gain, and it should be:
  its classifier calls an oscillation "growing" above 1.02 per period, and at the
  bisection's Kcr the linearised loop's dominant pole grows by about that ({growth} per
  period), with the same period to {period} %. The held joint's PID adds damping through the
  inertia coupling, which puts the held loop's Kcr {held_above} % above the one-joint formula.
{END}"""


# --- the house of make demo (README) -----------------------------------------------------------

#: The README's sentence on the house (wrapped anywhere); its two numbers come from the record.
HOUSE_SENTENCE = re.compile(r"at\s+true\s+size\s+is\s+traced\s+within\s+([0-9.]+)\s+mm\s+\(RMS\s+([0-9.]+)\s+mm\)")


def house_numbers(record: dict) -> tuple[str, str]:
    """The house's max and rms tracking errors (mm) as the README prints them."""
    return f"{record['max_tracking_error_mm']:.2f}", f"{record['rms_tracking_error_mm']:.2f}"


def render_house_sentence(record: dict) -> str:
    mx, rms = house_numbers(record)
    return f"at true size is traced within {mx} mm (RMS {rms} mm)"


def _with_house_numbers(readme: str, record: dict) -> str:
    mx, rms = house_numbers(record)

    def put(m):
        text = m.group(0)
        return text[:m.start(1) - m.start(0)] + mx + text[m.end(1) - m.start(0):m.start(2) - m.start(0)] + rms + \
            text[m.end(2) - m.start(0):]

    return HOUSE_SENTENCE.sub(put, readme)


# --- first-run times (README) -------------------------------------------------------------------

def _duration(seconds: float) -> str:
    seconds = round(seconds)
    return f"{seconds // 60} min {seconds % 60:02d} s" if seconds >= 60 else f"{seconds} s"


def render_first_run(record: dict) -> str:
    """The README's paragraph of measured set-up times, markers included."""
    m = record["machine"]
    runs = record["runs"]

    def one(key):
        r = runs[key]
        return (f"{_duration(r['wall_s'])} ({_duration(r['cpu_s'])} CPU, load average {r['load_before']:.1f} "
                f"before, {r['load_after']:.1f} after)")

    def at(key):  # a run kept from an earlier commit than the record's newest says so
        commit = runs[key].get("commit")
        return f" (commit {commit[:7]})" if commit and commit != record.get("commit") else ""

    fresh = ""
    if "test_fresh" in runs:  # `make test` as a second clone's first command (bench/first_run.py)
        r = runs["test_fresh"]
        pip = (f"pip: {r['pip_packages_downloaded']} packages downloaded, {r['pip_packages_from_local_files']} from "
               f"local wheel files, {r['pip_packages_from_pip_cache']} from its cache"
               if "pip_packages_downloaded" in r else
               f"pip's download cache {'warm' if r.get('pip_cache_warm') else 'empty'}")
        fresh = (f"\n`make test` as the first command of a fresh clone{at('test_fresh')} (its venv, install and compiles included; "
                 f"{pip}; two test workers): {one('test_fresh')}.")
    return f"""{FIRST_RUN_BEGIN}
Measured on a fresh clone (`make first-run` writes `bench/first_run.json`): {m['cores']} cores
shared with other work, {m['platform']}, Python {m['python']}, niced; pip's download cache
{'warm' if record['pip_cache_warm'] else 'empty (every package fetched from the index)'}, the compile cache empty. `make demo`{at('demo_first')}, first run (the venv and its install included): {one('demo_first')};
later runs: {one('demo_later')}. `make test`{at('test')}: {one('test')}.{fresh} On a busy machine the wall time
is what grows; the CPU time is what the work costs.
{FIRST_RUN_END}"""


# --- write and check ------------------------------------------------------------------------------

def write(house: Path | None = None, python_control: bool = True) -> list[Path]:
    """Regenerate the records that can be made here and re-render the text quoting them."""
    written = []
    if python_control:
        PYTHON_CONTROL_RECORD.write_text(_text(python_control_record()), encoding="utf-8")
        written.append(PYTHON_CONTROL_RECORD)
    if house is not None:
        summary = json.loads((Path(house) / "summary.json").read_text(encoding="utf-8"))
        HOUSE_RECORD.write_text(_text(without_wall_clock(summary, HOUSE_WALL_CLOCK)), encoding="utf-8")
        shutil.copyfile(Path(house) / "drawing.png", HOUSE_PICTURE)
        written += [HOUSE_RECORD, HOUSE_PICTURE]
    record = json.loads(PYTHON_CONTROL_RECORD.read_text(encoding="utf-8"))
    doc = PYTHON_CONTROL_DOC.read_text(encoding="utf-8")
    PYTHON_CONTROL_DOC.write_text(splice(doc, BEGIN, END, render_python_control(record), "docs/python-control.md"),
                                  encoding="utf-8")
    readme = README.read_text(encoding="utf-8")
    if HOUSE_RECORD.exists():
        readme = _with_house_numbers(readme, json.loads(HOUSE_RECORD.read_text(encoding="utf-8")))
    if FIRST_RUN_RECORD.exists():
        readme = splice(readme, FIRST_RUN_BEGIN, FIRST_RUN_END,
                                  render_first_run(json.loads(FIRST_RUN_RECORD.read_text(encoding="utf-8"))), "README.md")
    README.write_text(readme, encoding="utf-8")
    return written + [PYTHON_CONTROL_DOC, README]


def check() -> list[str]:
    """What is stale: the text quoting a record differs from what the record renders."""
    problems = [f"{path.relative_to(ROOT)} is missing (make docs; make first-run)"
                for path in (PYTHON_CONTROL_RECORD, HOUSE_RECORD, FIRST_RUN_RECORD) if not path.exists()]
    if problems:
        return problems
    record = json.loads(PYTHON_CONTROL_RECORD.read_text(encoding="utf-8"))
    if render_python_control(record) not in PYTHON_CONTROL_DOC.read_text(encoding="utf-8"):
        problems.append("docs/python-control.md: the numbers section is not what docs/python_control.json renders")
    readme = README.read_text(encoding="utf-8")
    house = json.loads(HOUSE_RECORD.read_text(encoding="utf-8"))
    if HOUSE_RECORD.read_text(encoding="utf-8") != _text(without_wall_clock(house, HOUSE_WALL_CLOCK)):
        problems.append("docs/drawing_house.json holds wall-clock fields or is not in its canonical form")
    found = HOUSE_SENTENCE.findall(readme)
    if found != [house_numbers(house)]:
        problems.append(f"README.md: the house's numbers {found or '(sentence not found)'} are not what "
                        f"docs/drawing_house.json gives: {render_house_sentence(house)!r}")
    first = render_first_run(json.loads(FIRST_RUN_RECORD.read_text(encoding="utf-8")))
    if first not in readme:
        problems.append("README.md: the first-run times are not what bench/first_run.json renders")
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fivebar.runtime.docrecords", description=__doc__.split("\n\n")[0])
    parser.add_argument("--write", action="store_true", help="regenerate the records and re-render the text (make docs)")
    parser.add_argument("--house", type=Path, default=None,
                        help="with --write: adopt this `fivebar draw` output folder (make demo's out/demo/drawing)")
    parser.add_argument("--check", action="store_true", help="exit 1 when a text differs from its record (make check-docs)")
    args = parser.parse_args(argv)
    if args.write == args.check:
        parser.error("give exactly one of --write and --check")
    if args.write:
        for path in write(args.house):
            print(f"wrote {path.relative_to(ROOT)}", file=sys.stderr)
        return 0
    return report(check(), "run `make docs`", "docs/python-control.md, README.md (house, first-run times)")


if __name__ == "__main__":
    raise SystemExit(main())
