# omnimeter's two commands (README): `make demo` and `make test`. Both install what is missing first.
# Everything else is CMake presets (CMakePresets.json); this file only chains them.
PRESET ?= release
BUILD  := build/$(PRESET)
JOBS   ?= $(shell nproc)

.PHONY: all deps configure build test test-asan bench demo install format clean

all: build

deps:
	@bash share/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) >/dev/null

build: configure
	@cmake --build --preset $(PRESET) -j $(JOBS)

test: build
	@ctest --preset $(PRESET) -j $(JOBS)

test-asan:
	@$(MAKE) --no-print-directory test PRESET=asan

demo: deps
	@cmake --preset $(PRESET) >/dev/null
	@cmake --build --preset $(PRESET) -j $(JOBS) --target omnimeter
	@$(BUILD)/plugin/cli/omnimeter demo

bench: build
	@mkdir -p $(BUILD)/bench
	@cmake --build --preset $(PRESET) --target bench

install: build
	@cmake --install $(BUILD) >/dev/null

format:
	@git ls-files '*.cpp' '*.hpp' '*.h' '*.c' | xargs clang-format -i

clean:
	@rm -rf build
