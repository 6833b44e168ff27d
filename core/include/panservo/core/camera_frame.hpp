// The camera's latest frame as a front end sees it (the Camera capability, capabilities.hpp):
// the image and what detection found in it, in plain types only (no Eigen, no OpenCV), so that
// the vision module, the renderer and the GUI can all read it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace panservo {

struct CameraMarker {
  bool found = false;
  int id = 0;  // the marker's id in its family (the scene's vision.id1, id2, id3)
  // Corners of the tag's outer black square as imaged [px]: top-left, top-right, bottom-right,
  // bottom-left as printed.
  std::array<std::array<double, 2>, 4> corners{};
  std::array<double, 2> centre{};  // the diagonals' intersection [px]
  double y = 0;                    // the image coordinate it gives, x_norm / tan(half FOV)
};

struct CameraFrame {
  double t = 0;  // capture time [s]
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;     // 8-bit grey, row major, width x height (empty: no image)
  std::array<CameraMarker, 3> markers;  // at features 1, 2, 3
  int found = 0;                        // markers found, of the three
  bool valid = false;       // all three found, finite and in I: the controller gets y (else brakes)
  double detect_ms = 0;     // the detector's wall time for this frame
  std::uint64_t index = 0;  // frames captured before this one (0: the first)
};

}  // namespace panservo
