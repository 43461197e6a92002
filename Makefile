# Convenience targets around CMake presets. The README's Quick start uses
# `make demo` and `make test`.
JOBS ?= $(shell nproc)

.PHONY: deps configure build demo test test-release test-debug bench format clean

deps:
	bash scripts/install-deps.sh

configure:
	cmake --preset release

build: configure
	cmake --build --preset release -j $(JOBS)

# Install what is missing, build, and run the embedded default scene (into
# runs/default, replacing the outputs of an earlier demo run there).
demo: deps build
	./build/release/apps/rubble run --overwrite

# The whole test suite: every test on the release build, then the unit
# tests again on the debug build under AddressSanitizer and UBSan.
test: test-release test-debug

test-release: build
	ctest --preset release

test-debug:
	cmake --preset debug
	cmake --build --preset debug -j $(JOBS)
	ctest --preset debug

bench: build
	./build/release/apps/rubble_bench

format:
	clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	rm -rf build
