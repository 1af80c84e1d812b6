"""The GIL is released while C++ computes: Python keeps running on another thread while
estimate_relative_pose solves.

The measure is a Python counter's rate on the main thread while a second thread solves pairs,
relative to its rate alone. It does not depend on how many pairs a second the machine manages
(throughput is python_bench.py's job: a ratio of two throughputs is noise on a shared or
hyper-threaded machine, which is why this test no longer asserts one). With a short switch
interval, a call that holds the GIL leaves the counter only the moments between calls, so the
control, a C loop that holds the GIL, shows what failing looks like in the same run."""
import os
import sys
import threading
import time

import pytest

import uafusion
from conftest import make_scene

OPTIONS = {"sigma_correction": "none"}


def count_for(seconds):
    """Counter increments a second on this thread, counting for `seconds`."""
    n = 0
    start = time.perf_counter()
    deadline = start + seconds
    while time.perf_counter() < deadline:
        n += 1
    return n / (time.perf_counter() - start)


def counter_share(step):
    """The counter's rate while another thread repeats `step`, over its rate alone (the same loop
    both times, so the ratio is of the thread's share of the machine alone), and how many steps
    the other thread finished meanwhile. An exception in the other thread is raised here."""
    alone = count_for(0.3)
    stop, steps, errors = threading.Event(), [0], []

    def work():
        try:
            while not stop.is_set():
                step()
                steps[0] += 1
        except BaseException as e:  # handed to the test, which raises it
            errors.append(e)

    worker = threading.Thread(target=work)
    worker.start()
    time.sleep(0.01)  # the worker is in its first step
    before = steps[0]
    during = count_for(0.3)
    done = steps[0] - before
    stop.set()
    worker.join()
    if errors:
        raise errors[0]
    return during / alone, done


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
    scenes = [make_scene(1000 + i, n=500, outliers=0.3) for i in range(16)]

    def solve():
        for s in scenes:
            uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"], OPTIONS)

    def hold_the_gil():
        sum(range(5_000_000))  # a C loop that never releases the GIL (about 50 ms)

    solve()  # warm up
    (released, solved), (held, _) = counter_share(solve), counter_share(hold_the_gil)
    print("counter's share of its own rate: while solving %.2f (%d rounds of 16 pairs), under a "
          "held GIL %.2f" % (released, solved, held))
    assert solved > 0  # the other thread did solve while the counter ran
    assert held < 0.25, held  # the control: the measure sees a held GIL
    assert released > 0.5, released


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
