#!/usr/bin/env bash
# Renders a scene and compares the image with a reference using OpenImageIO's idiff.
# usage: render_compare.sh PENUMBRA OUT.exr REFERENCE.exr FAIL_THRESHOLD WIDTH HEIGHT -- RENDER_ARGS...
# REFERENCE may itself be produced by a previous render (for method-vs-method checks).
# The image size is checked first (idiff would only report a mismatch), then every pixel
# must be within FAIL_THRESHOLD (absolute, linear radiance) of the reference. A threshold
# starting with '-' is passed to idiff as its own options instead (e.g. a percentage).
set -euo pipefail
penumbra=$1 out=$2 ref=$3 threshold=$4 width=$5 height=$6
shift 6
[ "$1" = "--" ] && shift
mkdir -p "$(dirname "$out")"
"$penumbra" render "$@" -o "$out" --width "$width" --height "$height" --quiet
info=$(oiiotool --info "$out")
echo "$info"
if ! grep -Eq ":[[:space:]]+$width x[[:space:]]+$height, 3 channel, float" <<<"$info"; then
  echo "FAIL: $out is not a ${width}x${height} 3-channel float image" >&2
  exit 1
fi
if ! oiiotool --stats "$out" | awk '/NanCount|InfCount/ { for (i = 3; i <= NF; i++) bad += $i } END { exit bad > 0 }'; then
  echo "FAIL: $out has NaN or infinite pixels" >&2
  exit 1
fi
# idiff exits 0 for a match, 1 for differences within the allowed failure percentage
# (a "WARNING"), 2 or more for a failure.
rc=0
if [[ "$threshold" == -* ]]; then
  # shellcheck disable=SC2086  # the options are meant to split
  idiff $threshold "$ref" "$out" || rc=$?
else
  idiff -fail "$threshold" -failpercent 0 "$ref" "$out" || rc=$?
fi
[ "$rc" -le 1 ] || exit "$rc"
