#!/usr/bin/env bash
# cli_scene.sh - checks `polyhit info`, `rays`, `trace` and `subdivide` on the
# small meshes in tests/data: the reported counts, the file sizes and formats
# of docs/formats.md, reproducibility, thread-count independence, and that bad
# input exits non-zero with one line on stderr and leaves no output file.
# Usage: bash cli_scene.sh POLYHIT_BINARY TESTS_DIR
set -u
bin=${1:?usage: cli_scene.sh POLYHIT_BINARY TESTS_DIR}
data=${2:?}/data
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
checks=0
fail() { failures=$((failures + 1)); echo "FAIL: $*" >&2; }
check() { # NAME CONDITION...
  local name=$1; shift
  checks=$((checks + 1))
  "$@" || fail "$name"
}
contains() { case "$1" in *"$2"*) return 0 ;; *) echo "    | $1" | head -20 >&2; return 1 ;; esac; }
size_is() { [ "$(stat -c %s "$1" 2>/dev/null)" = "$2" ]; }
# bad NAME EXPECTED_RC MESSAGE ARGS...: exits EXPECTED_RC, one stderr line containing MESSAGE, nothing on stdout
bad() {
  local name=$1 rc_want=$2 msg=$3; shift 3
  "$bin" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  checks=$((checks + 1))
  if [ "$rc" != "$rc_want" ]; then fail "$name: exit $rc, wanted $rc_want"; fi
  checks=$((checks + 1))
  [ "$(wc -l <"$tmp/err")" = 1 ] || { fail "$name: stderr is not one line"; cat "$tmp/err" >&2; }
  checks=$((checks + 1))
  grep -qF -- "$msg" "$tmp/err" || { fail "$name: stderr lacks '$msg'"; cat "$tmp/err" >&2; }
  checks=$((checks + 1))
  [ ! -s "$tmp/out" ] || fail "$name: printed on stdout"
}

# info: counts, degrees, closedness, JSON
out=$("$bin" info "$data/cube.obj")
check "info exit" [ $? = 0 ]
check "info vertices" contains "$out" "vertices  8"
check "info closed" contains "$out" "closed    yes"
out=$("$bin" info "$data/hexquad.off")
check "info degrees" contains "$out" "hexagons"
out=$("$bin" info --json "$data/tetra_binary.stl")
check "info json" python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert d["faces"]==4 and d["closed"] is True and d["faces_by_degree"]=={"3":4}, d' "$out"

# rays: sizes, reproducibility, seeds, text form
for kind in primary random diffuse; do
  "$bin" rays "$data/cube.obj" --kind $kind -n 1000 --seed 5 -o "$tmp/$kind.rays"
  check "rays $kind exit" [ $? = 0 ]
  check "rays $kind size" size_is "$tmp/$kind.rays" 32000
  "$bin" rays "$data/cube.obj" --kind $kind -n 1000 --seed 5 -o "$tmp/$kind.again.rays"
  check "rays $kind reproducible" cmp -s "$tmp/$kind.rays" "$tmp/$kind.again.rays"
done
"$bin" rays "$data/cube.obj" --kind random -n 1000 --seed 6 -o "$tmp/seed6.rays"
check "rays seed matters" bash -c "! cmp -s '$tmp/random.rays' '$tmp/seed6.rays'"
"$bin" rays "$data/cube.obj" --kind random -n 10 --seed 5 -o "$tmp/r.txt"
check "rays text lines" [ "$(grep -vc '^#' "$tmp/r.txt")" = 10 ]

# trace: sizes, stats line, thread independence, text form, occlusion
out=$("$bin" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/h1.hits" --threads 1 --stats)
check "trace exit" [ $? = 0 ]
check "trace size" size_is "$tmp/h1.hits" 16000
check "trace stats" python3 -c 'import sys; kv=dict(p.split("=") for p in sys.argv[1].split()); assert set(kv)>={"faces","rays","build_ms","trace_ms","mrays","hits"} and kv["rays"]=="1000" and kv["faces"]=="6", kv' "$out"
"$bin" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/h2.hits" --threads 2
check "trace threads" cmp -s "$tmp/h1.hits" "$tmp/h2.hits"
"$bin" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/h3.hits" --quality high
check "trace quality high" cmp -s "$tmp/h1.hits" "$tmp/h3.hits"
"$bin" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/h4.hits" --quality fast
check "trace quality fast" cmp -s "$tmp/h1.hits" "$tmp/h4.hits"
"$bin" trace "$data/cube.obj" "$tmp/r.txt" -o "$tmp/h.txt"
check "trace text" [ "$(grep -vc '^#' "$tmp/h.txt")" = 10 ]
"$bin" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/o.occ" --occluded
check "occluded size" size_is "$tmp/o.occ" 1000
hits=$(python3 -c 'import struct,sys; d=open(sys.argv[1],"rb").read(); print(sum(1 for i in range(0,len(d),16) if struct.unpack_from("<I",d,i+4)[0]!=0xFFFFFFFF))' "$tmp/h1.hits")
occ=$(python3 -c 'import sys; print(sum(open(sys.argv[1],"rb").read()))' "$tmp/o.occ")
check "occluded agrees with closest ($hits vs $occ)" [ "$hits" = "$occ" ]
check "random rays hit the cube" [ "$hits" -gt 100 ]
# a ray straight down the middle of the quad face hits the face with u = v = 0.5
printf '0.5 0.5 5  0 0 -1\n' > "$tmp/one.txt"
printf 'OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n' > "$tmp/quad.off"
"$bin" trace "$tmp/quad.off" "$tmp/one.txt" -o "$tmp/one.hits.txt"
check "quad uv" [ "$(grep -v '^#' "$tmp/one.hits.txt")" = "5 0 0.5 0.5" ]

# subdivide: 4 triangles a triangle, still closed
"$bin" subdivide "$data/cube.obj" --levels 2 -o "$tmp/fine.off"
out=$("$bin" info "$tmp/fine.off")
check "subdivide faces" contains "$out" "faces     96"
check "subdivide clean" contains "$out" "    none"
check "subdivide all vertices used" bash -c "! grep -q unused <<< '$out'"
check "subdivide closed" contains "$out" "closed    yes"

# bad input: one line, non-zero, no output file
bad "info missing" 1 "cannot open" info "$tmp/nope.obj"
bad "info dir" 1 "directory" info "$tmp"
printf '' > "$tmp/empty.off"
bad "info unknown option" 2 "unknown option" info --frobnicate "$data/cube.obj"
bad "rays no kind" 2 "needs MESH" rays "$data/cube.obj" -n 5 -o "$tmp/x.rays"
bad "rays bad n" 2 "-n" rays "$data/cube.obj" --kind random -n 0 -o "$tmp/x.rays"
bad "rays bad kind" 2 "--kind" rays "$data/cube.obj" --kind sideways -n 5 -o "$tmp/x.rays"
bad "rays bad seed" 2 "--seed" rays "$data/cube.obj" --kind random -n 5 --seed 1x -o "$tmp/x.rays"
bad "trace bad rule" 2 "--rule" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/x.hits" --rule odd
bad "trace bad quality" 2 "--quality" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/x.hits" --quality best
bad "trace bad threads" 2 "--threads" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp/x.hits" --threads -1
head -c 70 "$tmp/random.rays" > "$tmp/trunc.rays"
bad "trace truncated rays" 1 "byte 64" trace "$data/cube.obj" "$tmp/trunc.rays" -o "$tmp/x.hits"
bad "trace missing mesh" 1 "cannot open" trace "$tmp/nope.obj" "$tmp/random.rays" -o "$tmp/x.hits"
bad "trace output dir" 1 "directory" trace "$data/cube.obj" "$tmp/random.rays" -o "$tmp"
bad "subdivide levels" 2 "--levels" subdivide "$data/cube.obj" --levels 9 -o "$tmp/x.off"
bad "option without value" 2 "needs a value" trace "$data/cube.obj" "$tmp/random.rays" -o
check "no partial outputs" bash -c "! ls '$tmp' | grep -Eq '^x\.|tmp'"

echo "$checks checks, $failures failed"
[ "$failures" = 0 ]
