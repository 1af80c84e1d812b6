"""Shared fixtures of the Python tests: seeded synthetic scenes, the bundled pair and the CLI."""
import json
import os
import queue
import subprocess
import threading
import time

import numpy as np
import pytest

import uafusion

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEMO = os.path.join(REPO, "data", "demo", "images")
K_DEMO = np.array([[554.2562584, 0, 319.5], [0, 554.2562584, 239.5], [0, 0, 1]])


def rotation(yaw, pitch, roll):
    cy, sy, cp, sp, cr, sr = (np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch),
                              np.cos(roll), np.sin(roll))
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]])
    rz = np.array([[cr, -sr, 0], [sr, cr, 0], [0, 0, 1]])
    return ry @ rx @ rz


def make_scene(seed, n=300, noise_px=0.5, outliers=0.0, K=None, planar=False):
    """n points 4-8 m in front of camera 0 (planar: on one tilted plane about 6 m away), seen by
    camera 1 = [R | t], in pixels with Gaussian noise, and a share of outliers replaced by random
    pixels. Returns a dict."""
    rng = np.random.default_rng(seed)
    K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]]) if K is None else K
    R = rotation(*rng.uniform(-0.2, 0.2, 3))
    t = rng.normal(size=3)
    t /= np.linalg.norm(t)
    X = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(-2, 2, n), rng.uniform(4, 8, n)])
    if planar:
        X[:, 2] = 6.0 + 0.3 * X[:, 0] + 0.2 * X[:, 1]
    X1 = X @ R.T + t

    def project(P):
        p = P @ K.T
        return p[:, :2] / p[:, 2:]

    x0 = project(X) + rng.normal(scale=noise_px, size=(n, 2))
    x1 = project(X1) + rng.normal(scale=noise_px, size=(n, 2))
    bad = rng.random(n) < outliers
    x1[bad] = rng.uniform([0, 0], [640, 480], size=(bad.sum(), 2))
    return {"x0": x0, "x1": x1, "K": K, "R": R, "t": t, "outlier": bad}


def pairs_per_second(scenes, threads, options=None):
    """Pairs solved a second by estimate_relative_pose on `threads` Python threads, each taking the
    next pair from a shared queue (so no thread idles while the other has work left)."""
    todo = queue.SimpleQueue()
    for s in scenes:
        todo.put(s)

    def work():
        while True:
            try:
                s = todo.get_nowait()
            except queue.Empty:
                return
            uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"], options)

    workers = [threading.Thread(target=work) for _ in range(threads)]
    start = time.perf_counter()
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    return len(scenes) / (time.perf_counter() - start)


@pytest.fixture
def scene():
    return make_scene(7)


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("UAFUSION_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("UAFUSION_CLI is not set (ctest sets it)")
    return path


def run_cli_json(cli, *args):
    out = subprocess.run([cli, *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.fixture(scope="session")
def demo_images():
    return (os.path.join(DEMO, "pair00000_0.png"), os.path.join(DEMO, "pair00000_1.png"))
