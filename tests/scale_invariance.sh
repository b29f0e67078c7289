#!/usr/bin/env bash
# Scale and placement invariance: SCENE scaled by 1e-3 and by 1e3, and turned 37° about
# (1, 2, 3) and moved (1e4, -7e3, 5e3) away — each by one node matrix
# (tools/transform_scene.py) — renders by every method to the original's image.
# usage: scale_invariance.sh PENUMBRA SCENE OUTDIR
# Tolerances (absolute, linear radiance; pixel values up to ~17), 32x32, 2 spp, 1500 elements:
#   scaled (1e-3, 1e3), every method: every pixel within 1e-5 (measured on the three scenes
#     below: <= 1.3e-6; the same graph D0 curves, mesh, rays and random numbers — Embree sees
#     the scene in units of its diagonal, ray_tracer.cpp);
#   moved, aspect, bruteforce and mc: every pixel within 1e-4 (measured <= 1.5e-5: the path
#     tracer samples directions in each face's own frame, so the same random numbers trace
#     the same paths in the turned scene);
#   moved, exact and radiosity: at most 5% of the pixels beyond 2e-3 (measured: 2.2% on
#     cornell, 1.5% on floor_box_bar, 2.5% on boxes_on_floor; worst pixels 7.9e-3, 3.8e-2,
#     2.2e-2). Roundings at 1e4 lift the blocks' bottom edges ~1e-12 of the diagonal off the
#     floor, and the degenerate EV families of edges lying in the floor (D0 curves along the
#     blocks' footprints, which contact_curves gives the mesh anyway) are not cast there;
#     the discontinuity mesh and its form factors differ a little.
# ctest runs it on cornell.gltf, floor_box_bar.gltf and boxes_on_floor.glb (label slow,
# 20-30 s each alone, up to 80 s under load).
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
    if [ "$variant" != moved ]; then opts=(-fail 1e-5 -failpercent 0)
    elif [ "$method" = exact ] || [ "$method" = radiosity ]; then opts=(-fail 2e-3 -failpercent 5)
    else opts=(-fail 1e-4 -failpercent 0); fi
    rc=0
    result=$(idiff -v "${opts[@]}" "$out/${name}_${method}.exr" "$out/${name}_${variant}_${method}.exr" 2>&1) || rc=$?
    echo "$name $variant $method: $(grep -E 'Mean error|Max error|pixels .* over [^1]|PASS|FAILURE|WARNING' <<<"$result" | sed -E 's/ values are.*//' | tr -s ' ' | tr '\n' ' ')"
    [ "$rc" -le 1 ] || fail=1
  done
done
exit $fail
