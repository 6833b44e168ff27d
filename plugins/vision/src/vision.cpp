// The camera in front of a back-end (vision.hpp) and the loader of its OpenCV module.
#include "panservo/vision/vision.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "panservo/scene/backends.hpp"
#include "panservo/scene/locate.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo::vision {

const EngineApi& load_engine() {
  static const EngineApi* api = [] {
    // Installed or in the build tree, for the program and the Python module alike (locate.hpp).
    const std::string path =
        module_path("libpanservo_vision.so", "PANSERVO_VISION_MODULE").string();
    void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib)
      throw std::runtime_error(
          module_error("the camera", path, dlerror(), "panservo_vision", "PANSERVO_WITH_VISION"));
    using Get = const EngineApi* (*)();
    const auto get = reinterpret_cast<Get>(dlsym(lib, "panservo_vision_api"));
    if (!get) throw std::runtime_error(path + " is not panservo's vision module");
    return get();
  }();
  return *api;
}

std::array<TileView, 3> tile_views(const SensorModel& m, const Intrinsics& k, double marker_size,
                                   const Vec3& z) {
  // Camera coordinates of a world point w on the beacon's board, at height v above the optical
  // centre: d = w - p, X = d . (cos alpha, sin alpha), D = d . (-sin alpha, cos alpha), the
  // frame of eq. 15 (sensor.hpp, feature_frame) in metres.
  constexpr double kNear = 1e-3;  // [m]
  const double ca = std::cos(z[2]), sa = std::sin(z[2]), half = marker_size / 2;
  std::array<TileView, 3> out;
  for (int i = 0; i < 3; ++i) {
    const double xc = (i - 1) * m.h;
    // As printed: top-left, top-right, bottom-right, bottom-left, seen from the front.
    const double wx[4] = {xc - half, xc + half, xc + half, xc - half};
    const double wv[4] = {half, half, -half, -half};
    TileView& t = out[i];
    t.front = true;
    for (int c = 0; c < 4; ++c) {
      const double d1 = wx[c] - z[0], d2 = -z[1];
      const double X = d1 * ca + d2 * sa, D = -d1 * sa + d2 * ca;
      if (!(D > kNear)) t.front = false;
      t.corner[c] = {k.cx + k.fx * X / D, k.cy - k.fy * wv[c] / D};
    }
    // The printed side faces the camera when the image keeps the print's orientation.
    double area = 0;
    for (int c = 0; c < 4; ++c) {
      const auto& a = t.corner[c];
      const auto& b = t.corner[(c + 1) % 4];
      area += a[0] * b[1] - b[0] * a[1];
    }
    if (!(area > 0)) t.front = false;
  }
  return out;
}

VisionBackend::VisionBackend(const Scene& s, std::unique_ptr<RobotBackend> inner)
    : ForwardingBackend(std::move(inner)),
      sensor_(s.sensor),
      cfg_(vision_config(s)),
      seed_(s.sim.seed),
      frames_(cfg_.frames) {
  const EngineApi& api = load_engine();
  engine_ = api.make(engine_setup(cfg_, seed_));
  const Kind kind = cfg_.kind;
  try {
    if (kind == Kind::camera) api.open_source(*engine_, cfg_.source);
    if (kind == Kind::synthetic && !cfg_.record.empty())
      api.record(*engine_, cfg_.record, cfg_.frames.rate_hz);
  } catch (const std::exception& e) {
    s.fail(kind == Kind::camera ? "sensor.source" : "vision.record", e.what());
  }
  capture_due();
}

bool VisionBackend::seeded() const {
  // The noise and the procedural room are drawn from sim.seed.
  return inner().seeded() || (cfg_.kind == Kind::synthetic &&
                              (cfg_.noise > 0 || cfg_.background_kind == Background::texture));
}

void VisionBackend::reset(const BodyState& start) {
  inner().reset(start);
  engine_->restart_tracking();
  {
    const std::lock_guard<std::mutex> lock(frame_mutex_);
    frames_.reset();
    lost_ = 0;
    current_ = last_ = Frame{};
  }
  capture_due();
}

void VisionBackend::finish() {
  inner().finish();
  if (const std::string why = engine_->finish_recording(); !why.empty())
    throw std::runtime_error("vision.record: " + why);
}

void VisionBackend::advance(double dt, const Command& u, CommandSource* /*stages*/) {
  // No stages: an integrator that re-evaluated the controller would give it the exact y.
  inner().advance(dt, u, nullptr);
  capture_due();
}

void VisionBackend::capture_due() {
  const double now = inner().time();
  frames_.capture_due(now, [this] {
    const std::lock_guard<std::mutex> lock(frame_mutex_);
    return capture();
  });
  frames_.deliver_due(now, [this](const Frame& f) {
    Frame next = f;
    // ydot: the backward difference over consecutive delivered frames, smoothed (eq. in
    // docs/vision.md, "ydot"); 0 on a frame after a lost one.
    if (next.valid && current_.valid && next.t > current_.t) {
      const double a = cfg_.ydot_smoothing;
      const Vec3 diff = (next.y - current_.y) / (next.t - current_.t);
      next.ydot = a * current_.ydot + (1 - a) * diff;
    } else {
      next.ydot.setZero();
    }
    current_ = next;
  });
}

VisionBackend::Frame VisionBackend::capture() {
  const BodyState x = inner().state();
  const Vec3 z = x.z();
  const double t = inner().time();
  const Intrinsics& k = cfg_.intrinsics;
  Frame f;
  f.t = t;
  f.index = frames_.captured();
  if (cfg_.kind == Kind::synthetic) {
    RenderSettings r;
    r.tiles = tile_views(sensor_, k, cfg_.marker_size, z);
    r.optics_sigma = cfg_.optics_blur;
    r.brightness = cfg_.brightness;
    r.noise = cfg_.noise;
    r.seed = seed_ * 1000003u + static_cast<std::uint64_t>(f.index) + 1;
    r.pan_px = z[2] * k.fx;
    if (cfg_.exposure > 0) {
      // The image moves at du/dt = fx tan(half FOV) ydot (u = cx + fx tan(half FOV) y).
      const Vec3 ydot = Dc(sensor_, z) * x.zdot();
      const double speed = k.fx * sensor_.tan_half_fov * ydot.mean();
      if (std::isfinite(speed)) r.motion_px = std::clamp(speed * cfg_.exposure, -1e4, 1e4);
    }
    for (const Occluder& o : cfg_.occluders)
      if (t >= o.t && t < o.t + o.duration) {
        const double w = o.width * k.width;
        const double centre = -w / 2 + (t - o.t) / o.duration * (k.width + w);
        r.occluder_x0 = centre - w / 2;
        r.occluder_x1 = centre + w / 2;
      }
    engine_->render(r);
    engine_->record_frame();
  } else if (!source_ended_ && !engine_->read_frame()) {
    source_ended_ = true;  // the video ended: no more measurements
  }
  if (source_ended_) {
    f.y_err = std::numeric_limits<double>::quiet_NaN();
    ++lost_;
    last_ = f;
    return f;
  }
  f.detection = engine_->detect();
  const Detection& d = f.detection;
  f.ms = d.ms;
  f.markers = static_cast<int>(std::count(d.found.begin(), d.found.end(), true));
  for (int i = 0; i < 3; ++i) f.y[i] = d.found[i] ? y_of(sensor_, d.centre_norm[i][0]) : 0.0;
  // Valid only with all three markers, finite and in order (in I): never a wrong y.
  f.valid = f.markers == 3 && f.y.allFinite() && in_image_simplex(f.y);
  if (!f.valid) {
    f.y.setZero();
    ++lost_;
  }
  f.y_err = f.valid ? (f.y - c(sensor_, z)).cwiseAbs().maxCoeff()
                    : std::numeric_limits<double>::quiet_NaN();
  last_ = f;
  return f;
}

bool VisionBackend::latest_frame(CameraFrame& out) const {
  const std::lock_guard<std::mutex> lock(frame_mutex_);
  if (last_.index < 0) return false;
  const Intrinsics& k = engine_->camera();
  out.t = last_.t;
  out.width = k.width;
  out.height = k.height;
  const std::size_t n = static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height);
  if (source_ended_) {
    out.pixels.clear();  // the video ended: no image
  } else {
    const std::uint8_t* px = engine_->frame();  // draws the whole frame when it is not yet
    out.pixels.assign(px, px + n);
  }
  const Detection& d = last_.detection;
  const std::array<int, 3> ids = {cfg_.id1, cfg_.id2, cfg_.id3};
  for (int i = 0; i < 3; ++i) {
    CameraMarker& m = out.markers[i];
    m.found = d.found[i];
    m.id = ids[i];
    m.corners = d.corners[i];
    m.centre = d.centre_px[i];
    // Each found marker's y, also in a frame that is not valid as a whole.
    m.y = d.found[i] ? y_of(sensor_, d.centre_norm[i][0]) : 0.0;
  }
  out.found = last_.markers;
  out.valid = last_.valid;
  out.detect_ms = last_.ms;
  out.index = static_cast<std::uint64_t>(last_.index);
  return true;
}

Measurement VisionBackend::measure() {
  return current_.measurement(inner().measure().theta);  // the heading sensor is the back-end's
}

const char* VisionBackend::extra_name(int i) const {
  static constexpr const char* kNames[kExtras] = {"vision_ms", "vision_markers", "vision_y_err"};
  const int n = inner().extra_count();
  if (i < n) return inner().extra_name(i);
  return i - n < kExtras ? kNames[i - n] : "";
}

void VisionBackend::extras(double* out) const {
  inner().extras(out);
  double* v = out + inner().extra_count();
  v[0] = current_.ms;
  v[1] = current_.markers;
  v[2] = current_.y_err;
}

}  // namespace panservo::vision
