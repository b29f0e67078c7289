#!/usr/bin/env bash
# Draws bench_sweep's CSV (--csv) as CPU time per output feature (curve or region) against
# faces, log–log, one line per construction and scene family. Needs gnuplot (Debian:
# gnuplot-nox; installed here if missing, as root).
# usage: tools/plot_sweep.sh runs.csv OUT.png
set -euo pipefail
csv=${1:-sweep.csv} png=${2:-sweep.png}
source "$(dirname "$0")/ensure_gnuplot.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
plots=()
for family in "box stack" "random boxes" "geodesic sphere"; do
  for construction in sweep reference; do
    f="$tmp/$(echo "$family-$construction" | tr ' ' _).dat"
    awk -F, -v fam="$family" -v c="$construction" 'NR > 1 && index($1, fam) == 1 && $3 == c { print $2, $12 }' "$csv" |
      sort -n > "$f"
    [ -s "$f" ] && plots+=("'$f' using 1:2 with linespoints title '$family, $construction'")
  done
done
joined=$(IFS=,; echo "${plots[*]}")
gnuplot <<GP
set terminal pngcairo size 900,600
set output '$png'
set logscale xy
set xlabel 'faces'
set ylabel 'CPU µs per curve + region (complete graph)'
set key top left
set grid
plot $joined
GP
