#!/usr/bin/env python3
"""The hostile-input probe: panservo's commands and Python module given what a careless or
hostile user gives them (malformed and absurd options, 64-bit wrap-arounds, NaN, duplicate
grid keys, edited rows, full disks, silent and noisy serial peers, signals), each case with the
exit status README.md's rule asks for.

    tests/tools/hostile_probe.py BUILD_DIR [--surface NAME] [--list]

Prints one line per case that went wrong and a table by surface: cases, crashes (a signal or
std::terminate), hangs (past the case's time limit), false successes (exit 0 for what could not
be done), silent losses (exit 0 while recorded data was lost), wrong statuses (another non-zero
status, or a message that does not name what is wrong). Exit 0 when every count but the cases
is 0. Full-disk cases mount small tmpfs file systems and are skipped (said) where that is not
allowed. Run by ctest as Tools.HostileProbe.
"""

import argparse
import math
import os
import pty
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tty
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[2]
MODEL = SOURCE / "tests" / "scenes" / "model_example.toml"
VISION = SOURCE / "assets" / "scenes" / "vision.toml"
CRASH_STATUSES = {134, 136, 139}  # SIGABRT (std::terminate), SIGFPE, SIGSEGV as 128 + n


class Case:
    def __init__(self, surface, args, status, says=None, timeout=60, loss=False, env=None,
                 run=None):
        self.surface, self.args, self.status, self.says = surface, args, status, says
        self.timeout, self.loss, self.env, self.run = timeout, loss, env, run


class Probe:
    def __init__(self, build):
        self.build = Path(build).resolve()
        self.exe = str(self.build / "panservo")
        self.tmp = Path(tempfile.mkdtemp(prefix="hostile_probe_"))
        self.mounts = []
        self.cases = []

    # --- Helpers --------------------------------------------------------------------------

    def dir(self, name):
        d = self.tmp / name
        shutil.rmtree(d, ignore_errors=True)
        return d

    def small_fs(self, name, size):
        """A tmpfs of `size` mounted on a fresh folder, or None where mounting is not allowed."""
        d = self.dir(name)
        d.mkdir(parents=True)
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(d)],
                           capture_output=True)
        if r.returncode != 0:
            return None
        self.mounts.append(d)
        return d

    def cleanup(self):
        for d in self.mounts:
            subprocess.run(["umount", str(d)], capture_output=True)
        shutil.rmtree(self.tmp, ignore_errors=True)

    def sweep_dir(self, name, *args):
        d = self.dir(name)
        r = subprocess.run([self.exe, "sweep", "--scene", str(MODEL), "--set", "sim.duration=2",
                            *args, "--out", str(d)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return d

    def add(self, surface, args, status, says=None, **kw):
        self.cases.append(Case(surface, [str(a) for a in args], status, says, **kw))

    # --- The cases ------------------------------------------------------------------------

    def build_cases(self):
        sc = ["--scene", MODEL]
        out = lambda n: ["--out", self.dir(n)]
        # sweep: the grid, the integers, the numbers.
        for grid, says in [
            (["controller.k0=1:2:2", "controller.k0=3:4:2"], "has an axis already"),
            (["sim.seed=1,2,3", "--seeds", "2"], "needs --seeds 1"),
            (["initial.theta=1,2", "--starts", "2"], "needs --starts 0"),
            (["goal.alpha=0,3"], "outside the visible set"),
            (["camera.half_fov_deg=45,5"], "outside the visible set"),
            (["beacon.half_spacing=1,100"], "outside the visible set"),
            (["controller.k9=1:2:3"], "unknown key"), (["controller.k0=1:2:0"], "N must be"),
            (["controller.k0=1:2:1e7"], "N must be"), (["nf.eps=-1:1:3:log"], "log range"),
            (["sim.plant=a,b"], "cannot be a grid"), (["controller.k0=nan,1"], "not a number"),
            (["controller.k0=inf"], "not a number"), (["controller.k0=-1,1"], "positive"),
            (["nf.kind=new,best"], "best"), (["controller.k0"], "expected KEY="),
            (["vision.blur=0.5,1"], "would change nothing"),
            (["link.timeout=0.1,0.2"], "would change nothing"),
            (["robot.mass=10,20"], "would change nothing"), (["a" * 5000 + "=1"], "unknown key"),
        ]:
            g = ["--grid", grid[0]] + sum((["--grid", x] for x in grid[1:] if "=" in x), []) + \
                [x for x in grid[1:] if "=" not in x]
            self.add("sweep", ["sweep", *sc, *g, *out("g")], 2, says)
        for opt, val, says in [
            ("--shard", "0/4294967297", "expected K/N"), ("--shard", "0/1000000000000", "K/N"),
            ("--shard", "4294967296/2", "K/N"), ("--shard", "-1/2", "K/N"),
            ("--shard", "3/3", "K must be"), ("--shard", "1", "K/N"), ("--shard", "0/0", "K/N"),
            ("--shard", "0/2x", "K/N"), ("--starts", "4294967297", "--starts"),
            ("--starts", "-1", "--starts"), ("--starts", "1.5", "--starts"),
            ("--seeds", "0", "--seeds"), ("--seeds", "4294967297", "--seeds"),
            ("--jobs", "4294967297", "--jobs"), ("--jobs", "-1", "--jobs"),
            ("--jobs", "100000", "--jobs"), ("--seed", "18446744073709551616", "--seed"),
            ("--seed", "-1", "--seed"), ("--tolerance", "nan", "tolerance"),
            ("--tolerance", "0", "tolerance"), ("--tolerance", "-1", "tolerance"),
            ("--tolerance", "inf", "tolerance"), ("--max-phi", "nan", "max_phi"),
            ("--max-phi", "2", "max-phi"), ("--max-phi", "-0.1", "max-phi"),
        ]:
            self.add("sweep", ["sweep", *sc, opt, val, *out("o")], 2, says)
        self.add("sweep", ["sweep", *sc, "--shard-from-env", "NOPE", *out("e")], 2, "K_VAR,N_VAR")
        self.add("sweep", ["sweep", *sc, "--out", ""], 2, "--out")
        self.add("sweep", ["sweep", *sc, "--out", "/proc/nope"], 1, "cannot make the folder")
        self.add("sweep", ["sweep", "--scene", "/dev/zero", *out("z")], 2, "not a scene file")
        self.add("sweep", ["sweep", "--scene", "/", *out("z")], 2, "directory")
        # sweep on a full disk, on 1 and 2 threads; a thread that cannot start.
        for jobs in ("1", "2"):
            fs = self.small_fs(f"full{jobs}", "48k")
            if fs is not None:
                self.add("sweep", ["sweep", *sc, "--set", "sim.duration=1", "--grid",
                                   "controller.k0=1:8:2000", "--jobs", jobs, "--out", fs / "d"],
                         1, "No space left on device", loss=True, timeout=300)
        self.add("sweep", ["sh", "-c", f"ulimit -v 400000; exec {self.exe} sweep --scene {MODEL}"
                           f" --set sim.duration=1 --grid controller.k0=1:8:4000 --jobs 1024"
                           f" --out {self.dir('ulimit')}"], 1, "cannot start thread", timeout=300)
        # resume and merge with rows that are not their runs.
        full = self.sweep_dir("ident", "--grid", "controller.k0=1:8:3", "--starts", "3")
        rows = (full / "runs.csv").read_text().splitlines()
        for field, value in [(2, "4"), (1, "2"), (4, "0.1"), (6, "9"), (8, "12345"), (0, "7")]:
            d = self.dir(f"resume{field}")
            d.mkdir()
            shutil.copy(full / "sweep.txt", d / "sweep.txt")
            f = rows[4].split(",")
            f[field] = value
            (d / "runs.csv").write_text("\n".join(rows[:4] + [",".join(f)]) + "\n")
            self.add("resume", ["sweep", *sc, "--set", "sim.duration=2", "--grid",
                                "controller.k0=1:8:3", "--starts", "3", "--out", d, "--resume"],
                     2, "of this sweep")
        d = self.dir("resume_crlf")
        d.mkdir()
        (d / "sweep.txt").write_bytes((full / "sweep.txt").read_bytes().replace(b"\n", b"\r\n"))
        (d / "runs.csv").write_bytes(("\r\n".join(rows[:3]) + "\r\n").encode())
        self.add("resume", ["sweep", *sc, "--set", "sim.duration=2", "--grid",
                            "controller.k0=1:8:3", "--starts", "3", "--out", d, "--resume"], 0)
        d = self.dir("resume_other")
        d.mkdir()
        shutil.copy(full / "sweep.txt", d / "sweep.txt")
        (d / "runs.csv").write_text("\n".join(rows[:3]) + "\n")
        self.add("resume", ["sweep", *sc, "--set", "sim.duration=2", "--grid",
                            "controller.k0=1:8:4", "--starts", "3", "--out", d, "--resume"], 2,
                 "holds another sweep")
        s0 = self.sweep_dir("m0", "--grid", "controller.k0=1:8:3", "--starts", "3", "--shard",
                            "0/2")
        s1 = self.sweep_dir("m1", "--grid", "controller.k0=1:8:3", "--starts", "3", "--shard",
                            "1/2")
        other = self.sweep_dir("mo", "--grid", "controller.k0=1:8:3", "--starts", "3", "--shard",
                               "1/2", "--set", "goal.p=[0.2,-2.2]")
        good1 = (s1 / "runs.csv").read_text()
        for name, text, says in [
            ("edit_grid", good1.replace(",4.5,", ",4,", 1), "not this sweep's row"),
            ("edit_seed", None, "seed"), ("other_scene", (other / "runs.csv").read_text(),
                                          "rows of two sweeps"),
        ]:
            d = self.dir(f"merge_{name}")
            shutil.copytree(s1, d)
            if text is None:
                r = good1.splitlines()
                f = r[2].split(",")
                f[8] = "12345"
                r[2] = ",".join(f)
                text = "\n".join(r) + "\n"
            (d / "runs.csv").write_text(text)
            self.add("merge", ["sweep", "merge", "--out", self.dir(f"merged_{name}"), s0, d], 2,
                     says)
        self.add("merge", ["sweep", "merge", "--out", self.dir("merged_ok"), s0, s1], 0)
        self.add("merge", ["sweep", "merge", "--out", self.dir("merged_one"), s0], 2, "missing")
        self.add("merge", ["sweep", "merge", "--out", self.dir("merged_twice"), s0, s0, s1], 2,
                 "twice")
        # basin
        for opt, val in [("--grid", "4294967298x2"), ("--grid", "2x4294967298"),
                         ("--grid", "1x5"), ("--grid", "10"), ("--grid", "2x-4294967294"),
                         ("--theta", "nan"), ("--alpha", "nan"), ("--theta", "inf"),
                         ("--alpha", "1e300"), ("--x", "2:1"), ("--x", "nan:1"),
                         ("--y", "1:inf"), ("--max-phi", "2"), ("--max-phi", "nan"),
                         ("--tolerance", "0"), ("--jobs", "100000"), ("--jobs", "-1")]:
            self.add("basin", ["basin", *sc, opt, val, *out("b")], 2)
        # check
        trace = self.tmp / "base.csv"
        subprocess.run([self.exe, "check", "--update", "--baseline-trace", trace, "--set",
                        "sim.duration=2"], capture_output=True)
        lines = trace.read_text().splitlines()
        def number(cell):  # finite: words (the status) and nan stay as they are
            try:
                return math.isfinite(float(cell))
            except ValueError:
                return False

        for value in ("inf", "-inf", "nan"):
            body = [lines[0]] + [",".join([c[0]] + [value if number(x) else x for x in c[1:]])
                                 for c in (r.split(",") for r in lines[1:])]
            p = self.tmp / f"all{value}.csv"
            p.write_text("\n".join(body) + "\n")
            self.add("check", ["check", "--baseline-trace", p, "--set", "sim.duration=2",
                               "--tolerance", "*=1:1"], 1, "the trace differs")
        self.add("check", ["check", "--baseline-trace", trace, "--tolerance", "*=nan"], 2,
                 "ABS and REL")
        self.add("check", ["check", "--baseline-trace", self.tmp / "none.csv"], 2)
        self.add("check", ["check", "--baseline", self.tmp / "none"], 2, "no baseline folder")
        fs = self.small_fs("check_full", "1m")
        if fs is not None:
            b = fs / "base"
            subprocess.run([self.exe, "check", "--update", "--baseline", b, "--fps", "1",
                            "--duration", "2", "--size", "320x180"], capture_output=True)
            self.add("check", ["check", "--update", "--baseline", b, "--fps", "10", "--duration",
                               "10", "--size", "1280x720"], 3, "", loss=True, timeout=600)
            self.add("check", ["check", "--baseline", b], 0, timeout=300)
        # scenes and --set
        for args, says in [
            (["--scene", "/dev/zero"], "not a scene file"), (["--scene", "/"], "directory"),
            (["--scene", self.tmp / "none.toml"], "does not exist"),
            (["--scene", MODEL, "--set", "goal.alpha=3"], "--set goal.alpha=3"),
            (["--scene", MODEL, "--set", "camera.half_fov_deg=5"], "--set camera.half_fov_deg"),
            (["--scene", MODEL, "--set", "initial.alpha=3"], "--set initial.alpha=3"),
            (["--scene", MODEL, "--set", "nf.eps=nan"], "nf.eps"),
            (["--scene", MODEL, "--set", "sim.seed=-1"], "sim.seed"),
            (["--scene", MODEL, "--set", "sim.seed=1e30"], "sim.seed"),
            (["--scene", MODEL, "--set", "x" * 9000 + "=1"], "characters"),
            (["--scene", MODEL, "--set", "controller.k0"], "key=value"),
        ]:
            self.add("scene", ["sim", *args], 2, says)
        # render
        for args, says in [(["--video", self.tmp / "x.webm"], ".mp4 (mp4v) and .avi"),
                           (["--video", self.tmp / "x"], "supported containers"),
                           (["--video", self.tmp / "x.mkv"], "supported containers"),
                           (["--fps", "nan"], "--fps"), (["--size", "0x0"], "--size"),
                           (["--duration", "1e300"], "--duration")]:
            self.add("render", ["render", *args, *out("r")], 2, says)
        # vision
        v = ["--scene", VISION, "--set", "sim.duration=0.2"]
        for args, says in [
            (["--set", "sensor.kind=camera", "--set", "sensor.source=0"], "video source '0'"),
            (["--set", "sensor.kind=camera", "--set", "sensor.source=99999999999999999999"],
             "0 to 9999"),
            (["--set", "vision.record=/nonexistent/x.avi"], "vision.record"),
            (["--set", "vision.family=36h12"], "vision.family"),
            (["--set", "vision.full_frame_every=0"], "vision.full_frame_every = 0"),
            (["--set", "vision.full_frame_every=-1"], "vision.full_frame_every = -1"),
            (["--set", "vision.full_frame_every=nan"], "vision.full_frame_every"),
            (["--set", "vision.background=/nonexistent/room.png"], "cannot read the file"),
            (["--set", f"vision.background={VISION}"], "not an image"),
        ]:
            self.add("vision", ["sim", *v, *args], 2, says)
        small = self.tmp / "small.pgm"
        small.write_bytes(b"P5 32 24 255\n" + bytes(32 * 24))
        self.add("vision", ["sim", *v, "--set", f"vision.background={small}"], 2,
                 "smaller than the frame")
        board = self.tmp / "board.png"
        self.add("vision", ["vision", "board", "--scene", VISION, "--out", board], 0)
        for dpi in ("300", "2400", "10"):
            self.add("vision", ["vision", "board", "--scene", VISION, "--dpi", dpi, "--out",
                                self.tmp / f"b{dpi}.png"], 0 if dpi == "10" else 2,
                     None if dpi == "10" else "choose at most")
        self.add("vision", ["vision", "board", "--dpi", "nan", "--out", board], 2, "--dpi")
        self.add("vision", ["vision", "board", "--out", self.tmp / "b.jpg"], 2, ".png or .pdf")
        fs = self.small_fs("vision_full", "256k")
        if fs is not None:
            self.add("vision", ["sim", "--scene", VISION, "--set", "sim.duration=5", "--set",
                                f"vision.record={fs}/run.avi"], 1, "was not written whole",
                     loss=True, timeout=300)
        # Python
        py = [sys.executable, "-c"]
        pre = ("import panservo, math; s = panservo.load_scene(%r, overrides=['sim.duration=1']);"
               % str(MODEL))
        for call, says in [
            ("panservo.sweep(s, grid={'controller.k0': [1, 2]}, jobs=100000)", "jobs 100000"),
            ("panservo.sweep(s, grid={'controller.k0': [1, 2]}, jobs=-1)", "jobs -1"),
            ("panservo.basin(s, nx=3, ny=3, jobs=100000)", "jobs 100000"),
            ("panservo.sweep(s, tolerance=0)", "tolerance"),
            ("panservo.sweep(s, tolerance=float('nan'))", "tolerance"),
            ("panservo.sweep(s, tolerance=-1)", "tolerance"),
            ("panservo.sweep(s, max_phi=2)", "max_phi"),
            ("panservo.sweep(s, max_phi=float('nan'))", "max_phi"),
            ("panservo.sweep(s, starts=1.5)", "whole number"),
            ("panservo.sweep(s, grid={'controller.k0': [1, 2], 'sim.seed': [1, 2]}, seeds=2)",
             "sim.seed"),
            ("panservo.basin(s, nx=3, ny=3, theta=float('nan'))", "finite"),
            ("panservo.basin(s, nx=4294967298, ny=3)", "incompatible"),
        ]:
            self.add("python", [*py, pre + "\ntry:\n    " + call + "\nexcept Exception as e:\n"
                                "    print(type(e).__name__, e); raise SystemExit(2)"], 2, says,
                     env={"PYTHONPATH": str(self.build / "python")})
        # link: a silent peer, a noisy one, signals.
        self.add("link", ["link", "--robot", "serial:/dev/null", "--duration", "1"], 2,
                 "not a terminal")
        self.add("link", ["link", "--duration", "1"], 2, "--robot")
        for kind in ("silent", "garbage"):
            self.add("link", [kind], 1, "never came up", run=self.link_peer)
        for sig in (signal.SIGINT, signal.SIGTERM):
            self.add("link", [f"signal {int(sig)}"], 128 + int(sig), "interrupted",
                     run=self.link_signal)

    # --- Link cases: a pseudo-terminal the case drives ---------------------------------------

    def link_peer(self, case):
        master, slave = pty.openpty()
        tty.setraw(slave)
        path = os.ttyname(slave)
        stop = threading.Event()

        def noise():
            x = 12345
            while not stop.is_set():
                b = bytearray()
                for _ in range(64):
                    x = (x * 1664525 + 1013904223) & 0xFFFFFFFF
                    b.append(x >> 24)
                try:
                    os.write(master, bytes(b))
                except OSError:
                    pass
                time.sleep(0.005)

        t = threading.Thread(target=noise) if case.args[0] == "garbage" else None
        if t:
            t.start()
        try:
            return self.exec([self.exe, "link", "--robot", "serial:" + path, "--duration", "1"],
                             case.timeout)
        finally:
            stop.set()
            if t:
                t.join()
            os.close(master)
            os.close(slave)

    def link_signal(self, case):
        sig = int(case.args[0].split()[1])
        a_m, a_s = pty.openpty()
        b_m, b_s = pty.openpty()
        tty.setraw(a_s)
        tty.setraw(b_s)
        stop = threading.Event()

        def relay():
            while not stop.is_set():
                r, _, _ = select.select([a_m, b_m], [], [], 0.01)
                for fd in r:
                    try:
                        data = os.read(fd, 4096)
                        os.write(b_m if fd == a_m else a_m, data)
                    except OSError:
                        pass

        t = threading.Thread(target=relay)
        t.start()
        log = self.tmp / "link_signal.log"
        emu = subprocess.Popen([self.exe, "emulate", "--port", os.ttyname(a_s)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            with open(log, "w") as f:
                link = subprocess.Popen([self.exe, "link", "--robot", "serial:" + os.ttyname(b_s),
                                         "--duration", "600"], stdout=f, stderr=subprocess.STDOUT)
            deadline = time.time() + 60
            while "link up" not in log.read_text() and time.time() < deadline:
                time.sleep(0.05)
            link.send_signal(sig)
            try:
                rc = link.wait(case.timeout)
            except subprocess.TimeoutExpired:
                link.kill()
                link.wait()
                return None, log.read_text()
            return rc, log.read_text()
        finally:
            emu.terminate()
            try:
                emu.wait(10)
            except subprocess.TimeoutExpired:
                emu.kill()
                emu.wait()
            stop.set()
            t.join()
            for fd in (a_m, a_s, b_m, b_s):
                os.close(fd)

    # --- Running --------------------------------------------------------------------------

    def exec(self, argv, timeout, env=None):
        """(status, output); status None after a hang (the process is killed), negative when
        a signal ended it."""
        e = dict(os.environ, **(env or {}))
        try:
            r = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, env=e,
                               errors="replace")
            return r.returncode, r.stdout + r.stderr
        except subprocess.TimeoutExpired as x:
            out = (x.stdout or b"") + (x.stderr or b"")
            return None, out.decode(errors="replace") if isinstance(out, bytes) else out

    def run_case(self, case):
        if case.run:
            return case.run(case)
        argv = case.args if case.args[0] in ("sh", sys.executable) else [self.exe, *case.args]
        return self.exec(argv, case.timeout, case.env)

    def verdict(self, case, status, out):
        if status is None:
            return "hangs"
        if status < 0 or status in CRASH_STATUSES or "terminate called" in out:
            return "crashes"
        if status == 0 and case.status != 0:
            return "silent losses" if case.loss else "false successes"
        if status != case.status or (case.says and case.says not in out):
            return "wrong statuses"
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build")
    ap.add_argument("--surface")
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    probe = Probe(a.build)
    kinds = ["crashes", "hangs", "false successes", "silent losses", "wrong statuses"]
    table = {}
    try:
        probe.build_cases()
        cases = [c for c in probe.cases if not a.surface or c.surface == a.surface]
        if a.list:
            for c in cases:
                print(c.surface, c.status, " ".join(c.args)[:160])
            return 0
        if not probe.mounts:
            print("hostile probe: note: no tmpfs could be mounted; the full-disk cases are left "
                  "out")
        for c in cases:
            status, out = probe.run_case(c)
            v = probe.verdict(c, status, out)
            row = table.setdefault(c.surface, dict.fromkeys(["cases"] + kinds, 0))
            row["cases"] += 1
            if v:
                row[v] += 1
                print(f"{v[:-1] if v.endswith('s') else v}: {c.surface}: {' '.join(c.args)[:200]}"
                      f"\n  exit {status}, expected {c.status}"
                      f"{' saying ' + repr(c.says) if c.says else ''}\n  "
                      + out.strip().replace("\n", "\n  ")[-600:])
    finally:
        probe.cleanup()
    head = ["surface", "cases"] + kinds
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    total = dict.fromkeys(["cases"] + kinds, 0)
    for surface, row in table.items():
        print(f"| {surface} | " + " | ".join(str(row[k]) for k in ["cases"] + kinds) + " |")
        for k in total:
            total[k] += row[k]
    print("| all | " + " | ".join(str(total[k]) for k in ["cases"] + kinds) + " |")
    return 0 if all(total[k] == 0 for k in kinds) else 1


if __name__ == "__main__":
    sys.exit(main())
