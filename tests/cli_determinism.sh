#!/usr/bin/env bash
# Determinism: `polyhit trace` writes byte-identical hit and occlusion files for
# 1, 2 and N threads, and with PH_FORCE_SCALAR=1 (which forces the scalar
# kernels once SIMD kernels exist; until then both runs take the same path).
#   bash cli_determinism.sh POLYHIT TESTS_DIR
set -eu
ph=$1
data=$2/data
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
# A mesh of a few thousand faces, so that the threads really split the work.
# (A tetrahedron fills only a sixth of its box, so some random rays miss.)
"$ph" subdivide "$data/tetra_binary.stl" --levels 4 -o "$work/mesh.off" >/dev/null
n_threads=$(( $(nproc 2>/dev/null || echo 4) * 2 ))
[ $n_threads -ge 4 ] || n_threads=4
for kind in primary random diffuse; do
  "$ph" rays "$work/mesh.off" --kind $kind -n 5000 --seed 7 -o "$work/$kind.rays" >/dev/null
  for mode in closest occluded; do
    flag=""
    [ $mode = occluded ] && flag=--occluded
    ref="$work/$kind.$mode.1"
    "$ph" trace "$work/mesh.off" "$work/$kind.rays" $flag --threads 1 -o "$ref" >/dev/null
    for t in 2 $n_threads; do
      "$ph" trace "$work/mesh.off" "$work/$kind.rays" $flag --threads $t -o "$work/out" >/dev/null
      cmp -s "$ref" "$work/out" || { echo "FAIL $kind $mode: --threads $t differs from --threads 1"; fail=1; }
    done
    PH_FORCE_SCALAR=1 "$ph" trace "$work/mesh.off" "$work/$kind.rays" $flag --threads 2 -o "$work/out" >/dev/null
    cmp -s "$ref" "$work/out" || { echo "FAIL $kind $mode: PH_FORCE_SCALAR=1 differs"; fail=1; }
  done
  # Text output too (the same records, printed).
  "$ph" trace "$work/mesh.off" "$work/$kind.rays" --threads 1 -o "$work/a.txt" >/dev/null
  "$ph" trace "$work/mesh.off" "$work/$kind.rays" --threads $n_threads -o "$work/b.txt" >/dev/null
  cmp -s "$work/a.txt" "$work/b.txt" || { echo "FAIL $kind: text output differs between thread counts"; fail=1; }
done
# The comparison is not vacuous: some rays hit and some miss.
hits=$("$ph" trace "$work/mesh.off" "$work/random.rays" --stats -o "$work/out" | sed -n 's/.*hits=\([0-9]*\).*/\1/p')
[ "${hits:-0}" -gt 0 ] && [ "${hits:-0}" -lt 5000 ] || { echo "FAIL: $hits of 5000 random rays hit"; fail=1; }
[ $fail -eq 0 ] && echo "determinism: 1, 2 and $n_threads threads and PH_FORCE_SCALAR agree"
exit $fail
