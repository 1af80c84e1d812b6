"""The GIL is released while C++ computes: two threads solve about twice the pairs of one.
Run alone (ctest RUN_SERIAL): a throughput ratio means nothing beside other tests. Each
throughput is the best of three rounds, alternating one and two threads, since a noisy machine
only ever slows a round down; with the GIL held the best of two threads stays near one's."""
import os

import pytest

from conftest import make_scene, pairs_per_second

OPTIONS = {"sigma_correction": "none"}


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs 2 cores")
def test_two_threads_solve_about_twice_the_pairs_of_one():
    scenes = [make_scene(1000 + i, n=500, outliers=0.3) for i in range(24)]
    pairs_per_second(scenes[:4], 2, OPTIONS)  # warm up
    one, two = 0.0, 0.0
    for _ in range(3):
        one = max(one, pairs_per_second(scenes, 1, OPTIONS))
        two = max(two, pairs_per_second(scenes, 2, OPTIONS))
    print("pairs/s, best of 3: 1 thread %.1f, 2 threads %.1f (x%.2f)" % (one, two, two / one))
    assert two / one > 1.6, (one, two)
