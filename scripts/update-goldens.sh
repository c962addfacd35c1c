#!/usr/bin/env bash
# Regenerates the golden images (tests/data/golden/*.pfm) that tests/golden/golden_test.cpp
# holds the CPU backend to: every line of tests/data/golden/goldens.txt, rendered by the
# reference path (`--isa scalar`) of a release build, as linear float PFM.
#
#   scripts/update-goldens.sh
#
# Run it after a change that is meant to change the images (a shared formula, a material
# default), look at what changed (the test prints each image's largest difference), and say
# why in the commit. It builds the `shadelab` target first.
set -euo pipefail
cd "$(dirname "$0")/.."

cmake --preset release >/dev/null
cmake --build --preset release --target shadelab >/dev/null
dir=tests/data/golden
count=0
while read -r name scene shading model; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  args=(render "$dir/$scene" --backend cpu --isa scalar --shading "$shading" -o "$dir/$name.pfm")
  [[ "$model" != "-" ]] && args+=(--model "$model")
  build/release/shadelab "${args[@]}" 2>/dev/null
  count=$((count + 1))
done <"$dir/goldens.txt"
echo "update-goldens: wrote $count images to $dir"
