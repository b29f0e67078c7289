#!/usr/bin/env bash
# Installs every Debian 12 package Penumbra needs to build, test and run.
# Used by README.md's set-up commands and by .ci/run; safe to run again.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libembree-dev                               # camera and shadow rays
  libopenimageio-dev openimageio-tools        # EXR/PNG output, idiff for regressions
  libopencv-core-dev                          # Debian's OpenImageIO CMake config names opencv4
  libopenexr-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev   # glTF 2.0 loader
  libcgal-dev libgmp-dev libmpfr-dev          # exact predicates, Booleans, arrangements
  libtbb-dev                                  # both cores
  libglfw3-dev libgl-dev libepoxy-dev         # viewer
  xvfb xauth libgl1-mesa-dri                  # viewer tests without a display
  libgtest-dev googletest
  libcli11-dev                                # command lines (penumbra, the bench tools)
  python3                                     # tools/make_scenes.py (standard library only)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
