// The camera in front of a back-end's sensor (docs/vision.md): with sensor.kind = "synthetic"
// the beacon's three fiducials are rendered as the pan camera sees them and detected; with
// "camera" the frames come from a device or a video file. Either way the controller gets the y
// of the detected marker centres, not the sensor map's. No OpenCV here: that is in the module
// (engine.hpp).
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "panservo/core/backend.hpp"
#include "panservo/core/capabilities.hpp"
#include "panservo/core/delay_queue.hpp"
#include "panservo/core/sensor.hpp"
#include "panservo/vision/engine.hpp"

namespace panservo {

struct Scene;
struct BackendInstance;

namespace vision {

enum class Kind : int { ideal = 0, synthetic = 1, camera = 2 };

// A dark band crossing the image from left to right during [t, t + duration) (a person
// walking past the camera).
struct Occluder {
  double t = 0, duration = 1;
  double width = 0.2;  // of the image width
};

struct VisionConfig {
  Kind kind = Kind::ideal;
  Family family = Family::tag36h11;
  Detector detector = Detector::apriltag;
  int id1 = 0, id2 = 1, id3 = 2;                  // markers at features 1, 2, 3 (s = -1, 0, +1)
  double marker_size = 0.4;                       // side of the tag's black square [m]
  int width = 640, height = 480;                  // [px]
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  // OpenCV's distortion of the synthetic lens
  double camera_hz = 30, latency = 0;
  double optics_blur = 0.8;  // [px]
  double exposure = 0;       // [s]: motion blur from the image's motion during it
  double noise = 0;          // [grey levels]
  double brightness = 1;
  double ydot_smoothing = 0;  // a of the ydot filter (docs/vision.md)
  std::string calibration, source, record;
  std::vector<Occluder> occluders;
  Intrinsics intrinsics;  // from the calibration file, or the pinhole of camera.half_fov_deg
};

// The scene's vision section, with the intrinsics filled in.
const VisionConfig& vision_config(const Scene& s);
EngineSetup engine_setup(const VisionConfig& c);

// Where the ideal pinhole of the camera at z sees the beacon's tiles (corners of each tag's
// black square; front when facing it) and the horizontal image speed of the beacon [px/s].
std::array<TileView, 3> tile_views(const SensorModel& m, const Intrinsics& k, double marker_size,
                                   const Vec3& z);
// The image coordinate y of a detected marker centre (normalised x = X/D): x / tan(half FOV).
inline double y_of(const SensorModel& m, double x_norm) {
  return x_norm / m.tan_half_fov;
}

class VisionBackend final : public RobotBackend, public Camera {
 public:
  VisionBackend(const Scene& s, std::unique_ptr<RobotBackend> inner);

  const char* name() const override { return inner_->name(); }
  // The newest delivered frame's y and ydot; the heading from the inner back-end.
  Measurement measure() override;
  // Advances the inner back-end (holding u: the camera is its only sensor) and captures the
  // frames due by the new time.
  void advance(double dt, const Command& u, CommandSource* stages) override;
  BodyState state() const override { return inner_->state(); }
  double time() const override { return inner_->time(); }
  void reset(const BodyState& start) override;
  void finish() override;

  int extra_count() const override { return inner_->extra_count() + kExtras; }
  const char* extra_name(int i) const override;
  void extras(double* out) const override;
  int movable_count() const override { return inner_->movable_count(); }
  Vec3 movable_pose(int i) const override { return inner_->movable_pose(i); }
  Vec3 movable_start(int i) const override { return inner_->movable_start(i); }
  bool seeded() const override;
  bool drag_to(const Vec2* target) override { return inner_->drag_to(target); }
  const char* saturated() const override { return inner_->saturated(); }
  std::span<const char* const> saturation_kinds() const override {
    return inner_->saturation_kinds();
  }
  CommandLimits command_limits() const override { return inner_->command_limits(); }
  std::optional<double> param(std::string_view key) const override { return inner_->param(key); }
  bool set_param(std::string_view key, double v) override { return inner_->set_param(key, v); }
  Timeline* timeline() override { return inner_->timeline(); }
  LiveLink* live_link() override { return inner_->live_link(); }
  Camera* camera() override { return this; }
  // The newest captured frame with its image (Camera, capabilities.hpp); any thread.
  bool latest_frame(CameraFrame& out) const override;

  struct Frame {
    double t = 0;
    Vec3 y = Vec3::Zero(), ydot = Vec3::Zero();
    bool valid = false;
    int markers = 0;   // of the beacon's, found
    double ms = 0;     // detection time
    double y_err = 0;  // max |y_i - c(z)_i| at capture (NaN when not valid)
    Detection detection;
  };
  // The newest captured frame (not yet delivered when there is latency) and its image.
  const Frame& last_frame() const { return last_; }
  const Engine& engine() const { return *engine_; }
  std::int64_t frames() const { return frames_; }
  std::int64_t frames_lost() const { return lost_; }

  static constexpr int kExtras = 3;

 private:
  void capture_due();
  Frame capture();

  std::unique_ptr<RobotBackend> inner_;
  SensorModel sensor_;
  VisionConfig cfg_;
  std::uint64_t seed_ = 0;
  std::unique_ptr<Engine> engine_;
  std::int64_t frames_ = 0, lost_ = 0;
  DelayQueue<Frame> queue_;  // captured, not yet delivered
  Frame current_, last_;
  bool source_ended_ = false;
  // Held while a frame is captured (the engine's image and last_ change) and while
  // latest_frame copies them.
  mutable std::mutex frame_mutex_;
};

// The back-end wrapper make_backend applies (backends.hpp): a VisionBackend around `inner`
// when the scene's sensor.kind is not "ideal".
BackendInstance wrap_backend(const Scene& s, BackendInstance inner);

}  // namespace vision
}  // namespace panservo
