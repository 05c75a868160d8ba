# Two commands do everything on a fresh machine (they create .venv and install on first use):
#   make run    - the main job: attitude-rl paper (the paper's comparison with the shipped policies) -> out/paper
#   make test   - the test suite, Basilisk cross-validation included, in two pytest-xdist workers (a test file
#                 per worker at a time: module fixtures and the one local Ray are built once per file)
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test bench lint results clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e ".[dev,basilisk]"
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/attitude-rl paper --out out/paper

test: $(STAMP)
	ATTITUDE_RL_REQUIRE_BASILISK=1 $(BIN)/python -m pytest -n 2 --dist loadfile

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_sim.py

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks scripts
	$(BIN)/python scripts/check_text.py

results: $(STAMP)
	bash scripts/results.sh

clean:
	rm -rf $(VENV) out
