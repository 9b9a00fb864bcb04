# One command to set up and run the paper scenario, one to set up and run the tests.
VENV ?= .venv
PY := $(VENV)/bin/python
BB := $(VENV)/bin/baitball

.PHONY: demo test test-quick browser bench clean

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[all]"
	touch $@

demo: $(VENV)/.installed
	$(BB) run --preset paper --seed 0 --out out/paper
	$(BB) track --out out/track

browser:
	scripts/install-browser.sh

# the whole suite, on both cores (pytest-xdist)
test: $(VENV)/.installed browser
	$(PY) -m pytest -n 2

# the suite without the tests marked slow, on both cores: some 85 s on 2 cores once the
# kernels are cached (175 s on one)
test-quick: $(VENV)/.installed
	$(PY) -m pytest -m "not slow" -q -n 2

bench: $(VENV)/.installed
	$(PY) benchmarks/episode.py

clean:
	rm -rf out .pytest_cache
