#!/usr/bin/env bash
# cli_render.sh - checks `polyhit render`: each bad argument is refused with one
# clear line and exit status 2 (a missing mesh or an unwritable output with 1),
# no file or temporary file is left behind on failure, each output type is
# written with the right header and size, and a non-terminal stderr gets no
# progress bar, only the final timing line.
# Usage: bash cli_render.sh POLYHIT_BINARY TESTS_DIR
set -u
bin=${1:?usage: cli_render.sh POLYHIT_BINARY TESTS_DIR}
tests_dir=${2:?missing TESTS_DIR}
failures=0
checks=0
tmp=$(mktemp -d "${TMPDIR:-/tmp}/polyhit-render.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

fail() {
  failures=$((failures + 1))
  echo "FAIL: $*" >&2
}

# expect_error NAME STATUS NEEDLE ARGS...: polyhit render ARGS exits with STATUS,
# prints exactly one line on stderr containing NEEDLE, and leaves $tmp empty.
expect_error() {
  local name=$1 want=$2 needle=$3
  shift 3
  checks=$((checks + 1))
  local err rc
  err=$("$bin" render "$@" 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" -ne "$want" ]; then
    fail "$name: exit status $rc, expected $want"
  fi
  case "$err" in
    *"$needle"*) ;;
    *) fail "$name: message lacks '$needle': $err" ;;
  esac
  if [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ]; then
    fail "$name: expected one line of error, got: $err"
  fi
  if [ -n "$(ls -A "$tmp")" ]; then
    fail "$name: left files behind: $(ls -A "$tmp")"
    rm -rf "${tmp:?}"/*
  fi
}

# expect_ok NAME FILE ARGS...: renders to FILE, exit 0, one line on stderr.
expect_ok() {
  local name=$1 file=$2
  shift 2
  checks=$((checks + 1))
  local err rc
  err=$("$bin" render -o "$file" "$@" 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" -ne 0 ]; then
    fail "$name: exit status $rc: $err"
    return
  fi
  [ -s "$file" ] || fail "$name: $file not written"
  case "$err" in
    *"Mrays/s"*) ;;
    *) fail "$name: no timing line: $err" ;;
  esac
  if [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ]; then
    fail "$name: stderr is not one line (a progress bar on a non-terminal?): $err"
  fi
  case "$err" in
    *$'\r'*) fail "$name: carriage return on a non-terminal stderr" ;;
  esac
}

o=$tmp/out.png
expect_error "unknown mode" 2 "unknown mode 'shiny'" -o "$o" --shade shiny
expect_error "size without x" 2 "--size: '800' is not WIDTHxHEIGHT" -o "$o" --size 800
expect_error "size zero" 2 "--size width" -o "$o" --size 0x10
expect_error "size letters" 2 "--size height" -o "$o" --size 10xab
expect_error "quality unknown" 2 "--quality: 'best' is not fast, default or high" -o "$o" --quality best
expect_error "size too large" 2 "out of range" -o "$o" --size 100000x10
expect_error "camera too few" 2 "--camera: expected 10 finite numbers" -o "$o" --camera "0 0 5  0 0 0  0 1 0"
expect_error "camera too many" 2 "--camera: expected 10 numbers, found more" -o "$o" --camera "0 0 5  0 0 0  0 1 0  40 1"
expect_error "camera eye at look" 2 "eye and look point are the same" -o "$o" --camera "1 1 1  1 1 1  0 1 0  40"
expect_error "camera up along view" 2 "parallel to the view" -o "$o" --camera "0 0 5  0 0 0  0 0 1  40"
expect_error "camera fov" 2 "field of view" -o "$o" --camera "0 0 5  0 0 0  0 1 0  180"
expect_error "spp zero" 2 "--spp" -o "$o" --spp 0
expect_error "spp text" 2 "--spp: 'many' is not a whole number" -o "$o" --spp many
expect_error "threads" 2 "--threads" -o "$o" --threads -3
expect_error "rule" 2 "--rule: 'odd' is not evenodd or nonzero" -o "$o" --rule odd
expect_error "bits" 2 "--bits: '12' is not 8 or 16" -o "$o" --bits 12
expect_error "bits 16 ppm" 2 "--bits 16 needs a .png" -o "$tmp/out.ppm" --bits 16
expect_error "extension" 2 "does not end in .png, .ppm or .pfm" -o "$tmp/out.jpg"
expect_error "unknown option" 2 "unknown option '--colour'" -o "$o" --colour red
expect_error "missing value" 2 "option --shade needs a value" -o "$o" --shade
expect_error "two meshes" 2 "unexpected argument" a.off b.off -o "$o"
expect_error "missing mesh" 1 "$tmp/none.off" "$tmp/none.off" -o "$o"
expect_error "unwritable output" 1 "$tmp/no/such/dir/out.png" -o "$tmp/no/such/dir/out.png" --size 8x8

# Each output type, with its header and exact size where the format fixes it.
expect_ok "png" "$tmp/a.png" --size 24x16
[ "$(head -c 8 "$tmp/a.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "png: bad signature"
expect_ok "png16" "$tmp/b.png" --size 24x16 --bits 16 --shade normal
expect_ok "ppm" "$tmp/c.ppm" --size 24x16 --shade bary
[ "$(head -c 2 "$tmp/c.ppm")" = "P6" ] || fail "ppm: no P6 header"
[ "$(wc -c <"$tmp/c.ppm")" -eq $((13 + 24 * 16 * 3)) ] || fail "ppm: size $(wc -c <"$tmp/c.ppm")"
expect_ok "pfm" "$tmp/d.pfm" --size 24x16 --shade depth
[ "$(head -c 2 "$tmp/d.pfm")" = "PF" ] || fail "pfm: no PF header"
for mode in shaded bary normal uv depth face winding cost vertexcolor; do
  expect_ok "mode $mode" "$tmp/m-$mode.png" --size 20x12 --shade "$mode" --spp 2 --threads 2
done
expect_ok "camera and rule" "$tmp/e.png" --size 16x16 --rule nonzero --camera "3.6 3.2 1  3.6 3.2 -2.8  0 1 0  20"
if [ -f "$tests_dir/data/cube.obj" ]; then
  expect_ok "mesh file" "$tmp/f.png" "$tests_dir/data/cube.obj" --size 16x16
fi

# The same arguments give the same bytes, for any thread count.
expect_ok "threads 1" "$tmp/t1.ppm" --size 40x24 --spp 3 --threads 1
expect_ok "threads 2" "$tmp/t2.ppm" --size 40x24 --spp 3 --threads 2
cmp -s "$tmp/t1.ppm" "$tmp/t2.ppm" || fail "1 and 2 threads wrote different images"
# ... and for any build quality (the tree changes, the hits do not).
expect_ok "quality high" "$tmp/t3.ppm" --size 40x24 --spp 3 --quality high
cmp -s "$tmp/t1.ppm" "$tmp/t3.ppm" || fail "the high-quality build changed the image"

checks=$((checks + 1))
help=$("$bin" render --help)
case "$help" in
  *"winding"*"cost"*"vertexcolor"*) ;;
  *) fail "--help does not explain the modes" ;;
esac

leftovers=$(find "$tmp" -name '*.tmp*')
[ -z "$leftovers" ] || fail "temporary files left: $leftovers"

echo "$checks checks, $failures failed"
[ "$failures" -eq 0 ]
