# bafflebench — the commands a user types. Everything else is in CMake.
#   make quick       the reduced study (installs dependencies first if missing)
#   make test        build and run the fast tests (installs dependencies first if missing)
#   make reproduce   the full 96-case study (FIDELITY=paper JOBS=1 by default)
#   make reference   reports/reference/ from a finished study (FIDELITY=quick after its reproduce)
#   make plan        what `make reproduce` would run, in what order, and its estimate (runs nothing)
#   make bench       engine speed on the standard dense chute
#   make deps        install the Debian packages we need (as root)
BUILD    ?= build
JOBS     ?= 1
FIDELITY ?= paper
RESULTS  ?= results
NPROC    := $(shell nproc 2>/dev/null || echo 2)
BIN      := $(BUILD)/experiments/bafflebench

.PHONY: all deps build test test-heavy quick reproduce reference plan bench format clean

all: build

deps:
	@scripts/deps.sh install

# Configure and build; installs dependencies first when any is missing.
build:
	@scripts/deps.sh check >/dev/null || scripts/deps.sh install
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(NPROC)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -LE heavy -j $(NPROC)

test-heavy: build
	ctest --test-dir $(BUILD) --output-on-failure -L heavy

# The reduced set (10 mm and PSD3 at 35 deg, free and baffle) at the quick fidelity, two cases
# at a time on one thread each (one at a time on a single core: a sweep never oversubscribes).
QUICK_JOBS := $(shell [ $(NPROC) -ge 2 ] && echo 2 || echo 1)
quick: build
	$(BIN) sweep --set quick --fidelity quick --jobs $(QUICK_JOBS) --threads-per-job 1 --out $(RESULTS)
	$(BIN) fit --source results --results $(RESULTS) --json $(RESULTS)/fit.json
	$(BIN) report --results $(RESULTS) --out reports/out
	$(BIN) reference --compare --results $(RESULTS)

# All 96 cases. SCHEDULER=slurm submits a job array (one case per task) and a fit + report job
# that depends on it (the report then lands in $(RESULTS)/report).
SCHEDULER ?= local
reproduce: build
ifeq ($(SCHEDULER),slurm)
	$(BIN) sweep --set full --fidelity $(FIDELITY) --slurm --out $(RESULTS)
else
	$(BIN) sweep --set full --fidelity $(FIDELITY) --jobs $(JOBS) --out $(RESULTS)
	$(BIN) fit --source results --results $(RESULTS) --json $(RESULTS)/fit.json
	$(BIN) report --results $(RESULTS) --out reports/out
	$(BIN) reference --compare --results $(RESULTS)
endif

# The committed "what you should get": reports/reference/ from the study in $(RESULTS) (run
# `make reproduce FIDELITY=quick JOBS=2` first); a test fails while it is stale.
reference: build
	$(BIN) fit --source results --results $(RESULTS) --json $(RESULTS)/fit.json
	$(BIN) report --results $(RESULTS) --out reports/out
	$(BIN) reference --results $(RESULTS) --report reports/out --fidelity $(FIDELITY)

plan: build
	$(BIN) sweep --set full --fidelity $(FIDELITY) --jobs $(JOBS) --out $(RESULTS) --dry-run

bench: build
	$(BIN) bench --threads 1
	$(BIN) bench --threads 2

format:
	@find engine fitting experiments reports reference_tables tests -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
