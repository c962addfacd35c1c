#!/usr/bin/env bash
# Takes the viewer's README screenshots (docs/images/viewer-*.png) the way the viewer tests
# drive it: a private Xvfb, key presses from xdotool, the viewer's own P screenshot.
# Usage: scripts/viewer-screenshots.sh [BUILD_DIR]   (default: build/release)
# Needs: xvfb, xdotool (scripts/install-deps.sh --test) and a build with the viewer.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build/release}" && pwd)
out="$root/docs/images"
mkdir -p "$out"

if [[ -x "$build/shadelab" ]] && "$build/shadelab" view --help >/dev/null 2>&1; then
  viewer=("$build/shadelab" view)
else
  echo "viewer-screenshots: no viewer in $build (configure with -DSHADELAB_BUILD_VIEWER=ON)" >&2
  exit 1
fi

work=$(mktemp -d)
xvfb_pid=""
viewer_pid=""
cleanup() {
  [[ -n "$viewer_pid" ]] && kill "$viewer_pid" 2>/dev/null || true
  [[ -n "$xvfb_pid" ]] && kill "$xvfb_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# Xvfb picks a free display number and writes it to the fd we give it (its stdout here).
Xvfb -displayfd 1 -screen 0 1920x1080x24 -nolisten tcp >"$work/display" 2>"$work/xvfb.log" &
xvfb_pid=$!
for _ in $(seq 100); do [[ -s "$work/display" ]] && break; sleep 0.1; done
export DISPLAY=":$(head -n1 "$work/display")"

# shoot NAME KEYS VIEWER-ARGS...: starts the viewer, presses KEYS then P, keeps the PNG.
shoot() {
  local name=$1 keys=$2
  shift 2
  rm -rf "$work/shots"
  "${viewer[@]}" --screenshot-dir "$work/shots" "$@" >"$work/viewer.log" 2>&1 &
  viewer_pid=$!
  local id
  id=$(timeout 20 xdotool search --sync --onlyvisible --name '^shadelab view$' | head -n1)
  xdotool windowfocus "$id"
  xdotool mousemove --sync 900 400
  # Thirty frames first (each cursor move redraws), so that the panel's frame time is not
  # the first frames' (shader compilation).
  for i in $(seq 30); do
    xdotool mousemove --sync 900 $((400 + i))
    sleep 0.1
  done
  # shellcheck disable=SC2086
  xdotool key $keys p
  for _ in $(seq 200); do [[ -f "$work/shots/shadelab-view-0001.png" ]] && break; sleep 0.05; done
  cp "$work/shots/shadelab-view-0001.png" "$out/$name"
  kill "$viewer_pid"
  wait "$viewer_pid" 2>/dev/null || true
  viewer_pid=""
  echo "viewer-screenshots: wrote docs/images/$name"
}

shoot viewer-single.png "" --width 1280 --height 720 --samples 4
shoot viewer-split.png "" --width 1536 --height 512 --split 3 --hide-panel --samples 4
shoot viewer-overlays.png "1 w n" --width 1280 --height 720 --samples 4 --hide-panel
