#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install what is missing, build, run every test, then
# run each event-reader fuzzer for a short fixed budget (IMACATCH_FUZZ_SECONDS, default 5; 0 skips).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
start=$(date +%s)
bash "$root/scripts/build.sh"
built=$(date +%s)
build_dir="${IMACATCH_BUILD_DIR:-$root/build}"
ctest --test-dir "$build_dir" --output-on-failure -j "${IMACATCH_JOBS:-$(nproc)}" 2>&1 | tee "$build_dir/ctest.log"
# The MuJoCo-free real-time core (issue 16): the same sources with IMACATCH_WITH_MUJOCO=OFF, its
# tests on the analytic Panda model (the option decides, not whether MuJoCo is installed).
nomj_dir="${build_dir}-nomj"
IMACATCH_BUILD_DIR="$nomj_dir" bash "$root/scripts/build.sh" -DIMACATCH_WITH_MUJOCO=OFF
ctest --test-dir "$nomj_dir" --output-on-failure -j "${IMACATCH_JOBS:-$(nproc)}" 2>&1 | tee "$nomj_dir/ctest.log"
tested=$(date +%s)
fuzz_seconds="${IMACATCH_FUZZ_SECONDS:-5}"
if [ "$fuzz_seconds" != "0" ]; then
  bash "$root/scripts/fuzz.sh" "$fuzz_seconds" "$build_dir/fuzz"
fi
done_t=$(date +%s)
echo "build: $((built - start)) s, tests: $((tested - built)) s, fuzz: $((done_t - tested)) s"
# ctest's summary last, so that it is the run's closing line.
echo "MuJoCo-free core: $(grep -E "tests passed|tests failed" "$nomj_dir/ctest.log" | tail -n 1)"
grep -E "tests passed|tests failed" "$build_dir/ctest.log" | tail -n 1
