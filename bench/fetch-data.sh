#!/usr/bin/env bash
# Fetches the benchmark meshes into bench/data/ (or $1):
#   - the CGAL demo data (Debian package libcgal-demo, usr/share/doc/libcgal-dev/data.tar.gz):
#     armadillo, bunny00, ChineseDragon-10kv, refined_elephant, polygon_mesh and the small
#     quad and polygon meshes;
#   - glmark2's bunny.obj (Debian package glmark2-data);
#   - larger meshes made by midpoint subdivision of the armadillo (4 triangles per triangle
#     per level): 2 levels (832,000 triangles) and 3 levels (3,328,000 triangles).
# Needs apt-get (packages are downloaded, not installed) and a built polyhit (make build).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/data}"
polyhit="${POLYHIT:-$here/../build/polyhit}"
mkdir -p "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

fetch_deb() { # package -> extracted tree in $work/$1
  (cd "$work" && apt-get download "$1" >/dev/null 2>&1) || {
    apt-get update -q >/dev/null && (cd "$work" && apt-get download "$1" >/dev/null)
  }
  mkdir -p "$work/$1"
  dpkg-deb -x "$work/$1"_*.deb "$work/$1"
}

if [ ! -f "$out/armadillo.off" ]; then
  fetch_deb libcgal-demo
  mkdir -p "$work/cgal"
  tar -xzf "$work/libcgal-demo/usr/share/doc/libcgal-dev/data.tar.gz" -C "$work/cgal"
  for name in armadillo bunny00 ChineseDragon-10kv refined_elephant polygon_mesh elephant \
              cube_quad torus_quad cross_quad cube_poly corner_poly quad; do
    f="$(find "$work/cgal" -name "$name.off" | head -n 1)"
    if [ -n "$f" ]; then cp "$f" "$out/"; else echo "fetch-data: $name.off not found in the CGAL data" >&2; fi
  done
fi
if [ ! -f "$out/bunny.obj" ]; then
  fetch_deb glmark2-data
  cp "$work/glmark2-data/usr/share/glmark2/models/bunny.obj" "$out/bunny.obj"
fi
if [ -x "$polyhit" ]; then
  [ -f "$out/armadillo-sub2.off" ] || "$polyhit" subdivide "$out/armadillo.off" --levels 2 -o "$out/armadillo-sub2.off"
  [ -f "$out/armadillo-sub3.off" ] || "$polyhit" subdivide "$out/armadillo.off" --levels 3 -o "$out/armadillo-sub3.off"
else
  echo "fetch-data: $polyhit not built; skipping the subdivided meshes (run make build first)" >&2
fi
ls -l "$out"
