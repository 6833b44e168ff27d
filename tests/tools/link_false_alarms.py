#!/usr/bin/env python3
"""Link losses on a loaded machine (docs/link.md, "A loaded host").

    tests/tools/link_false_alarms.py PANSERVO [--seconds 60] [--hogs 2xCORES]

Runs `panservo emulate` and `panservo link` over a pseudo-terminal pair (socat) beside HOGS
busy processes for SECONDS, then counts the host's "link lost" lines (per minute) and says
which side starved around each: the robot, when its own trace (a row every 10 ms of its clock)
has a gap longer than the link's 100 ms timeout at that time; else the host (its trace's rows,
also every 10 ms, show its own gaps). The robot never stops sending here, so every loss is a
false alarm.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def gaps(trace, longer_than):
    """(t, gap) of the rows of a trace whose t follows the previous row's by more than `longer_than`."""
    out, prev = [], None
    for line in Path(trace).read_text().splitlines()[1:]:
        try:
            t = float(line.split(",", 1)[0])
        except ValueError:
            continue
        if prev is not None and t - prev > longer_than:
            out.append((t, t - prev))
        prev = t
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("panservo")
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--hogs", type=int, default=2 * (os.cpu_count() or 1))
    a = ap.parse_args()
    d = Path(tempfile.mkdtemp(prefix="link_false_alarms_"))
    robot, host = d / "robot", d / "host"
    procs = []
    try:
        procs.append(subprocess.Popen(["socat", f"pty,raw,echo=0,link={robot}",
                                       f"pty,raw,echo=0,link={host}"]))
        while not (robot.exists() and host.exists()):
            time.sleep(0.05)
        hogs = [subprocess.Popen(["/bin/sh", "-c", "while :; do :; done"])
                for _ in range(a.hogs)]
        procs += hogs
        emu = subprocess.Popen([a.panservo, "emulate", "--port", str(robot), "--trace",
                                str(d / "robot.csv")], stdout=open(d / "emu.log", "w"),
                               stderr=subprocess.STDOUT)
        procs.append(emu)
        while " control" not in (d / "emu.log").read_text():
            time.sleep(0.05)
        link = subprocess.run([a.panservo, "link", "--robot", f"serial:{host}", "--duration",
                               str(a.seconds), "--trace", str(d / "host.csv")],
                              capture_output=True, text=True)
        log = link.stdout + link.stderr
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
    losses = [l for l in log.splitlines() if "link lost at" in l]
    robot_gaps = gaps(d / "robot.csv", 0.1)
    host_gaps = gaps(d / "host.csv", 0.1)
    minutes = a.seconds / 60
    print(f"{a.hogs} hogs on {os.cpu_count()} cores, {a.seconds:.0f} s: {len(losses)} link "
          f"losses ({len(losses) / minutes:.1f} per minute); the robot's trace has "
          f"{len(robot_gaps)} gaps > 100 ms (largest "
          f"{max((g for _, g in robot_gaps), default=0) * 1e3:.0f} ms), the host's "
          f"{len(host_gaps)} (largest {max((g for _, g in host_gaps), default=0) * 1e3:.0f} ms)")
    for l in losses[:10]:
        print("  " + l)
    print(log.strip().splitlines()[-2] if log.strip() else "")
    return 0


if __name__ == "__main__":
    sys.exit(main())
