# The two set-up commands of the README: `make demo` runs the main job, `make test` the tests.
# Each creates or reuses the virtual environment in .venv and installs what is missing
# (Debian packages through scripts/install-debian-packages.sh, Python packages from
# pyproject.toml's extras), then runs.

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.tourguide-installed
DEMO_OUT ?= runs/demo
# The default acoustic model (speech.pocketsphinx_hmm = "generated:espeak-map-mixed"), generated
# from the repository's files: espeak-ng enrollment + MAP adaptation, ~2 min, deterministic.
SPEECH_MODEL := dialog/speech/adaptation/generated/espeak-map-mixed/recipe.txt

.PHONY: demo test bench lint setup clean

setup: $(STAMP) $(SPEECH_MODEL)

$(STAMP): pyproject.toml scripts/install-debian-packages.sh
	bash scripts/install-debian-packages.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[speech,dev]'
	touch $(STAMP)

$(SPEECH_MODEL): $(STAMP) dialog/speech/adapt.py
	$(BIN)/tourguide adapt --generated espeak-map-mixed

demo: $(STAMP) $(SPEECH_MODEL)
	$(BIN)/tourguide demo -o $(DEMO_OUT)

test: $(STAMP) $(SPEECH_MODEL)
	$(BIN)/python -m pytest -q

bench: $(STAMP) $(SPEECH_MODEL)
	$(BIN)/tourguide bench --json runs/bench.json

lint: $(STAMP)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) runs .pytest_cache
