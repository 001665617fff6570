#!/usr/bin/env bash
# install_test.sh - checks that an installed polyhit is usable: `cmake --install`
# of the build tree into a temporary prefix, then examples/ configured and built
# against that prefix with find_package(polyhit) (shared and static targets),
# run, and lecture_steps.c compiled once more with pkg-config's flags alone.
# Usage: bash install_test.sh BUILD_DIR SOURCE_DIR C_COMPILER [EXTRA_FLAGS]
#   EXTRA_FLAGS: compile/link flags the installed library needs in every program
#   that links it (the sanitizer flags of a sanitizer build), may be empty.
set -euo pipefail
build=${1:?usage: install_test.sh BUILD_DIR SOURCE_DIR C_COMPILER [EXTRA_FLAGS]}
src=${2:?missing SOURCE_DIR}
cc=${3:?missing C_COMPILER}
extra=${4:-}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/polyhit-install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix

step() { echo "== $*"; }
die() { echo "install_test: $*" >&2; exit 1; }

step "cmake --install $build --prefix $prefix"
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; die "cmake --install failed"; }

# What an installation must contain.
for f in include/polyhit/polyhit.h include/polyhit/core.h include/polyhit/geom.h bin/polyhit; do
  [ -e "$prefix/$f" ] || die "missing $f in the installation"
done
cfg=$(find "$prefix" -name polyhitConfig.cmake | head -n 1)
pc=$(find "$prefix" -name polyhit.pc | head -n 1)
[ -n "$cfg" ] || die "no polyhitConfig.cmake installed"
[ -n "$pc" ] || die "no polyhit.pc installed"
libdir=$(dirname "$(dirname "$pc")")
ls "$libdir"/libpolyhit.a >/dev/null || die "no static library in $libdir"

step "the installed CLI runs"
"$prefix/bin/polyhit" hit --ray "0.2 0.3 1  0 0 -1" --polygon "0 0 0, 1 0 0, 1 1 0, 0 1 0" >"$tmp/hit.txt" ||
  die "installed polyhit hit failed"
grep -q "HIT at t = 1" "$tmp/hit.txt" || die "installed polyhit hit did not report the hit"

step "examples/ with find_package(polyhit CONFIG REQUIRED)"
cmake -S "$src/examples" -B "$tmp/examples" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_C_FLAGS="$extra" -DCMAKE_EXE_LINKER_FLAGS="$extra" >"$tmp/configure.log" ||
  { cat "$tmp/configure.log"; die "configuring examples/ against the installation failed"; }
cmake --build "$tmp/examples" >"$tmp/build.log" || { cat "$tmp/build.log"; die "building examples/ failed"; }

# The examples must have used the installed headers, not the source tree's.
grep -rq -- "$src/include" "$tmp/examples/build.ninja" && die "examples/ saw the source tree's include/"

expected="weights (0.333333, 0.333333, 0.333333) -> colour (0.333333, 0.333333, 0.333333)"
for exe in lecture_steps lecture_steps_static; do
  step "run $exe"
  out=$("$tmp/examples/$exe") || die "$exe failed"
  printf '%s\n' "$out"
  case "$out" in *"$expected"*) ;; *) die "$exe: no '$expected' in its output" ;; esac
done
step "run readme_example"
out=$("$tmp/examples/readme_example") || die "readme_example failed"
printf '%s\n' "$out"
case "$out" in "hit 1 at t = 1, weights "*) ;; *) die "readme_example: unexpected output" ;; esac
step "run trace_mesh on tests/data/cube.obj"
out=$("$tmp/examples/trace_mesh" "$src/tests/data/cube.obj" 1000) || die "trace_mesh failed"
printf '%s\n' "$out"
case "$out" in *" of 1000 rays hit, "*"ray "*": face "*) ;; *) die "trace_mesh: unexpected output" ;; esac

step "cc lecture_steps.c \$(pkg-config --cflags --libs polyhit)"
export PKG_CONFIG_PATH="$libdir/pkgconfig"
flags=$(pkg-config --cflags --libs polyhit) || die "pkg-config does not know polyhit"
echo "pkg-config: $flags"
# pkg-config links the shared library when there is one: the rpath lets the
# program find it in the temporary prefix.
# shellcheck disable=SC2086
"$cc" -std=c11 $extra "$src/examples/lecture_steps.c" $flags -Wl,-rpath,"$libdir" -o "$tmp/lecture_steps_pc" ||
  die "compiling with pkg-config's flags failed"
out=$("$tmp/lecture_steps_pc") || die "the pkg-config build failed to run"
case "$out" in *"$expected"*) ;; *) die "pkg-config build: no '$expected' in its output" ;; esac

step "static link with pkg-config --static"
sflags=$(pkg-config --cflags --libs --static polyhit) || die "pkg-config --static failed"
echo "pkg-config --static: $sflags"
# -DPH_STATIC is what the CMake target adds for the static library; with
# pkg-config a static user passes it (only needed on Windows, harmless here).
# shellcheck disable=SC2086
"$cc" -std=c11 $extra -DPH_STATIC "$src/examples/lecture_steps.c" -L"$libdir" -Wl,-Bstatic -lpolyhit -Wl,-Bdynamic \
  $(pkg-config --libs-only-other --static polyhit) $(pkg-config --libs-only-l --static polyhit | sed 's/-lpolyhit//') \
  $(pkg-config --cflags polyhit) -o "$tmp/lecture_steps_pc_static" || die "static link with pkg-config failed"
out=$("$tmp/lecture_steps_pc_static") || die "the static pkg-config build failed to run"
case "$out" in *"$expected"*) ;; *) die "static pkg-config build: no '$expected' in its output" ;; esac

echo "install_test: ok"
