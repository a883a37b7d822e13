# symkin: every target creates .venv/ if missing and installs the project into it.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
DEMO_STAMP := $(VENV)/.installed-demo-stamp
SOURCES := pyproject.toml $(shell find symkin templates -type f -not -name '*.pyc' 2>/dev/null)
PRESETS := $(sort $(basename $(notdir $(wildcard symkin/description/presets/*.toml))))
DEMO_OUT := build/demo
# pytest-xdist: a worker per core, the groups and order tests/conftest.py gives
XDIST := -n auto --dist loadgroup --no-loadscope-reorder
# one BLAS thread per process: the workers already take every core (OpenBLAS's own threads
# only spin beside them: a MuJoCo run of the mecanum took 9 % more CPU with them, the
# diffdrive's 55 % more)
ONE_THREAD := OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

# system tools the C, LaTeX and documentation tests use (they skip without them, but fail when CI=true)
SYSTEM_PACKAGES := make gcc g++ texlive-latex-base cppcheck qemu-user \
	gcc-arm-none-eabi libnewlib-arm-none-eabi gcc-arm-linux-gnueabihf libc6-dev-armhf-cross \
	chromium libjs-mathjax fonts-mathjax

.PHONY: demo test fuzz docs generate bench lint clean system-deps

NEW_VENV := test -x $(PY) || $(PYTHON) -m venv $(VENV); $(PY) -m pip install --quiet --upgrade pip

# everything (test, lint, docs, bench): every extra, which includes what the demo needs
$(STAMP): $(SOURCES)
	$(NEW_VENV)
	$(PY) -m pip install --quiet ".[test,physics,distributed,calibration,bench,docs]"
	touch $(STAMP) $(DEMO_STAMP)

# the demo: the dependencies and the physics extra only (check's default targets include mjcf,
# which loads the model in MuJoCo); no pytest, Sphinx or SymForce
$(DEMO_STAMP): $(SOURCES)
	$(NEW_VENV)
	$(PY) -m pip install --quiet ".[physics]"
	touch $(DEMO_STAMP)

## demo: derive every preset to every target, then check every target against the model and
## verify every equation of its LaTeX and Markdown documents (installs only what that needs)
demo: $(DEMO_STAMP)
	@for robot in $(PRESETS); do \
		$(VENV)/bin/symkin derive $$robot --emit all --out $(DEMO_OUT) || exit 1; \
	done
	@for robot in $(PRESETS); do \
		$(VENV)/bin/symkin check $$robot --generated $(DEMO_OUT) || exit 1; \
	done
	@docs=""; for robot in $(PRESETS); do \
		docs="$$docs $(DEMO_OUT)/$$robot/$$robot.md $(DEMO_OUT)/$$robot/$$robot.tex"; \
	done; \
	out=$$($(VENV)/bin/symkin verify-doc $$docs -q) || { echo "$$out"; exit 1; }; \
	echo "$$out" | grep -E '^[^ ]+: [0-9]+ equations checked: '
	@if command -v pdflatex > /dev/null; then \
		for robot in $(PRESETS); do \
			(cd $(DEMO_OUT)/$$robot && pdflatex -interaction=nonstopmode -halt-on-error \
				$$robot.tex > /dev/null) || { echo "pdflatex failed on $$robot.tex"; exit 1; }; \
			echo "$(DEMO_OUT)/$$robot/$$robot.pdf"; \
		done; \
	else echo "pdflatex not installed: LaTeX documents not compiled"; fi

## test: the full test suite, in parallel (pytest-xdist, one worker per core, a module's tests
## on one worker, the longest first: see tests/conftest.py), then the 15 slowest tests
test: $(STAMP)
	$(ONE_THREAD) $(PY) -m pytest $(XDIST) -q --durations=15

## fuzz: the long fuzz: every Hypothesis property (the robot, document, URDF and equation
## fuzzers) with five times CI's examples (the profile fuzz of tests/hypothesis_profiles.py)
fuzz: $(STAMP)
	$(ONE_THREAD) $(PY) -m pytest $(XDIST) -q --durations=15 -m hypothesis --hypothesis-profile fuzz

## docs: the documentation (Sphinx, MyST Markdown) into build/docs/; a warning is an error
docs: $(STAMP)
	$(PY) -m sphinx -W --keep-going -b html docs build/docs

## generate: rewrite generated/ (the committed output of every preset)
generate: $(STAMP)
	@for robot in $(PRESETS); do \
		$(VENV)/bin/symkin derive $$robot --emit all --out generated --quiet > /dev/null || exit 1; \
	done
	@echo "generated/ updated"

## bench: timings and operation counts with ratios measured in one run, SymForce side by side,
## the scaling study; writes benchmarks/results.md and benchmarks/scaling.png
bench: $(STAMP)
	$(PY) -m benchmarks.run

## system-deps: install the system tools with apt (needs root; CI runs it)
system-deps:
	apt-get install -y -qq --no-install-recommends $(SYSTEM_PACKAGES)

lint: $(STAMP)
	$(VENV)/bin/ruff check symkin tests benchmarks docs

clean:
	rm -rf $(VENV) build .pytest_cache docs/presets docs/_generated
