# Thin wrapper over CMake. `make run` and `make test` work on a fresh machine.
BUILD ?= build
JOBS  ?= $(shell nproc)
MICE  := $(BUILD)/apps/mice

.PHONY: all deps configure build run plots test test-asan fuzz bench format clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

## Runs the main job (the teaching demo) on built-in defaults; builds only the
## executable (the tests are built by `make test`).
run: configure
	@cmake --build $(BUILD) -j $(JOBS) --target mice
	@$(MICE) demo

## Redraws every figure of docs/img from the committed run data (docs/results/runs) with
## the recipes of plots/ (plots/redraw.sh); builds only the executable.
plots: configure
	@cmake --build $(BUILD) -j $(JOBS) --target plots

## The whole suite: unit tests (label `unit`), integration tests and smoke runs
## (`integration`), built in $(BUILD)-test with assertions on (-O2 without NDEBUG:
## Eigen checks every index and size; the timed commands use the Release build).
test: deps
	@cmake -S . -B $(BUILD)-test -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2"
	@cmake --build $(BUILD)-test -j $(JOBS)
	@cd $(BUILD)-test && ctest --output-on-failure -j $(JOBS)

## The unit tests (label `unit`) built with AddressSanitizer, UndefinedBehaviorSanitizer
## and assertions on (no NDEBUG: Eigen checks every index and size).
test-asan: deps
	@cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DMICE_SANITIZE=ON
	@cmake --build $(BUILD)-asan -j $(JOBS)
	@cd $(BUILD)-asan && ctest --output-on-failure -j $(JOBS) -L unit

## Fuzzes each parser for SECONDS seconds (libFuzzer, clang, ASan + UBSan). New inputs go to
## $(BUILD)-fuzz/corpus/TARGET, crashes to $(BUILD)-fuzz/crash-TARGET-*; fuzz/corpus holds
## the seeds and fixed crashes (docs/reliability.md "Fuzzing").
SECONDS ?= 60
FUZZ_TARGETS := cmdp_io train_config checkpoint prove_replay
fuzz:
	@bash scripts/install-deps.sh --fuzz
	@CXX=clang++ CC=clang cmake -S . -B $(BUILD)-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DMICE_FUZZ=ON -DBUILD_TESTING=OFF
	@cmake --build $(BUILD)-fuzz -j $(JOBS)
	@failed=""; for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(BUILD)-fuzz/corpus/$$t; \
	  echo "fuzz: $$t for $(SECONDS) s"; \
	  $(BUILD)-fuzz/fuzz/fuzz_$$t -max_total_time=$(SECONDS) -timeout=20 -rss_limit_mb=4096 \
	    -print_final_stats=1 -artifact_prefix=$(BUILD)-fuzz/crash-$$t- \
	    $(BUILD)-fuzz/corpus/$$t fuzz/corpus/$$t || failed="$$failed $$t"; \
	done; \
	if [ -n "$$failed" ]; then echo "fuzz: crashes in$$failed (inputs: $(BUILD)-fuzz/crash-*)"; exit 1; fi; \
	echo "fuzz: no crash in $(FUZZ_TARGETS)"

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	@rm -rf $(BUILD)
