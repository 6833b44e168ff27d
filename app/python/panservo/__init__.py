"""panservo in Python: scenes, runs, the navigation function and the studies (docs/python.md).

    import panservo
    scene = panservo.load_scene("assets/scenes/default.toml", overrides={"controller.k1": 2.5})
    trace = panservo.simulate(scene, seed=3)
    print(trace["phi"][-1], trace.to_pandas().describe())

Everything is computed by the same C++ core, scene layer and parameter table as the
`panservo` command; the GIL is released while it runs.
"""

import csv as _csv
import io as _io
import operator as _operator

import numpy as _np

from . import _panservo

__version__ = _panservo.__version__
SceneError = _panservo.SceneError

__all__ = [
    "SceneError", "Scene", "Table", "SweepResult", "load_scene", "default_scene", "params",
    "simulate", "phi", "phi_gradient", "phi_hessian", "sensor_map", "sensor_inverse",
    "in_visible_set", "controller", "upsilon2", "sweep", "basin",
]


def params():
    """The parameter table: one dict per key (key, type, default, lo, hi, unit, label,
    equation, help, choices, live, section), in the order `panservo params` lists them."""
    return _panservo.param_table()


_TABLE = None


def _table():
    global _TABLE
    if _TABLE is None:
        _TABLE = {p["key"]: p for p in params()}
    return _TABLE


def _value_text(v):
    """A Python value as the TOML text --set takes."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return v
    if isinstance(v, (list, tuple, _np.ndarray)):
        return "[" + ", ".join(_value_text(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, (float, _np.floating)) else str(v)


def _overrides(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={_value_text(v)}" for k, v in overrides.items()]
    return [str(o) for o in overrides]


class _Group:
    """One table of a scene (`scene.controller`): its keys as attributes."""

    def __init__(self, scene, group):
        object.__setattr__(self, "_scene", scene)
        object.__setattr__(self, "_group", group)

    def _key(self, name):
        key = f"{self._group}.{name}"
        if key not in _table():
            raise AttributeError(f"{key}: unknown key (see panservo.params())")
        return key

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return self._scene[self._key(name)]

    def __setattr__(self, name, value):
        self._scene[self._key(name)] = value

    def __dir__(self):
        prefix = self._group + "."
        return [k[len(prefix):] for k in _table() if k.startswith(prefix) and "[]" not in k]

    def __repr__(self):
        items = []
        for name in self.__dir__():
            try:
                items.append(f"{name}={getattr(self, name)!r}")
            except (KeyError, AttributeError):
                pass
        return f"<{self._group}: {', '.join(items)}>"


class Scene:
    """A scene, validated as the command line validates it. Every parameter of the table is an
    attribute of its group (`scene.controller.k1 = 2.5`) or an item (`scene["nf.eps"]`); a value
    out of range raises ValueError naming the key and the range."""

    def __init__(self, native):
        object.__setattr__(self, "_s", native)

    @classmethod
    def from_toml(cls, text, source="<string>", overrides=None):
        """A scene from TOML text; errors name `source`, the line and the key."""
        return cls(_panservo.parse_scene(text, source, _overrides(overrides)))

    @property
    def source(self):
        return self._s.source

    def copy(self):
        return Scene(_panservo._Scene(self._s))

    def to_toml(self):
        """The scene as TOML, as `panservo` would read it back."""
        return self._s.to_toml()

    def __getitem__(self, key):
        return self._s.get(key)

    def __setitem__(self, key, value):
        kind = _table()[key]["type"] if key in _table() else None
        if isinstance(value, (list, tuple, _np.ndarray)) or kind == "text":
            value = _value_text(value)
            if kind == "text":
                value = '"' + value.strip('"') + '"'
        self._s.set(key, value)

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        if any(k.startswith(name + ".") for k in _table()):
            return _Group(self, name)
        raise AttributeError(f"{name}: no such table of scene keys (see panservo.params())")

    def __setattr__(self, name, value):
        raise AttributeError(f"set a key of a table, e.g. scene.controller.k1 = 2.5, not '{name}'")

    def __dir__(self):
        return sorted({k.split(".")[0] for k in _table()} | {"copy", "to_toml", "source"})

    def __repr__(self):
        return f"<panservo.Scene {self.source}>"


def load_scene(path, overrides=None):
    """Reads a scene file; `overrides` are dotted keys as `--set` takes them
    ({"controller.k1": 2.5} or ["controller.k1=2.5"]). Raises SceneError naming the file, line,
    key and value."""
    return Scene(_panservo.load_scene(str(path), _overrides(overrides)))


def default_scene(overrides=None):
    """The built-in default scene (assets/scenes/default.toml)."""
    return Scene(_panservo.parse_scene(_panservo.default_scene_text(), "<default scene>",
                                       _overrides(overrides)))


def _native(scene):
    if isinstance(scene, Scene):
        return scene._s
    if isinstance(scene, str):
        return load_scene(scene)._s
    raise TypeError("expected a panservo.Scene (or a scene file's path)")


class Table(dict):
    """Columns of a table (a trace, runs.csv, cells.csv) as NumPy arrays keyed by name."""

    def to_pandas(self):
        import pandas
        return pandas.DataFrame({k: v for k, v in self.items()})

    @property
    def rows(self):
        return len(next(iter(self.values()))) if self else 0

    @classmethod
    def from_csv(cls, text):
        """Numeric columns as float arrays, the others (names) as str arrays."""
        reader = _csv.reader(_io.StringIO(text))
        header = next(reader)
        cols = list(zip(*reader)) if text.count("\n") > 1 else [()] * len(header)
        out = cls()
        for name, col in zip(header, cols):
            try:
                out[name] = _np.array([float(v) for v in col], dtype=float)
            except ValueError:
                out[name] = _np.array(col, dtype=str)
        return out


def simulate(scene, seed=None, duration=None, robot=""):
    """Runs the scene to sim.duration and returns its trace: a Table keyed by the trace's
    column names (docs/trace.md), the same values `panservo sim --trace` writes (status as
    names). `seed` and `duration` override sim.seed and sim.duration; `robot` the back-end
    as --robot takes it. `trace.meta` holds the set-up and loop wall times."""
    s = _native(scene)
    if seed is not None or duration is not None:
        s = _panservo._Scene(s)
        if seed is not None:
            s.set("sim.seed", int(seed))
        if duration is not None:
            s.set("sim.duration", float(duration))
    header, data, meta = _panservo.simulate(s, robot)
    out = Table()
    names = _np.array(_panservo.status_names())
    for i, name in enumerate(header):
        col = data[:, i].copy()
        out[name] = names[col.astype(int)] if name == "status" else col
    out.meta = meta
    return out


def _points(*arrays):
    arrays = _np.broadcast_arrays(*(_np.asarray(a, dtype=float) for a in arrays))
    shape = arrays[0].shape
    return shape, [_np.ascontiguousarray(a).reshape(-1) for a in arrays]


def phi(scene, p1, p2, alpha):
    """phi(c(z)) at z = (p1, p2, alpha), any broadcastable shapes (eqs. 17, 18); 1 outside V."""
    shape, (x, y, a) = _points(p1, p2, alpha)
    return _panservo.phi(_native(scene), x, y, a, 0)[0].reshape(shape)


def phi_gradient(scene, p1, p2, alpha):
    """The task-space gradient of phi: shape + (3,), d/d(p1, p2, alpha); zero outside V."""
    shape, (x, y, a) = _points(p1, p2, alpha)
    return _panservo.phi(_native(scene), x, y, a, 1)[1].reshape(shape + (3,))


def phi_hessian(scene, p1, p2, alpha):
    """The task-space Hessian of phi: shape + (3, 3); zero outside V."""
    shape, (x, y, a) = _points(p1, p2, alpha)
    return _panservo.phi(_native(scene), x, y, a, 2)[2].reshape(shape + (3, 3))


def _rows3(v, what):
    v = _np.asarray(v, dtype=float)
    if v.shape[-1:] != (3,):
        raise ValueError(f"{what}: the last axis must have length 3, not shape {v.shape}")
    return v.shape[:-1], _np.ascontiguousarray(v).reshape(-1, 3)


def sensor_map(scene, p1, p2, alpha):
    """y = c(z) (shape + (3,)), the image coordinates of the three features; NaN outside V."""
    shape, (x, y, a) = _points(p1, p2, alpha)
    ys, _ = _panservo.sensor_map(_native(scene), _np.stack([x, y, a], axis=1))
    return ys.reshape(shape + (3,))


def in_visible_set(scene, p1, p2, alpha):
    """Whether z = (p1, p2, alpha) is in V."""
    shape, (x, y, a) = _points(p1, p2, alpha)
    _, inside = _panservo.sensor_map(_native(scene), _np.stack([x, y, a], axis=1))
    return inside.reshape(shape)


def sensor_inverse(scene, y):
    """z = c^-1(y) for y of shape (..., 3); NaN where y is outside the image simplex I."""
    shape, flat = _rows3(y, "y")
    return _panservo.sensor_inverse(_native(scene), flat).reshape(shape + (3,))


def controller(scene, y, ydot, theta):
    """The controller (eqs. 5-10) at measurements y, ydot (..., 3) and headings theta (...),
    each evaluated on its own. Returns a dict of arrays: v1, v3, u2, phi, eta, theta_r,
    status (names), brake (bool), and the Upsilon2 used."""
    shape, ys = _rows3(y, "y")
    _, yd = _rows3(_np.broadcast_to(_np.asarray(ydot, dtype=float), shape + (3,)), "ydot")
    th = _np.ascontiguousarray(_np.broadcast_to(_np.asarray(theta, dtype=float), shape))
    out = _panservo.controller(_native(scene), ys, yd, th.reshape(-1))
    names = _np.array(_panservo.status_names())
    res = {}
    for k, v in out.items():
        if k == "upsilon2":
            res[k] = v
        elif k == "status":
            res[k] = names[v.astype(int)].reshape(shape)
        elif k == "brake":
            res[k] = v.astype(bool).reshape(shape)
        else:
            res[k] = v.reshape(shape)
    return res


def upsilon2(scene):
    """Upsilon2 = max over V of |Pf|^2 (Proposition 1) for the scene's NF and sensor."""
    return _panservo.upsilon2(_native(scene))


def _whole(v, name):
    """A whole number argument: an int (or numpy integer) as it is; 1.5 or "2" refused."""
    try:
        return _operator.index(v)
    except TypeError:
        raise SceneError(f"{name} = {v!r}: expected a whole number") from None


def _axis_spec(key, values):
    if isinstance(values, str):
        return values if "=" in values else f"{key}={values}"
    vals = []
    for v in _np.atleast_1d(values):
        vals.append(v if isinstance(v, str) else repr(float(v)))
    return f"{key}=" + ",".join(vals)


class SweepResult:
    """A sweep's runs and cells: `runs` and `cells` as Tables, `runs_csv` and `cells_csv` as
    the bytes panservo sweep writes."""

    def __init__(self, runs_csv, cells_csv):
        self.runs_csv, self.cells_csv = runs_csv, cells_csv
        self.runs = Table.from_csv(runs_csv)
        self.cells = Table.from_csv(cells_csv)

    def __repr__(self):
        return f"<panservo.SweepResult: {self.runs.rows} runs, {self.cells.rows} cells>"


def sweep(scene, grid=None, starts=0, seeds=1, seed=0, max_phi=0.9, tolerance=0.05, jobs=0):
    """Runs of `scene` over a grid of scene keys (docs/sweeps.md), as panservo sweep does.
    `grid` maps keys to values (a list or array, or "LO:HI:N[:log]" as --grid takes it);
    `starts` random starts per cell (0: the scene's own start), `seeds` seeds per start;
    `jobs` threads (0: every core). The same values in the same order as the CLI's files."""
    specs = [_axis_spec(k, v) for k, v in (grid or {}).items()]
    runs, cells = _panservo.sweep(_native(scene), specs, _whole(starts, "starts"),
                                  _whole(seeds, "seeds"), _whole(seed, "seed"), float(max_phi),
                                  float(tolerance), _whole(jobs, "jobs"))
    return SweepResult(runs, cells)


BASIN_OUTCOMES = {-1: "not_a_start", 0: "converged", 1: "landmark_lost", 2: "not_settled"}


def basin(scene, nx=41, ny=31, x=None, y=None, theta=None, alpha=None, max_phi=1.0,
          tolerance=0.05, jobs=0):
    """A basin map (docs/sweeps.md, "Basin maps"): starts at rest over an nx by ny grid of the
    task plane (p1 range `x`, p2 range `y`, heading `theta`, pan `alpha`), each run to the end.
    Returns a dict with the axes p1 (nx) and p2 (ny) and arrays of shape (ny, nx): outcome
    (BASIN_OUTCOMES), settling_time, final_error, landmark_lost; and csv (basin.csv)."""
    nan = float("nan")
    x0, x1 = x if x is not None else (nan, nan)
    y0, y1 = y if y is not None else (nan, nan)
    return _panservo.basin(_native(scene), _whole(nx, "nx"), _whole(ny, "ny"), float(x0),
                           float(x1), float(y0), float(y1),
                           None if theta is None else float(theta),
                           None if alpha is None else float(alpha), float(max_phi),
                           float(tolerance), _whole(jobs, "jobs"))
