#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (address + undefined sanitizers, every
# undefined-behaviour report fatal) and fuzzes each for FUZZ_SECONDS seconds
# (default 60), starting from its seed corpus and dictionary. Fails on any
# crash, leak, timeout or sanitizer report. New inputs go to a scratch corpus
# under the build directory, never into fuzz/corpus/; a crashing input is left
# as fuzz/artifacts/<target>/crash-* to be fixed and added to the corpus.
#
#   fuzz/run.sh [target ...]        (targets: obj off ply stl mesh rays hits; default all)
# Environment: FUZZ_SECONDS, FUZZ_BUILD (default build-fuzz), FUZZ_JOBS (build jobs, 2),
#              CC (default clang), FUZZ_LOG (a file that receives one summary line per target).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${FUZZ_SECONDS:-60}
build=${FUZZ_BUILD:-build-fuzz}
jobs=${FUZZ_JOBS:-2}
cc=${CC:-clang}
command -v "$cc" >/dev/null || { echo "fuzz/run.sh: $cc not found (run scripts/install-deps.sh)" >&2; exit 1; }

flags="-g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all"
# Recoverable only so that fuzz/ubsan.supp can name known reports; halt_on_error
# keeps every other report of this kind fatal.
flags="$flags -fsanitize-recover=float-cast-overflow"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER="$cc" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DPH_BUILD_FUZZERS=ON -DPH_BUILD_TESTS=OFF -DPH_BUILD_TOOLS=OFF -DPH_BUILD_BENCH=OFF \
  -DPH_BUILD_SHARED=OFF -DPH_USE_OPENMP=OFF >/dev/null
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(obj off ply stl mesh rays hits)
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}" >/dev/null

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:suppressions=$root/fuzz/ubsan.supp}
status=0
for t in "${targets[@]}"; do
  work="$build/corpus-$t"
  art="$root/fuzz/artifacts/$t"
  mkdir -p "$work" "$art"
  log="$build/fuzz_$t.log"
  dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="fuzz/dict/$t.dict")
  echo "-- fuzz_$t for ${seconds}s"
  if "$build/fuzz/fuzz_$t" "${dict[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -max_len=65536 -print_final_stats=1 -artifact_prefix="$art/" \
       "$work" "fuzz/corpus/$t" >"$log" 2>&1; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
    corpus=$(find "$work" -type f | wc -l)
    line="fuzz_$t: ${execs:-?} executions in ${seconds}s, coverage ${cov:-?} edges, $corpus new corpus inputs, no crash"
    echo "$line"
    [ -z "${FUZZ_LOG:-}" ] || echo "$line" >>"$FUZZ_LOG"
    rmdir "$art" 2>/dev/null || true
  else
    status=1
    echo "fuzz_$t FAILED; the last lines of $log:" >&2
    tail -40 "$log" >&2
    echo "crashing inputs: $(ls "$art")" >&2
  fi
done
exit $status
