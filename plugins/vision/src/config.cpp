// The vision section of the parameter table (docs/scenes.md, "Camera and vision") and the
// wrapper that puts a camera in front of every back-end when sensor.kind asks for one.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "panservo/scene/backends.hpp"
#include "panservo/scene/section.hpp"
#include "panservo/vision/vision.hpp"

namespace panservo::vision {

namespace {

using P = Param<VisionConfig>;

constexpr std::string_view kKinds[] = {"ideal", "synthetic", "camera"};
constexpr std::string_view kFamilies[] = {"36h11", "25h9", "16h5", "36h10"};
constexpr std::string_view kDetectors[] = {"aruco", "apriltag"};
constexpr ParamRange kIds{0.0, 586.0};  // 36h11 has 587 codes; smaller families are checked
constexpr ParamRange kDistortion{-10.0, 10.0};

const P kVision[] = {
    {{.key = "sensor.kind",
      .type = ParamType::choice,
      .def = 0,
      .choices = kKinds,
      .label = "sensor",
      .help = "`ideal`: the back-end's own sensor map; `synthetic`: the beacon rendered and its "
              "fiducials detected; `camera`: frames from `sensor.source` (docs/vision.md)"},
     PANSERVO_FIELD(kind)},
    {{.key = "sensor.source",
      .type = ParamType::text,
      .help = "`camera`: a device number, `/dev/videoN` or a video file (relative: to the "
              "scene's folder when there)"},
     PANSERVO_FIELD(source)},
    {{.key = "camera.calibration",
      .type = ParamType::text,
      .help = "an OpenCV calibration file (camera_matrix, distortion_coefficients, image_width, "
              "image_height); replaces the pinhole of `camera.half_fov_deg` and `vision.width`"},
     PANSERVO_FIELD(calibration)},
    {{.key = "vision.record",
      .type = ParamType::text,
      .help = "`synthetic`: also write every frame to this MJPG .avi file"},
     PANSERVO_FIELD(record)},
    {{.key = "vision.family",
      .type = ParamType::choice,
      .def = 0,
      .choices = kFamilies,
      .label = "tag family",
      .help = "AprilTag family of the three markers"},
     PANSERVO_FIELD(family)},
    {{.key = "vision.detector",
      .type = ParamType::choice,
      .def = 1,
      .choices = kDetectors,
      .label = "detector",
      .help = "OpenCV's `aruco` or the AprilTag library (docs/vision.md, \"Detectors\")"},
     PANSERVO_FIELD(detector)},
    {{.key = "vision.id1",
      .type = ParamType::integer,
      .def = 0,
      .range = kIds,
      .help = "marker id at feature 1 (world (-h, 0)); the three must differ"},
     PANSERVO_FIELD(id1)},
    {{.key = "vision.id2",
      .type = ParamType::integer,
      .def = 1,
      .range = kIds,
      .help = "marker id at feature 2 (0, 0)"},
     PANSERVO_FIELD(id2)},
    {{.key = "vision.id3",
      .type = ParamType::integer,
      .def = 2,
      .range = kIds,
      .help = "marker id at feature 3 (h, 0)"},
     PANSERVO_FIELD(id3)},
    {{.key = "vision.marker_size",
      .def = 0.4,
      .range = {0.0, 100.0, true},
      .unit = "m",
      .label = "marker size",
      .help = "side of each tag's black square; the printed tile adds a quiet zone of 2 cells "
              "a side"},
     PANSERVO_FIELD(marker_size)},
    {{.key = "vision.width",
      .type = ParamType::integer,
      .def = 640,
      .range = {16.0, 8192.0},
      .unit = "px",
      .help = "image width; the focal length follows from `camera.half_fov_deg`"},
     PANSERVO_FIELD(width)},
    {{.key = "vision.height",
      .type = ParamType::integer,
      .def = 480,
      .range = {16.0, 8192.0},
      .unit = "px",
      .help = "image height (square pixels)"},
     PANSERVO_FIELD(height)},
    {{.key = "vision.k1",
      .def = 0,
      .range = kDistortion,
      .help = "synthetic lens: OpenCV's radial distortion k1"},
     PANSERVO_FIELD(k1)},
    {{.key = "vision.k2", .def = 0, .range = kDistortion, .help = "radial k2"}, PANSERVO_FIELD(k2)},
    {{.key = "vision.p1", .def = 0, .range = kDistortion, .help = "tangential p1"},
     PANSERVO_FIELD(p1)},
    {{.key = "vision.p2", .def = 0, .range = kDistortion, .help = "tangential p2"},
     PANSERVO_FIELD(p2)},
    {{.key = "vision.k3", .def = 0, .range = kDistortion, .help = "radial k3"}, PANSERVO_FIELD(k3)},
    {{.key = "vision.blur",
      .def = 0.8,
      .range = {0.0, 20.0},
      .unit = "px",
      .help = "standard deviation of the optics' Gaussian blur"},
     PANSERVO_FIELD(optics_blur)},
    {{.key = "vision.exposure",
      .def = 0,
      .range = {0.0, 1.0},
      .unit = "s",
      .help = "exposure time: motion blur along the image's motion during it"},
     PANSERVO_FIELD(exposure)},
    {{.key = "vision.noise",
      .def = 0,
      .range = {0.0, 100.0},
      .unit = "grey levels",
      .help = "standard deviation of the sensor's noise (0..255 scale)"},
     PANSERVO_FIELD(noise)},
    {{.key = "vision.brightness",
      .def = 1,
      .range = {0.05, 5.0},
      .help = "gain on the scene's grey levels (1: paper 235, ink 20, background 110)"},
     PANSERVO_FIELD(brightness)},
    {{.key = "vision.ydot_smoothing",
      .def = 0,
      .range = {0.0, 1.0, false, true},
      .help = "a of the ydot filter: ydot = a ydot_prev + (1 - a) (y - y_prev) / dt"},
     PANSERVO_FIELD(ydot_smoothing)},
    {{.key = "vision.full_frame_every",
      .type = ParamType::integer,
      .def = 150,
      .range = {1.0, 1e6},
      .unit = "frames",
      .help = "tracking: markers are verified at their predicted positions (searched in "
              "windows round them when not there), and the whole frame at least every this "
              "many frames (1: always the whole frame; docs/vision.md, \"Tracking\")"},
     PANSERVO_FIELD(full_frame_every)},
    {{.key = "vision.background",
      .type = ParamType::text,
      .def_text = "flat",
      .help = "`synthetic`: what is behind the beacon: `flat` (grey 110, the default), "
              "`texture` (a procedural room with edges and corners, from `sim.seed`) or an "
              "image file at least the frame's size (relative: to the scene's folder when "
              "there)"},
     PANSERVO_FIELD(background)},
    {{.key = "vision.occluder",
      .type = ParamType::table_array,
      .label = "occluders",
      .help = "dark bands crossing the image left to right"}},
    {{.key = "vision.occluder[].t",
      .range = {0.0, 1e6},
      .unit = "s",
      .help = "when it enters the image",
      .flags = kRequired}},
    {{.key = "vision.occluder[].duration",
      .def = 1,
      .range = {0.0, 1e6, true},
      .unit = "s",
      .help = "how long it takes to cross"}},
    {{.key = "vision.occluder[].width",
      .def = 0.2,
      .range = {0.0, 1.0, true},
      .help = "its width, a share of the image width"}},
};

const ParamInfo& info(std::string_view key) {
  return entry(std::span<const P>(kVision), key).info;
}

// A relative path: against the scene's folder when the file is there, else as given.
std::string resolve(const Scene& s, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute()) return path;
  std::error_code ec;
  const fs::path beside = fs::path(s.source).parent_path() / path;
  if (!fs::path(s.source).parent_path().empty() && fs::exists(beside, ec)) return beside.string();
  return path;
}

// The frames a camera renders and detects at most, per second and in flight.
constexpr double kMaxRate = 1e4, kMaxDelayedImages = 1e5;

void read_vision(const SceneReader& r, VisionConfig& c) {
  const Scene& s = r.scene();
  c.calibration = resolve(s, c.calibration);
  c.source = resolve(s, c.source);
  c.background_kind = c.background == "flat"      ? Background::flat
                      : c.background == "texture" ? Background::texture
                                                  : Background::file;
  if (c.background_kind == Background::file) c.background_file = resolve(s, c.background);
  for (std::size_t i = 0; i < r.count("vision.occluder"); ++i) {
    const std::string k = "vision.occluder[" + std::to_string(i) + "].";
    if (!r.has(k + "t")) r.fail(k + "t", "missing required key (when it enters [s])");
    Occluder o;
    o.t = r.number(k + "t", info("vision.occluder[].t"));
    o.duration = r.number(k + "duration", info("vision.occluder[].duration"));
    o.width = r.number(k + "width", info("vision.occluder[].width"));
    c.occluders.push_back(o);
  }
  // The pinhole of camera.half_fov_deg: y = +-1 at the image's left and right edges.
  Intrinsics& k = c.intrinsics;
  k.width = c.width;
  k.height = c.height;
  k.fx = k.fy = 0.5 * k.width / s.sensor.tan_half_fov;
  k.cx = 0.5 * (k.width - 1);
  k.cy = 0.5 * (k.height - 1);
  k.dist = {c.k1, c.k2, c.p1, c.p2, c.k3};
#if !PANSERVO_WITH_ARUCO
  if (c.detector == Detector::aruco)
    r.fail("vision.detector",
           "this panservo was built without OpenCV's aruco (Debian package "
           "libopencv-contrib-dev, then rebuild); use \"apriltag\"");
#endif
  if (c.kind == Kind::ideal) return;
  // The band of rows a whole frame is searched in first: the tiles' half-height over the
  // nearest depth at which the beacon seen square on is whole in the image,
  // D = (h + tile/2) / tan(half FOV). A nearer marker (seen obliquely) is taller than the band
  // and found in the rest of the frame.
  const double cells = tag_cells(c.family);
  const double half_tile = c.marker_size * (cells + 2 * kQuietCells) / cells / 2;
  if (c.kind == Kind::synthetic)
    c.band = half_tile * s.sensor.tan_half_fov / (s.half_spacing + half_tile);

  // A camera is used: what it needs must hold.
  const Family fam = c.family;
  const int codes = fam == Family::tag36h11   ? 587
                    : fam == Family::tag36h10 ? 2320
                    : fam == Family::tag25h9  ? 35
                                              : 30;
  const int ids[3] = {c.id1, c.id2, c.id3};
  for (int i = 0; i < 3; ++i) {
    const std::string key = "vision.id" + std::to_string(i + 1);
    if (ids[i] >= codes)
      r.fail(key, "the family " + std::string(kFamilies[static_cast<int>(fam)]) + " has ids 0.." +
                      std::to_string(codes - 1));
    for (int j = 0; j < i; ++j)
      if (ids[j] == ids[i])
        r.fail(key, "the same id as vision.id" + std::to_string(j + 1) +
                        ": the three markers must differ");
  }
  const double tile = c.marker_size * (tag_cells(fam) + 2 * kQuietCells) / tag_cells(fam);
  if (tile >= 2 * s.half_spacing) {
    std::ostringstream os;
    os << "its tile (" << tile << " m with the quiet zone) must be narrower than the features' "
       << "spacing beacon.half_spacing = " << s.half_spacing << " m";
    r.fail("vision.marker_size", os.str());
  }
  c.frames = s.frames;
  if (c.frames.rate_hz > kMaxRate)
    r.fail("sensor.camera_hz", "a rendered camera takes at most 1e4 Hz");
  if (c.frames.latency * c.frames.rate_hz > kMaxDelayedImages)
    r.fail("sensor.latency",
           "sensor.latency * sensor.camera_hz must be at most 1e5 frames of images");
  const Kind kind = c.kind;
  if (kind == Kind::camera && c.source.empty())
    r.fail("sensor.kind", "a camera needs sensor.source (a device or a video file)");
  const bool number = std::all_of(c.source.begin(), c.source.end(), ::isdigit);
  if (kind == Kind::camera && !number && !std::filesystem::exists(c.source))
    r.fail("sensor.source", "no such device or file");
  if (kind == Kind::camera && number && (c.source.size() > 4))
    r.fail("sensor.source", "a device number is 0 to 9999 (/dev/videoN)");
  if (!c.record.empty() && kind != Kind::synthetic)
    r.fail("vision.record", "only the synthetic camera records");
  if (c.background_kind != Background::flat && kind != Kind::synthetic)
    r.fail("vision.background", "only the synthetic camera draws a background");
  if (!c.calibration.empty()) {
    try {
      k = load_engine().read_calibration(c.calibration);
    } catch (const std::exception& e) {
      r.fail("camera.calibration", e.what());
    }
  }
  if (c.background_kind == Background::file) {
    try {
      load_engine().check_background(c.background_file, k.width, k.height);
    } catch (const std::exception& e) {
      r.fail("vision.background",
             c.background_file + ": " + e.what() + " (\"flat\", \"texture\" or an image file)");
    }
  }
}

const bool kSection = register_section(SectionSpec<VisionConfig>{
    "vision", "Camera and vision (docs/vision.md)", kVision, &read_vision});

}  // namespace

const VisionConfig& vision_config(const Scene& s) {
  (void)kSection;
  return s.section<VisionConfig>("vision");
}

EngineSetup engine_setup(const VisionConfig& c, std::uint64_t seed) {
  EngineSetup e;
  e.camera = c.intrinsics;
  e.family = c.family;
  e.detector = c.detector;
  e.ids = {c.id1, c.id2, c.id3};
  e.background = c.background_kind;
  e.background_file = c.background_file;
  e.seed = seed;
  e.full_frame_every = c.full_frame_every;
  e.band = c.band;
  return e;
}

BackendInstance wrap_backend(const Scene& s, BackendInstance inner) {
  if (vision_config(s).kind == Kind::ideal) return inner;
  inner.backend = std::make_unique<VisionBackend>(s, std::move(inner.backend));
  return inner;
}

namespace {
const BackendWrapperRegistrar kWrapper(&wrap_backend);
}  // namespace

}  // namespace panservo::vision
