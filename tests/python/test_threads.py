"""The GIL is released while C++ computes: Python keeps running on another thread while
estimate_relative_pose solves.

The measure: a counter that the main thread keeps incrementing, read by a second thread just
before and just after each of its calls. A call that holds the GIL stops the counter for as long
as it runs: it advances only while the GIL changes hands at the call's start, which takes a few
milliseconds on a loaded machine and does not grow with the call. A call that releases it lets
the counter run for as long as the OS schedules the main thread. So the test compares the
counter's advance during a long solve with its advance during a C loop of similar length that
holds the GIL (the control), in the same run. Measured with a build and other tests beside it
(load 3-4 on 2 cores): about 2,000,000 a 300 ms solve against 38,000-65,000 for the control.
An earlier version compared the counter's rate while solving with its rate alone: on such a
machine that ratio fell to 0.43-0.57, and a solve that held the GIL for 10 ms a call gave
0.07-0.43, so it could neither pass reliably nor tell the two apart. Throughput is
python_bench.py's job."""
import os
import statistics
import sys
import threading
import time

import pytest

import uafusion
from conftest import make_scene

OPTIONS = {"sigma_correction": "none"}


def advances_during(call, calls=5):
    """How far the main thread's counter advanced during each of `calls` calls of `call` on a
    second thread, and the calls' mean duration in seconds. An exception in the second thread is
    raised here."""
    count, advances, errors = [0], [], []
    done = threading.Event()
    seconds = [0.0]

    def work():
        try:
            for _ in range(calls):
                before, start = count[0], time.perf_counter()
                call()
                seconds[0] += time.perf_counter() - start
                advances.append(count[0] - before)
        except BaseException as e:  # handed to the test, which raises it
            errors.append(e)
        finally:
            done.set()

    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        count[0] += 1
    worker.join()
    if errors:
        raise errors[0]
    return advances, seconds[0] / calls


@pytest.fixture
def short_switch_interval():
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)  # s: a thread waiting for the GIL gets it within 0.1 ms
    yield
    sys.setswitchinterval(old)


def usable_cores():
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


@pytest.mark.skipif(usable_cores() < 2, reason="needs 2 cores")
@pytest.mark.skipif(not getattr(sys, "_is_gil_enabled", lambda: True)(),
                    reason="free-threaded Python: no GIL to release")
def test_python_runs_while_a_pose_is_solved(short_switch_interval):
    scene = make_scene(1000, n=2000, outliers=0.5)
    # OpenCV's RANSAC at 1 px runs to its cap here: one call of 100-200 ms, long against the few
    # milliseconds a loaded machine may take to hand the GIL over at the start of a call.
    slow = dict(OPTIONS, ransac="ransac")

    def solve():
        uafusion.estimate_relative_pose(scene["x0"], scene["x1"], scene["K"], scene["K"], slow)

    solve()  # warm up
    solved, solve_s = advances_during(solve)

    start = time.perf_counter()
    sum(range(1_000_000))
    length = max(1, int(solve_s / (time.perf_counter() - start) * 1_000_000))

    def hold_the_gil():  # a C loop that never releases the GIL, about as long as one solve
        sum(range(length))

    held, held_s = advances_during(hold_the_gil)
    print("counter's advance a call, median: while solving %d (%.1f ms a call), under a held GIL "
          "%d (%.1f ms)" % (statistics.median(solved), 1e3 * solve_s, statistics.median(held),
                            1e3 * held_s))
    assert statistics.median(solved) > 4 * statistics.median(held) + 1000, (solved, held)


def test_two_threads_give_the_poses_of_one():
    """Poses solved on two threads at once are those of one thread (no shared state races)."""
    scenes = [make_scene(2000 + i, n=300, outliers=0.3) for i in range(8)]

    def theta(s):
        r = uafusion.estimate_relative_pose_result(s["x0"], s["x1"], s["K"], s["K"], OPTIONS)
        return None if r["theta"] is None else list(r["theta"])

    alone = [theta(s) for s in scenes]
    together = [None] * len(scenes)

    def work(k):
        for i in range(k, len(scenes), 2):
            together[i] = theta(scenes[i])

    workers = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert together == alone
