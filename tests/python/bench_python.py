"""The Python module's numbers (docs/python.md, "Numbers"): phi over a 200x200 grid against the
same formula in NumPy, simulate against the command's own loop time, and two threads running
simulate together against one after the other. Reports; asserts nothing.

    PYTHONPATH=build/python python3 tests/python/bench_python.py [--panservo build/panservo]
"""

import argparse
import os
import re
import subprocess
import threading
import time
from pathlib import Path

import numpy as np

import panservo
import reference

ROOT = Path(__file__).resolve().parents[2]
ap = argparse.ArgumentParser()
ap.add_argument("--panservo", default=str(ROOT / "build" / "panservo"))
ap.add_argument("--repeat", type=int, default=20)
args = ap.parse_args()
os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core


def best(f, n=args.repeat):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times), float(np.median(times))


model = panservo.load_scene(ROOT / "tests" / "scenes" / "model_example.toml")
x, y = np.meshgrid(np.linspace(-2.5, 2.5, 200), np.linspace(-5, -0.2, 200))
a = np.full_like(x, 0.15)
print("phi, 200x200, one core: module %.2f ms (median %.2f)" %
      tuple(1e3 * v for v in best(lambda: panservo.phi(model, x, y, a))))
print("phi, 200x200, one core: NumPy   %.2f ms (median %.2f)" %
      tuple(1e3 * v for v in best(lambda: reference.phi_eq18(x, y, a, (0, -2, 0), 0.1))))
print("gradient, 200x200, one core: %.2f ms" %
      (1e3 * best(lambda: panservo.phi_gradient(model, x, y, a))[0]))

ideal = panservo.load_scene(ROOT / "tests" / "scenes" / "model_example.toml",
                            overrides={"sim.duration": 20.0})
runs = []
for _ in range(5):
    tr = panservo.simulate(ideal)
    runs.append((tr.meta["setup_s"], tr.meta["wall_s"]))
setup, loop = min(r[0] for r in runs), min(r[1] for r in runs)
model_path = str(ROOT / "tests" / "scenes" / "model_example.toml")


def cli_loop(*extra):
    """The command's own loop time (its summary's wall), best of 5."""
    walls = []
    for _ in range(5):
        out = subprocess.run([args.panservo, "sim", "--scene", model_path, "--set",
                              "sim.duration=20", *extra], capture_output=True, text=True,
                             check=True).stdout
        walls.append(float(re.search(r"wall ([0-9.]+) s", out).group(1)))
    return min(walls)


print("simulate, 20 s ideal run: loop %.2f ms (+ %.2f ms set-up); panservo sim's loop %.0f ms "
      "without a trace, %.0f ms writing one to /dev/null" %
      (1e3 * loop, 1e3 * setup, 1e3 * cli_loop(), 1e3 * cli_loop("--trace", "/dev/null")))

os.sched_setaffinity(0, set(range(os.cpu_count())))
scenes = [panservo.load_scene(ROOT / "assets" / "scenes" / "default.toml",
                              overrides={"sim.duration": 20.0, "controller.k1": k})
          for k in (1.5, 2.5)]


def sequential():
    for s in scenes:
        panservo.simulate(s)


def parallel():
    ts = [threading.Thread(target=panservo.simulate, args=(s,)) for s in scenes]
    for t in ts:
        t.start()
    for t in ts:
        t.join()


seq, par = best(sequential, 5)[0], best(parallel, 5)[0]
print("two Box2D simulate calls: one after the other %.0f ms, in two threads %.0f ms (%.0f %%),"
      " load average %.2f" % (1e3 * seq, 1e3 * par, 100 * par / seq, os.getloadavg()[0]))
