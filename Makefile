# The two commands a newcomer needs: `make demo` and `make test`. Both build .venv from scratch.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python

.PHONY: demo test bench clean

$(VENV)/.base: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e .
	touch $@

$(VENV)/.test: $(VENV)/.base
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

demo: $(VENV)/.base
	for f in examples/scenario1.toml examples/m1.toml examples/warehouse12.toml; do \
	  echo "== $$f"; $(VENV)/bin/mmapf-ql solve $$f || exit 1; done

test: $(VENV)/.test
	$(PY) -m pytest

bench: $(VENV)/.test
	$(PY) bench/run.py

clean:
	rm -rf $(VENV) build dist *.egg-info
