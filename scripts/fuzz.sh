#!/usr/bin/env bash
# Builds one libFuzzer target per event reader with clang (ASan + UBSan) and runs each for a
# fixed budget. Usage: scripts/fuzz.sh [seconds per target, default 10] [build dir, default build-fuzz]
# Seeds: 16 KiB prefixes of the recordings in ../shared/data/events (when present) and small
# synthetic YARP / text samples, written to a temporary corpus outside the tree.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
budget="${1:-10}"
build="${2:-$here/build-fuzz}"
CXX="${CXX_FUZZ:-clang++}"
command -v "$CXX" >/dev/null || { echo "fuzz.sh: $CXX not found (apt-get install clang)"; exit 2; }
mkdir -p "$build"
srcs=(event_reader reader_evt2 reader_evt3 reader_dat reader_yarp reader_text)
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -I"$here/include")
objs=()
for s in "${srcs[@]}"; do
  obj="$build/$s.o"
  "$CXX" "${flags[@]}" -c "$here/src/perception/$s.cpp" -o "$obj"
  objs+=("$obj")
done
names=(auto evt2 evt3 dat yarp_log rpg_text text_us)
corpus_root="$(mktemp -d "${TMPDIR:-/tmp}/imacatch-fuzz.XXXXXX")"
trap 'rm -rf "$corpus_root"' EXIT
data="$here/../shared/data/events"
seed() {  # seed NAME FILE...
  local d="$corpus_root/$1"; mkdir -p "$d"; shift
  for f in "$@"; do [[ -f "$f" ]] && head -c 16384 "$f" > "$d/$(basename "$f")"; done
  return 0
}
printf '0 1557917472.171312 AE (1250 41000 2500 982622)\n1 1557917472.2 AE (3000 5 3100 7)\n' > "$corpus_root/yarp.log"
printf '0.000000000 10 20 1\n0.003811000 96 133 0\n' > "$corpus_root/rpg.txt"
printf '100 10 20 1\n250 96 133 0\n' > "$corpus_root/text.txt"
seed auto "$data/evt2_gen3_640x480.raw" "$data/evt3_gen41_1280x720.raw" "$data/ncars_sample.dat" "$corpus_root/yarp.log" "$corpus_root/rpg.txt"
seed evt2 "$data/evt2_gen3_640x480.raw"
seed evt3 "$data/evt3_gen41_1280x720.raw"
seed dat "$data/ncars_sample.dat"
seed yarp_log "$corpus_root/yarp.log"
seed rpg_text "$corpus_root/rpg.txt"
seed text_us "$corpus_root/text.txt"
status=0
start=$(date +%s)
for i in "${!names[@]}"; do
  n="${names[$i]}"
  bin="$build/fuzz_$n"
  "$CXX" "${flags[@]}" -fsanitize=fuzzer -DIMACATCH_FUZZ_FORMAT="$i" "$here/fuzz/fuzz_event_reader.cpp" "${objs[@]}" -o "$bin"
  echo "== fuzz_$n: ${budget}s"
  if ! "$bin" -max_total_time="$budget" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$build/crash_${n}_" "$corpus_root/$n" 2>"$build/fuzz_$n.log"; then
    echo "fuzz_$n: FAILED (see $build/fuzz_$n.log and $build/crash_${n}_*)"
    status=1
  else
    tail -n 1 "$build/fuzz_$n.log"
  fi
done
echo "fuzz.sh: done in $(( $(date +%s) - start ))s (plus build), status $status"
exit $status
