#!/usr/bin/env bash
# Every option a command's source accepts is named in its --help (aliases -h,
# --help and --output excepted), --help exits 0, and the exit codes are those
# of docs/cli.md: 1 for an input that cannot be read or an output that cannot
# be written, 2 for a usage error (unknown option, bad number, missing
# argument, unknown command).
#   bash cli_help.sh POLYHIT TESTS_DIR
set -u
ph=$1
src=$2/../tools/polyhit
mesh=$2/data/cube.obj
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0

for c in hit info rays trace inside render subdivide; do
  help=$("$ph" "$c" --help) || { echo "FAIL: polyhit $c --help exits non-zero"; fail=1; }
  for o in $(grep -oE '"--?[a-z][a-z0-9-]*"' "$src/cmd_$c.c" | tr -d '"' | sort -u); do
    case $o in -h|--help|--output) continue ;; esac
    grep -qE -- "(^|[^a-z-])$o([^a-z0-9-]|$)" <<<"$help" ||
      { echo "FAIL: polyhit $c accepts $o but --help does not name it"; fail=1; }
  done
done

# expect RC COMMAND...: the command exits with RC.
expect() {
  local want=$1
  shift
  "$@" >/dev/null 2>&1
  local rc=$?
  [ "$rc" = "$want" ] || { echo "FAIL: exit $rc, want $want: $*"; fail=1; }
}
expect 0 "$ph" --help
expect 2 "$ph"
expect 2 "$ph" bogus
expect 1 "$ph" info "$work/missing.obj"
expect 2 "$ph" info "$mesh" --bogus
expect 2 "$ph" rays "$mesh" --kind random -n 0 -o "$work/r.rays"
expect 1 "$ph" rays "$mesh" --kind random -n 5 -o "$work/no/such/dir/r.rays"
expect 0 "$ph" rays "$mesh" --kind random -n 5 -o "$work/r.rays"
expect 2 "$ph" trace "$mesh" "$work/r.rays"
expect 1 "$ph" trace "$mesh" "$work/missing.rays" -o "$work/h.hits"
expect 0 "$ph" trace "$mesh" "$work/r.rays" -o "$work/h.hits"
expect 2 "$ph" inside "$mesh" --rule bogus
expect 1 "$ph" inside "$mesh" "$work/missing.pts" -o "$work/i.in"
expect 2 "$ph" render --spp 0
expect 2 "$ph" render -o "$work/x.jpg"
expect 1 "$ph" render "$work/missing.obj" -o "$work/x.png"
expect 2 "$ph" subdivide "$mesh" --levels 9 -o "$work/s.off"
expect 2 "$ph" hit --ray "0 0 1  0 0 -1"
expect 0 "$ph" hit --ray "0.2 0.3 1  0 0 -1" --polygon "0 0 0, 1 0 0, 1 1 0, 0 1 0"

[ $fail = 0 ] && echo "cli_help: ok"
exit $fail
