"""The appendix diff: transcription, readings, repairs and every verdict, pinned."""
import json
import os
from importlib import resources
from pathlib import Path

import pytest
import sympy as sp

from fivebar.derive.appendix import latex
from fivebar.derive.appendix.printed import PRINTED
from fivebar.derive.appendix.readings import REPAIRS, Edit, RepairError, check_repair

#: The thesis as text: $FIVEBAR_THESIS_TEXT, else the seed file beside the checkout's parent.
SEED = Path(os.environ.get("FIVEBAR_THESIS_TEXT") or
            Path(__file__).resolve().parents[2] / "shared" / "seed" / "000_ab7580bf32ca3fde.txt")

# Every (entry, reading, variant) -> (verdict, holds_for). A change of transcription,
# repair or derivation that moves any verdict fails here.
EXPECTED = {
    ("4.12", "literal", "physical"): ("mismatch", None),
    ("4.12", "literal", "thesis"): ("mismatch", None),
    ("4.13", "literal", "physical"): ("mismatch", None),
    ("4.13", "literal", "thesis"): ("mismatch", None),
    ("4.14", "literal", "physical"): ("match", "all-parameters"),
    ("4.14", "literal", "thesis"): ("match", "all-parameters"),
    ("4.15", "literal", "physical"): ("match", "all-parameters"),
    ("4.15", "literal", "thesis"): ("match", "all-parameters"),
    ("4.16", "literal", "physical"): ("match", "all-parameters"),
    ("4.16", "literal", "thesis"): ("match", "all-parameters"),
    ("4.24", "literal", "physical"): ("mismatch", None),
    ("4.24", "literal", "thesis"): ("mismatch", None),
    ("4.25", "literal", "physical"): ("match", "all-parameters"),
    ("4.25", "literal", "thesis"): ("match", "all-parameters"),
    ("4.26", "literal", "physical"): ("match", "all-parameters"),
    ("4.26", "literal", "thesis"): ("match", "all-parameters"),
    ("4.27", "literal", "physical"): ("match", "all-parameters"),
    ("4.27", "literal", "thesis"): ("match", "all-parameters"),
    ("4.28/psi11", "literal", "physical"): ("mismatch", None),
    ("4.28/psi11", "literal", "thesis"): ("mismatch", None),
    ("4.28/psi12", "literal", "physical"): ("mismatch", None),
    ("4.28/psi12", "literal", "thesis"): ("mismatch", None),
    ("4.28/psi21", "literal", "physical"): ("mismatch", None),
    ("4.28/psi21", "literal", "thesis"): ("mismatch", None),
    ("4.28/psi22", "literal", "physical"): ("mismatch", None),
    ("4.28/psi22", "literal", "thesis"): ("mismatch", None),
    ("5.40", "literal", "physical"): ("mismatch", None),
    ("5.40", "literal", "thesis"): ("mismatch", None),
    ("5.41", "literal", "physical"): ("mismatch", None),
    ("5.41", "literal", "thesis"): ("mismatch", None),
    ("5.55/k11", "literal", "physical"): ("match", "all-parameters"),
    ("5.55/k11", "literal", "thesis"): ("match", "all-parameters"),
    ("5.55/k12", "literal", "physical"): ("match", "all-parameters"),
    ("5.55/k12", "literal", "thesis"): ("match", "all-parameters"),
    ("5.55/k13", "literal", "physical"): ("match", "all-parameters"),
    ("5.55/k13", "literal", "thesis"): ("match", "all-parameters"),
    ("5.55/k14", "literal", "physical"): ("match", "all-parameters"),
    ("5.55/k14", "literal", "thesis"): ("match", "all-parameters"),
    ("5.55/k21", "literal", "physical"): ("match", "all-parameters"),
    ("5.55/k21", "literal", "thesis"): ("match", "all-parameters"),
    ("5.55/k22", "literal", "physical"): ("mismatch", None),
    ("5.55/k22", "literal", "thesis"): ("mismatch", None),
    ("5.55/k23", "literal", "physical"): ("match", "all-parameters"),
    ("5.55/k23", "literal", "thesis"): ("match", "all-parameters"),
    ("5.55/k24", "literal", "physical"): ("match", "all-parameters"),
    ("5.55/k24", "literal", "thesis"): ("match", "all-parameters"),
    ("A.1", "literal", "physical"): ("mismatch", None),
    ("A.1", "literal", "thesis"): ("match", "all-parameters"),
    ("A.2", "literal", "physical"): ("match", "all-parameters"),
    ("A.2", "literal", "thesis"): ("match", "all-parameters"),
    ("A.3", "literal", "physical"): ("mismatch", None),
    ("A.3", "literal", "thesis"): ("match", "all-parameters"),
    ("A.4", "literal", "physical"): ("match", "all-parameters"),
    ("A.4", "literal", "thesis"): ("match", "all-parameters"),
    ("A.5", "literal", "physical"): ("match", "all-parameters"),
    ("A.5", "literal", "thesis"): ("match", "all-parameters"),
    ("A.6", "literal", "physical"): ("mismatch", None),
    ("A.6", "literal", "thesis"): ("match", "all-parameters"),
    ("A.7", "literal", "physical"): ("match", "all-parameters"),
    ("A.7", "literal", "thesis"): ("match", "all-parameters"),
    ("A.8", "literal", "physical"): ("mismatch", None),
    ("A.8", "literal", "thesis"): ("match", "all-parameters"),
    ("A.9", "literal", "physical"): ("mismatch", None),
    ("A.9", "literal", "thesis"): ("match", "all-parameters"),
    ("A.10", "literal", "physical"): ("match", "all-parameters"),
    ("A.10", "literal", "thesis"): ("match", "all-parameters"),
    ("A.11", "literal", "physical"): ("match", "all-parameters"),
    ("A.11", "literal", "thesis"): ("match", "all-parameters"),
    ("A.12", "literal", "physical"): ("match", "all-parameters"),
    ("A.12", "literal", "thesis"): ("match", "all-parameters"),
    ("A.13", "literal", "physical"): ("match", "all-parameters"),
    ("A.13", "literal", "thesis"): ("match", "all-parameters"),
    ("A.14", "literal", "physical"): ("mismatch", None),
    ("A.14", "literal", "thesis"): ("match", "all-parameters"),
    ("A.15", "literal", "physical"): ("match", "all-parameters"),
    ("A.15", "literal", "thesis"): ("match", "all-parameters"),
    ("A.16", "literal", "physical"): ("match", "all-parameters"),
    ("A.16", "literal", "thesis"): ("match", "all-parameters"),
    ("A.17", "literal", "physical"): ("factorization-differs", None),
    ("A.17", "literal", "thesis"): ("match", "all-parameters"),
    ("A.18", "literal", "physical"): ("match", "all-parameters"),
    ("A.18", "literal", "thesis"): ("match", "all-parameters"),
    ("A.19", "literal", "physical"): ("factorization-differs", None),
    ("A.19", "literal", "thesis"): ("match", "all-parameters"),
    ("A.20", "literal", "physical"): ("match", "all-parameters"),
    ("A.20", "literal", "thesis"): ("match", "all-parameters"),
    ("A.21", "literal", "physical"): ("match", "all-parameters"),
    ("A.21", "literal", "thesis"): ("match", "all-parameters"),
    ("A.22", "literal", "physical"): ("factorization-differs", None),
    ("A.22", "literal", "thesis"): ("match", "all-parameters"),
    ("A.23", "literal", "physical"): ("match", "all-parameters"),
    ("A.23", "literal", "thesis"): ("match", "all-parameters"),
    ("A.24", "literal", "physical"): ("factorization-differs", None),
    ("A.24", "literal", "thesis"): ("match", "all-parameters"),
    ("A.25", "literal", "physical"): ("match", "all-parameters"),
    ("A.25", "literal", "thesis"): ("match", "all-parameters"),
    ("A.26", "literal", "physical"): ("match", "all-parameters"),
    ("A.26", "literal", "thesis"): ("match", "all-parameters"),
    ("A.27", "literal", "physical"): ("match", "all-parameters"),
    ("A.27", "literal", "thesis"): ("match", "all-parameters"),
    ("A.28", "literal", "physical"): ("match", "all-parameters"),
    ("A.28", "literal", "thesis"): ("match", "all-parameters"),
    ("A.29", "literal", "physical"): ("match", "all-parameters"),
    ("A.29", "literal", "thesis"): ("match", "all-parameters"),
    ("A.30", "literal", "physical"): ("match", "all-parameters"),
    ("A.30", "literal", "thesis"): ("match", "all-parameters"),
    ("A.31", "literal", "physical"): ("match", "all-parameters"),
    ("A.31", "literal", "thesis"): ("match", "all-parameters"),
    ("A.32", "literal", "physical"): ("match", "all-parameters"),
    ("A.32", "literal", "thesis"): ("match", "all-parameters"),
    ("B.1", "literal", "physical"): ("unparseable", None),
    ("B.1", "literal", "thesis"): ("unparseable", None),
    ("B.1", "repaired", "physical"): ("mismatch", None),
    ("B.1", "repaired", "thesis"): ("match", "thesis-parameters-only"),
    ("B.2", "literal", "physical"): ("mismatch", None),
    ("B.2", "literal", "thesis"): ("mismatch", None),
    ("B.2", "repaired", "physical"): ("mismatch", None),
    ("B.2", "repaired", "thesis"): ("match", "thesis-parameters-only"),
    ("B.3", "literal", "physical"): ("mismatch", None),
    ("B.3", "literal", "thesis"): ("mismatch", None),
    ("B.3", "repaired", "physical"): ("mismatch", None),
    ("B.3", "repaired", "thesis"): ("match", "thesis-parameters-only"),
    ("B.4", "literal", "physical"): ("mismatch", None),
    ("B.4", "literal", "thesis"): ("mismatch", None),
    ("B.4", "repaired", "physical"): ("mismatch", None),
    ("B.4", "repaired", "thesis"): ("match", "thesis-parameters-only"),
    ("B.5", "literal", "physical"): ("unparseable", None),
    ("B.5", "literal", "thesis"): ("unparseable", None),
    ("B.5", "repaired", "physical"): ("mismatch", None),
    ("B.5", "repaired", "thesis"): ("match", "thesis-parameters-only"),
    ("B.6", "literal", "physical"): ("unparseable", None),
    ("B.6", "literal", "thesis"): ("unparseable", None),
    ("B.6", "repaired", "physical"): ("mismatch", None),
    ("B.6", "repaired", "thesis"): ("match", "thesis-parameters-only"),
    ("B.7", "literal", "physical"): ("unparseable", None),
    ("B.7", "literal", "thesis"): ("unparseable", None),
    ("B.7", "repaired", "physical"): ("mismatch", None),
    ("B.7", "repaired", "thesis"): ("match", "thesis-parameters-only"),
    ("B.8", "literal", "physical"): ("unparseable", None),
    ("B.8", "literal", "thesis"): ("unparseable", None),
    ("B.8", "repaired", "physical"): ("mismatch", None),
    ("B.8", "repaired", "thesis"): ("match", "thesis-parameters-only"),}


@pytest.fixture(scope="module")
def report():
    from fivebar.derive.appendix.diff import Differ
    return Differ(quiet=True).run()


def test_every_verdict_is_pinned(report):
    got = {(e["id"], e["reading"], e["variant"]): (e["verdict"], e["holds_for"]) for e in report["entries"]}
    assert got == EXPECTED


def test_records_have_the_documented_shape(report):
    keys = {"id", "reading", "variant", "verdict", "holds_for", "max_rel_err", "diagnosis"}
    for e in report["entries"]:
        assert set(e) == keys
        assert e["reading"] in ("literal", "repaired") and e["variant"] in ("physical", "thesis")
        assert e["verdict"] in ("match", "factorization-differs", "mismatch", "unparseable")
        assert e["holds_for"] in ("all-parameters", "thesis-parameters-only", None)
        assert isinstance(e["diagnosis"], str) and e["diagnosis"] and "\n" not in e["diagnosis"]


def test_thesis_variant_reproduces_appendix_a_and_repaired_b(report):
    for e in report["entries"]:
        if e["variant"] == "thesis" and (e["id"].startswith("A.") or (e["id"].startswith("B.") and e["reading"] == "repaired")):
            assert e["verdict"] == "match", e
            assert e["max_rel_err"] is not None and e["max_rel_err"] < 1e-9


def test_kinetic_energy_finding(report):
    rows = {r["energy"].split(" ")[0]: r for r in report["kinetic_energy"]["candidates"]}
    # Appendix A is the relative-rate energy; eq 5.41 is eq 5.35's; the rigid body is neither.
    assert rows["relative"]["appendix_A"] and not rows["physical"]["appendix_A"] and not rows["eqs"]["appendix_A"]
    assert rows["eqs"]["eq_5.41"] and not rows["relative"]["eq_5.41"]
    assert report["kinetic_energy"]["skew_symmetry"]["physical"]["full_symbolic"]
    assert not report["kinetic_energy"]["skew_symmetry"]["thesis"]["full_symbolic"]
    assert report["kinetic_energy"]["reduced_inertia_rel_diff"]["median"] > 0.05


def test_tables_in_the_report(report):
    t = report["tables"]
    assert [r["reproduced"] for r in t["table6"]] == [True] * 6 + [False]
    assert [r["reproduced"] for r in t["table7"]] == [True, True, True, False]
    assert abs(t["tool_offset"]["b_lsq_mm"] - 46.758) < 0.001
    assert all(row["follows"] for row in t["table12"].values())


def test_committed_report_is_fresh(report):
    committed = json.loads(Path(str(resources.files("fivebar.generated").joinpath("appendix_diff.json"))).read_text())
    assert committed == json.loads(json.dumps(report)), "run `make diff-appendix`"


@pytest.mark.skipif(not SEED.exists(), reason=f"the thesis text is not at {SEED}: set FIVEBAR_THESIS_TEXT to its .txt to run this test")
def test_transcription_is_verbatim():
    text = SEED.read_text(encoding="utf-8")
    for entry_id, printed in PRINTED.items():
        assert f"$${printed}$$" in text, entry_id


@pytest.mark.parametrize("entry_id", sorted(REPAIRS))
def test_repairs_are_only_their_listed_edits(entry_id):
    repaired = check_repair(entry_id)
    printed = PRINTED[entry_id]
    assert strip(repaired) == strip(printed)
    assert len(REPAIRS[entry_id]) == sum(1 for e in REPAIRS[entry_id] if e.char in "()")
    latex.parse(repaired)  # the repaired reading parses


def strip(text):
    return [(k, v) for k, v in latex.strip_parentheses(latex.tokenize(text))]


def test_a_repair_that_changes_more_than_parentheses_is_refused(monkeypatch):
    bad = list(REPAIRS["B.2"]) + [Edit("delete", 40, "a", PRINTED["B.2"][:40], "not a parenthesis")]
    monkeypatch.setitem(REPAIRS, "B.2", bad)
    with pytest.raises(RepairError, match="only touch a parenthesis"):
        check_repair("B.2")
    moved = [Edit("insert", 100, ")", PRINTED["B.2"][90:99], "wrong context")]
    monkeypatch.setitem(REPAIRS, "B.2", moved)
    with pytest.raises(RepairError, match="the text before offset 100"):
        check_repair("B.2")


def test_parser_reads_the_printed_grammar():
    a, b, c = sp.symbols("a12 a13 m13", real=True)
    p = sp.Symbol("psi12", real=True)
    assert latex.parse(r"= (a_{12}^2 m_{13})/12") == a**2 * c / 12
    # Division and implicit multiplication bind left to right: a/b c = (a/b) c.
    assert latex.parse(r"= a_{12} / a_{13} m_{13}") == a / b * c
    assert latex.parse(r"= \text{sen}(\psi_{12})^2") == sp.sin(p) ** 2
    assert latex.parse(r"= (-2)a_{12}\frac{d\psi_{12}}{dt}") == -2 * a * sp.Symbol("dpsi12", real=True)
    assert latex.parse(r"= \frac{a_{12}}{a_{13}}") == a / b
    with pytest.raises(latex.LatexError, match="never closed"):
        latex.parse(r"= (a_{12} + a_{13}")
    with pytest.raises(latex.LatexError, match="closes nothing"):
        latex.parse(r"= a_{12}) + (a_{13}")
