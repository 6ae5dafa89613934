# Two commands on a fresh machine: `make demo` and `make test`. Each makes .venv and
# installs snarpy into it (building the mqI helper) the first time, and again whenever
# the build inputs change.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.snarpy-installed
# The editable install knows the package's modules by name, so a new module needs a
# reinstall: the manifest changes (and the install runs again) only when the list does.
MANIFEST := $(VENV)/.snarpy-modules

.PHONY: demo test bench lint clean-queues distclean compiled FORCE

$(MANIFEST): FORCE
	@mkdir -p $(VENV)
	@find snarpy -name '*.py' -not -path '*/__pycache__/*' | sort > $@.new
	@cmp -s $@.new $@ && rm -f $@.new || mv $@.new $@

# mqI links libzmq where the build finds it: installing (or removing) libzmq3-dev later
# changes this file, so the next make rebuilds mqI with (or without) ZeroMQ.
ZMQ := $(VENV)/.snarpy-libzmq

$(ZMQ): FORCE
	@mkdir -p $(VENV)
	@(pkg-config --modversion libzmq 2>/dev/null || echo none) > $@.new
	@cmp -s $@.new $@ && rm -f $@.new || mv $@.new $@

$(STAMP): pyproject.toml CMakeLists.txt $(wildcard mqi/*.c mqi/*.h) $(MANIFEST) $(ZMQ)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# Python's bytecode, written ahead: where PYTHONDONTWRITEBYTECODE is set (as on some CI
# machines), every process would otherwise compile snarpy's modules from source each time
# it starts, about 0.1 s of each run's start-up. Only what changed is compiled again.
compiled: $(STAMP)
	@$(PY) -m compileall -q snarpy brains examples

demo: compiled
	$(VENV)/bin/snarpy run avoid --world walls

test: compiled
	$(VENV)/bin/ruff check --quiet snarpy brains examples tests benchmarks
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check snarpy brains examples tests benchmarks

bench: compiled
	$(PY) benchmarks/ipc.py --json

clean-queues: $(STAMP)
	$(VENV)/bin/snarpy clean

distclean:
	rm -rf $(VENV) build
