#!/usr/bin/env python3
"""The Python module's cost: per-pair overhead of uafusion.estimate_relative_pose against the same
C++ call on the same correspondences (n = 500, timed inside C++ in the same process and run), and
the throughput of 1 and 2 Python threads (the GIL is released while C++ computes), and match()
on the bundled pair call after call with uafusion.keep_freed_memory() and without (each in fresh
processes, alternating).

  PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--pairs 40] [--repeats 5]
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests",
                                "python"))
import uafusion  # noqa: E402
from conftest import make_scene, pairs_per_second  # noqa: E402

OPTIONS = {"sigma_correction": "none"}


def python_ms(s, repeats):
    start = time.perf_counter()
    for _ in range(repeats):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"], OPTIONS)
    return 1e3 * (time.perf_counter() - start) / repeats


MATCH_CALLS = r"""
import json, statistics, sys
import uafusion
kept = sys.argv[1] == "1" and uafusion.keep_freed_memory()
img = [uafusion.read_image(p) for p in sys.argv[2:4]]
ms = [uafusion.match(img[0], img[1])["time_ms"] for _ in range(int(sys.argv[4]))]
print(json.dumps({"kept": kept, "first": ms[0], "later": statistics.median(ms[1:])}))
"""


def match_ms(keep, calls):
    demo = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "demo",
                        "images")
    images = [os.path.join(demo, "pair00000_%d.png" % i) for i in (0, 1)]
    out = subprocess.run([sys.executable, "-c", MATCH_CALLS, "1" if keep else "0", *images,
                          str(calls)], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def print_keep_freed_memory(rounds=4, calls=10):
    runs = {False: [], True: []}
    for _ in range(rounds):
        for keep in (False, True):
            runs[keep].append(match_ms(keep, calls))
    later = {k: np.median([r["later"] for r in v]) for k, v in runs.items()}
    first = {k: np.median([r["first"] for r in v]) for k, v in runs.items()}
    print("match() on the bundled pair, %d processes each, %d calls each: first call %.1f -> %.1f "
          "ms, later calls %.1f -> %.1f ms = %.2fx faster with keep_freed_memory() (kept: %s)"
          % (rounds, calls, first[False], first[True], later[False], later[True],
             later[False] / later[True], all(r["kept"] for r in runs[True])))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    scenes = [make_scene(5000 + i, n=500, outliers=0.3) for i in range(a.pairs)]
    py, cc = [], []
    for s in scenes:  # interleaved, so drift in the machine's load hits both alike
        cc.append(uafusion._uafusion._time_estimate_relative_pose(s["x0"], s["x1"], s["K"],
                                                                  OPTIONS, "", a.repeats))
        py.append(python_ms(s, a.repeats))
    py, cc = np.median(py), np.median(cc)
    print("n= 500 pairs %d: python %.3f ms  c++ %.3f ms  overhead %.3f ms = %.1f%% of the call"
          % (a.pairs, py, cc, py - cc, 100 * (py - cc) / cc))
    # The binding's own cost where C++ has nothing to do (4 points: too few, it returns at once).
    s = make_scene(1, n=4)
    start, calls = time.perf_counter(), 2000
    for _ in range(calls):
        uafusion.estimate_relative_pose_result(s["x0"], s["x1"], s["K"], s["K"], OPTIONS)
    print("a call that returns at once (4 points): %.1f us" % (1e6 * (time.perf_counter() - start)
                                                              / calls))
    one, two = pairs_per_second(scenes, 1, OPTIONS), pairs_per_second(scenes, 2, OPTIONS)
    print("threads: 1 -> %.1f pairs/s, 2 -> %.1f pairs/s = %.2fx (%d cores)"
          % (one, two, two / one, os.cpu_count()))
    print_keep_freed_memory()


if __name__ == "__main__":
    main()
