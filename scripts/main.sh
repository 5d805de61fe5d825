#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install what is missing, build, and run the main job
# (the reference 1-D drop), writing out/drop-1d/{metrics.json,log.csv,report.png}.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
build_dir="${IMACATCH_BUILD_DIR:-$root/build}"
"$build_dir/bin/imacatch" run "$root/configs/drop-1d.yaml" --out "$root/out/drop-1d" "$@"
