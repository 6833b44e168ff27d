// The OpenCV side of the vision plugin (docs/vision.md) behind an interface of plain types:
// it lives in libpanservo_vision.so, loaded with dlopen only when a scene uses a camera
// (load_engine), so that no other start of panservo maps OpenCV's calib3d, videoio or aruco.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "panservo/core/camera_frame.hpp"

namespace panservo::vision {

// Fiducial families (the scene's vision.family, in this order).
enum class Family : int { tag36h11 = 0, tag25h9 = 1, tag16h5 = 2, tag36h10 = 3 };
// Detectors (vision.detector, in this order).
enum class Detector : int { aruco = 0, apriltag = 1 };
// What the synthetic camera sees behind the beacon (vision.background).
enum class Background : int { flat = 0, texture = 1, file = 2 };

// Pinhole intrinsics and OpenCV's distortion (k1, k2, p1, p2, k3), pixels.
struct Intrinsics {
  int width = 640, height = 480;
  double fx = 320, fy = 320, cx = 319.5, cy = 239.5;
  std::array<double, 5> dist = {0, 0, 0, 0, 0};
  bool distorted() const { return dist != std::array<double, 5>{0, 0, 0, 0, 0}; }
};

struct EngineSetup {
  Intrinsics camera;
  Family family = Family::tag36h11;
  Detector detector = Detector::apriltag;
  std::array<int, 3> ids = {0, 1, 2};  // the markers at features 1, 2, 3
  Background background = Background::flat;
  std::string background_file;  // Background::file: an image at least the frame's size
  std::uint64_t seed = 0;       // of the procedural texture
  // Tracking (docs/vision.md, "Tracking"): every this many frames the whole frame is searched
  // even when the markers were tracked (verified or found in their windows); 1: every frame whole.
  int full_frame_every = 150;
  // The rows where the beacon can be (docs/vision.md, "Whole frames"): the synthetic camera is
  // at the height of the board's centre, so its tiles lie within |v - cy| <= fy band of the
  // horizon row; a whole frame is searched there first. 0: no band (the real camera).
  double band = 0;
};

// A marker tile as the ideal (undistorted) pinhole sees it: corners of the tag's outer black
// square in pixels, top-left, top-right, bottom-right, bottom-left as printed; drawn only when
// `front` (every corner in front of the camera and the printed side facing it).
struct TileView {
  bool front = false;
  std::array<std::array<double, 2>, 4> corner{};
};

struct RenderSettings {
  std::array<TileView, 3> tiles;
  double optics_sigma = 0.8;                // Gaussian blur of the optics [px]
  double motion_px = 0;                     // horizontal motion during the exposure [px], signed
  double brightness = 1.0;                  // gain on the scene's radiance
  double noise = 0;                         // sensor noise standard deviation [grey levels]
  double occluder_x0 = 0, occluder_x1 = 0;  // a dark band over these columns [px]
  double pan_px = 0;  // the camera's heading alpha times fx: where the backdrop is [px]
  std::uint64_t seed = 0;
};

struct Detection {
  std::array<bool, 3> found = {false, false, false};
  // Marker centres (the diagonals' intersection) in pixels as imaged, and undistorted to
  // normalised camera coordinates (x = X/D, y = V/D).
  std::array<std::array<double, 2>, 3> centre_px{}, centre_norm{};
  std::array<std::array<std::array<double, 2>, 4>, 3> corners{};
  int candidates = 0;  // markers of the family found, whatever their id
  double ms = 0;       // the detector's wall time for this frame [ms]
  // Found round the predicted markers alone: each verified at its prediction or found by the
  // detector in its window (no whole frame).
  bool tracked = false;
  int windows = 0;   // image regions drawn and searched (1 for the whole frame)
  int searched = 0;  // of those, windows the detector searched round predicted markers
  // Found at the prediction, verified by its code, without the detector (before the whole
  // frame, when a tracked frame fell back to it). Not found when the detector saw a second
  // copy of its id elsewhere.
  std::array<bool, 3> verified = {false, false, false};
  // A tracked detection's regions (x, y, width, height), `windows` of them: where each marker
  // was verified at its prediction, then the windows the detector searched.
  std::array<std::array<int, 4>, 6> window{};
};

class Engine {
 public:
  virtual ~Engine() = default;
  // The synthetic frame (8-bit grey, row major, width x height) of these settings: drawn when
  // it is needed; for a tracked detection only in its regions (where each marker is verified
  // at its prediction, then the detector's windows), whole for anything else.
  virtual void render(const RenderSettings& r) = 0;
  // The next frame of the source opened with open_source; false at its end.
  virtual bool read_frame() = 0;
  // Detects the beacon's markers in the current frame: when the last frame had them all, each
  // first verified at its prediction from the last two frames, then searched by the detector
  // in a window round it when it was not; else (and every full_frame_every frames) in the
  // whole frame (docs/vision.md, "Tracking").
  virtual Detection detect() = 0;
  // The whole frame searched, all of it (no band, no windows): the reference the others are
  // tested against. Leaves the tracking as it is.
  virtual Detection detect_whole() = 0;
  // Forgets the markers' last positions: the next detect searches the whole frame.
  virtual void restart_tracking() = 0;
  // The current frame, whole (drawn now when detection drew only its regions).
  virtual const std::uint8_t* frame() = 0;
  // The frame's pixels as drawn so far: after a tracked detection, only its regions are the
  // frame's (VisionTracking.* compares them with the whole frame's).
  virtual const std::uint8_t* drawn() const = 0;
  virtual const Intrinsics& camera() const = 0;
  // Appends the current frame to the recording opened with record (a lossless-enough MJPG
  // AVI); no-op when none.
  virtual void record_frame() = 0;
  // Closes the recording and reads it back: empty when it holds every frame given, else why
  // not (a full disk: OpenCV's writer reports no write error).
  virtual std::string finish_recording() = 0;
};

// What libpanservo_vision.so exports, looked up by load_engine. Every function throws
// std::runtime_error with a message naming the file or value it refused.
struct EngineApi {
  std::unique_ptr<Engine> (*make)(const EngineSetup& s) = nullptr;
  // Opens a device ("0", "/dev/video0") or a video file as the engine's frame source; its
  // frames must be camera().width x height.
  void (*open_source)(Engine& e, const std::string& source) = nullptr;
  // Starts writing every frame given to record_frame to `path` at fps.
  void (*record)(Engine& e, const std::string& path, double fps) = nullptr;
  // Reads an OpenCV calibration file (camera_matrix, distortion_coefficients, image_width,
  // image_height), as OpenCV's calibration tools write it.
  Intrinsics (*read_calibration)(const std::string& path) = nullptr;
  // The printable beacon: three tiles with their quiet zones at the feature spacing, to scale
  // at `dpi` (0: the most up to 300 within 30000 pixels a side); PNG or PDF by the extension.
  // A dpi that makes the PNG too large or too small throws std::invalid_argument.
  void (*write_board)(const std::string& path, const EngineSetup& s, double marker_size_m,
                      double half_spacing_m, double dpi) = nullptr;
  // A camera frame (the Camera capability's) as a PNG with what detection found drawn on it:
  // each found marker's outline and id, the y it gives, and LOST when the frame is not valid.
  void (*write_frame)(const std::string& path, const CameraFrame& f) = nullptr;
  // The tag `id` of the family as printed: tag_cells(f) x tag_cells(f) cells, row major,
  // 0 black, 255 white (the black border and the data, no quiet zone).
  std::vector<std::uint8_t> (*tag_cells)(Family f, int id) = nullptr;
  // Checks an image file for vision.background: it reads as an image at least width x height
  // pixels; throws std::runtime_error saying why not.
  void (*check_background)(const std::string& path, int width, int height) = nullptr;
};

// The module's API (loaded once; PANSERVO_VISION_MODULE overrides where it is looked for).
// Throws std::runtime_error when the module cannot be loaded.
const EngineApi& load_engine();

// A tag's outer black square spans this many cells; the printed tile adds kQuietCells of
// white on every side (docs/vision.md, "The beacon").
inline int tag_cells(Family f) {
  switch (f) {
    case Family::tag25h9:
      return 7;
    case Family::tag16h5:
      return 6;
    case Family::tag36h10:
    case Family::tag36h11:
      break;
  }
  return 8;  // 6 x 6 data cells and a black border cell a side
}
inline constexpr int kQuietCells = 2;

}  // namespace panservo::vision
