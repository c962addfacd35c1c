#!/usr/bin/env bash
# Regenerates the README's pictures with shadelab itself. Run after changing the renderer:
#   scripts/render-readme-images.sh [path/to/shadelab]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/release/shadelab}"
mkdir -p docs/images
"$bin" figure -o docs/images/comparison.png
"$bin" figure --materials -o docs/images/materials.png
if [[ -f scenes/shadows.json ]] && "$bin" figure --help | grep -q -- --shadows; then
  "$bin" figure --shadows -o docs/images/shadows.png
fi
# The Python example's plot (docs/python.md), with the module built beside the binary.
python="$(dirname "$bin")/python"
if [[ -d "$python/shadelab" ]]; then
  MPLBACKEND=Agg PYTHONPATH="$python" /usr/bin/python3 docs/examples/psnr_vs_triangles.py docs/images/python-psnr.png >/dev/null
fi
# The accuracy chart of the environment sweep (README, docs/lab.md): split sum against the
# exact image in the royal_esplanade probe of shared/data/environments, where it is present.
for d in ../shared/data/environments ../../shared/data/environments; do
  if [[ -f "$d/royal_esplanade_1k.hdr" ]]; then
    chart="$(mktemp -d)"
    "$bin" compare --sweep environment chart --environments "$d/royal_esplanade_1k.hdr" --irradiance map \
      --size 256 -o "$chart/run" >/dev/null
    cp "$chart"/run/images/chart_*royal_esplanade_1k_map-figure.png docs/images/environment-chart.png
    rm -rf "$chart"
    break
  fi
done
echo "regenerated docs/images/*.png"
