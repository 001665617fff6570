#!/usr/bin/env bash
# make-gallery.sh - renders every picture of docs/gallery.md into docs/gallery/
# and writes docs/gallery.md itself, each picture under the command that made it.
# Run from the source root after `make build` and `bench/fetch-data.sh`:
#   scripts/make-gallery.sh [BUILD_DIR] [DATA_DIR]
set -euo pipefail
build=${1:-build}
data=${2:-bench/data}
out=docs/gallery
md=docs/gallery.md
mkdir -p "$out"
size=480x300
modes="shaded bary normal uv depth face winding cost vertexcolor"
arm_cam="90 75 -240  0 21 0  0 1 0  40"

# run FILE CAPTION CMD...: runs CMD (which writes $out/FILE) and appends its entry.
run() {
  local file=$1 caption=$2
  shift 2
  "$@" >/dev/null 2>"$out/.log" || { cat "$out/.log" >&2; exit 1; }
  local shown=("$@")
  shown[0]=${shown[0]/#$build\//.\/build\/}
  {
    printf '%s\n\n```\n' "$caption"
    local first=1
    for a in "${shown[@]}"; do
      if [ $first -eq 0 ]; then printf ' '; fi
      first=0
      case "$a" in *" "*) printf '"%s"' "$a" ;; *) printf '%s' "$a" ;; esac
    done
    printf '\n```\n\n![%s](gallery/%s)\n\n' "$file" "$file"
  } >>"$md"
}

cat >"$md" <<'EOF'
# Gallery

Every picture here was drawn by polyhit itself: one ray a sample through a pinhole camera into a
scene behind a BVH, the hit's face, t, weights and winding number turned into colour. Each is
preceded by the exact command that made it; `scripts/make-gallery.sh` runs them all again (after
`make build` and `bench/fetch-data.sh`). `polyhit render --help` describes the modes.

## The lecture's figures

EOF
rm -f "$out/.log"

run lecture-bary-triangle.png \
  "Barycentric coordinates as colours (the lecture's slide): \`bary\` paints the weights (1-u-v, u, v) of the hit as red, green and blue, so each vertex is pure and the centroid is an even grey (1/3, 1/3, 1/3 in the file's 8-bit values)." \
  "$build/polyhit" render -o "$out/lecture-bary-triangle.png" --size 300x300 --shade bary \
  --camera "-3.3 2.9 2  -3.3 2.9 -2.8  0 1 0  26"
run lecture-vertexcolor-triangle.png \
  "The same weights interpolating the triangle's vertex colours (\`vertexcolor\`, linear RGB): what the lecture means by using them for 'anything' per vertex." \
  "$build/polyhit" render -o "$out/lecture-vertexcolor-triangle.png" --size 300x300 --shade vertexcolor \
  --camera "-3.3 2.9 2  -3.3 2.9 -2.8  0 1 0  26"
run lecture-halfspace.png \
  "The half-space test on a convex pentagon. Left: the corrected test <cross(n, e_i), p - v_i> >= 0; every point of the plane is shaded by how many of the five edges accept it (lighter: more), and where all five do it is inside (orange): exactly the pentagon. Right: the slide's pseudocode, which dots with the edge e_i instead of the half-space normal: the accepted regions are slabs perpendicular to the edges, and no point is accepted by all five (geom.h, ph_inside_half_space_lecture). Drawn by examples/halfspace_figure.c with the library's own ph_inside_half_space and ph_inside_half_space_lecture." \
  "$build/halfspace_figure" "$out/lecture-halfspace.png"
run lecture-pentagram-evenodd.png \
  "Crossing versus winding on the pentagram, even-odd rule (the crossing test): a ray through the centre crosses the star's edges an even number of times (the centre is wound twice), so it is outside: the wall shows through, and the star's shadow on the wall has the same hole." \
  "$build/polyhit" render -o "$out/lecture-pentagram-evenodd.png" --size 480x200 --rule evenodd \
  --camera "1.35 3.2 3  1.35 3.2 -2.8  0 1 0  30"
run lecture-pentagram-winding-evenodd.png \
  "The same in \`winding\` mode, which colours the winding number the hit reports: blue for front faces, dim for |winding| 1 (the wall and the polygons alike), bright for 2." \
  "$build/polyhit" render -o "$out/lecture-pentagram-winding-evenodd.png" --size 480x200 --shade winding --rule evenodd \
  --camera "1.35 3.2 3  1.35 3.2 -2.8  0 1 0  30"
run lecture-pentagram-nonzero.png \
  "The nonzero rule (the winding number test): the centre, winding number 2, is inside." \
  "$build/polyhit" render -o "$out/lecture-pentagram-nonzero.png" --size 480x200 --rule nonzero \
  --camera "1.35 3.2 3  1.35 3.2 -2.8  0 1 0  30"
run lecture-pentagram-winding-nonzero.png \
  "And in \`winding\` mode: the centre is now a hit with winding number 2, drawn bright blue." \
  "$build/polyhit" render -o "$out/lecture-pentagram-winding-nonzero.png" --size 480x200 --shade winding --rule nonzero \
  --camera "1.35 3.2 3  1.35 3.2 -2.8  0 1 0  30"
run lecture-polygons-bary.png \
  "The hit's weights on n-gons: polyhit reports the weights of the fan triangle (corner 0, fan+1, fan+2) that holds the hit, so \`bary\` shows the fan, also on the non-convex arrow and the pentagram (nonzero rule)." \
  "$build/polyhit" render -o "$out/lecture-polygons-bary.png" --size 480x200 --shade bary --rule nonzero \
  --camera "1.35 3.2 3  1.35 3.2 -2.8  0 1 0  30"

printf '## Every mode on the built-in scene\n\n' >>"$md"
run demo.png "What \`make demo\` writes (the README's picture): the defaults, 800x500, 4 samples a pixel." \
  "$build/polyhit" render -o "$out/demo.png"
for m in $modes; do
  run "demo-$m.png" "\`--shade $m\`" "$build/polyhit" render -o "$out/demo-$m.png" --size "$size" --shade "$m"
done

printf '## The CGAL armadillo (52,000 triangles)\n\n' >>"$md"
for m in $modes; do
  run "armadillo-$m.png" "\`--shade $m\`" "$build/polyhit" render "$data/armadillo.off" -o "$out/armadillo-$m.png" \
    --size "$size" --shade "$m" --camera "$arm_cam"
done

printf '## The bunny (75,408 triangles)\n\n' >>"$md"
for m in $modes; do
  run "bunny-$m.png" "\`--shade $m\`" "$build/polyhit" render "$data/bunny00.off" -o "$out/bunny-$m.png" \
    --size "$size" --shade "$m"
done
rm -f "$out/.log"
du -ch "$out"/*.png | tail -n 1
