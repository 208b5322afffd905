# make test    - ruff + the test suite (creates .venv on first use)
# make report  - the model-versus-FE comparison report in report/
# make bench   - the benchmark scripts in benchmarks/
PYTHON_VERSION := $(shell cat .python-version)
PYTHON ?= $(shell command -v python$(PYTHON_VERSION) 2>/dev/null || \
            ls $$HOME/.pyenv/versions/$(PYTHON_VERSION)*/bin/python3 2>/dev/null | tail -n 1)
VENV := .venv
STAMP := $(VENV)/.installed
BIN := $(VENV)/bin
REPORT_DIR ?= report

.PHONY: venv test report report-quick bench lint clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	@if [ -z "$(PYTHON)" ]; then echo "Python $(PYTHON_VERSION) not found (set PYTHON=...)"; exit 1; fi
	@if [ ! -x $(BIN)/python ] || ! $(BIN)/python -c 'import sys; sys.exit(sys.version_info[:2] != tuple(map(int, "$(PYTHON_VERSION)".split("."))))'; then \
		rm -rf $(VENV); $(PYTHON) -m venv $(VENV); fi
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[fe,dev]'
	@touch $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check .

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q

report: $(STAMP)
	$(BIN)/kresling report --out $(REPORT_DIR)

report-quick: $(STAMP)
	$(BIN)/kresling report --quick --out $(REPORT_DIR)

bench: $(STAMP)
	@for f in benchmarks/bench_*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) $(REPORT_DIR) .pytest_cache .ruff_cache
