#!/usr/bin/env bash
# cli_hit.sh - checks `polyhit hit`: the printed lecture steps and their values
# for known cases, the JSON form, and that each kind of bad input is refused
# with a message and a non-zero exit.
# Usage: bash cli_hit.sh POLYHIT_BINARY TESTS_DIR
set -u
bin=${1:?usage: cli_hit.sh POLYHIT_BINARY TESTS_DIR}
failures=0
checks=0

fail() {
  failures=$((failures + 1))
  echo "FAIL: $*" >&2
}

# expect_contains NAME OUTPUT NEEDLE: NEEDLE occurs literally in OUTPUT.
expect_contains() {
  checks=$((checks + 1))
  case "$2" in
    *"$3"*) ;;
    *) fail "$1: output lacks '$3'"; printf '%s\n' "$2" | sed 's/^/    | /' >&2 ;;
  esac
}

# expect_line NAME OUTPUT REGEX: some line of OUTPUT matches the extended REGEX.
expect_line() {
  checks=$((checks + 1))
  if ! printf '%s\n' "$2" | grep -Eq -- "$3"; then
    fail "$1: no line matches /$3/"
    printf '%s\n' "$2" | sed 's/^/    | /' >&2
  fi
}

# run_ok NAME ARGS...: runs polyhit hit, which must exit 0; output in $out.
run_ok() {
  local name=$1
  shift
  checks=$((checks + 1))
  out=$("$bin" hit "$@" 2>&1)
  local rc=$?
  [ $rc -eq 0 ] || fail "$name: exit status $rc, expected 0: $out"
}

# run_bad NAME WANT_RC STDERR_NEEDLE ARGS...: polyhit hit must exit with
# WANT_RC, print nothing on stdout and one line on stderr containing the needle.
run_bad() {
  local name=$1 want=$2 needle=$3
  shift 3
  checks=$((checks + 1))
  local errf
  errf=$(mktemp)
  local so
  so=$("$bin" hit "$@" 2>"$errf")
  local rc=$?
  local se
  se=$(cat "$errf")
  rm -f "$errf"
  [ $rc -eq "$want" ] || fail "$name: exit status $rc, expected $want (stderr: $se)"
  [ -z "$so" ] || fail "$name: printed on stdout: $so"
  case "$se" in
    *"$needle"*) ;;
    *) fail "$name: stderr '$se' lacks '$needle'" ;;
  esac
  [ "$(printf '%s\n' "$se" | wc -l)" -eq 1 ] || fail "$name: stderr is not one line: $se"
}

square="0 0 0, 1 0 0, 1 1 0, 0 1 0"

# The README example: a ray straight down onto the unit square. <n, d> = -1,
# t = (0 - 1)/(-1) = 1, p = (0.2, 0.3, 0), and every inside test says inside.
run_ok readme --ray "0.2 0.3 1  0 0 -1" --polygon "$square"
expect_contains readme "$out" "Newell normal N = (0, 0, 2)"
expect_line readme "$out" "area +1$"
expect_contains readme "$out" "n = N/|N| = (0, 0, 1), dist = 0"
expect_line readme "$out" "convex +yes"
expect_line readme "$out" "defects +none"
expect_contains readme "$out" "<n, d> = 0*0 + 0*0 + 1*(-1) = -1"
expect_contains readme "$out" "not parallel"
expect_contains readme "$out" "<n, p0> = 1"
expect_contains readme "$out" "t = (0 - 1) / (-1) = 1"
expect_contains readme "$out" "interval test: 0 <= 1 <= inf is true"
expect_contains readme "$out" "point p = p0 + t d = (0.2, 0.3, 0)"
expect_line readme "$out" "^  half-space +inside "
expect_line readme "$out" "^  crossing \(even-odd\) +inside "
expect_line readme "$out" "^  winding \(nonzero\) +inside +winding number 1$"
expect_line readme "$out" "^  barycentric +skipped \(triangles only\)"
expect_line readme "$out" "^  Moller-Trumbore +skipped \(triangles only\)"
expect_line readme "$out" "^  watertight +hit +winding number 1 .*front face, t = 1$"
expect_line readme "$out" "^  lecture pseudocode +(inside|outside) +contrast only"
expect_contains readme "$out" "HIT at t = 1, point (0.2, 0.3, 0), front side"
expect_contains readme "$out" "Weights (mean-value)"
# Mean value weights are a partition of unity.
expect_contains readme "$out" "(sum 1)"

# A miss: the plane point (2, 0.5, 0) is outside the square; steps 1 and 2 pass.
run_ok miss --ray "2 0.5 1  0 0 -1" --polygon "$square"
expect_contains miss "$out" "interval test: 0 <= 1 <= inf is true"
expect_contains miss "$out" "point p = p0 + t d = (2, 0.5, 0)"
expect_line miss "$out" "^  half-space +outside "
expect_line miss "$out" "^  crossing \(even-odd\) +outside "
expect_line miss "$out" "^  winding \(nonzero\) +outside +winding number 0$"
expect_line miss "$out" "^  watertight +miss "
expect_contains miss "$out" "MISS"

# Behind the origin: the plane is at t = -1, which the interval [0, inf] rejects.
run_ok behind --ray "0.5 0.5 1  0 0 1" --polygon "$square"
expect_contains behind "$out" "t = (0 - 1) / 1 = -1"
expect_contains behind "$out" "is false (the plane is behind the origin)"
expect_contains behind "$out" "MISS"

# t exactly at tmax is a hit: the interval is closed.
run_ok tmax --ray "0.5 0.5 1  0 0 -1  0 1" --polygon "$square"
expect_contains tmax "$out" "interval test: 0 <= 1 <= 1 is true"
expect_contains tmax "$out" "HIT at t = 1"

# A parallel ray: <n, d> = 0, steps 2 and 3 have nothing to work on.
run_ok parallel --ray "0 0 1  1 0 0" --polygon "$square"
expect_contains parallel "$out" "<n, d> = 0*1 + 0*0 + 1*0 = 0"
expect_contains parallel "$out" "parallel: <n, d> = 0"
expect_contains parallel "$out" "skipped: step 1 found no intersection with the plane"
expect_contains parallel "$out" "MISS"

# The pentagram's centre winds twice: outside under even-odd (crossing), inside
# under nonzero (winding number 2). The polygon is flagged self-intersecting.
star="0 1 0, -0.587785 -0.809017 0, 0.951057 0.309017 0, -0.951057 0.309017 0, 0.587785 -0.809017 0"
run_ok pentagram --ray "0 0 1  0 0 -1" --polygon "$star"
expect_line pentagram "$out" "^  crossing \(even-odd\) +outside "
expect_line pentagram "$out" "^  winding \(nonzero\) +inside +winding number 2$"
expect_line pentagram "$out" "convex +no"
expect_contains pentagram "$out" "self-intersecting"
expect_contains pentagram "$out" "the polygon is not convex"
expect_line pentagram "$out" "^  watertight +miss +winding number 2 "
run_ok pentagram-nonzero --ray "0 0 1  0 0 -1" --polygon "$star" --method watertight --rule nonzero
expect_line pentagram-nonzero "$out" "^  watertight +hit +winding number 2 \(nonzero rule\)"
expect_contains pentagram-nonzero "$out" "HIT at t = 1"

# The lecture's RGB triangle at its centroid (1, 1): barycentric weights and
# the interpolated colour are thirds.
third=0.33333334
run_ok rgb --ray "1 1 1  0 0 -1" --polygon "0 0 0, 3 0 0, 0 3 0" --attr "1 0 0, 0 1 0, 0 0 1"
expect_contains rgb "$out" "a1 = $third, a2 = $third, a3 = $third"
expect_contains rgb "$out" "D(ABC) = 4.5, D(PBC) = 1.5, D(APC) = 1.5, D(ABP) = 1.5"
expect_line rgb "$out" "^  Moller-Trumbore +hit +t = 1, u = $third, v = $third"
expect_contains rgb "$out" "Weights (barycentric) at the hit point: w0 = $third w1 = $third w2 = $third"
expect_contains rgb "$out" "Interpolated attribute: ($third, $third, $third)"

# Normals are interpolated and renormalised: the three axes, weighted a third
# each at the centroid, give (1, 1, 1)/sqrt(3) = 0.5773503 in each coordinate.
run_ok normals --ray "1 1 1  0 0 -1" --polygon "0 0 0, 3 0 0, 0 3 0" --normals "1 0 0, 0 1 0, 0 0 1"
expect_line normals "$out" "Interpolated normal: \((0\.5773502[67]+, ){2}0\.5773502[67]+\)"

# A clockwise polygon is hit from the back.
run_ok back --ray "0.2 0.3 1  0 0 -1" --polygon "0 0 0, 0 1 0, 1 1 0, 1 0 0"
expect_contains back "$out" "from the back side"
expect_line back "$out" "^  watertight +hit +winding number -1 .*back face"

# --method selects one test and the verdict's method.
run_ok method --ray "0.2 0.3 1  0 0 -1" --polygon "$square" --method crossing
expect_contains method "$out" "Verdict (crossing)"
checks=$((checks + 1))
case "$out" in *"winding (nonzero)"*) fail "method: --method crossing still shows the winding test" ;; esac

# --weights fan on the square.
run_ok fan --ray "0.2 0.3 1  0 0 -1" --polygon "$square" --weights fan
expect_contains fan "$out" "Weights (fan)"

# --help explains the options and shows examples.
out=$("$bin" hit --help)
checks=$((checks + 1))
[ $? -eq 0 ] || fail "help: non-zero exit"
for word in --ray --polygon --attr --normals --method --rule --weights --json Examples; do
  expect_contains help "$out" "$word"
done

# JSON: one object with the documented keys and values.
checks=$((checks + 1))
if command -v python3 >/dev/null 2>&1; then
  if ! "$bin" hit --ray "0.2 0.3 1  0 0 -1" --polygon "$square" --attr "1 0, 0 1, 1 1, 0 0" --json |
    python3 -c '
import json, sys
j = json.load(sys.stdin)
for k in ("ray", "polygon", "analysis", "step1", "step2", "step3", "hit", "weights", "attr", "normal"):
    assert k in j, "missing key " + k
assert j["ray"]["tmax"] is None, "tmax inf must be null"
assert j["analysis"]["plane"]["n"] == [0, 0, 1]
assert j["analysis"]["defects"] == []
assert j["step1"]["n_dot_d"] == -1 and j["step1"]["meets_plane"] is True and j["step1"]["side"] == "front"
assert j["step2"]["t"] == 1 and j["step2"]["in_interval"] is True
assert j["step2"]["point"] == [0.2, 0.3, 0]
t = j["step3"]
for k in ("half-space", "crossing", "winding", "watertight"):
    assert t[k]["inside" if k != "watertight" else "hit"] is True, k
assert t["winding"]["winding_number"] == 1
assert t["barycentric"] is None and t["moller-trumbore"] is None
assert j["hit"]["hit"] is True and j["hit"]["t"] == 1 and j["hit"]["front"] is True
assert abs(sum(j["weights"]["values"]) - 1) < 1e-6
assert len(j["attr"]) == 2
# Mean value coordinates reproduce linear functions: the weighted vertices
# give back the point.
w = j["weights"]["values"]
xs = [v[0] for v in j["polygon"]]; ys = [v[1] for v in j["polygon"]]
assert abs(sum(a * b for a, b in zip(w, xs)) - 0.2) < 1e-6
assert abs(sum(a * b for a, b in zip(w, ys)) - 0.3) < 1e-6
'; then
    fail "json: the JSON output did not parse or lacked documented values"
  fi
  if ! "$bin" hit --ray "0 0 1  1 0 0" --polygon "$square" --json |
    python3 -c '
import json, sys
j = json.load(sys.stdin)
assert j["step1"]["meets_plane"] is False and j["step2"] is None and j["hit"]["hit"] is False
assert j["weights"] is None
'; then
    fail "json-parallel: a parallel ray must give meets_plane false, step2 null, no hit"
  fi
else
  out=$("$bin" hit --ray "0.2 0.3 1  0 0 -1" --polygon "$square" --json)
  for key in '"ray"' '"analysis"' '"step1"' '"step2"' '"step3"' '"hit"' '"weights"'; do
    expect_contains json "$out" "$key"
  done
fi

# A degenerate polygon is analysed and reported, not a usage error.
run_ok zero-area --ray "0 0 1  0 0 -1" --polygon "0 0 0, 1 0 0, 2 0 0"
expect_contains zero-area "$out" "zero area"
expect_contains zero-area "$out" "MISS"

# Bad input: one clear line on stderr and exit status 2.
run_bad no-ray 2 "missing --ray" --polygon "$square"
run_bad no-polygon 2 "missing --polygon" --ray "0 0 1 0 0 -1"
run_bad ray-count 2 "expected 6 numbers" --ray "0 0 1 0 0" --polygon "$square"
run_bad ray-seven 2 "got 7" --ray "0 0 1 0 0 -1 0" --polygon "$square"
run_bad ray-garbage 2 "'1x' is not a number" --ray "0 0 1x 0 0 -1" --polygon "$square"
run_bad ray-nan 2 "NaN" --ray "0 0 nan 0 0 -1" --polygon "$square"
run_bad ray-inf 2 "infinite" --ray "0 0 inf 0 0 -1" --polygon "$square"
run_bad ray-zero-dir 2 "zero vector" --ray "0 0 1 0 0 0" --polygon "$square"
run_bad ray-empty-interval 2 "greater than tmax" --ray "0 0 1 0 0 -1 2 1" --polygon "$square"
run_bad two-vertices 2 "at least 3" --ray "0 0 1 0 0 -1" --polygon "0 0 0, 1 0 0"
run_bad vertex-dim 2 "vertex 1 has 2 numbers, expected 3" --ray "0 0 1 0 0 -1" --polygon "0 0 0, 1 0, 1 1 0"
run_bad vertex-garbage 2 "vertex 2: '1x' is not a number" --ray "0 0 1 0 0 -1" --polygon "0 0 0, 1 0 0, 1 1x 0"
run_bad vertex-nan 2 "NaN" --ray "0 0 1 0 0 -1" --polygon "0 0 0, 1 NaN 0, 1 1 0"
run_bad vertex-empty 2 "vertex 3 is empty" --ray "0 0 1 0 0 -1" --polygon "0 0 0, 1 0 0, 1 1 0,"
run_bad attr-count 2 "2 tuples for 4 vertices" --ray "0 0 1 0 0 -1" --polygon "$square" --attr "1, 2"
run_bad attr-dim 2 "tuple 1 has 1 value(s) but tuple 0 has 2" --ray "0 0 1 0 0 -1" --polygon "$square" --attr "1 2, 3, 4 5, 6 7"
run_bad normals-count 2 "3 normals for 4 vertices" --ray "0 0 1 0 0 -1" --polygon "$square" --normals "0 0 1, 0 0 1, 0 0 1"
run_bad method 2 "unknown --method 'fastest'" --ray "0 0 1 0 0 -1" --polygon "$square" --method fastest
run_bad rule 2 "--rule: 'odd' is not evenodd or nonzero" --ray "0 0 1 0 0 -1" --polygon "$square" --rule odd
run_bad weights 2 "unknown --weights" --ray "0 0 1 0 0 -1" --polygon "$square" --weights cubic
run_bad bary-weights 2 "needs a triangle" --ray "0 0 1 0 0 -1" --polygon "$square" --weights barycentric
run_bad option 2 "unknown option '--rays'" --rays "0 0 1 0 0 -1" --polygon "$square"
run_bad value 2 "option --polygon needs a value" --ray "0 0 1 0 0 -1" --polygon

echo "cli_hit: $checks checks, $failures failures"
[ $failures -eq 0 ]
