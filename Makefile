# fivebar -- every target works on a fresh clone: the first one run creates .venv and
# installs the project into it from its own files (pyproject.toml).
PYTHON ?= python3
VENV   := .venv
VPY    := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
OUT    ?= out/demo

.PHONY: help venv regenerate check-generated diff-appendix check-appendix rig-doc check-rig-doc singularity-doc check-singularity-doc test wheel-check bench demo clean

help:
	@echo "make demo             the main job: the thesis experiment on the emulated rig (writes $(OUT))"
	@echo "make test             the test suite"
	@echo "make regenerate       derive the models and rewrite generated/"
	@echo "make check-generated  fail when generated/ differs from a fresh regeneration"
	@echo "make diff-appendix    diff the thesis's printed equations against the derivation (docs/errata.md)"
	@echo "make check-appendix   fail when generated/appendix_diff.json or docs/errata.md is stale"
	@echo "make wheel-check      build the wheel, install it (not editable) in a fresh venv, run the CLI and README from it"
	@echo "make singularity-doc  record the singular crossing (docs/singularity.json, the figure) and write docs/singularity.md"
	@echo "make bench            benchmarks; figures written to out/bench/results.json (bench/results.json is the committed record)"

$(STAMP): pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --disable-pip-version-check -e '.[test]'
	@touch $(STAMP)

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

# docs/singularity.md from its record (the crossing of the parallel singularity, issue 18).
singularity-doc: $(STAMP)
	$(VPY) bench/crossing.py --record docs/singularity.json --figure docs/singularity_crossing.png
	$(VPY) -m fivebar.runtime.crossing.doc

check-singularity-doc: $(STAMP)
	$(VPY) -m fivebar.runtime.crossing.doc --check

test: $(STAMP)
	$(VPY) -m pytest -q

wheel-check: $(STAMP)
	PYTHON=$(abspath $(VPY)) .ci/wheel-check

bench: $(STAMP)
	@mkdir -p out/bench
	$(VPY) bench/run.py --out out/bench/results.json

demo: $(STAMP)
	$(VENV)/bin/fivebar demo --out $(OUT)
	$(VENV)/bin/fivebar draw examples/drawings/house.dxf --true-size --out $(OUT)/drawing

clean:
	rm -rf $(VENV) out .pytest_cache
