#!/usr/bin/env bash
# Configures and builds grainlab (Release, warnings on) into build/ (or the folder in
# GRAINLAB_BUILD_DIR). A new build folder uses Ninja when it is installed (scripts/setup.sh
# installs it): it compiles the objects of every library in parallel, where Make waits for
# each library's dependencies first. An existing folder keeps the generator it was made with.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${GRAINLAB_BUILD_DIR:-build}
generator=()
[ -f "$dir/CMakeCache.txt" ] || ! command -v ninja >/dev/null || generator=(-G Ninja)
cmake -S . -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$dir" -j"$(nproc)"
