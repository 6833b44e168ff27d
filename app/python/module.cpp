// _panservo: the C++ half of `import panservo` (docs/python.md). Scenes, runs, the navigation
// function and sensor map, the controller and the studies, on NumPy arrays. The Python half
// (panservo/__init__.py) shapes arguments and results; everything computed is computed here.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "panservo/app/basin.hpp"
#include "panservo/app/session.hpp"
#include "panservo/app/sweep.hpp"
#include "panservo/core/capabilities.hpp"
#include "panservo/core/nav.hpp"
#include "panservo/core/sensor.hpp"
#include "panservo/scene/grid.hpp"
#include "panservo/scene/section.hpp"
#include "panservo/scene/trace.hpp"

namespace py = pybind11;

namespace panservo {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// 0: every core; any other number as given (the study refuses what is outside [1, kMaxJobs]).
int all_cores(int jobs) {
  return jobs != 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Runs `work(stop)` on a thread of its own with the GIL released, so other Python threads run
// meanwhile; the calling thread looks for a pending signal (Ctrl-C) every 50 ms and then sets
// `stop`, waits for the work to end and raises the signal's exception.
template <class F>
void run_released(F&& work) {
  std::atomic<bool> stop{false};
  bool interrupted = false;
  {
    py::gil_scoped_release nogil;
    auto done = std::async(std::launch::async, [&] { work(stop); });
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire gil;
      if (!interrupted && PyErr_CheckSignals() != 0) {
        interrupted = true;
        stop = true;
      }
    }
    done.get();  // the work's own exception, if any
  }
  if (interrupted) throw py::error_already_set();
}

std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// --- Scenes ---------------------------------------------------------------------------------

const ParamInfo& info_of(std::string_view key) {
  const auto p = find_param(key);
  if (!p) throw py::key_error(truncated(key) + ": unknown key (see panservo.params())");
  return p->info();
}

std::string range_text(const ParamInfo& info) {
  if (info.type == ParamType::choice) {
    std::string s = "one of";
    for (std::string_view c : info.choices) s += " " + std::string(c);
    return s;
  }
  const ParamRange& r = info.range;
  return std::string(r.lo_open ? "(" : "[") + format_number(r.lo) + ", " + format_number(r.hi) +
         (r.hi_open ? ")" : "]");
}

py::object get_value(const Scene& s, const std::string& key) {
  const ParamInfo& info = info_of(key);
  if (const auto v = get_param_vector(s, key)) {
    py::tuple t(v->size());
    for (std::size_t i = 0; i < v->size(); ++i) t[i] = (*v)[i];
    return t;
  }
  if (const auto v = get_param_string(s, key)) return py::str(*v);
  const std::optional<double> v = get_param(s, key);
  if (!v)
    throw py::key_error(key + ": not a scalar parameter; give it in the scene's TOML (" +
                        std::string(info.help) + ")");
  if (info.type == ParamType::choice) return py::str(info.choices[static_cast<std::size_t>(*v)]);
  if (info.type == ParamType::integer) return py::int_(static_cast<long long>(*v));
  return py::float_(*v);
}

// A scalar through the table's checks; any other key (a vector, the plant) as TOML text, by
// reading the scene again with it as an override.
void set_value(Scene& s, const std::string& key, const py::object& value) {
  const ParamInfo& info = info_of(key);
  std::string why;
  std::string shown;
  if (info.scalar()) {
    if (py::isinstance<py::str>(value)) {
      shown = value.cast<std::string>();
      why = set_param_text(s, key, shown);
    } else {
      double v = 0;
      try {
        v = value.cast<double>();
      } catch (const py::cast_error&) {
        throw py::type_error(key + ": expected a number or a name, not " +
                             std::string(py::str(value.get_type())));
      }
      shown = format_number(v);
      why = set_param(s, key, v);
    }
    if (!why.empty()) {
      if (why.find(key) == std::string::npos) why = key + " = " + truncated(shown) + ": " + why;
      throw py::value_error(why + " (range " + range_text(info) + ")");
    }
    return;
  }
  const std::string text = value.cast<std::string>();
  Scene next = parse_scene(write_scene(s), s.source, {key + "=" + text});
  next.overrides = s.overrides;
  next.overrides.push_back(key + "=" + text);
  s = std::move(next);
}

py::list param_table() {
  py::list out;
  for (const ParamRef& p : all_params()) {
    const ParamInfo& i = p.info();
    py::dict d;
    static const char* kTypes[] = {"real",   "integer", "choice",     "text",
                                   "vector", "polygon", "table_array"};
    d["key"] = std::string(i.key);
    d["type"] = kTypes[static_cast<int>(i.type)];
    d["default"] = i.def;
    d["size"] = static_cast<int>(i.size);
    d["lo"] = i.range.lo;
    d["hi"] = i.range.hi;
    d["lo_open"] = i.range.lo_open;
    d["hi_open"] = i.range.hi_open;
    d["unit"] = std::string(i.unit);
    d["label"] = std::string(i.label);
    d["equation"] = std::string(i.equation);
    d["help"] = std::string(i.help);
    d["live"] = i.live();
    py::list choices;
    for (std::string_view c : i.choices) choices.append(std::string(c));
    d["choices"] = choices;
    d["section"] = std::string(p.section->name());
    out.append(d);
  }
  return out;
}

// --- Runs -----------------------------------------------------------------------------------

// Every trace column, each sample's values as the CSV writes them (trace_value).
class Collector final : public SampleSink {
 public:
  Collector(const RobotBackend& b, std::size_t rows)
      : extra_(b.extra_count()), width_(trace_columns().size() + static_cast<std::size_t>(extra_)) {
    data_.reserve(rows * width_);
  }
  void on_sample(const Sample& s) override {
    for (const TraceColumn& c : trace_columns()) data_.push_back(trace_value(c, s));
    for (int i = 0; i < extra_; ++i) data_.push_back(s.extra[static_cast<std::size_t>(i)]);
  }
  std::size_t width() const { return width_; }
  std::vector<double>& data() { return data_; }

 private:
  int extra_;
  std::size_t width_;
  std::vector<double> data_;
};

py::tuple simulate(const Scene& scene, const std::string& robot) {
  std::vector<std::string> header;
  std::vector<double> data;
  std::size_t width = 0;
  double setup = 0, wall = 0, t_end = 0;
  run_released([&](const std::atomic<bool>& stop) {
    const auto t0 = std::chrono::steady_clock::now();
    Session session(scene, robot);
    if (LiveLink* link = session.backend().live_link(); link && !link->stats().port_open)
      throw std::invalid_argument(link->stats().error);
    session.check_bounds(true);
    const double rows = std::ceil(scene.sim.duration / scene.sim.sample_every) + 2;
    Collector sink(session.backend(), static_cast<std::size_t>(rows));
    header = split_fields(CsvTraceWriter::header(session.backend()), ',');
    session.runner().add_sink(&sink);
    const auto t1 = std::chrono::steady_clock::now();
    Runner& run = session.runner();
    for (std::int64_t i = run.stats().ticks; i < session.total_ticks(); ++i) {
      if ((i & 4095) == 0 && stop) break;
      run.step();
    }
    run.finish();
    session.backend().finish();
    const auto t2 = std::chrono::steady_clock::now();
    setup = std::chrono::duration<double>(t1 - t0).count();
    wall = std::chrono::duration<double>(t2 - t1).count();
    t_end = run.time();
    width = sink.width();
    data = std::move(sink.data());
  });
  const std::size_t n = width ? data.size() / width : 0;
  Array a({n, width});
  std::copy(data.begin(), data.end(), a.mutable_data());
  py::dict meta;
  meta["setup_s"] = setup;
  meta["wall_s"] = wall;
  meta["t_end"] = t_end;
  return py::make_tuple(header, a, meta);
}

py::list status_names() {
  py::list l;
  for (Status s :
       {Status::ok, Status::invalid_measurement, Status::non_finite, Status::outside_visible})
    l.append(to_string(s));
  return l;
}

// --- The math, over flat arrays (the Python half broadcasts and reshapes) -----------------------

// n points of (p1, p2, alpha) given as three arrays of n.
std::size_t check_same(const Array& a, const Array& b, const Array& c) {
  if (a.ndim() != 1 || b.ndim() != 1 || c.ndim() != 1 || a.size() != b.size() ||
      a.size() != c.size())
    throw py::value_error("expected three flat arrays of one length");
  return static_cast<std::size_t>(a.size());
}

std::size_t check_rows3(const Array& a, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(what) + ": expected an array of shape (n, 3)");
  return static_cast<std::size_t>(a.shape(0));
}

// phi_z at n points; order 0: phi (n); 1: also the gradient (n, 3); 2: also the Hessian.
py::tuple phi(const Scene& s, const Array& p1, const Array& p2, const Array& alpha, int order) {
  const std::size_t n = check_same(p1, p2, alpha);
  Array v(n);
  Array g(order >= 1 ? std::vector<py::ssize_t>{static_cast<py::ssize_t>(n), 3}
                     : std::vector<py::ssize_t>{0, 3});
  Array h(order >= 2 ? std::vector<py::ssize_t>{static_cast<py::ssize_t>(n), 3, 3}
                     : std::vector<py::ssize_t>{0, 3, 3});
  const double *x = p1.data(), *y = p2.data(), *a = alpha.data();
  double *pv = v.mutable_data(), *pg = g.mutable_data(), *ph = h.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 z(x[i], y[i], a[i]);
      if (order == 0) {
        pv[i] = phi_z_value(s.sensor, s.nf, z);
        continue;
      }
      const NfEval e = phi_z(s.sensor, s.nf, z);
      pv[i] = e.phi;
      for (int r = 0; r < 3; ++r) {
        pg[3 * i + static_cast<std::size_t>(r)] = e.grad[r];
        if (order >= 2)
          for (int c = 0; c < 3; ++c)
            ph[9 * i + static_cast<std::size_t>(3 * r + c)] = e.hess(r, c);
      }
    }
  }
  return py::make_tuple(v, g, h);
}

// c(z) at n points (n, 3); NaN where z is outside V. Also whether each is in V.
py::tuple sensor_map_at(const Scene& s, const Array& z) {
  const std::size_t n = check_rows3(z, "z");
  Array y({n, std::size_t{3}});
  py::array_t<bool> inside(static_cast<py::ssize_t>(n));
  const double* pz = z.data();
  double* py_ = y.mutable_data();
  bool* pin = inside.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 zi(pz[3 * i], pz[3 * i + 1], pz[3 * i + 2]);
    pin[i] = in_visible_set(s.sensor, zi);
    const Vec3 yi = pin[i] ? c(s.sensor, zi) : Vec3::Constant(NAN);
    for (int k = 0; k < 3; ++k) py_[3 * i + static_cast<std::size_t>(k)] = yi[k];
  }
  return py::make_tuple(y, inside);
}

// c^-1(y) at n points (n, 3); NaN where y is outside the image simplex I.
Array sensor_inverse(const Scene& s, const Array& y) {
  const std::size_t n = check_rows3(y, "y");
  Array z({n, std::size_t{3}});
  const double* p = y.data();
  double* pz = z.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 yi(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    const Vec3 zi = in_image_simplex(yi) ? c_inv(s.sensor, yi) : Vec3::Constant(NAN);
    for (int k = 0; k < 3; ++k) pz[3 * i + static_cast<std::size_t>(k)] = zi[k];
  }
  return z;
}

// The controller at n measurements, each on its own (a fresh controller: the lifted angle of
// eq. 5 starts at atan2(f2, f1)).
py::dict controller(const Scene& s, const Array& y, const Array& ydot, const Array& theta) {
  const std::size_t n = check_rows3(y, "y");
  if (check_rows3(ydot, "ydot") != n || theta.ndim() != 1 ||
      static_cast<std::size_t>(theta.size()) != n)
    throw py::value_error("y, ydot and theta must describe the same number of measurements");
  const Controller ctl = make_controller(s);
  const char* names[] = {"v1", "v3", "u2", "phi", "eta", "theta_r", "status", "brake"};
  std::vector<Array> cols;
  for (std::size_t k = 0; k < std::size(names); ++k) cols.emplace_back(n);
  const double *py_ = y.data(), *pyd = ydot.data(), *pt = theta.data();
  {
    py::gil_scoped_release nogil;
    for (std::size_t i = 0; i < n; ++i) {
      Measurement m;
      m.y = Vec3(py_[3 * i], py_[3 * i + 1], py_[3 * i + 2]);
      m.ydot = Vec3(pyd[3 * i], pyd[3 * i + 1], pyd[3 * i + 2]);
      m.theta = pt[i];
      m.valid = true;
      const ControllerOutput o = ctl.evaluate(m);
      const bool ok = o.status == Status::ok;
      const double v[] = {o.cmd.v1,
                          o.cmd.v3,
                          o.cmd.u2,
                          ok ? o.phi : NAN,
                          ok ? o.eta : NAN,
                          ok ? o.theta_r : NAN,
                          static_cast<double>(o.status),
                          o.cmd.brake ? 1.0 : 0.0};
      for (std::size_t k = 0; k < std::size(names); ++k) cols[k].mutable_data()[i] = v[k];
    }
  }
  py::dict out;
  for (std::size_t k = 0; k < std::size(names); ++k) out[names[k]] = cols[k];
  out["upsilon2"] = ctl.upsilon2();
  return out;
}

// --- Studies --------------------------------------------------------------------------------

// runs.csv and cells.csv as panservo sweep writes them (cells from the rows as written).
py::tuple sweep(const Scene& base, const std::vector<std::string>& grid, int starts, int seeds,
                std::uint64_t seed, double max_phi, double tolerance, int jobs) {
  SweepSpec spec;
  for (const std::string& g : grid) spec.axes.push_back(parse_grid_axis(g));
  spec.starts = starts;
  spec.seeds = seeds;
  spec.seed = seed;
  spec.max_phi = max_phi;
  spec.tolerance = tolerance;
  spec.jobs = all_cores(jobs);
  std::string runs, cells;
  run_released([&](const std::atomic<bool>& stop) {
    const Sweep sw(base, spec);
    const std::string header = sw.runs_header();
    runs = header + "\n";
    std::vector<RunMetrics> all;
    sw.run_all(
        [&](const RunMetrics& m) {
          const std::string row = sw.runs_row(m);
          runs += row + "\n";
          all.push_back(parse_runs_row(header, row, "run " + std::to_string(m.run)));
        },
        &stop);
    if (!stop) cells = sw.cells_csv(all);
  });
  return py::make_tuple(runs, cells);
}

py::dict basin(const Scene& base, int nx, int ny, double x0, double x1, double y0, double y1,
               std::optional<double> theta, std::optional<double> alpha, double max_phi,
               double tolerance, int jobs) {
  BasinSpec spec{nx, ny, x0, x1, y0, y1, theta, alpha, max_phi, tolerance, all_cores(jobs)};
  BasinMap map;
  run_released([&](const std::atomic<bool>& stop) { map = compute_basin(base, spec, {}, &stop); });
  const auto rows = static_cast<std::size_t>(ny), cols = static_cast<std::size_t>(nx);
  py::array_t<std::int8_t> outcome({rows, cols});
  py::array_t<int> lost({rows, cols});
  Array settling({rows, cols}), error({rows, cols});
  for (std::size_t k = 0; k < rows * cols; ++k) {
    outcome.mutable_data()[k] = static_cast<std::int8_t>(map.outcome[k]);
    settling.mutable_data()[k] = map.settling_time[k];
    error.mutable_data()[k] = map.final_error[k];
    lost.mutable_data()[k] = map.landmark_lost[k];
  }
  py::dict out;
  out["p1"] = Array(map.p1s.size(), map.p1s.data());
  out["p2"] = Array(map.p2s.size(), map.p2s.data());
  out["theta"] = map.theta;
  out["alpha"] = map.alpha;
  out["outcome"] = outcome;
  out["settling_time"] = settling;
  out["final_error"] = error;
  out["landmark_lost"] = lost;
  out["csv"] = map.csv();
  return out;
}

}  // namespace

}  // namespace panservo

PYBIND11_MODULE(_panservo, m) {
  using namespace panservo;
  m.doc() = "panservo's C++ core (use the panservo package, docs/python.md)";
  static py::exception<SceneError> scene_error(m, "SceneError", PyExc_ValueError);
  scene_error.attr("__module__") = "panservo";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneError& e) {
      PyErr_SetString(scene_error.ptr(), e.what());
    } catch (const TraceError& e) {
      PyErr_SetString(scene_error.ptr(), e.what());
    }
  });

  py::class_<Scene>(m, "_Scene")
      .def(py::init<const Scene&>())
      .def("get", &get_value)
      .def("set", &set_value)
      .def("to_toml", &write_scene)
      .def("hash", &scene_hash)
      .def_readonly("source", &Scene::source)
      .def_readonly("overrides", &Scene::overrides);
  m.def("load_scene", &load_scene_file, py::arg("path"), py::arg("overrides"));
  m.def("parse_scene", &parse_scene, py::arg("text"), py::arg("source"), py::arg("overrides"));
  m.def("default_scene_text", [] { return std::string(default_scene_text()); });
  m.def("param_table", &param_table);
  m.def("simulate", &simulate);
  m.def("status_names", &status_names);
  m.def("phi", &phi);
  m.def("sensor_map", &sensor_map_at);
  m.def("sensor_inverse", &sensor_inverse);
  m.def("controller", &controller);
  m.def("upsilon2", [](const Scene& s) { return estimate_upsilon2(s.sensor, s.nf); });
  m.def("sweep", &sweep);
  m.def("basin", &basin);
  m.attr("__version__") = PANSERVO_VERSION;
}
