# Two commands do everything on a fresh machine (they create .venv and install on first use):
#   make run    - the main job (for now: the paper scenario with the classical controllers)
#   make test   - the test suite, Basilisk cross-validation included
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test bench lint clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e ".[dev,basilisk]"
	touch $(STAMP)

run: $(STAMP)
	mkdir -p out
	$(BIN)/attitude-rl simulate scenarios/paper.yaml --controller pd --csv out/paper-pd.csv --plot out/paper-pd.png
	$(BIN)/attitude-rl simulate scenarios/paper.yaml --controller pd-fdir --csv out/paper-pd-fdir.csv --plot out/paper-pd-fdir.png
	$(BIN)/attitude-rl simulate scenarios/paper.yaml --controller pd-oracle --csv out/paper-pd-oracle.csv --plot out/paper-pd-oracle.png

test: $(STAMP)
	ATTITUDE_RL_REQUIRE_BASILISK=1 $(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_sim.py

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks

clean:
	rm -rf $(VENV) out
