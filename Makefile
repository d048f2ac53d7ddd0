# fivebar -- every target works on a fresh clone: the first one run creates .venv and
# installs the project into it from its own files (pyproject.toml).
PYTHON ?= python3
VENV   := .venv
VPY    := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
OUT    ?= out/demo
INSTALL_MINUTES := 1-3

.PHONY: bench-ab bench-record perf-record perf-doc check-perf-doc identification-record bench-viewer drawing-real drawing-real-preview help venv regenerate check-generated diff-appendix check-appendix rig-doc check-rig-doc hil-doc singularity-doc check-singularity-doc test wheel-check bench bench-check docs check-docs first-run demo clean

help:
	@echo "make demo             the main job: the thesis experiment on the emulated rig and a drawing (writes $(OUT))"
	@echo "make test             the test suite"
	@echo "make venv             create .venv and install the project into it (every target does this first)"
	@echo "make regenerate       derive the models and rewrite generated/"
	@echo "make check-generated  fail when generated/ differs from a fresh regeneration"
	@echo "make diff-appendix    diff the thesis's printed equations against the derivation (docs/errata.md)"
	@echo "make check-appendix   fail when generated/appendix_diff.json or docs/errata.md is stale"
	@echo "make rig-doc          rewrite docs/rig.md (and its record docs/rig_summary.json) from $(OUT)/summary.json"
	@echo "make check-rig-doc    fail when docs/rig.md is not what its committed record renders"
	@echo "make wheel-check      build the wheel, install it (not editable) in a fresh venv, run the CLI and README from it"
	@echo "make hil-doc          measure the emulated HIL board's clock (bench/hil.py, ~3 min) into docs/hil_timing.json and docs/hil.md"
	@echo "make docs             re-render the measured numbers of docs/ and README from their records (the house of make demo drawn afresh, ~5 s)"
	@echo "make check-docs       fail when docs/rig.md, python-control.md, singularity.md, hil.md, identification.md or README's measured numbers differ from their records"
	@echo "make first-run        time a fresh clone's make demo (twice) and make test into bench/first_run.json (tens of minutes)"
	@echo "make bench            benchmarks; figures written to out/bench/results.json (bench/results.json is the committed record); reports missed targets, exits 0"
	@echo "make bench-check      the benchmarks, failing when a target is missed"
	@echo "make perf-record      issue 21's figures (single call, threads, cold start) into bench/perf.json and README"
	@echo "make bench-viewer     the viewer's frame times in headless Chromium into bench/viewer.json"
	@echo "make drawing-real     draw the committed real DXF files (examples/drawings/real) on the emulated rig into bench/drawing_real.json (~10 min)"
	@echo "make drawing-real-preview  the same, planned only (--controller none), into bench/drawing_real_preview.json (~2 min)"
	@echo "make bench-record     every benchmark into the committed record bench/results.json, and README's Performance table from it"
	@echo "make bench-ab         issue 15's floors: main against the commit the issue measured, same machine, into bench/ab_issue15.json (~5 min)"
	@echo "make perf-doc         re-render README's performance tables from bench/perf.json and bench/results.json"
	@echo "make check-perf-doc   fail when README's performance tables differ from bench/perf.json or bench/results.json"
	@echo "make clean            remove .venv and out/"
	@echo "make help             this list"
	@echo "the command line: $(VENV)/bin/fivebar --help (or '. $(VENV)/bin/activate', then fivebar)"
	@echo "make identification-record  measure the identification targets into docs/identification_targets.json"
	@echo "make check-singularity-doc  fail when docs/singularity.md is not what its record renders"
	@echo "make singularity-doc  record the singular crossing (docs/singularity.json, the figure) and write docs/singularity.md"

# Once per clone: pip's own lines show each package as it is collected and installed.
$(STAMP): pyproject.toml setup.py
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "fivebar needs Python >= 3.11; this is " + sys.version.split()[0] + " (make PYTHON=python3.12 ...)")'
	@echo "fivebar: creating $(VENV) and installing numpy, scipy, matplotlib, ezdxf, cffi, sympy, jinja2, pytest, pytest-xdist, hypothesis, control into it"
	@echo "fivebar: (once per clone; about $(INSTALL_MINUTES) min, mostly downloads -- longer on a slow network or a busy machine)"
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --disable-pip-version-check --progress-bar on -e '.[test]'
	@touch $(STAMP)
	@echo "fivebar: installed; the command is $(VENV)/bin/fivebar (or run '. $(VENV)/bin/activate' once, then fivebar)"

venv: $(STAMP)

regenerate: $(STAMP)
	$(VPY) -m fivebar.derive.regenerate

check-generated: $(STAMP)
	$(VPY) -m fivebar.derive.regenerate --check

diff-appendix: $(STAMP)
	$(VPY) -m fivebar.derive.appendix.diff

check-appendix: $(STAMP)
	$(VPY) -m fivebar.derive.appendix.diff --check

rig-doc: $(STAMP)
	$(VPY) -m fivebar.runtime.rigdoc --from $(OUT)/summary.json

check-rig-doc: $(STAMP)
	$(VPY) -m fivebar.runtime.rigdoc --check

hil-doc: $(STAMP)
	$(VPY) bench/hil.py --out docs/hil_timing.json
	$(VPY) -m fivebar.runtime.quarc.timingdoc --record docs/hil_timing.json

# docs/singularity.md from its record (the crossing of the parallel singularity, issue 18).
singularity-doc: $(STAMP)
	$(VPY) bench/crossing.py --record docs/singularity.json --figure docs/singularity_crossing.png
	$(VPY) -m fivebar.runtime.crossing.doc

check-singularity-doc: $(STAMP)
	$(VPY) -m fivebar.runtime.crossing.doc --check

# Two workers (pytest-xdist), a test module never split between them (its module-scoped
# fixtures run once); the compiled libraries are built once before the workers start
# (tests/conftest.py). TEST_WORKERS=0 runs it in one process.
TEST_WORKERS ?= 2
test: $(STAMP)
	$(VPY) -m pytest -q $(if $(filter 0,$(TEST_WORKERS)),,-n $(TEST_WORKERS) --dist loadscope)

wheel-check: $(STAMP)
	PYTHON=$(abspath $(VPY)) .ci/wheel-check

# Issue 23: fivebar draw on the DXF files made by CAD programs, committed gzipped with their
# sources and licence in examples/drawings/real (bench/drawing_real.py).
drawing-real: $(STAMP)
	$(VPY) bench/drawing_real.py --out bench/drawing_real.json
	$(VPY) -m fivebar.runtime.drawing.recorddoc --write

drawing-real-preview: $(STAMP)
	$(VPY) bench/drawing_real.py --controller none --out bench/drawing_real_preview.json

bench: $(STAMP)
	@mkdir -p out/bench
	$(VPY) bench/run.py --out out/bench/results.json

# The measured numbers of docs/ and the README from their committed records (runtime/docrecords.py):
# python-control's, and the house of `make demo` drawn here and now by the same command (~5 s):
# a house left in $(OUT)/drawing by an older checkout would record that checkout's figures.
docs: $(STAMP)
	$(VENV)/bin/fivebar draw examples/drawings/house.dxf --true-size --out out/docs-house
	$(VPY) -m fivebar.runtime.docrecords --write --house out/docs-house

check-docs: $(STAMP)
	$(VPY) -m fivebar.runtime.rigdoc --check
	$(VPY) -m fivebar.runtime.docrecords --check
	$(VPY) -m fivebar.runtime.crossing.doc --check
	$(VPY) -m fivebar.runtime.quarc.timingdoc --check
	$(VPY) -m fivebar.runtime.viewer.benchdoc --check
	$(VPY) -m fivebar.runtime.identification.doc --check
	$(VPY) -m fivebar.runtime.drawing.recorddoc --check

# A fresh clone's make demo (twice) and make test, timed (bench/first_run.json; tens of minutes).
first-run:
	$(PYTHON) bench/first_run.py --out bench/first_run.json

# Issue 21's figures against their alternatives in one process (bench/perf.py) into the committed
# record bench/perf.json, and README's table rendered from it (check-perf-doc: CI's comparison).
perf-record: $(STAMP)
	nice -n 10 $(VPY) bench/run.py --only perf_single_call perf_batch perf_rig_threads perf_single_run perf_peers perf_fma perf_cold_start --out bench/perf.json
	$(VPY) bench/perf_table.py

perf-doc: $(STAMP)
	$(VPY) bench/perf_table.py
	$(VPY) bench/results_table.py

check-perf-doc: $(STAMP)
	$(VPY) bench/perf_table.py --check
	$(VPY) bench/results_table.py --check
	$(VPY) bench/ab.py --check

# Issue #15's floors: main against the commit the issue measured, same machine (bench/ab_issue15.json).
bench-ab: $(STAMP)
	nice -n 10 $(VPY) bench/ab.py

# Every benchmark into the committed record bench/results.json (README's Performance table).
bench-record: $(STAMP)
	nice -n 10 $(VPY) bench/run.py --out bench/results.json
	$(VPY) bench/results_table.py
	$(VPY) -m fivebar.runtime.drawing.recorddoc --write

bench-check: $(STAMP)
	@mkdir -p out/bench
	$(VPY) bench/run.py --check --out out/bench/results.json

# The viewer's frame times in headless Chromium (bench/viewer.py), the committed record bench/viewer.json.
bench-viewer: $(STAMP)
	$(VPY) bench/run.py --only viewer_frames --out bench/viewer.json
	$(VPY) -m fivebar.runtime.viewer.benchdoc --write

demo: $(STAMP)
	$(VENV)/bin/fivebar demo --out $(OUT)
	$(VENV)/bin/fivebar draw examples/drawings/house.dxf --true-size --out $(OUT)/drawing
	$(VENV)/bin/fivebar view --out $(OUT)/view.html --run $(OUT)

identification-record: $(STAMP)
	nice -n 10 $(VPY) -m fivebar.runtime.identification.targets --out docs/identification_targets.json
	$(VPY) -m fivebar.runtime.identification.doc --write

clean:
	rm -rf $(VENV) out .pytest_cache
