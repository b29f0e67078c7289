#!/usr/bin/env bash
# Draws bench_gi's CSV as error against time (log–log), one panel per scene and light
# (direct, global illumination), one line per method. Needs gnuplot (Debian: gnuplot-nox;
# installed here if missing, as root).
# usage: tools/plot_speed_error.sh speed_error.csv OUT.png
set -euo pipefail
csv=${1:-speed_error.csv} png=${2:-speed_error.png}
source "$(dirname "$0")/ensure_gnuplot.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
scenes=$(tail -n +2 "$csv" | cut -d, -f1 | awk '!seen[$0]++')
n=$(echo "$scenes" | wc -l)
methods="exact exact-hier radiosity radiosity-uniform radiosity-hier mc"
# One data file per scene, light and method, in the order of the settings (the references
# left out; an error of 0 drawn
# at 1e-15, the floor of the plot).
for s in $scenes; do
  for light in direct gi; do
    for m in $methods; do
      awk -F, -v s="$s" -v l="$light" -v m="$m" '$1 == s && $2 == l && $3 == m && $4 !~ /^reference/ { print $5, ($6 > 1e-15 ? $6 : 1e-15) }' "$csv" \
        > "$tmp/$s.$light.$m.dat"
    done
    awk -F, -v s="$s" -v l="$light" '$1 == s && $2 == l && $9 > 0 { print $9; exit }' "$csv" > "$tmp/$s.$light.noise"
  done
done
{
  echo "set terminal pngcairo noenhanced size 1200,$((360 * n)) font 'sans,10'"
  echo "set output '$png'"
  echo "set multiplot layout $n,2"
  echo "set logscale xy; set grid; set key top right"
  echo "set xlabel 'seconds (end to end, 2 cores)'; set ylabel 'relative RMS error'"
  for s in $scenes; do
    for light in direct gi; do
      title="$s — $([ $light = direct ] && echo 'direct light' || echo 'global illumination')"
      echo "set title '$title'"
      plot="plot"
      sep=""
      for m in $methods; do
        f="$tmp/$s.$light.$m.dat"
        [ -s "$f" ] || continue
        plot="$plot$sep '$f' using 1:2 with linespoints lw 2 title '$m'"
        sep=","
      done
      if [ -s "$tmp/$s.$light.noise" ]; then
        plot="$plot$sep $(cat "$tmp/$s.$light.noise") with lines dt 2 lc rgb 'gray' title 'reference noise'"
      fi
      # A light with no rows (bench_gi --gi-only or --direct-only): an empty panel.
      [ "$plot" = "plot" ] && plot="plot [1:10] [1e-3:1] NaN notitle"
      echo "$plot"
    done
  done
  echo "unset multiplot"
} > "$tmp/plot.gp"
gnuplot "$tmp/plot.gp"
echo "wrote $png"
