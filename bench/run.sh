#!/usr/bin/env bash
# The polyhit / Embree 3 benchmark: bench/embree_compare on the meshes of
# bench/fetch-data.sh, then a markdown table (bench/results/results.md), the
# raw numbers (bench/results/results.csv) and a chart of the polyhit/Embree
# throughput ratios (docs/performance.png, drawn with gnuplot, which this
# script installs with apt-get when it is missing and it runs as root).
#   bench/run.sh [DATA_DIR]     environment: BUILD (build), RAYS (1000000),
#                               REPEATS (5), THREADS (1,2), MESHES (the four below)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
data="${1:-$here/data}"
build="${BUILD:-$here/../build}"
rays="${RAYS:-1000000}"
repeats="${REPEATS:-5}"
threads="${THREADS:-1,2}"
meshes="${MESHES:-armadillo refined_elephant armadillo-sub2 armadillo-sub3}"
out="$here/results"
bin="$build/embree_compare"
if [ ! -x "$bin" ]; then
  echo "run.sh: $bin not built (install libembree-dev, then cmake --build $build)" >&2
  exit 1
fi
mkdir -p "$out"
log="$out/run.log"
: > "$log"
{
  echo "# polyhit vs Embree 3: $(date -u +%Y-%m-%d), $rays rays per kind, $repeats repeats, threads $threads"
  echo
  lscpu | grep -E "Model name|^CPU\(s\)|L2 cache|L3 cache" | sed 's/^/    /'
} > "$out/results.md"
for m in $meshes; do
  f="$data/$m.off"
  [ -f "$f" ] || { echo "run.sh: $f missing (bench/fetch-data.sh)" >&2; continue; }
  echo "run.sh: $m" >&2
  "$bin" "$f" --name "$m" --rays "$rays" --repeats "$repeats" --threads "$threads" \
    --watertight-max-faces 1000000 | tee -a "$log" >/dev/null
done
{ echo; grep -v '^csv,' "$log"; } >> "$out/results.md"
grep '^csv,' "$log" | sed 's/^csv,//' > "$out/results.csv"

# Chart: polyhit/Embree Mrays/s ratios per mesh and ray kind, closest and any hit.
if ! command -v gnuplot >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ]; then apt-get install -y -q gnuplot-nox >/dev/null || true; fi
fi
if command -v gnuplot >/dev/null 2>&1; then
  awk -F, '$1=="trace" { key=$2" "$4; if (!(key in seen)) { seen[key]=1; order[n++]=key }
            v[key","$3",c"]=$5/$6; v[key","$3",a"]=$7/$8 }
           $1=="group8" { key=$2" "$4", groups of 8"; if (!(key in seen)) { seen[key]=1; order[n++]=key }
            v[key","$3",c"]=$5/$6; v[key","$3",a"]=$7/$8 }
           END { for (i=0;i<n;i++) { k=order[i];
                 printf "\"%s\" %.3f %.3f %.3f %.3f\n", k, v[k",1,c"], v[k",2,c"], v[k",1,a"], v[k",2,a"] } }' \
    "$out/results.csv" > "$out/ratios.dat"
  gnuplot <<GP
set terminal pngcairo size 2000,700 noenhanced font ",10"
set rmargin 18
set output "$here/../docs/performance.png"
set title "polyhit / Embree 3 throughput (Mrays/s ratio; > 1: polyhit faster; goal 1.2)"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set xtics rotate by -30
set yrange [0:2]
set grid ytics
set key top center horizontal
set arrow from graph 0, first 1.2 to graph 1, first 1.2 nohead dt 2 lc rgb "red"
set arrow from graph 0, first 1.0 to graph 1, first 1.0 nohead lc rgb "black"
plot "$out/ratios.dat" using 2:xtic(1) title "closest, 1 thread", \
     "" using 3 title "closest, 2 threads", "" using 4 title "any, 1 thread", "" using 5 title "any, 2 threads"
GP
  echo "run.sh: chart in docs/performance.png" >&2
else
  echo "run.sh: gnuplot not available; no chart" >&2
fi
echo "run.sh: table in $out/results.md" >&2
