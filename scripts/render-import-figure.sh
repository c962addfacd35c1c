#!/usr/bin/env bash
# Regenerates docs/images/khronos-samples.png (docs/import.md): every Khronos sample model in
# shared/data/gltf-khronos rendered by `shadelab render MODEL` with no flags, next to the
# model's reference screenshot. Run after changing import, materials, cameras or lights:
#   scripts/render-import-figure.sh [path/to/shadelab] [path/to/gltf-khronos]
# Each render's messages go to docs/images/khronos-samples.log (warnings name what is not
# implemented); a model shadelab refuses gets an empty panel saying so.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/release/shadelab}"
data="${2:-}"
if [[ -z "$data" ]]; then
  for d in ../shared/data/gltf-khronos ../../shared/data/gltf-khronos; do
    if [[ -d "$d" ]]; then data="$d"; break; fi
  done
fi
[[ -d "$data" ]] || { echo "render-import-figure: no gltf-khronos folder (give its path)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
log=docs/images/khronos-samples.log
: >"$log"
args=()
for dir in "$data"/*/; do
  name="$(basename "$dir")"
  model="$(ls "$dir"glTF-Binary/*.glb 2>/dev/null | head -n 1 || true)"
  [[ -n "$model" ]] || model="$(ls "$dir"glTF/*.gltf 2>/dev/null | head -n 1 || true)"
  [[ -n "$model" ]] || continue
  shot="$(ls "$dir"screenshot/screenshot.png "$dir"screenshot/screenshot.jpg "$dir"screenshot/screenshot-*.* 2>/dev/null | head -n 1 || true)"
  echo "== $name ($(basename "$model"))" >>"$log"
  if "$bin" render "$model" -o "$tmp/$name.png" >>"$tmp/$name.log" 2>&1; then
    args+=(--image "$name=$tmp/$name.png")
  else
    args+=(--image "$name: refused=")
  fi
  grep -v "^shadelab: wrote" "$tmp/$name.log" | sed -e "s|$data/||g" >>"$log" || true
  args+=(--image "reference=$shot")
done
"$bin" figure --panel-size 96 --panel-width 128 --columns 6 \
  --title "shadelab render MODEL (no flags) | the sample's reference screenshot" "${args[@]}" \
  -o docs/images/khronos-samples.png
