# optseg — set-up, demo, tests and benchmarks. Every target installs what it needs.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.install-stamp

.PHONY: install demo test bench browser docs clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[all]"
	touch $(STAMP)

# Debian's Chromium for the studio's browser tests (Playwright drives it; nothing is downloaded by Playwright).
browser:
	@command -v chromium >/dev/null 2>&1 || test -x /usr/bin/chromium || \
	  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

demo: install
	$(BIN)/optseg reproduce --out results/
	@echo "Open results/report.html in a browser."

test: install browser
	$(BIN)/python -m pytest

bench: install
	$(BIN)/python benchmarks/run.py

docs: install
	$(BIN)/python docs/make_segmentation_benchmarks.py

clean:
	rm -rf $(VENV) results .pytest_cache
