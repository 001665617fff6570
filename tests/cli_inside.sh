#!/usr/bin/env bash
# cli_inside.sh - checks `polyhit inside` (text and binary points, both rules,
# --stats, thread independence, the warning for meshes that are not closed,
# bad input) and `polyhit trace --count` (crossing counts, text and binary).
# Usage: bash cli_inside.sh POLYHIT_BINARY TESTS_DIR
set -u
bin=${1:?usage: cli_inside.sh POLYHIT_BINARY TESTS_DIR}
failures=0
checks=0
dir=$(mktemp -d /tmp/ph_cli_inside_XXXXXX)
trap 'rm -rf "$dir"' EXIT

fail() {
  failures=$((failures + 1))
  echo "FAIL: $*" >&2
}

# check NAME CONDITION-COMMAND...: the command must succeed.
check() {
  local name=$1
  shift
  checks=$((checks + 1))
  "$@" || fail "$name"
}

# expect_contains NAME TEXT NEEDLE
expect_contains() {
  checks=$((checks + 1))
  case "$2" in
    *"$3"*) ;;
    *) fail "$1: output lacks '$3'"; printf '%s\n' "$2" | sed 's/^/    | /' >&2 ;;
  esac
}

# run NAME EXPECTED_RC ARGS...: runs polyhit; stdout+stderr in $out, stderr in $err.
run() {
  local name=$1 want=$2
  shift 2
  checks=$((checks + 1))
  "$bin" "$@" >"$dir/stdout" 2>"$dir/stderr"
  local rc=$?
  out=$(cat "$dir/stdout" "$dir/stderr")
  err=$(cat "$dir/stderr")
  if [ "$rc" -ne "$want" ]; then
    fail "$name: exit $rc, expected $want"
    printf '%s\n' "$out" | sed 's/^/    | /' >&2
  fi
}

# The cube [0, 2]^3 of quads, counter-clockwise seen from outside, and the same
# box without its top (not closed).
cat >"$dir/cube.off" <<'END'
OFF
8 6 0
0 0 0
2 0 0
2 2 0
0 2 0
0 0 2
2 0 2
2 2 2
0 2 2
4 0 3 2 1
4 4 5 6 7
4 0 1 5 4
4 2 3 7 6
4 1 2 6 5
4 0 4 7 3
END
head -n 15 "$dir/cube.off" | sed 's/^8 6 0$/8 5 0/' >"$dir/open.off"

# Points: inside, outside, on the +x face (inside by the rule), on the -x face
# (outside), on the far vertex (inside), on the near vertex (outside).
printf '1 1 1\n3 1 1\n2 0.5 1.5\n0 0.5 1.5\n2 2 2\n0 0 0\n' >"$dir/p.txt"
expect_in=$'1\n0\n1\n0\n1\n0'

run "inside text" 0 inside "$dir/cube.off" "$dir/p.txt" -o "$dir/o.txt"
check "inside text: answers" [ "$(cat "$dir/o.txt")" = "$expect_in" ]
check "inside text: no warning for a closed mesh" [ -z "$err" ]

run "inside winding" 0 inside "$dir/cube.off" "$dir/p.txt" -o "$dir/w.txt" --rule winding
check "inside winding: answers" [ "$(cat "$dir/w.txt")" = "$expect_in" ]

# Binary points (12 bytes each, little-endian float32) and binary output.
if command -v perl >/dev/null; then
  perl -e 'print pack("f<*", 1,1,1, 3,1,1, 2,0.5,1.5, 0,0.5,1.5, 2,2,2, 0,0,0)' >"$dir/p.pts"
  run "inside binary" 0 inside "$dir/cube.off" "$dir/p.pts" -o "$dir/o.bin" --stats
  check "inside binary: one byte a point" [ "$(wc -c <"$dir/o.bin")" -eq 6 ]
  check "inside binary: answers" [ "$(od -An -tu1 "$dir/o.bin" | tr -s ' ' | sed 's/^ //')" = "1 0 1 0 1 0" ]
  checks=$((checks + 1))
  printf '%s\n' "$out" | grep -Eq '^points=6 inside=3 ms=[0-9.]+ mpoints=[0-9.]+$' ||
    fail "inside --stats: no key=value line"
  # Many points: the answer does not depend on the number of threads.
  perl -e 'srand(5); print pack("f<*", map { rand(3) - 0.5 } 1 .. 3 * 20000)' >"$dir/many.pts"
  run "inside threads 1" 0 inside "$dir/cube.off" "$dir/many.pts" -o "$dir/t1.bin" --threads 1
  run "inside threads 2" 0 inside "$dir/cube.off" "$dir/many.pts" -o "$dir/t2.bin" --threads 2
  check "inside: same bytes for 1 and 2 threads" cmp -s "$dir/t1.bin" "$dir/t2.bin"
  check "inside: some points inside" [ "$(od -An -tu1 -v "$dir/t1.bin" | tr -s ' ' '\n' | grep -c '^1$')" -gt 1000 ]
  # Truncated binary points file.
  head -c 13 "$dir/p.pts" >"$dir/short.pts"
  run "inside truncated points" 1 inside "$dir/cube.off" "$dir/short.pts" -o "$dir/x.bin"
  expect_contains "inside truncated points" "$out" "not a multiple of 12"
  expect_contains "inside truncated points" "$out" "short.pts"
  check "inside truncated points: no output" [ ! -e "$dir/x.bin" ]
fi

# A mesh that is not closed: a warning naming it and its open edges, answers anyway.
run "inside open mesh" 0 inside "$dir/open.off" "$dir/p.txt" -o "$dir/open.txt"
expect_contains "inside open mesh" "$err" "warning: $dir/open.off is not closed (4 open edges): containment is not meaningful"
check "inside open mesh: still answers" [ "$(wc -l <"$dir/open.txt")" -eq 6 ]

# Bad input and usage.
printf '1 1 1\n1 1\n' >"$dir/bad.txt"
run "inside bad text" 1 inside "$dir/cube.off" "$dir/bad.txt" -o "$dir/x.txt"
expect_contains "inside bad text" "$out" "bad.txt:2:"
expect_contains "inside bad text" "$out" "a point needs 3 numbers"
run "inside no output" 2 inside "$dir/cube.off" "$dir/p.txt"
expect_contains "inside no output" "$out" "needs MESH, POINTS and -o OUT"
run "inside bad rule" 2 inside "$dir/cube.off" "$dir/p.txt" -o "$dir/x.txt" --rule odd
expect_contains "inside bad rule" "$out" "unknown rule 'odd'"
run "inside bad threads" 2 inside "$dir/cube.off" "$dir/p.txt" -o "$dir/x.txt" --threads 0
run "inside missing mesh" 1 inside "$dir/nothere.off" "$dir/p.txt" -o "$dir/x.txt"
expect_contains "inside missing mesh" "$out" "nothere.off"
run "inside missing points" 1 inside "$dir/cube.off" "$dir/nothere.txt" -o "$dir/x.txt"
expect_contains "inside missing points" "$out" "nothere.txt"
run "inside help" 0 inside --help
expect_contains "inside help" "$out" "usage: polyhit inside MESH POINTS -o OUT"
run "top-level help lists inside" 0 --help
expect_contains "top-level help lists inside" "$out" "inside"

# trace --count: through the cube (2 crossings), from inside (1), missing (0),
# from inside out exactly through the edge x = 2, z = 2 (1: one of its two
# faces, not both, not neither), and in and out through two edges (2).
printf '%s\n' '-1 1 1 1 0 0' '1 1 1 0 1 0' '-1 5 1 1 0 0' '1 1 1 1 0 1' \
  '-1 1 -1 1 0 1' >"$dir/r.txt"
run "trace --count text" 0 trace "$dir/cube.off" "$dir/r.txt" --count -o "$dir/c.txt" --stats
check "trace --count: counts" [ "$(cat "$dir/c.txt")" = $'2\n1\n0\n1\n2' ]
checks=$((checks + 1))
printf '%s\n' "$out" | grep -Eq '^faces=6 rays=5 .* hits=6$' || fail "trace --count --stats: hits= is the sum"
run "trace --count binary" 0 trace "$dir/cube.off" "$dir/r.txt" --count -o "$dir/c.bin"
check "trace --count binary: 4 bytes a ray" [ "$(wc -c <"$dir/c.bin")" -eq 20 ]
check "trace --count binary: values" [ "$(od -An -tu4 "$dir/c.bin" | tr -s ' \n' ' ' | sed 's/^ //;s/ $//')" = "2 1 0 1 2" ]
run "trace --count --occluded" 2 trace "$dir/cube.off" "$dir/r.txt" --count --occluded -o "$dir/x"
expect_contains "trace --count --occluded" "$out" "exclusive"

echo "$checks checks, $failures failed"
[ "$failures" -eq 0 ]
