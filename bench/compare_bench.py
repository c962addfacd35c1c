#!/usr/bin/python3
"""Times the CPU backend of two builds side by side: shadelab_backends_bench --cpu-only of
the old and the new build, alternating (old, new, old, new, ...), on 1 and 2 threads.

    bench/compare_bench.py OLD_BENCH NEW_BENCH [--rounds N] [--frames N] [--only TEXT]
                           [--pin CPU]

Each round runs both binaries once per thread count; a row's time is the minimum over the
rounds of its "CPU ms (image reused)" column (the least disturbed frame: on a shared machine
the noise only adds). --pin runs the one-thread rounds under `taskset -c CPU` (a VM's vCPUs
may differ in speed). Prints a Markdown table of both builds' times and new / old, and the
load average before and after.
"""
import argparse
import os
import subprocess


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
        rows[cells[0] + " " + cells[1]] = float(cells[header.index("CPU ms (image reused)")])
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--frames", type=int, default=9)
    parser.add_argument("--only", default="")
    parser.add_argument("--pin", type=int)
    options = parser.parse_args()
    load = os.getloadavg()
    best = {}
    order = []
    for _ in range(options.rounds):
        for threads in (1, 2):
            for which, binary in (("old", options.old), ("new", options.new)):
                for row, ms in run(binary, threads, options.frames, options.only, options.pin).items():
                    key = (row, threads, which)
                    if row not in order:
                        order.append(row)
                    best[key] = min(best.get(key, float("inf")), ms)
    print(f"load average before: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; after: "
          + " ".join(f"{x:.2f}" for x in os.getloadavg()))
    print(f"minimum of {options.rounds} alternating rounds, {options.frames} frames each (median), image reused\n")
    print("| row | old ms, 1 thread | new ms, 1 thread | new / old | old ms, 2 threads | new ms, 2 threads | new / old |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for row in order:
        cells = [row]
        for threads in (1, 2):
            old, new = best[(row, threads, "old")], best[(row, threads, "new")]
            cells += [f"{old:.2f}", f"{new:.2f}", f"{new / old:.3f}"]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
