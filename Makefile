# Thin wrapper over CMake + Ninja. The README's two commands are `make demo` and `make test`.
BUILD   ?= build
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all build demo test sanitize tsan fuzz install-test deps clean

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

# Thread sanitizer on the concurrent-query tests. OpenMP is off in this build:
# libgomp is not TSan-instrumented, so its barriers would be reported as races;
# test_scene_threads uses POSIX threads instead (see the file's comment).
TSAN_TESTS ?= test_scene_threads test_scene_api
tsan:
	cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DPH_USE_OPENMP=OFF \
	  -DPH_BUILD_BENCH=OFF -DPH_BUILD_SHARED=OFF -DPH_BUILD_TOOLS=OFF \
	  -DCMAKE_C_FLAGS="-fsanitize=thread -g -O1" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread"
	cmake --build build-tsan -j $(JOBS) --target $(TSAN_TESTS)
	for t in $(TSAN_TESTS); do TSAN_OPTIONS=halt_on_error=1 ./build-tsan/tests/$$t || exit 1; done

# libFuzzer on every fuzz target for FUZZ_SECONDS each (default 60); needs clang.
fuzz:
	./fuzz/run.sh

# Install the packages a fresh Debian machine lacks (run as root).
deps:
	./scripts/install-deps.sh

clean:
	rm -rf build build-*
