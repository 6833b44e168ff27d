"""import panservo against the panservo command and the reference values of docs/model.md.

Run by ctest (Python.*) with PYTHONPATH at the build tree's python folder, PANSERVO at the
panservo executable and PANSERVO_SOURCE at the source tree.
"""

import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import panservo
import reference

SOURCE = Path(os.environ.get("PANSERVO_SOURCE", Path(__file__).resolve().parents[2]))
EXE = os.environ.get("PANSERVO", str(SOURCE / "build" / "panservo"))
MODEL = SOURCE / "tests" / "scenes" / "model_example.toml"
DEFAULT = SOURCE / "assets" / "scenes" / "default.toml"


def cli(*args, cwd=None):
    """Runs the panservo command; fails the test with its output when it fails."""
    r = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, timeout=600,
                       cwd=cwd)
    assert r.returncode == 0, f"panservo {' '.join(map(str, args))}: {r.stderr}{r.stdout}"
    return r


def printed(name, v):
    """A trace value as the CSV prints it (docs/trace.md)."""
    if name == "status":
        return str(v)
    if name == "valid":
        return "%d" % v
    return "nan" if np.isnan(v) else "%.10g" % v


# --- Runs -------------------------------------------------------------------------------------

@pytest.mark.parametrize("plant", ["ideal", "box2d"])
def test_simulate_equals_the_cli_trace(tmp_path, plant):
    over = {"sim.plant": plant, "sim.duration": 6.0}
    csv = tmp_path / "trace.csv"
    cli("sim", "--scene", DEFAULT, "--set", f"sim.plant={plant}", "--set", "sim.duration=6",
        "--seed", 3, "--trace", csv)
    lines = csv.read_text().splitlines()
    header, rows = lines[0].split(","), [l.split(",") for l in lines[1:]]
    trace = panservo.simulate(panservo.load_scene(DEFAULT, overrides=over), seed=3)
    assert list(trace.keys()) == header
    assert trace.rows == len(rows) > 500
    for j, name in enumerate(header):
        got = [printed(name, v) for v in trace[name]]
        want = [r[j] for r in rows]
        assert got == want, f"column {name} differs first at row {next(i for i, (a, b) in enumerate(zip(got, want)) if a != b)}"


def test_a_vision_scene_finds_the_camera_module_by_itself(tmp_path):
    """The module loads libpanservo_vision.so from where it is built (or installed) with no
    PANSERVO_VISION_MODULE; the same trace as the command's."""
    env = {k: v for k, v in os.environ.items() if k != "PANSERVO_VISION_MODULE"}
    scene, csv = SOURCE / "assets" / "scenes" / "vision.toml", tmp_path / "vision.csv"
    code = ("import sys, panservo; t = panservo.simulate(panservo.load_scene(sys.argv[1], "
            "overrides={'sim.duration': 1.0})); print(t.rows, t['phi'][-1])")
    r = subprocess.run([sys.executable, "-c", code, str(scene)], capture_output=True, text=True,
                       timeout=600, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    cli("sim", "--scene", scene, "--set", "sim.duration=1", "--trace", csv)
    rows, phi = r.stdout.split()
    lines = csv.read_text().splitlines()
    assert int(rows) == len(lines) - 1 > 10
    assert printed("phi", float(phi)) == lines[-1].split(",")[lines[0].split(",").index("phi")]


def test_to_pandas_keeps_every_column():
    pd = pytest.importorskip("pandas")
    trace = panservo.simulate(panservo.load_scene(MODEL), duration=1.0)
    df = trace.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(trace.keys()) and len(df) == trace.rows
    assert df["t"].iloc[-1] == pytest.approx(1.0)


def test_simulations_in_threads_give_the_sequential_traces():
    scenes = [panservo.load_scene(DEFAULT, overrides={"controller.k1": k, "sim.duration": 4.0})
              for k in (1.0, 3.0)]
    alone = [panservo.simulate(s, seed=1) for s in scenes]
    together = [None, None]

    def run(i):
        together[i] = panservo.simulate(scenes[i], seed=1)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together):
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
    assert not np.array_equal(alone[0]["p1"], alone[1]["p1"])


def test_simulate_refuses_a_run_beyond_its_bounds():
    scene = panservo.load_scene(MODEL, overrides={"sim.duration": 1e6, "sim.sample_every": 0.002})
    with pytest.raises(panservo.SceneError, match="sim.sample_every"):
        panservo.simulate(scene)


# --- Scenes -----------------------------------------------------------------------------------

def test_a_scene_error_names_file_line_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[goal]\np = [0.0, -2.0]\n[controller]\nk0 = 3.0\nk1 = -2.0\n")
    with pytest.raises(panservo.SceneError) as e:
        panservo.load_scene(bad)
    msg = str(e.value)
    assert f"{bad}:5" in msg and "controller.k1" in msg and "-2" in msg
    with pytest.raises(panservo.SceneError, match=r"<nb>:4.*nf\.kind.*circle"):
        panservo.Scene.from_toml("[goal]\np = [0.0, -2.0]\n[nf]\nkind = 'circle'\n",
                                 source="<nb>")
    with pytest.raises(panservo.SceneError, match="controller.k9"):
        panservo.load_scene(MODEL, overrides={"controller.k9": 1})


def test_attributes_read_and_set_through_the_table():
    scene = panservo.load_scene(MODEL)
    assert scene.controller.k1 == 2.0 and scene["controller.k1"] == 2.0
    assert scene.nf.kind == "new" and scene.goal.p == (0.0, -2.0)
    scene.controller.k1 = 2.5
    scene.nf.kind = "kr"
    scene.initial.p = [0.3, -2.8]
    assert (scene.controller.k1, scene.nf.kind, scene.initial.p) == (2.5, "kr", (0.3, -2.8))
    same = panservo.load_scene(MODEL, overrides={"controller.k1": 2.5, "nf.kind": "kr",
                                                 "initial.p": [0.3, -2.8]})
    a = panservo.simulate(scene, duration=2.0)
    b = panservo.simulate(same, duration=2.0)
    np.testing.assert_array_equal(a["p1"], b["p1"])
    assert "k1" in dir(scene.controller)


def test_an_out_of_range_attribute_raises_value_error_naming_key_and_range():
    scene = panservo.load_scene(MODEL)
    with pytest.raises(ValueError, match=r"controller\.k1 = -1.*range \(0, "):
        scene.controller.k1 = -1
    with pytest.raises(ValueError, match=r"nf\.kind.*one of new kr"):
        scene.nf.kind = "circle"
    with pytest.raises(AttributeError, match="controller.k9"):
        scene.controller.k9 = 1.0
    assert scene.controller.k1 == 2.0  # a refused value changes nothing


# --- The math ---------------------------------------------------------------------------------

def test_sensor_map_and_phi_reference_values():
    scene = panservo.load_scene(MODEL)  # h = 1, 45 deg, goal (0, -2, 0), eps = 0.1, w = 1
    z = np.array([[0.5, -3, 0.2], [-0.7, -2.5, -0.3], [0.1, -4, 0.05]])
    y = panservo.sensor_map(scene, z[:, 0], z[:, 1], z[:, 2])
    np.testing.assert_allclose(y[0], [-0.269931093697, 0.034865439754, 0.382292455031],
                               atol=1e-9)
    np.testing.assert_allclose(y[1], [-0.445887759274, -0.026997853481, 0.306245436364],
                               atol=1e-9)
    np.testing.assert_allclose(panservo.phi(scene, z[:, 0], z[:, 1], z[:, 2]),
                               [0.666181427121, 0.54303734711, 0.885329753706], atol=1e-9)
    np.testing.assert_allclose(panservo.phi_gradient(scene, z[:, 0], z[:, 1], z[:, 2]),
                               [[0.180232744417, -0.394392162417, 0.099638376751],
                                [-0.424474469064, -0.34524296693, -0.242886951734],
                                [0.0056790639, -0.12620591959, 0.005371317409]], atol=1e-9)
    np.testing.assert_allclose(panservo.sensor_inverse(scene, y), z, atol=1e-9)


def grid(n=200):
    x, y = np.meshgrid(np.linspace(-2.5, 2.5, n), np.linspace(-5, -0.2, n))
    return x, y, 0.15


def test_phi_over_a_grid_equals_the_direct_formula():
    scene = panservo.load_scene(MODEL)
    x, y, a = grid()
    got = panservo.phi(scene, x, y, a)
    want = reference.phi_eq18(x, y, np.full_like(x, a), goal=(0, -2, 0), eps=0.1)
    assert got.shape == (200, 200)
    inside = want < 1
    assert 0.2 < inside.mean() < 0.95  # the grid crosses the edge of V
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    vis = panservo.in_visible_set(scene, x, y, a)
    np.testing.assert_array_equal(vis, reference.sensor_map(x, y, np.full_like(x, a))[1])


def test_gradient_and_hessian_agree_with_finite_differences():
    scene = panservo.load_scene(MODEL)
    rng = np.random.default_rng(7)
    z = np.stack([rng.uniform(-1.5, 1.5, 400), rng.uniform(-4, -0.5, 400),
                  rng.uniform(-0.4, 0.4, 400)], axis=1)
    z = z[panservo.in_visible_set(scene, z[:, 0], z[:, 1], z[:, 2])]
    z = z[panservo.phi(scene, z[:, 0], z[:, 1], z[:, 2]) < 0.98]
    assert len(z) > 100
    g = panservo.phi_gradient(scene, z[:, 0], z[:, 1], z[:, 2])
    H = panservo.phi_hessian(scene, z[:, 0], z[:, 1], z[:, 2])
    step = 1e-5
    for k in range(3):
        dz = np.zeros(3)
        dz[k] = step
        zp, zm = z + dz, z - dz
        fd = (panservo.phi(scene, *zp.T) - panservo.phi(scene, *zm.T)) / (2 * step)
        np.testing.assert_allclose(g[:, k], fd, rtol=1e-5, atol=1e-6)
        fdg = (panservo.phi_gradient(scene, *zp.T) - panservo.phi_gradient(scene, *zm.T)) / (
            2 * step)
        np.testing.assert_allclose(H[:, :, k], fdg, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(H, np.swapaxes(H, 1, 2), atol=1e-12)


def test_the_controller_on_arrays():
    scene = panservo.load_scene(MODEL)
    # docs/model.md, "Controller outputs": smooth, feedforward; ydot from zdot through Dc.
    z = np.array([0.5, -3, 0.2])
    zdot = np.array([0.1, 0.3, -0.05])
    step = 1e-6
    Dc = np.stack([(panservo.sensor_map(scene, *(z + step * e)) -
                    panservo.sensor_map(scene, *(z - step * e))) / (2 * step)
                   for e in np.eye(3)], axis=1)
    y = panservo.sensor_map(scene, *z)
    out = panservo.controller(scene, y, Dc @ zdot, 1.2)
    assert out["status"] == "ok"
    np.testing.assert_allclose([out["v1"], out["v3"], out["u2"]],
                               [0.3098443487, -0.1838110278, 2.329226101], rtol=1e-6)
    np.testing.assert_allclose(out["theta_r"], -0.7732113379, atol=1e-6)
    # Many at once, and y outside the image simplex: the safe command, and why.
    ys = np.array([y, [0.5, 0.0, -0.5], [np.nan, 0, 0.5]])
    many = panservo.controller(scene, ys, np.zeros(3), 0.0)
    assert list(many["status"]) == ["ok", "outside_visible", "non_finite"]
    assert list(many["brake"]) == [False, True, True]
    assert np.isfinite(many["v1"]).all() and (many["v1"][1:] == 0).all()


# --- Studies ----------------------------------------------------------------------------------

def test_sweep_gives_the_cli_files(tmp_path):
    over = ["sim.duration=6", "sim.plant=ideal"]
    out = tmp_path / "sweep"
    cli("sweep", "--scene", MODEL, *sum((["--set", o] for o in over), []), "--grid",
        "controller.k1=0.5,2,8", "--grid", "nf.kind=new,kr", "--starts", 3, "--seed", 11,
        "--jobs", 2, "--out", out)
    scene = panservo.load_scene(MODEL, overrides=over)
    res = panservo.sweep(scene, grid={"controller.k1": np.array([0.5, 2, 8]),
                                      "nf.kind": ["new", "kr"]}, starts=3, seed=11, jobs=2)
    assert res.runs_csv == (out / "runs.csv").read_text()
    assert res.cells_csv == (out / "cells.csv").read_text()
    assert res.runs.rows == 18 and res.cells.rows == 6
    assert set(res.cells["nf.kind"]) == {"new", "kr"}


def test_basin_equals_the_cli_map(tmp_path):
    over = ["sim.duration=8", "sim.plant=ideal"]
    out = tmp_path / "basin"
    cli("basin", "--scene", MODEL, *sum((["--set", o] for o in over), []), "--grid", "9x7",
        "--jobs", 2, "--out", out)
    b = panservo.basin(panservo.load_scene(MODEL, overrides=over), nx=9, ny=7, jobs=2)
    assert b["csv"] == (out / "basin.csv").read_text()
    assert b["outcome"].shape == (7, 9) and len(b["p1"]) == 9 and len(b["p2"]) == 7
    assert (b["outcome"] == 0).sum() > 10
    conv = b["outcome"] == 0
    assert np.isfinite(b["settling_time"][conv]).all()
    assert np.isnan(b["settling_time"][~conv]).all()


@pytest.mark.parametrize("args, says", [
    ({"jobs": 100000}, r"jobs 100000: must be in \[1, 1024\]"),
    ({"jobs": -1}, r"jobs -1: must be in \[1, 1024\]"),
    ({"tolerance": 0}, r"tolerance 0: must be in \[1e-6, 10\]"),
    ({"tolerance": float("nan")}, r"tolerance nan"),
    ({"tolerance": -1}, r"tolerance -1"),
    ({"max_phi": 2}, r"max_phi 2: must be in \[0, 1\]"),
    ({"max_phi": float("nan")}, r"max_phi nan"),
    ({"starts": 1.5}, r"starts = 1.5: expected a whole number"),
    ({"seeds": 2.5}, r"seeds = 2.5: expected a whole number"),
])
def test_sweep_refuses_what_the_cli_refuses(args, says):
    """The checks of panservo sweep, the same implementation: an exception, before any run."""
    scene = panservo.load_scene(MODEL, overrides=["sim.duration=1"])
    with pytest.raises(panservo.SceneError, match=says):
        panservo.sweep(scene, grid={"controller.k0": [1, 2]}, **args)


@pytest.mark.parametrize("args, says", [
    ({"jobs": 100000}, r"jobs 100000: must be in \[1, 1024\]"),
    ({"jobs": -1}, r"jobs -1"),
    ({"theta": float("nan")}, r"theta and alpha must be finite"),
    ({"alpha": float("inf")}, r"theta and alpha must be finite"),
    ({"nx": 4294967298}, r"nx = 4294967298|incompatible function arguments"),
    ({"nx": 2.5}, r"nx = 2.5: expected a whole number"),
])
def test_basin_refuses_what_the_cli_refuses(args, says):
    scene = panservo.load_scene(MODEL, overrides=["sim.duration=1"])
    with pytest.raises((panservo.SceneError, TypeError), match=says):
        panservo.basin(scene, **{"nx": 3, "ny": 3, **args})


# --- Examples ---------------------------------------------------------------------------------

@pytest.mark.parametrize("script", ["fig4.py", "levelsets.py"])
def test_examples_run_and_draw(tmp_path, script):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([os.environ.get("PYTHON", sys.executable),
                        str(SOURCE / "examples" / "python" / script), "--quick", "--out",
                        str(tmp_path / "fig.png")], capture_output=True, text=True, env=env,
                       timeout=900)
    assert r.returncode == 0, r.stderr
    png = (tmp_path / "fig.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000
