# sloshsph — quick start:  make demo  (a sloshing case with and without a baffle, plots)   make test  (the tests)
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.docs-installed

.PHONY: demo test test-slow test-all bench install docs clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/sloshsph run kishev-2006 -o out/demo/no-baffle --overwrite
	$(BIN)/sloshsph run kishev-2006-baffle-0.1 -o out/demo/baffle-0.1 --overwrite
	$(BIN)/sloshsph compare out/demo/no-baffle out/demo/baffle-0.1 --probe left_20mm --from 1.0 -o out/demo/comparison.png
	@echo "results: out/demo/comparison.png (left-wall pressure with and without the baffle, peak reduction in comparison.json);"
	@echo "         out/demo/no-baffle/ and out/demo/baffle-0.1/ (report.html, particles.png, velocity.png, probes.png, probes.csv,"
	@echo "         forces.csv, motion.csv, impacts.csv, summary.json, motion.png; particles.pvd for ParaView; sloshsph animate out/demo/no-baffle for a video)"

# `make test`: one check per capability, ~10 min from an empty Numba cache on 2 cores;
# `make test-slow`: the long tier (tests/conftest.py, SLOW); `make test-all`: both
test: $(STAMP)
	$(BIN)/python -m pytest -q -n auto -m "not slow" --durations=15

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n auto -m slow --durations=15

test-all: test test-slow

# the documentation site (docs/, mkdocs.yml) into site/, every warning an error
$(DOCS_STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[docs]"
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(BIN)/python -m mkdocs build --strict
	@echo "site: site/index.html"

bench: $(STAMP)
	$(BIN)/python -m benchmarks

clean:
	rm -rf out .pytest_cache site dist
