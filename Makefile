# One command to set up and run the paper scenario, one to set up and run the tests.
VENV ?= .venv
PY := $(VENV)/bin/python
BB := $(VENV)/bin/baitball

# Python keeps the bytecode it compiles, and pytest its rewritten test modules, for the
# next run (and the next xdist worker): an environment that turns that off is overridden.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: demo test test-quick browser bench clean

# The venv, once; the installs below add to it, each with its own stamp, so `make demo`
# then `make test` installs only the rest. --no-compile: pip does not byte-compile every
# module of every package (some 40% of the install's time); Python compiles and keeps
# those a run imports.
$(PY):
	python3 -m venv $(VENV)

# What `make demo` needs: the core dependencies alone. The paper run, its figures (and
# `baitball animate`'s GIF, through matplotlib's Pillow) and the tracking case import
# nothing else.
$(VENV)/.installed-core: pyproject.toml | $(PY)
	$(PY) -m pip install -q --no-compile -e .
	touch $@

# What the test suite runs besides: animation, sweeps on Dask, the environments, the
# learning stack (torch, TorchRL, SB3), the bench's peers, pytest and its plug-ins.
# BenchMARL without its own requirements: they ask for torchvision, which it never
# imports and which PyPI builds for another torch; what it does import comes with [rl].
$(VENV)/.installed-all: pyproject.toml $(VENV)/.installed-core
	$(PY) -m pip install -q --no-compile -e ".[all]"
	$(PY) -m pip install -q --no-compile --no-deps benchmarl==1.5.2
	touch $@

demo: $(VENV)/.installed-core
	$(BB) run --preset paper --seed 0 --out out/paper
	$(BB) track --out out/track

browser:
	scripts/install-browser.sh

# the whole suite, on both cores (pytest-xdist); tests/conftest.py compiles the kernels
# once into numba's cache before the workers start
test: $(VENV)/.installed-all browser
	$(PY) -m pytest -n 2 --durations=30

# the suite without the tests marked slow, on both cores
test-quick: $(VENV)/.installed-all
	$(PY) -m pytest -m "not slow" -q -n 2

bench: $(VENV)/.installed-all
	$(PY) benchmarks/episode.py

clean:
	rm -rf out .pytest_cache
