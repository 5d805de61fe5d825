#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install what is missing, build, run every test.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
start=$(date +%s)
bash "$root/scripts/build.sh"
built=$(date +%s)
build_dir="${IMACATCH_BUILD_DIR:-$root/build}"
ctest --test-dir "$build_dir" --output-on-failure -j "${IMACATCH_JOBS:-$(nproc)}"
done_t=$(date +%s)
echo "build: $((built - start)) s, tests: $((done_t - built)) s"
