#!/usr/bin/env bash
# Lists the CPU backend's lane kernels that GCC left scalar, and fails if one that runs is.
#   scripts/check-vectorization.sh [BUILD_DIR]   (default build/release, configured with GCC)
#
# The kernels' speed rests on GCC vectorizing their loops across lanes (shade_kernel_isa.h's
# header says how), and a small change (a branch in a shared formula, a copy returned
# instead of updated in place) can leave a loop scalar without changing a result. This
# reads GCC's -fdump-tree-vect-optimized dumps of shade_kernel_<isa>.cpp, texture_lanes.cpp
# and vertex_stage.cpp (the build's own, with SHADELAB_VECTORIZATION_DUMPS=ON, else it
# compiles them with the build's command) and checks every function that must hold a
# vectorized loop:
# each instruction set's lightLanes, frameLanes, frameAndLightLanes, interpolateBody,
# interpolateRowBody, spanDepthsBody, depthTestSpanBody and storeGouraudBody, the environment
# light's environmentLobeLanes, environmentTapLanes and environmentValueLanes, the textured
# lanes' uvLanesBody, footprintLanes, tapLanes and texturedLaneInputsBody (texture_lanes.cpp),
# and windowVertices.
# lightLanes instantiated for "any model" or "any light type" (-1: the switches' default
# branches, which no valid scene reaches, and the general kernel that a clearcoated or
# sheened cook-torrance material takes) may stay scalar; they are listed apart, and so are
# the environment lobes that GCC 12 leaves scalar (phong, the blinn-phongs, ward,
# ashikhmin-shirley, untextured anisotropic cook-torrance and "any model") and the baseline
# (SSE2) irradiance level's taps. Exit status
# 0 when every other kernel is vectorized, 1 otherwise, 2 on a usage error.
set -euo pipefail
cd "$(dirname "$0")/.."

build="${1:-build/release}"
if [[ ! -f "$build/compile_commands.json" ]]; then
  echo "check-vectorization: no $build/compile_commands.json (configure with cmake --preset release first)" >&2
  exit 2
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

sources=(shade_kernel_x86_64 shade_kernel_avx2 shade_kernel_avx512 texture_lanes vertex_stage)
compile() {
  local source="$1" command directory
  command="$(/usr/bin/python3 - "$build/compile_commands.json" "$source" <<'EOF'
import json, sys
for entry in json.load(open(sys.argv[1])):
    if entry["file"].endswith("/render/cpu/" + sys.argv[2] + ".cpp"):
        print(entry["directory"] + "\n" + entry["command"])
        break
EOF
)"
  directory="${command%%$'\n'*}"
  command="${command#*$'\n'}"
  if [[ "$command" != *c++* && "$command" != *g++* ]] || "${command%% *}" --version | grep -qi clang; then
    echo "check-vectorization: $build is not a GCC build" >&2
    exit 2
  fi
  # The object goes to the scratch folder; the dump names each function and its loops.
  command="$(sed -E "s# -o [^ ]+# -o $work/$source.o#" <<<"$command")"
  (cd "$directory" && eval "$command -fdump-tree-vect-optimized=$work/$source.vect")
}
# A build configured with SHADELAB_VECTORIZATION_DUMPS wrote the dumps as it compiled;
# otherwise each file is compiled once more, two at a time (the machines this runs on have two
# cores or more).
if grep -q '^SHADELAB_VECTORIZATION_DUMPS:BOOL=ON$' "$build/CMakeCache.txt" 2>/dev/null; then
  for source in "${sources[@]}"; do
    if [[ ! -f "$build/vectorization/$source.vect" ]]; then
      echo "check-vectorization: no $build/vectorization/$source.vect (build $build first)" >&2
      exit 2
    fi
    cp "$build/vectorization/$source.vect" "$work/"
  done
else
  pids=()
  for source in "${sources[@]}"; do
    compile "$source" &
    pids+=($!)
    if (( ${#pids[@]} == 2 )); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
  for pid in "${pids[@]}"; do wait "$pid"; done
fi

/usr/bin/python3 - "$work" <<'EOF'
import re, sys
work = sys.argv[1]
kernels = re.compile(r"::(kernels\w+)::(lightLanes|frameLanes|frameAndLightLanes|interpolateBody|interpolateRowBody|"
                     r"spanDepthsBody|depthTestSpanBody|storeGouraudBody|uvLanesBody|footprintLanes|tapLanes|texturedLaneInputsBody|"
                     r"environmentLobeLanes|environmentTapLanes|environmentValueLanes)\b")
# environmentLobeLanes<Model, Anisotropic, Textured> that may stay scalar (see the header).
scalarLobes = {"-1", "1", "2", "3", "5", "6"}
checked, scalar, generic, lobes = 0, [], [], []
for source in ("shade_kernel_x86_64", "shade_kernel_avx2", "shade_kernel_avx512", "texture_lanes", "vertex_stage"):
    text = open(f"{work}/{source}.vect").read()
    for section in re.split(r"^;; Function ", text, flags=re.M)[1:]:
        head = section.split("\n", 1)[0]
        name = head.split(" (", 1)[0]
        mangled = head.split(" (", 1)[1].split(",", 1)[0] if " (" in head else ""
        # GCC names a copy specialized by constant propagation "environmentLobeLanes.constprop".
        match = kernels.search(name.replace(".constprop", ""))
        if source == "vertex_stage":
            if not name.endswith("::windowVertices"):
                continue
            label = "windowVertices"
        elif match:
            arguments = re.search(r"I((?:L[^E]+E)+)E", mangled)
            # Template arguments as written: Li4E -> 4, Lin1E -> -1, Lb1E -> true.
            values = re.findall(r"L(i|b)(n?)(\d+)E", arguments.group(1)) if arguments else []
            written = [("true" if d == "1" else "false") if k == "b" else ("-" if n else "") + d for k, n, d in values]
            label = f"{match.group(1)}::{match.group(2)}" + (f"<{', '.join(written)}>" if written else "")
        else:
            continue
        vectorized = "loop vectorized" in section
        checked += 1
        if vectorized:
            continue
        if match and match.group(2) == "lightLanes" and arguments and "Lin1E" in arguments.group(1):
            generic.append(label)
        elif match and match.group(2) == "environmentLobeLanes" and written and (
                written[0] in scalarLobes or written[:3] == ["4", "true", "false"]):
            lobes.append(label)
        elif label == "kernelsBaseline::environmentTapLanes<false>":
            lobes.append(label)
        else:
            scalar.append(label)
print(f"check-vectorization: {checked} kernel functions checked, "
      f"{checked - len(scalar) - len(generic) - len(lobes)} vectorized")
if generic:
    print(f"  {len(generic)} scalar and allowed, for any model or light type (-1: default branches, coated and sheened materials"
          f"): {', '.join(sorted(set(g.split('::', 1)[1] for g in generic)))}")
if lobes:
    print(f"  {len(lobes)} scalar and allowed, environment lobes and baseline taps GCC leaves scalar: "
          f"{', '.join(sorted(set(g.split('::', 1)[1] for g in lobes)))}")
for label in scalar:
    print(f"  SCALAR: {label}")
if checked < 200:
    print("check-vectorization: fewer kernel functions than expected; has the code changed shape?")
    sys.exit(1)
sys.exit(1 if scalar else 0)
EOF
