#!/usr/bin/env bash
# Runs the lab's full sweeps and regenerates, from their reports, the findings of docs/lab.md
# and of README.md (between their lab-findings markers) and the lab's figures in docs/images,
# with the machine and the time of the run:
#   scripts/lab-findings.sh [path/to/shadelab] [work folder]
# The normals sweep measures the meshes of the shared data folder ($SHADELAB_DATA, else the
# first of ../shared/data and ../../shared/data that exists): the Stanford bunny, the Utah
# teapot and Keenan Crane's Spot. Reruns resume the sweeps in the work folder.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="$(realpath "${1:-build/release/shadelab}")"
work="${2:-build/lab-findings}"
data="${SHADELAB_DATA:-}"
for candidate in ../shared/data ../../shared/data; do
  [[ -z "$data" && -d "$candidate/meshes-classic" ]] && data="$candidate"
done
[[ -n "$data" ]] || { echo "lab-findings: no shared data folder (set SHADELAB_DATA)" >&2; exit 2; }
meshes=("$data/meshes-classic/stanford-bunny.obj" "$data/meshes-classic/teapot.obj"
        "$data/meshes-classic/spot/spot_triangulated.obj")
mkdir -p "$work" docs/images

machine="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), $(nproc) threads, $(free -g | awk '/Mem:/ {print $2}') GiB"
started="$(date -u '+%Y-%m-%d %H:%M UTC')"
load="$(cut -d' ' -f1-3 /proc/loadavg)"
# The code's commit (the files this script writes do not count as changes).
commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD -- . ':!docs' ':!README.md' 2>/dev/null || echo '+changes')"

declare -A seconds
run() {  # name, then the compare arguments
  local name="$1"
  shift
  local t0=$SECONDS
  "$bin" compare "$@" -o "$work/$name" --repeats 5 > "$work/$name.txt" 2> "$work/$name.log" ||
    { tail -5 "$work/$name.log" >&2; exit 1; }
  # A rerun that found every cell done keeps the time of the run that computed them.
  if grep -q ', 0 computed now)' "$work/$name.log" && [[ -f "$work/$name.seconds" ]]; then
    seconds[$name]=$(cat "$work/$name.seconds")
  else
    seconds[$name]=$((SECONDS - t0))
    echo "${seconds[$name]}" > "$work/$name.seconds"
    date -u '+%Y-%m-%d %H:%M UTC' > "$work/$name.date"
    cut -d' ' -f1-3 /proc/loadavg > "$work/$name.load"
  fi
  echo "lab-findings: $name done in ${seconds[$name]} s"
}
run shading --sweep shading
run shadows --sweep shadows
run lights --sweep lights
run normals --sweep normals --max-triangles 300000 sphere cube cylinder "${meshes[@]}"

# The findings and claims of a report.md, then each subject's first table, headings one level
# down (docs/lab.md's findings sit under "## Findings").
extract() {
  awk '
    /^### Findings/ { on = 1 }
    /^### / && !/^### (Findings|Claims, checked)/ { subject = 1; tables = 0; on = 1 }
    on && subject && /^\*/ { tables++ }
    on && !(subject && tables > 1) { print }
  ' "$1" | sed 's/^### /#### /'
}
claims() {
  awk '/^### Claims, checked/ { on = 1; next } on && /^### / { exit } on { print }' "$1"
}

block="$work/lab.md.block"
{
  echo "Reports written $started on $machine (load average $load), shadelab $commit,"
  echo "OpenGL renderer: $("$bin" info 2>/dev/null | grep -m1 -i 'renderer' | cut -d: -f2- | sed 's/^ *//')."
  echo
  for name in shading shadows lights normals; do
    echo "### $name ($(grep -c '' "$work/$name/results.csv" | awk '{print $1 - 1}') cells, ${seconds[$name]} s, finished $(cat "$work/$name.date"), load average $(cat "$work/$name.load"))"
    echo
    echo '```sh'
    grep -o 'Command: `[^`]*`' "$work/$name/report.md" | sed 's/Command: `//; s/`$//'
    echo '```'
    echo
    case $name in
      shading) echo "![Interior PSNR against triangles](images/lab-psnr-interior.svg)" && echo ;;
      shadows) echo "![Penumbra width error against map size](images/lab-shadows-penumbra.svg)" && echo ;;
      lights) echo "![CPU time against the number of lights](images/lab-lights-time.svg)" && echo ;;
      normals) echo "![Interior PSNR of the normal weightings on the cube](images/lab-normals-cube.svg)" && echo ;;
    esac
    extract "$work/$name/report.md"
  done
} > "$block"

readme="$work/readme.block"
{
  echo "From a full run ($started, $machine; [docs/lab.md](docs/lab.md) has the findings, tables"
  echo "and commands; \`scripts/lab-findings.sh\` regenerates them):"
  echo
  for name in shading shadows lights normals; do
    echo "**--sweep $name**"
    echo
    claims "$work/$name/report.md"
  done
} > "$readme"

# Replace what lies between the markers of a file by a block.
splice() {
  local file="$1" content="$2"
  awk -v content="$content" '
    /<!-- lab-findings:begin -->/ { print; while ((getline line < content) > 0) print line; skip = 1; next }
    /<!-- lab-findings:end -->/ { skip = 0 }
    !skip { print }
  ' "$file" > "$file.tmp" && mv "$file.tmp" "$file"
}
splice docs/lab.md "$block"
splice README.md "$readme"

cp "$work/shading/figures/sphere-psnr-interior.svg" docs/images/lab-psnr-interior.svg
cp "$work/shading/figures/sphere-highlight.svg" docs/images/lab-highlight.svg
cp "$work/shading/figures/sphere-time-cpu.svg" docs/images/lab-time.svg
cp "$work/shading/figures/sphere-grid.png" docs/images/lab-grid.png
cp "$work/shadows/figures/cube-penumbra.svg" docs/images/lab-shadows-penumbra.svg
cp "$work/lights/figures/sphere-time-cpu.svg" docs/images/lab-lights-time.svg
cp "$work/normals/figures/cube-psnr-interior-gouraud.svg" docs/images/lab-normals-cube.svg
echo "lab-findings: regenerated docs/lab.md and README.md's findings, docs/images/lab-*"
