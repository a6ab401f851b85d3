# Thin wrapper over CMake. `make run` and `make test` work on a fresh machine.
BUILD ?= build
JOBS  ?= $(shell nproc)
MICE  := $(BUILD)/apps/mice

.PHONY: all deps configure build run test test-all bench format clean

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

## Unit tests, short integration tests and smoke runs (everything but label `slow`).
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE slow

## The whole suite, slow tests included.
test-all: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	@rm -rf $(BUILD)
