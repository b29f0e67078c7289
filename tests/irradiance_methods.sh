#!/usr/bin/env bash
# `penumbra irradiance` through the σ-aspect graph equals the brute force at points on a
# scene whose graph is complete (single_occluder): a grid of 400 floor points including
# umbra, penumbra and full light, compared to 1e-9 relative (+1e-12 absolute), and the
# Monte Carlo method within 5 sigma + 1e-3 of the exact value.
set -euo pipefail
penumbra=$1 scene=$2 dir=$3
mkdir -p "$dir"
{
  echo "x,y,z"
  for i in $(seq 0 19); do
    for j in $(seq 0 19); do
      awk -v i="$i" -v j="$j" 'BEGIN { printf "%.6f,0,%.6f\n", -1.2 + i * 0.125, -1.2 + j * 0.125 }'
    done
  done
} > "$dir/points.csv"
"$penumbra" irradiance "$scene" --points "$dir/points.csv" --method bruteforce -o "$dir/bf.csv" --quiet
"$penumbra" irradiance "$scene" --points "$dir/points.csv" --method aspect -o "$dir/aspect.csv" --quiet
"$penumbra" irradiance "$scene" --points "$dir/points.csv" --method mc --light-samples 4096 -o "$dir/mc.csv" --quiet
[ "$(head -1 "$dir/bf.csv")" = "x,y,z,face,E_r,E_g,E_b" ] || { echo "FAIL: bad header"; exit 1; }
paste -d, "$dir/bf.csv" "$dir/aspect.csv" "$dir/mc.csv" | awk -F, '
  NR == 1 { next }
  {
    n++
    for (c = 5; c <= 7; ++c) {
      e = $c; a = $(c + 7); m = $(c + 14); s = $(c + 17)
      if (e > 0) lit++
      d = e - a; if (d < 0) d = -d
      if (d > 1e-9 * (e < 0 ? -e : e) + 1e-12) { bad++; if (bad < 5) print "aspect differs at line " NR ": " e " vs " a }
      dm = e - m; if (dm < 0) dm = -dm
      if (dm > 5 * s + 1e-3) { badmc++; if (badmc < 5) print "mc differs at line " NR ": " e " vs " m " sigma " s }
      if (e == 0) umbra++
    }
  }
  END {
    printf "%d points: aspect differs at %d channel values, mc at %d; %d zero (umbra) values\n", n, bad, badmc, umbra
    if (n != 400 || bad > 0 || badmc > 0 || umbra == 0 || lit == 0) exit 1
  }'
