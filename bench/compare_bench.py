#!/usr/bin/python3
"""Times the CPU backend of two builds side by side: shadelab_backends_bench --cpu-only of
the old and the new build, row by row, alternating, on 1 and 2 threads.

    bench/compare_bench.py OLD_BENCH NEW_BENCH [--rounds N] [--frames N] [--only TEXT]
                           [--pin CPU]

Each round runs every row (`--only scene/shading`) with both binaries back to back, the one
that goes first alternating from row to row and round to round, so that the two runs of a
pair see the same load. A row's time is the median over the rounds of its "CPU ms (image
reused)" column (itself a median of frames); its ratio is the median over the rounds of the
pairs' new / old, which cancels the load the pair shared (a median of ratios, not a ratio
of medians). The same for the process CPU time of the reused frame ("CPU-time"), which a
busy machine inflates less than the wall time: the thread's waits for a core are not in it.
--pin runs the one-thread runs under `taskset -c CPU` (a VM's vCPUs may differ in speed).
Prints a Markdown table and the load average before and after.
"""
import argparse
import os
import statistics
import subprocess

WALL = "CPU ms (image reused)"
CPU_TIME = "CPU CPU-time ms (reused)"


def run(binary, threads, frames, only, pin):
    command = [binary, "--cpu-only", "--threads", str(threads), "--frames", str(frames)]
    if only:
        command += ["--only", only]
    if pin is not None and threads == 1:
        command = ["taskset", "-c", str(pin)] + command
    text = subprocess.run(command, capture_output=True, text=True, check=True).stdout
    rows = {}
    header = None
    for line in text.splitlines():
        if not line.startswith("|") or line.startswith("|---"):
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        if header is None:
            header = cells
            continue
        rows[(cells[0], cells[1])] = (float(cells[header.index(WALL)]), float(cells[header.index(CPU_TIME)]))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--frames", type=int, default=9)
    parser.add_argument("--only", default="")
    parser.add_argument("--pin", type=int)
    options = parser.parse_args()
    load = os.getloadavg()
    rows = list(run(options.new, 1, 1, options.only, None))
    samples = {}  # (row, threads) -> list of ((old wall, old cpu), (new wall, new cpu))
    pair = 0
    for _ in range(options.rounds):
        for threads in (1, 2):
            for row in rows:
                label = f"{row[0]}/{row[1]}"
                order = [("old", options.old), ("new", options.new)]
                if pair % 2:
                    order.reverse()
                pair += 1
                got = {which: run(binary, threads, options.frames, label, options.pin)[row] for which, binary in order}
                samples.setdefault((row, threads), []).append((got["old"], got["new"]))
    print(f"load average before: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; after: "
          + " ".join(f"{x:.2f}" for x in os.getloadavg()))
    print(f"{options.rounds} rounds, each row old and new back to back; {options.frames} frames a run (median), image"
          " reused; ms: medians over the rounds; new / old: median of the pairs' ratios\n")
    print("| row | threads | old ms | new ms | new / old | old CPU-time ms | new CPU-time ms | new / old (CPU-time) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for threads in (1, 2):
        for row in rows:
            pairs = samples[(row, threads)]
            cells = [f"{row[0]} {row[1]}", str(threads)]
            for k in (0, 1):
                old = statistics.median(o[k] for o, _ in pairs)
                new = statistics.median(n[k] for _, n in pairs)
                ratio = statistics.median(n[k] / o[k] for o, n in pairs)
                cells += [f"{old:.2f}", f"{new:.2f}", f"{ratio:.3f}"]
            print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
