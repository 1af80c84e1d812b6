#!/usr/bin/env python3
"""The Python module's cost: per-pair overhead of uafusion.estimate_relative_pose against the same
C++ call on the same correspondences (n = 500, timed inside C++ in the same process and run), and
the throughput of 1 and 2 Python threads (the GIL is released while C++ computes).

  PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--pairs 40] [--repeats 5]
"""
import argparse
import os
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


if __name__ == "__main__":
    main()
