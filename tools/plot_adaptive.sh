#!/usr/bin/env bash
# Draws bench_adaptive's CSVs as relMSE against time (log–log): one panel per scene and
# image size, one line per sampling mode (uniform, adaptive, and the path tracer for direct
# light), the reference's own estimated error dashed. Needs gnuplot (Debian: gnuplot-nox;
# installed here if missing, as root).
# usage: tools/plot_adaptive.sh OUT.png A.csv [B.csv ...]
set -euo pipefail
png=$1
shift
source "$(dirname "$0")/ensure_gnuplot.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat "$@" | awk -F, 'NR == 1 || $1 != "scene"' > "$tmp/all.csv"
panels=$(tail -n +2 "$tmp/all.csv" | awk -F, '{ print $1 "," $2 "," $3 }' | awk '!seen[$0]++')
n=$(echo "$panels" | wc -l)
rows=$(( (n + 1) / 2 ))
i=0
for p in $panels; do
  IFS=, read -r scene light size <<<"$p"
  for m in uniform adaptive nosplit mc; do
    awk -F, -v s="$scene" -v l="$light" -v z="$size" -v m="$m" \
      '$1 == s && $2 == l && $3 == z && $4 == m { print $7, ($10 > 1e-15 ? $10 : 1e-15), $5 }' "$tmp/all.csv" > "$tmp/$i.$m.dat"
  done
  awk -F, -v s="$scene" -v l="$light" -v z="$size" '$1 == s && $2 == l && $3 == z && $4 == "reference" { print $11; exit }' \
    "$tmp/all.csv" > "$tmp/$i.noise"
  echo "$scene ($light light, $size)" > "$tmp/$i.title"
  i=$((i + 1))
done
{
  echo "set terminal pngcairo noenhanced size 1200,$((380 * rows)) font 'sans,10'"
  echo "set output '$png'"
  echo "set multiplot layout $rows,2"
  echo "set logscale xy; set grid; set key top right; set format y '%.0e'"
  echo "set xlabel 'seconds (end to end, 2 cores)'; set ylabel 'relMSE against the converged reference'"
  for ((k = 0; k < i; k++)); do
    echo "set title '$(cat "$tmp/$k.title")'"
    plot="plot"
    sep=""
    for m in uniform adaptive nosplit mc; do
      f="$tmp/$k.$m.dat"
      [ -s "$f" ] || continue
      label=$m
      case $m in uniform) colour='#7b2cbf' ;; adaptive) colour='#0077b6' ;; nosplit) colour='#f4a261' ;; mc) colour='#d62828' ;; esac
      [ $m = mc ] && label="path tracer"
      [ $m = nosplit ] && label="adaptive, no split cells"
      plot="$plot$sep '$f' using 1:2 with linespoints lw 2 lc rgb '$colour' title '$label', '$f' using 1:2:3 with labels offset 0,0.8 notitle"
      sep=","
    done
    if [ -s "$tmp/$k.noise" ] && awk '{ exit !($1 > 0) }' "$tmp/$k.noise"; then
      plot="$plot$sep $(cat "$tmp/$k.noise") with lines dt 2 lc rgb 'gray' title 'reference error (estimate)'"
    fi
    echo "$plot"
  done
  echo "unset multiplot"
} > "$tmp/plot.gp"
gnuplot "$tmp/plot.gp"
echo "wrote $png"
