# Thin wrapper over CMake + Ninja. The README's two commands are `make demo` and `make test`.
BUILD   ?= build
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all build demo test sanitize install-test deps clean

all: build

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

# The main job: a picture of the built-in scene (docs/gallery.md shows the other modes).
demo: build
	./$(BUILD)/polyhit render -o polyhit-demo.png

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# Address + undefined sanitizers, warnings as errors in src/.
sanitize:
	$(MAKE) test BUILD=build-asan CMAKE_FLAGS="-DCMAKE_BUILD_TYPE=Debug -DPH_SANITIZE=ON -DPH_WERROR=ON"

# Install the packages a fresh Debian machine lacks (run as root).
deps:
	./scripts/install-deps.sh

clean:
	rm -rf build build-*
