# The README's quick start: `make reproduce` and `make test`, each works on a fresh machine with Python 3.11.
# Both install the exact versions of constraints.txt (bit-identical data needs fixed versions); setup.cfg keeps
# ranges for people who manage their own environment.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin

.PHONY: reproduce test test-fast docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV) || python3 -m venv $(VENV)

$(VENV)/.installed: $(BIN)/python setup.cfg pyproject.toml constraints.txt
	$(BIN)/pip install -q -c constraints.txt -e .
	touch $@

$(VENV)/.installed-test: $(VENV)/.installed
	$(BIN)/pip install -q -c constraints.txt -e '.[test,cluster,docs,mujoco]'
	touch $@

reproduce: $(VENV)/.installed
	$(BIN)/pastil reproduce

# every test (-m "" lifts setup.cfg's "not slow"), on every core: the users of the small reproduction share one
# worker, which makes it once (tests/conftest.py); then the display tests in one process (PyBullet's GUI does not
# start in an xdist worker)
test: $(VENV)/.installed-test
	$(BIN)/ruff check . && $(BIN)/lint-imports
	$(BIN)/python -m pytest -m "not gui" -n auto --dist loadgroup --durations=25
	$(BIN)/python -m pytest -m gui --durations=10

# the fast tier for a developer's loop (under 3 minutes on 2 cores): every test not marked slow, as plain pytest
test-fast: $(VENV)/.installed-test
	$(BIN)/ruff check . && $(BIN)/lint-imports
	$(BIN)/python -m pytest -n auto --dist loadgroup --durations=25

docs: $(VENV)/.installed-test
	$(BIN)/pastil reproduce
	$(BIN)/sphinx-build -j auto -W --keep-going -q -b html docs docs/_build/html

clean:
	rm -rf $(VENV) build *.egg-info
