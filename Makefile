# The two commands a newcomer needs: `make demo` and `make test`. Both build .venv from scratch.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python

# What the editor and picture tests drive: real editors, a real SVG renderer, a real browser.
SYSTEM_PACKAGES := neovim emacs-nox elpa-eglot librsvg2-bin chromium
# `npm ci` leaves this file behind; it is newer than the lock file once the install is complete.
NODE_MODULES := editors/vscode/node_modules/.package-lock.json

.PHONY: demo lint test bench bench-quick soak system-deps vsix clean

$(VENV)/.base: pyproject.toml $(VENV)/.native
	$(PY) -m pip install --quiet -e .
	touch $@

# The native search core (native/cbs, Rust + PyO3, built by maturin through pip). Optional: where
# cargo is missing or the build fails, one line says so and the clingo engine answers alone.
NATIVE_SOURCES := $(wildcard native/cbs/src/*.rs) native/cbs/Cargo.toml native/cbs/pyproject.toml
$(VENV)/.native: $(NATIVE_SOURCES)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	@if command -v cargo >/dev/null && CARGO_TARGET_DIR=$(CURDIR)/native/cbs/target $(PY) -m pip install --quiet ./native/cbs; then \
	  echo "native core: mmapf_cbs installed"; \
	else \
	  echo "native core: not built (no cargo or the build failed); the pure fallback (the clingo engine) will answer"; \
	fi
	touch $@

$(VENV)/.test: $(VENV)/.base
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

demo: $(VENV)/.base
	$(VENV)/bin/mmapf-ql solve examples/m1.toml
	$(VENV)/bin/mmapf-ql run examples/tour.mmq --svg pictures
	$(VENV)/bin/mmapf-ql render examples/m1.toml --plan examples/m1-plan.json --animate -o pictures/m1.html

$(NODE_MODULES): editors/vscode/package-lock.json
	cd editors/vscode && npm ci --no-audit --no-fund --loglevel=error

# The static checks (configured in pyproject.toml): ruff's lint and format check, then mypy.
lint: $(VENV)/.test
	$(PY) -m ruff check mmapf_ql tests bench
	$(PY) -m ruff format --check mmapf_ql tests bench
	$(PY) -m mypy

test: lint $(NODE_MODULES)
	$(PY) -m pytest

# Debian packages for the editor and picture tests (CI calls this; elsewhere it says what to install).
system-deps:
	@if command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(SYSTEM_PACKAGES) >/dev/null; \
	else \
	  echo "system-deps: install these with your package manager: $(SYSTEM_PACKAGES)"; \
	fi

# The VS Code extension as editors/vscode/mmapf-ql.vsix (`code --install-extension` takes it): the
# plain vsce command, whose vscode:prepublish step type-checks and builds the minified bundle.
vsix: $(NODE_MODULES)
	cd editors/vscode && npx vsce package --out mmapf-ql.vsix

bench: $(VENV)/.test
	$(PY) bench/run.py

bench-quick: $(VENV)/.test
	$(PY) bench/run.py --quick

# The daemon under load: 4 clients x 1,000 questions, hang-ups and junk frames (not in CI).
soak: $(VENV)/.test
	$(PY) bench/soak.py

clean:
	rm -rf $(VENV) build dist *.egg-info pictures native/cbs/target editors/vscode/node_modules editors/vscode/out editors/vscode/*.vsix
