# The two commands a newcomer needs: `make demo` and `make test`. Both build .venv from scratch.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python

.PHONY: demo test bench bench-quick clean

$(VENV)/.base: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e .
	touch $@

$(VENV)/.test: $(VENV)/.base
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

demo: $(VENV)/.base
	$(VENV)/bin/mmapf-ql solve examples/m1.toml
	$(VENV)/bin/mmapf-ql run examples/tour.mmq

test: $(VENV)/.test
	$(PY) -m pytest

bench: $(VENV)/.test
	$(PY) bench/run.py

bench-quick: $(VENV)/.test
	$(PY) bench/run.py --quick

clean:
	rm -rf $(VENV) build dist *.egg-info
