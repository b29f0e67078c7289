#!/usr/bin/env bash
# Scale and placement invariance: SCENE scaled by 1e-3 and by 1e3, and turned 37° about
# (1, 2, 3) and moved (1e4, -7e3, 5e3) away — each by one node matrix
# (tools/transform_scene.py) — renders by every method to the original's image.
# usage: scale_invariance.sh PENUMBRA SCENE OUTDIR
# Tolerances (absolute, linear radiance; pixel values up to ~17):
#   aspect, bruteforce (direct light, exact): every pixel within 1e-5 (measured <= 7e-6);
#   mc, exact, radiosity scaled: every pixel within 1e-4 (the same mesh, the same random
#     numbers; measured <= 7e-6 for exact);
#   moved (float shadow rays and the blocks' contact with the floor broken by roundings at
#     1e4, so another discontinuity mesh and other ray hits): direct methods as above;
#     mc, exact, radiosity only on average — at most 5% of the pixels beyond 2e-3.
# Not registered with ctest: on cornell.gltf 4 of the 15 pairs fail today (32x32, 2 spp,
# 1500 elements): mc moved (one pixel 0.52: float shadow rays at 1e4), exact and radiosity
# at 1e-3 (6.2e-4 at 1500 elements), radiosity moved (0.025; exact moved 6.9e-3 is within
# its average bound). Passes: aspect and bruteforce everywhere, mc at 1e-3 and 1e3, exact
# and radiosity at 1e3.
set -euo pipefail
penumbra=$1 scene=$2 out=$3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
name=$(basename "${scene%.*}")
python3 "$here/../tools/transform_scene.py" "$scene" "$out/${name}_small.gltf" --scale 1e-3
python3 "$here/../tools/transform_scene.py" "$scene" "$out/${name}_large.gltf" --scale 1e3
python3 "$here/../tools/transform_scene.py" "$scene" "$out/${name}_moved.gltf" --rotate 1,2,3,37 --translate 1e4,-7e3,5e3
render() {  # scene method output
  "$penumbra" render "$1" -o "$3" --width 32 --height 32 --spp 2 --method "$2" --elements 1500 --quiet
}
fail=0
for method in aspect bruteforce mc exact radiosity; do
  render "$scene" "$method" "$out/${name}_${method}.exr"
  for variant in small large moved; do
    render "$out/${name}_${variant}.gltf" "$method" "$out/${name}_${variant}_${method}.exr"
    if [ "$method" = aspect ] || [ "$method" = bruteforce ]; then opts=(-fail 1e-5 -failpercent 0)
    elif [ "$variant" = moved ]; then opts=(-fail 2e-3 -failpercent 5)
    else opts=(-fail 1e-4 -failpercent 0); fi
    rc=0
    result=$(idiff "${opts[@]}" "$out/${name}_${method}.exr" "$out/${name}_${variant}_${method}.exr" 2>&1) || rc=$?
    echo "$name $variant $method: $(grep -E 'Max error|PASS|FAILURE|WARNING' <<<"$result" | tr -s ' ' | tr '\n' ' ')"
    [ "$rc" -le 1 ] || fail=1
  done
done
exit $fail
