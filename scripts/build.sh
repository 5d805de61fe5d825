#!/usr/bin/env bash
# Configures and builds the project (Release by default) into build/ (or $IMACATCH_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${IMACATCH_BUILD_DIR:-$root/build}"
build_type="${IMACATCH_BUILD_TYPE:-Release}"
jobs="${IMACATCH_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" -DIMACATCH_WERROR=ON "$@" >/dev/null
cmake --build "$build_dir" -j "$jobs"
