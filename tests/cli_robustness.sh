#!/usr/bin/env bash
# CLI robustness: every command, given a missing file, a directory, an empty
# file, a truncated file, an unknown flag or a bad number, exits non-zero with
# exactly one line on stderr, and leaves no output file and no temporary file
# (*.tmp*) behind. Commands that read a mesh get each bad mesh; those that read
# rays get each bad ray file.
#   bash cli_robustness.sh POLYHIT TESTS_DIR
set -u
ph=$1
data=$2/data
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
mesh=$data/cube.obj

printf '' >"$work/empty.obj"
head -c 40 "$data/cube_le.ply" >"$work/truncated.ply"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n' >"$work/badindex.obj"
mkdir "$work/dir.obj"
"$ph" rays "$mesh" --kind random -n 10 -o "$work/good.rays" >/dev/null 2>&1 || { echo "cannot make rays"; exit 1; }
head -c 40 "$work/good.rays" >"$work/truncated.rays"
printf '0 0 0 1 1\n' >"$work/bad.rays.txt"

# expect_fail NAME OUT_FILE -- COMMAND...: non-zero, one stderr line, no output left.
expect_fail() {
  local name=$1 out=$2
  shift 3
  rm -f "$work"/out* "$work"/*.tmp*
  "$@" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  local lines
  lines=$(wc -l <"$work/stderr")
  if [ $rc -eq 0 ]; then
    echo "FAIL $name: exit status 0"; fail=1
  elif [ $rc -ge 128 ]; then
    echo "FAIL $name: killed by signal $((rc - 128))"; fail=1
  fi
  if [ "$lines" -ne 1 ]; then
    echo "FAIL $name: $lines lines on stderr:"; sed 's/^/    /' "$work/stderr"; fail=1
  elif ! grep -q '[a-z]' "$work/stderr"; then
    echo "FAIL $name: empty message"; fail=1
  fi
  if [ -n "$out" ] && [ -e "$out" ]; then
    echo "FAIL $name: left $out behind"; fail=1
  fi
  if ls "$work"/*.tmp* >/dev/null 2>&1; then
    echo "FAIL $name: left a temporary file: $(ls "$work"/*.tmp*)"; fail=1
  fi
}

bad_meshes=("$work/missing.obj" "$work/dir.obj" "$work/empty.obj" "$work/truncated.ply" "$work/badindex.obj")
for m in "${bad_meshes[@]}"; do
  b=$(basename "$m")
  # An empty file is a valid empty OBJ, but a mesh without faces is refused.
  expect_fail "info $b" "" -- "$ph" info "$m"
  expect_fail "subdivide $b" "$work/out.off" -- "$ph" subdivide "$m" -o "$work/out.off"
  expect_fail "rays $b" "$work/out.rays" -- "$ph" rays "$m" --kind random -n 5 -o "$work/out.rays"
  expect_fail "trace $b" "$work/out.hits" -- "$ph" trace "$m" "$work/good.rays" -o "$work/out.hits"
done
for r in "$work/missing.rays" "$work/dir.obj" "$work/truncated.rays" "$work/bad.rays.txt"; do
  expect_fail "trace rays $(basename "$r")" "$work/out.hits" -- "$ph" trace "$mesh" "$r" -o "$work/out.hits"
done

# Unknown flags and bad numbers, command by command.
expect_fail "hit unknown flag" "" -- "$ph" hit --frobnicate
expect_fail "hit bad ray" "" -- "$ph" hit --ray "0 0 x 0 0 1" --polygon "0 0 0, 1 0 0, 0 1 0"
expect_fail "hit short ray" "" -- "$ph" hit --ray "0 0 1" --polygon "0 0 0, 1 0 0, 0 1 0"
expect_fail "info unknown flag" "" -- "$ph" info "$mesh" --frobnicate
expect_fail "info no file" "" -- "$ph" info
expect_fail "rays unknown flag" "$work/out.rays" -- "$ph" rays "$mesh" --kind random -n 5 -o "$work/out.rays" --frobnicate
expect_fail "rays bad count" "$work/out.rays" -- "$ph" rays "$mesh" --kind random -n 5x -o "$work/out.rays"
expect_fail "rays negative count" "$work/out.rays" -- "$ph" rays "$mesh" --kind random -n -5 -o "$work/out.rays"
expect_fail "rays huge count" "$work/out.rays" -- "$ph" rays "$mesh" --kind random -n 99999999999999999999 -o "$work/out.rays"
expect_fail "rays bad kind" "$work/out.rays" -- "$ph" rays "$mesh" --kind sideways -n 5 -o "$work/out.rays"
expect_fail "rays bad seed" "$work/out.rays" -- "$ph" rays "$mesh" --kind random -n 5 --seed 1.5 -o "$work/out.rays"
expect_fail "rays no output" "" -- "$ph" rays "$mesh" --kind random -n 5
expect_fail "trace unknown flag" "$work/out.hits" -- "$ph" trace "$mesh" "$work/good.rays" -o "$work/out.hits" --frobnicate
expect_fail "trace bad threads" "$work/out.hits" -- "$ph" trace "$mesh" "$work/good.rays" -o "$work/out.hits" --threads two
expect_fail "trace negative threads" "$work/out.hits" -- "$ph" trace "$mesh" "$work/good.rays" -o "$work/out.hits" --threads -1
expect_fail "trace bad rule" "$work/out.hits" -- "$ph" trace "$mesh" "$work/good.rays" -o "$work/out.hits" --rule odd
expect_fail "trace output is a directory" "" -- "$ph" trace "$mesh" "$work/good.rays" -o "$work/dir.obj"
expect_fail "trace output in a missing directory" "$work/nodir/out.hits" -- "$ph" trace "$mesh" "$work/good.rays" -o "$work/nodir/out.hits"
expect_fail "subdivide unknown flag" "$work/out.off" -- "$ph" subdivide "$mesh" -o "$work/out.off" --frobnicate
expect_fail "subdivide bad levels" "$work/out.off" -- "$ph" subdivide "$mesh" --levels x -o "$work/out.off"
expect_fail "subdivide zero levels" "$work/out.off" -- "$ph" subdivide "$mesh" --levels 0 -o "$work/out.off"
expect_fail "unknown command" "" -- "$ph" frobnicate
for cmd in render inside; do
  expect_fail "$cmd missing file" "$work/out.png" -- "$ph" $cmd "$work/missing.obj" -o "$work/out.png"
  expect_fail "$cmd unknown flag" "$work/out.png" -- "$ph" $cmd "$mesh" --frobnicate -o "$work/out.png"
done

# A failed write over an existing output keeps the old file whole.
printf 'old\n' >"$work/keep.hits"
"$ph" trace "$mesh" "$work/truncated.rays" -o "$work/keep.hits" >/dev/null 2>&1
[ "$(cat "$work/keep.hits")" = old ] || { echo "FAIL a failed trace replaced its output"; fail=1; }

[ $fail -eq 0 ] && echo "cli robustness: all passed"
exit $fail
