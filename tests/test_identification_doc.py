"""README.md's and docs/identification.md's identification numbers are what the record renders."""
from __future__ import annotations

import copy
import json

from fivebar.runtime.identification import doc


def test_the_committed_text_is_what_the_record_renders():
    assert doc.check() == []


def test_a_changed_record_changes_the_text():
    rec = json.loads(doc.RECORD.read_text(encoding="utf-8"))
    changed = copy.deepcopy(rec)
    changed["quantised"]["zz13R"]["relative_error"] = 0.0234
    changed["coverage"]["within_3_sigma"] -= 1
    assert doc.render_readme(changed) != doc.render_readme(rec)
    assert "+2.34 %" in doc.render_table(changed) and "+2.34 %" not in doc.render_table(rec)
    # The README's sentence quotes the record's worst well-excited parameter and the coverage.
    text = doc.render_readme(rec)
    worst = max((abs(rec["quantised"][n]["relative_error"]) for n in doc.well_excited(rec["quantised"])))
    assert f"within {100 * worst:.2f} %" in text
    assert f"{rec['coverage']['within_3_sigma']} of {rec['coverage']['cases']}" in text
