#!/usr/bin/python3
"""Renders one matrix of CPU-backend images with two shadelab binaries and compares them.

    bench/compare_images.py OLD_SHADELAB NEW_SHADELAB [--jobs N] [--out DIR]
                            [--new-arg ARG ...] [--model FILE ...]

The matrix (bench/scenes/images/*.json and scenes/shadows.json, rendered as linear PFM):
- "matrix": 6 scenes x 9 reflection models x 2 projections x phong and gouraud (216);
- "flat": the 6 scenes x 9 models, perspective;
- "msaa4", "screen", "scanline": the 6 scenes x 3 shading frequencies with 4 samples, with
  screen-space interpolation, with the scanline strategy;
- "textured": tests/data/golden/textured.json and each --model FILE (a textured model, e.g. a glTF sample)
  x 3 frequencies x 1 and 4 samples;
- "shadowed": scenes/shadows.json (PCF, PCSS maps) and shadow_filters.json (hard map,
  exact rays) x 3 frequencies x 1 and 4 samples.
Prints, per group, how many renders are bit-identical and the largest absolute difference
of any channel, then the worst renders. --new-arg passes an argument to the new binary only
(e.g. --new-arg=--isa --new-arg=x86-64). Exit status 0 whatever the differences (the
numbers are the result); 1 when a render fails.
"""
import argparse
import concurrent.futures
import os
import struct
import subprocess
import sys
import tempfile
from array import array

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = os.path.join(ROOT, "bench", "scenes", "images")
MODELS = ["lambert", "phong", "blinn-phong", "blinn-phong-normalized", "cook-torrance", "ward",
          "ashikhmin-shirley", "kajiya-kay", "oren-nayar"]
SHADINGS = ["flat", "gouraud", "phong"]


def matrix_scenes():
    scenes = [os.path.join(SCENES, n + ".json") for n in ("spheres", "spots", "closeup", "blend", "dense")]
    # The shipped shadows scene, smaller and with one sample for the matrix.
    scenes.append(os.path.join(ROOT, "scenes", "shadows.json"))
    return scenes


def small(scene, samples=True):
    if not scene.endswith("scenes/shadows.json"):
        return []
    return ["--width", "200", "--height", "150"] + (["--samples", "1"] if samples else [])


def cases(extra_models):
    out = []
    for scene in matrix_scenes():
        name = os.path.basename(scene)[:-5]
        for model in MODELS:
            for projection in ("perspective", "orthographic"):
                for shading in ("phong", "gouraud"):
                    out.append(("matrix", f"{name}/{model}/{projection}/{shading}",
                                [scene, "--model", model, "--projection", projection, "--shading", shading] + small(scene)))
            out.append(("flat", f"{name}/{model}/flat", [scene, "--model", model, "--shading", "flat"] + small(scene)))
        for shading in SHADINGS:
            base = [scene, "--shading", shading] + small(scene, samples=False)
            out.append(("msaa4", f"{name}/{shading}/x4", base + ["--samples", "4"]))
            base += ["--samples", "1"]
            out.append(("screen", f"{name}/{shading}/screen", base + ["--interpolation", "screen"]))
            out.append(("scanline", f"{name}/{shading}/scanline", base + ["--strategy", "scanline"]))
    for scene in [os.path.join(ROOT, "tests", "data", "golden", "textured.json")] + list(extra_models):
        name = os.path.basename(scene)
        size = ["--width", "200", "--height", "150"] if scene.endswith(".json") else ["--width", "240", "--height", "180"]
        for shading in SHADINGS:
            for samples in ("1", "4"):
                out.append(("textured", f"{name}/{shading}/x{samples}", [scene, "--shading", shading, "--samples", samples] + size))
    for scene in (os.path.join(ROOT, "scenes", "shadows.json"), os.path.join(SCENES, "shadow_filters.json")):
        name = os.path.basename(scene)[:-5]
        for shading in SHADINGS:
            for samples in ("1", "4"):
                args = [scene, "--shading", shading, "--samples", samples]
                if scene.endswith("scenes/shadows.json"):
                    args += ["--width", "200", "--height", "150"]
                out.append(("shadowed", f"{name}/{shading}/x{samples}", args))
    return out


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    header = []
    pos = 0
    while len(header) < 3:
        end = data.index(b"\n", pos)
        header.append(data[pos:end].decode())
        pos = end + 1
    width, height = map(int, header[1].split())
    values = array("f")
    values.frombytes(data[pos:pos + 12 * width * height])
    if float(header[2]) > 0:  # big-endian
        values.byteswap()
    return width, height, values


def render(binary, args, out, extra):
    command = [binary, "render"] + args + ["--backend", "cpu", "--threads", "1", "-o", out] + extra
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(" ".join(command) + "\n" + result.stderr)


def compare(old, new):
    wa, ha, a = read_pfm(old)
    wb, hb, b = read_pfm(new)
    if (wa, ha) != (wb, hb):
        return float("inf"), wa * ha
    worst, pixels = 0.0, 0
    for i in range(0, len(a), 3):
        d = max(abs(a[i] - b[i]), abs(a[i + 1] - b[i + 1]), abs(a[i + 2] - b[i + 2]))
        if d > 0.0:
            pixels += 1
            worst = max(worst, d)
    return worst, pixels


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", help="keep the images here (default: a temporary folder)")
    parser.add_argument("--new-arg", action="append", default=[])
    parser.add_argument("--model", action="append", default=[], help="a textured model file for the textured group")
    options = parser.parse_args()
    work = options.out or tempfile.mkdtemp(prefix="shadelab-images-")
    os.makedirs(work, exist_ok=True)
    todo = cases(options.model)

    def run(index):
        group, label, args = todo[index]
        old = os.path.join(work, f"{index:04d}-old.pfm")
        new = os.path.join(work, f"{index:04d}-new.pfm")
        render(options.old, args, old, [])
        render(options.new, args, new, options.new_arg)
        worst, pixels = compare(old, new)
        if not options.out:
            os.remove(old)
            os.remove(new)
        return group, label, worst, pixels

    results = []
    with concurrent.futures.ThreadPoolExecutor(options.jobs) as pool:
        for r in pool.map(run, range(len(todo))):
            results.append(r)
    groups = {}
    for group, label, worst, pixels in results:
        g = groups.setdefault(group, [0, 0, 0.0])
        g[0] += 1
        g[1] += 1 if worst == 0.0 else 0
        g[2] = max(g[2], worst)
    print("| group | renders | bit-identical | max abs difference |")
    print("|---|---:|---:|---:|")
    for group, (count, same, worst) in groups.items():
        print(f"| {group} | {count} | {same} | {worst:.3g} |")
    different = sorted((r for r in results if r[2] > 0.0), key=lambda r: -r[2])
    if different:
        print("\nlargest differences (render, max abs difference, pixels that differ):")
        for group, label, worst, pixels in different[:15]:
            print(f"  {group} {label}: {worst:.3g}, {pixels} px")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except RuntimeError as e:
        print(e, file=sys.stderr)
        sys.exit(1)
