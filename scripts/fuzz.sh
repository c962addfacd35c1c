#!/usr/bin/env bash
# Runs every libFuzzer target (src/shadelab/{scene,import,environment}/*_fuzz.cpp: the scene
# parser, the model loaders, texture decoding, the environment maps) for a bounded time over
# its crash-free corpus (tests/fuzz_corpus/<target>/) with AddressSanitizer and
# UndefinedBehaviorSanitizer, and exits non-zero if any target crashes, leaks, times out or
# trips a sanitizer. The scene target is also seeded, at every run, with the shipped scenes
# (scenes/*.json) and the JSON examples of README.md and docs/*.md, so it starts from what
# users start from. New inputs go to a scratch folder, so the corpus in the repository only
# changes with --merge (which minimizes them, and the seeds, into it).
#
#   scripts/fuzz.sh [--seconds N] [--build-dir DIR] [--jobs N] [--merge] [target...]
#   --jobs: targets run side by side, one core each (default: the number of cores)
#   targets: obj mtl gltf glb ply stl off scene texture environment prefilter_cache (default: all)
#
# The build uses the "fuzz" CMake preset's settings (clang-14, SHADELAB_FUZZ=ON).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds=60
build="$root/build/fuzz"
merge=0
jobs="$(nproc)"
targets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --merge) merge=1; shift ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ ${#targets[@]} -eq 0 ]] && targets=(obj mtl gltf glb ply stl off scene texture environment prefilter_cache)

if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DSHADELAB_SANITIZE=ON \
    -DSHADELAB_FUZZ=ON -DSHADELAB_BUILD_TESTS=OFF -DSHADELAB_BUILD_BENCHMARKS=OFF \
    -DSHADELAB_BUILD_VIEWER=OFF
fi
cmake --build "$build" --target "${targets[@]/%/_fuzz}"

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
failed=()
# The scene target's seeds: each shipped scene, and each ```json block of the docs.
seeds() {
  local out="$1"
  mkdir -p "$out"
  [[ "$2" == scene ]] || return 0
  cp "$root"/scenes/*.json "$out/"
  local doc
  for doc in "$root"/README.md "$root"/docs/*.md; do
    awk -v out="$out/$(basename "$doc" .md)" '
      /^```json/ { inside = 1; n++; file = out "-" n ".json"; next }
      /^```/     { inside = 0; next }
      inside     { print > file }' "$doc"
  done
}

# One target's run, its outcome in $scratch/$t/status (0: no finding).
fuzz_one() {
  local t="$1" corpus="$root/tests/fuzz_corpus/$1"
  mkdir -p "$scratch/$t/new" "$scratch/$t/artifacts" "$corpus"
  seeds "$scratch/$t/seeds" "$t"
  # -error_exitcode/-timeout_exitcode: any finding is a failure; inputs up to 64 kB.
  local status=0
  "$build/fuzz/${t}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -error_exitcode=77 -timeout_exitcode=78 -print_final_stats=1 \
    -artifact_prefix="$scratch/$t/artifacts/" "$scratch/$t/new" "$corpus" "$scratch/$t/seeds" \
    >"$scratch/$t/log" 2>&1 || status=$?
  echo "$status" >"$scratch/$t/status"
}

# Each target runs on one core: as many at a time as there are cores (at most --jobs), the
# next started as soon as any one ends.
running=0
for t in "${targets[@]}"; do
  if (( running >= jobs )); then
    wait -n
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait

# The outcomes in the targets' order.
for t in "${targets[@]}"; do
  corpus="$root/tests/fuzz_corpus/$t"
  echo "== ${t}_fuzz: ${seconds} s over $corpus"
  if [[ "$(cat "$scratch/$t/status")" != 0 ]]; then
    failed+=("$t")
    tail -n 60 "$scratch/$t/log"
    mkdir -p "$root/build/fuzz-artifacts/$t"
    cp -r "$scratch/$t/artifacts/." "$root/build/fuzz-artifacts/$t/"
    echo "!! ${t}_fuzz failed; the input is in build/fuzz-artifacts/$t/"
    continue
  fi
  grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec|^stat::peak_rss_mb" "$scratch/$t/log" || true
  if [[ $merge -eq 1 ]]; then
    "$build/fuzz/${t}_fuzz" -merge=1 -max_len=65536 "$corpus" "$scratch/$t/new" "$scratch/$t/seeds" >/dev/null 2>&1
    echo "   merged: $(ls "$corpus" | wc -l) files, $(du -sh "$corpus" | cut -f1)"
  fi
done

if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz: failures in: ${failed[*]}"
  exit 1
fi
echo "fuzz: all targets ran ${seconds} s without a finding"
