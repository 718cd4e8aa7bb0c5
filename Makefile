# The README's two commands are `make demo` and `make test`; CI runs `make test`.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: help demo test bench bench-summary bench-quality bench-outline clean

help:
	@echo "make demo    create $(VENV), install quadmesh, mesh every case in cases/ into $(OUT)/"
	@echo "make test    create $(VENV), install quadmesh with test extras, run the tests"
	@echo "make bench   speed and memory benchmark (not part of the tests)"
	@echo "make bench-summary  mesh summary and quality summary against the mesh time, 10M and 20M quads"
	@echo "make bench-outline  outline-only input against Gmsh's all-quad pipelines"
	@echo "make bench-quality  quality vs Gmsh on five domains at 100k and 1M quads (~20 min)"
	@echo "make clean   remove $(OUT)/ and caches"

# Stamps: re-install when pyproject.toml changes.
$(VENV)/.installed-demo: pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -e .
	@touch $@

$(VENV)/.installed-test: pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -e '.[test]'
	@touch $@ $(VENV)/.installed-demo

demo: $(VENV)/.installed-demo
	$(PY) examples/demo.py --out $(OUT)

test: $(VENV)/.installed-test
	$(PY) -m pytest -q

bench: $(VENV)/.installed-test
	$(PY) bench/bench.py
	$(PY) bench/bench_summary.py
	$(PY) bench/bench_convert.py

bench-summary: $(VENV)/.installed-test
	$(PY) bench/bench_summary.py

bench-outline: $(VENV)/.installed-test
	$(PY) bench/bench_outline.py
	$(PY) bench/bench_outline.py --graded
	$(PY) bench/bench_outline.py --layers
# Needs the gmsh package (a test extra); prints a Markdown table and the goals.
bench-quality: $(VENV)/.installed-test
	$(PY) bench/bench_quality.py --json $(OUT)/bench-quality.json

clean:
	rm -rf $(OUT) .pytest_cache .hypothesis
