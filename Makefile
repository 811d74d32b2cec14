# Two entry points (see README): `make demo` and `make test`. Both set up .venv first.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test test-long examples bench clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	# torch first and pinned: on these machines 2.13.0 is a local CPU build, while an
	# unpinned request would download a multi-GB CUDA build
	$(BIN)/pip install --quiet --disable-pip-version-check torch==2.13.0
	$(BIN)/pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $@

demo: $(BIN)/.installed
	$(BIN)/trajc compile examples/ur5e_palletize.yaml --fields position,velocity,acceleration
	@echo "wrote examples/ur5e_palletize.csv ($$(wc -l < examples/ur5e_palletize.csv) lines)"

# The suite on every core; tests of one example share a worker (and its compile). Property
# campaigns run at their quick size here, five times larger in test-long.
PYTEST := $(BIN)/python -m pytest -n auto --dist loadgroup

test: $(BIN)/.installed
	$(BIN)/ruff check trajc tests benchmarks robots
	$(BIN)/mypy
	$(PYTEST)

test-long: $(BIN)/.installed
	HYPOTHESIS_PROFILE=long $(PYTEST)

examples: $(BIN)/.installed
	PATH="$(CURDIR)/$(BIN):$$PATH" $(MAKE) -C examples

bench: $(BIN)/.installed
	$(BIN)/pip install --quiet --disable-pip-version-check -e '.[test,bench]'
	$(BIN)/python benchmarks/bench_compile.py
	$(BIN)/python benchmarks/bench_dynamics.py
	$(BIN)/python benchmarks/bench_cartesian_ik.py
	$(BIN)/python benchmarks/bench_time_optimal.py

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
	$(MAKE) -C examples clean
