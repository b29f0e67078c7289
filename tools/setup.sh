#!/usr/bin/env bash
# One-step set-up on a fresh Debian 12 machine: install the Debian packages, configure and
# build (Release, Ninja) into build/. Safe to run again: it only does what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --parallel "$(nproc)"
# The furnished room (~0.8 MB .glb) is generated rather than committed.
[ -f scenes/large/furnished_room.glb ] || python3 tools/make_scenes.py --large >/dev/null
echo "setup: built build/bin/penumbra"
