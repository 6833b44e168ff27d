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
#include "panservo/core/forwarding_backend.hpp"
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
  FrameTiming frames;                             // the scene's sensor.camera_hz and sensor.latency
  double optics_blur = 0.8;                       // [px]
  double exposure = 0;  // [s]: motion blur from the image's motion during it
  double noise = 0;     // [grey levels]
  double brightness = 1;
  double ydot_smoothing = 0;        // a of the ydot filter (docs/vision.md)
  int full_frame_every = 150;       // tracking: the whole frame at least every this many frames
  std::string background = "flat";  // vision.background: flat, texture or an image file
  Background background_kind = Background::flat;
  double band = 0;  // EngineSetup::band
  std::string calibration, source, record;
  std::string background_file;  // background = file: the image, resolved
  std::vector<Occluder> occluders;
  Intrinsics intrinsics;  // from the calibration file, or the pinhole of camera.half_fov_deg
};

// The scene's vision section, with the intrinsics filled in.
const VisionConfig& vision_config(const Scene& s);
// `seed`: the scene's sim.seed (the procedural backdrop's).
EngineSetup engine_setup(const VisionConfig& c, std::uint64_t seed = 0);

// Where the ideal pinhole of the camera at z sees the beacon's tiles (corners of each tag's
// black square; front when facing it) and the horizontal image speed of the beacon [px/s].
std::array<TileView, 3> tile_views(const SensorModel& m, const Intrinsics& k, double marker_size,
                                   const Vec3& z);
// The image coordinate y of a detected marker centre (normalised x = X/D): x / tan(half FOV).
inline double y_of(const SensorModel& m, double x_norm) {
  return x_norm / m.tan_half_fov;
}

class VisionBackend final : public ForwardingBackend, public Camera {
 public:
  VisionBackend(const Scene& s, std::unique_ptr<RobotBackend> inner);

  // The newest delivered frame's y and ydot; the heading from the inner back-end.
  Measurement measure() override;
  // Advances the inner back-end (holding u: the camera is its only sensor) and captures the
  // frames due by the new time.
  void advance(double dt, const Command& u, CommandSource* stages) override;
  void reset(const BodyState& start) override;
  void finish() override;

  int extra_count() const override { return inner().extra_count() + kExtras; }
  const char* extra_name(int i) const override;
  void extras(double* out) const override;
  bool seeded() const override;
  Capabilities capabilities() override {
    Capabilities c = inner().capabilities();
    c.camera = this;
    return c;
  }
  // The newest captured frame with its image (Camera, capabilities.hpp); any thread.
  bool latest_frame(CameraFrame& out) const override;

  struct Frame : SensorFrame {
    std::int64_t index = -1;  // frame k of the run, captured at k / sensor.camera_hz
    int markers = 0;          // of the beacon's, found
    double ms = 0;            // detection time
    double y_err = 0;         // max |y_i - c(z)_i| at capture (NaN when not valid)
    Detection detection;
  };
  // The newest captured frame (not yet delivered when there is latency) and its image.
  const Frame& last_frame() const { return last_; }
  const Engine& engine() const { return *engine_; }
  std::int64_t frames() const { return frames_.captured(); }
  std::int64_t frames_lost() const { return lost_; }

  static constexpr int kExtras = 3;

 private:
  void capture_due();
  Frame capture();

  SensorModel sensor_;
  VisionConfig cfg_;
  std::uint64_t seed_ = 0;
  std::unique_ptr<Engine> engine_;
  std::int64_t lost_ = 0;
  DelayedFrames<Frame> frames_;  // captured, not yet delivered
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
