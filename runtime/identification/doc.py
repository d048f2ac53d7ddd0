"""The identification numbers of README.md and docs/identification.md, rendered from the record.

docs/identification_targets.json (``make identification-record``) is the record; the README's
sentence between the IDENT markers and docs/identification.md's table between its markers
are rendered from it here, and ``make check-docs`` fails when either differs from what the
record renders (as :mod:`fivebar.runtime.docrecords` does for its records).

    python -m fivebar.runtime.identification.doc --write   # after make identification-record
    python -m fivebar.runtime.identification.doc --check   # make check-docs
"""
from __future__ import annotations

import json
from pathlib import Path

from ..docblock import splice, write_or_check, wrapped

__all__ = ["render_readme", "render_table", "well_excited", "check", "write", "main"]

ROOT = Path(__file__).resolve().parents[2]
RECORD = ROOT / "docs" / "identification_targets.json"
README = ROOT / "README.md"
DOC = ROOT / "docs" / "identification.md"
README_BEGIN = ("<!-- identification numbers: rendered from docs/identification_targets.json "
                "(`make identification-record`); do not edit by hand -->")
README_END = "<!-- end of the identification numbers -->"
TABLE_BEGIN = ("<!-- identification table: rendered from docs/identification_targets.json "
               "(`make identification-record`); do not edit by hand -->")
TABLE_END = "<!-- end of the identification table -->"
FRICTION = ("viscous_1", "viscous_2", "coulomb_1", "coulomb_2")


def well_excited(params: dict) -> list:
    """The base parameters (not friction) with a true value and sigma <= 1 % of it."""
    return [n for n, v in params.items() if n not in FRICTION and v["truth"] != 0
            and v["std"] <= 0.01 * abs(v["truth"])]


def _worst(params: dict, names) -> tuple:
    n = max(names, key=lambda k: abs(params[k]["relative_error"]))
    return n, params[n]["relative_error"]


def _pct(x: float) -> str:
    return f"{100 * x:+.2f} %"


def render_readme(rec: dict) -> str:
    q, v = rec["quantised"], rec["vertical"]["parameters"]
    wq, wv = _worst(q, well_excited(q)), _worst(v, well_excited(v))
    fq, fv = _worst(q, FRICTION), _worst(v, FRICTION)
    cov = rec["coverage"]
    ideal = max(abs(p["relative_error"]) for p in rec["ideal"].values() if p["relative_error"] is not None)
    before = max(abs(p["relative_error"]) for p in rec["ideal_filtered_method"].values()
                 if p["relative_error"] is not None)
    h, hv = rec["holdout_trajectory_counts_rms"], rec["vertical"]["holdout_trajectory_counts_rms"]
    rot = rec["rotor_protocol"]["rotor_inertia"]
    sep = _worst(rec["rotor_protocol"]["separated"], ("zz12R", "zz22R"))
    return (f"Horizontal: the well-excited base parameters within {abs(wq[1]) * 100:.2f} % (worst {wq[0]}), "
            f"friction within {abs(fq[1]) * 100:.2f} %, a held-out trajectory reproduced within "
            f"{h['identified']:.2f} counts RMS (the nominal description: {h['nominal']:.2f}). Vertical (gravity in "
            f"the plane, {len(v)} quantities): base parameters within {abs(wv[1]) * 100:.2f} % (worst {wv[0]}), "
            f"friction within {abs(fv[1]) * 100:.2f} %, held-out {hv['identified']:.2f} counts RMS (nominal "
            f"{hv['nominal']:.2f}). Intervals (statistical σ plus the processing's systematic term): "
            f"{cov['within_3_sigma']} of {cov['cases']} true values within 3σ, {cov['within_2_sigma']} within 2σ, "
            f"over {cov['runs']} runs (two 'real' robots, three excitations, both mountings; largest "
            f"|z| {cov['max_abs_z']:.1f}, RMS z {cov['rms_z']:.2f}: conservative). Ideal sensors (2^{int(rec['ideal_counts_per_rev']).bit_length() - 1} "
            f"counts/rev), sample-exact formulation: every quantity within {ideal:.1e} relative (the filtered "
            f"formulation on the same log: {before:.1e}). The rotor inertia from a run with the links detached: "
            f"{_pct(rot['relative_error'])} (the nominal description's was {_pct(rot['nominal'] / rot['truth'] - 1)}); "
            f"with it taken out, zz12R and zz22R alone within {abs(sep[1]) * 100:.2f} %.")


def render_table(rec: dict) -> str:
    q, v, i, f = rec["quantised"], rec["vertical"]["parameters"], rec["ideal"], rec["ideal_filtered_method"]
    names = list(dict.fromkeys(list(v) + list(q)))
    rows = ["| quantity | horizontal: error | σ / value | z | vertical: error | z | ideal: sampled | ideal: filtered |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]

    def err(d, n):
        if n not in d:
            return "–"
        e = d[n]
        return _pct(e["relative_error"]) if e["relative_error"] is not None else f"{e['absolute_error']:+.1e} (true 0)"

    def rel_std(d, n):
        if n not in d or not d[n]["truth"]:
            return "–"
        return f"{100 * d[n]['std'] / abs(d[n]['truth']):.2f} %"

    def z(d, n):
        return f"{d[n]['z']:+.1f}" if n in d else "–"

    def ideal(d, n):
        if n not in d:
            return "–"
        e = d[n]
        return f"{e['relative_error']:+.1e}" if e["relative_error"] is not None else f"{e['absolute_error']:+.1e} (abs)"

    for n in names:
        rows.append(f"| {n} | {err(q, n)} | {rel_std(q, n)} | {z(q, n)} | {err(v, n)} | {z(v, n)} | {ideal(i, n)} | "
                    f"{ideal(f, n)} |")
    return "\n".join(rows)


def _rendered(path: Path, begin: str, end: str, body: str) -> tuple[str, str]:
    text = path.read_text(encoding="utf-8")
    return text, splice(text, begin, end, wrapped(begin, body, end), str(path.relative_to(ROOT)))


def write() -> list:
    rec = json.loads(RECORD.read_text(encoding="utf-8"))
    out = []
    for path, begin, end, body in ((README, README_BEGIN, README_END, render_readme(rec)),
                                   (DOC, TABLE_BEGIN, TABLE_END, render_table(rec))):
        old, new = _rendered(path, begin, end, body)
        path.write_text(new, encoding="utf-8")
        out.append(path)
    return out


def check() -> list:
    """What is stale: a rendered section that differs from what the record renders."""
    rec = json.loads(RECORD.read_text(encoding="utf-8"))
    problems = []
    for path, begin, end, body in ((README, README_BEGIN, README_END, render_readme(rec)),
                                   (DOC, TABLE_BEGIN, TABLE_END, render_table(rec))):
        old, new = _rendered(path, begin, end, body)
        if old != new:
            problems.append(f"{path.relative_to(ROOT)}: the identification numbers are not what "
                            f"{RECORD.relative_to(ROOT)} renders")
    return problems


def main(argv=None) -> int:
    return write_or_check(argv, "python -m fivebar.runtime.identification.doc", __doc__.split("\n\n")[0], write, check,
                          "run `python -m fivebar.runtime.identification.doc --write`",
                          "README.md and docs/identification.md (identification numbers)")


if __name__ == "__main__":
    raise SystemExit(main())
