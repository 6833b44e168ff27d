// libpanservo_vision.so: the synthetic camera's renderer, the fiducial detectors (the AprilTag
// library, and OpenCV's aruco when built with it), the real camera's capture, calibration files
// and the printable beacon (docs/vision.md). Loaded with dlopen by load_engine (vision.cpp) when
// a scene asks for a camera.
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#if PANSERVO_WITH_ARUCO
#include <opencv2/aruco.hpp>
#endif
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <stdexcept>

#include "panservo/vision/engine.hpp"

namespace panservo::vision {

namespace {

// Grey levels of the scene at brightness 1: the room behind the beacon, the paper, the ink.
constexpr int kBackground = 110, kPaper = 235, kInk = 20, kOccluder = 35;
constexpr int kTexCell = 8;  // texture pixels per tag cell

// Where two segments' lines cross (the marker's centre from its diagonals).
std::array<double, 2> cross_point(const std::array<std::array<double, 2>, 4>& c) {
  const double x1 = c[0][0], y1 = c[0][1], x2 = c[2][0], y2 = c[2][1];
  const double x3 = c[1][0], y3 = c[1][1], x4 = c[3][0], y4 = c[3][1];
  const double den = (x1 - x2) * (y3 - y4) - (y1 - y2) * (x3 - x4);
  if (std::abs(den) < 1e-12) return {(x1 + x2) / 2, (y1 + y2) / 2};
  const double t = ((x1 - x3) * (y3 - y4) - (y1 - y3) * (x3 - x4)) / den;
  return {x1 + t * (x2 - x1), y1 + t * (y2 - y1)};
}

apriltag_family_t* make_family(Family f) {
  switch (f) {
    case Family::tag25h9:
      return tag25h9_create();
    case Family::tag16h5:
      return tag16h5_create();
    case Family::tag36h10:
      return tag36h10_create();
    case Family::tag36h11:
      break;
  }
  return tag36h11_create();
}

void free_family(Family f, apriltag_family_t* t) {
  switch (f) {
    case Family::tag25h9:
      tag25h9_destroy(t);
      return;
    case Family::tag16h5:
      tag16h5_destroy(t);
      return;
    case Family::tag36h10:
      tag36h10_destroy(t);
      return;
    case Family::tag36h11:
      tag36h11_destroy(t);
      return;
  }
}

// The tag as printed: tag_cells(f) cells of black border and data, 255 = white, 0 = black, from
// the AprilTag library's code for the id. Its cells are those of the library's
// apriltag_to_image turned by 180 degrees, which is how OpenCV's aruco draws the same family
// (pixel for pixel, VisionTags.AprilTagImagesEqualAruco): the beacon is the same whichever
// library drew it, and either detector reads it.
std::vector<std::uint8_t> tag_cells_of(Family f, int id) {
  apriltag_family_t* fam = make_family(f);
  const int n = tag_cells(f), codes = static_cast<int>(fam->ncodes);
  if (id < 0 || id >= codes) {
    free_family(f, fam);
    std::ostringstream os;
    os << "marker id " << id << " is not in the family (ids 0.." << codes - 1 << ")";
    throw std::runtime_error(os.str());
  }
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(n) * n, 0);
  const std::uint64_t code = fam->codes[id];
  for (std::uint32_t i = 0; i < fam->nbits; ++i)
    if ((code >> (fam->nbits - 1 - i)) & 1)
      cells[static_cast<std::size_t>(n - 1 - fam->bit_y[i]) * n + (n - 1 - fam->bit_x[i])] = 255;
  free_family(f, fam);
  return cells;
}

cv::Mat tag_cells_image(Family f, int id) {
  const int n = tag_cells(f);
  return cv::Mat(n, n, CV_8U, tag_cells_of(f, id).data()).clone();
}

using Corners = std::array<std::array<double, 2>, 4>;
using Found = std::vector<std::pair<int, Corners>>;

// The corners' bounding box: {x0, y0, x1, y1}.
std::array<double, 4> bounds(const Corners& c) {
  std::array<double, 4> b = {1e300, 1e300, -1e300, -1e300};
  for (const auto& q : c) {
    b[0] = std::min(b[0], q[0]), b[2] = std::max(b[2], q[0]);
    b[1] = std::min(b[1], q[1]), b[3] = std::max(b[3], q[1]);
  }
  return b;
}

// Whether every corner is at least `margin` px inside the image (from its first and last
// pixels' centres).
bool inside(const cv::Mat& im, const Corners& c, double margin) {
  return std::all_of(c.begin(), c.end(), [&](const auto& q) {
    return q[0] >= margin && q[1] >= margin && q[0] <= im.cols - 1 - margin &&
           q[1] <= im.rows - 1 - margin;
  });
}

// How far outside a marker's corners refine_corners reads [px] (its profiles across the edges,
// and the bilinear samples' next pixel).
constexpr int kReach = 5;
// The AprilTag library's decimation (docs/vision.md, "Detectors").
constexpr float kDecimate = 2;

// The image at (x, y), bilinear, clamped to the image.
double bilinear(const cv::Mat& im, double x, double y) {
  x = std::clamp(x, 0.0, im.cols - 1.0);
  y = std::clamp(y, 0.0, im.rows - 1.0);
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const double fx = x - ix, fy = y - iy;
  const std::uint8_t* p = im.ptr<std::uint8_t>(iy) + ix;
  const int right = ix + 1 < im.cols ? 1 : 0;
  const std::size_t down = iy + 1 < im.rows ? im.step[0] : 0;
  return (1 - fy) * ((1 - fx) * p[0] + fx * p[right]) +
         fy * ((1 - fx) * p[down] + fx * p[down + right]);
}

// bilinear at a point at least a pixel inside the image's last row and column: the same value
// without the clamps.
double bilinear_inside(const cv::Mat& im, double x, double y) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const double fx = x - ix, fy = y - iy;
  const std::size_t down = im.step[0];
  const std::uint8_t* p = im.data + static_cast<std::size_t>(iy) * down + ix;
  return (1 - fy) * ((1 - fx) * p[0] + fx * p[1]) + fy * ((1 - fx) * p[down] + fx * p[down + 1]);
}

// A window's pixels must be the whole frame's (docs/vision.md, "Tracking"). OpenCV's Gaussian
// blur of a small region costs 116 us of CPU (as an image of its own; an ROI's reads its parent
// but differs from the whole image's by a grey level here and there), and its 8-bit kernels
// wider than 7 taps are not computed in fixed point. gaussian_blur is the same computation for
// every pixel whatever the region, in a third of that time for a window, and with up to 7 taps
// the same pixels as OpenCV's blur of the whole image (which is 3.7 times faster on a whole
// frame: it is used there).

// Index i of n reflected at the ends, the edge pixel not repeated (OpenCV's BORDER_REFLECT_101).
int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
  return i;
}

// The taps of OpenCV's Gaussian kernel for 8-bit images and this sigma.
int blur_taps(double sigma) {
  return cvRound(sigma * 6 + 1) | 1;
}

// That kernel (getGaussianKernel with blur_taps taps) in 8-bit fixed point: weights summing
// to 256.
std::vector<std::uint16_t> blur_kernel(double sigma) {
  const int taps = blur_taps(sigma), rad = taps / 2;
  const cv::Mat k = cv::getGaussianKernel(taps, sigma, CV_64F);
  std::vector<std::uint16_t> w(static_cast<std::size_t>(taps));
  int total = 0;
  for (int t = 0; t < taps; ++t)
    total += w[t] = static_cast<std::uint16_t>(std::lround(k.at<double>(t) * 256));
  w[rad] = static_cast<std::uint16_t>(w[rad] + 256 - total);  // each pass's weights sum to 256
  return w;
}

// The optics' Gaussian blur of `src` into `dst` (same size) over the rectangle `a`: the
// kernel `w` (blur_kernel), separable, the border reflected (BORDER_REFLECT_101); `rows`,
// `sums`: scratch.
void gaussian_blur(const cv::Mat& src, cv::Mat& dst, const cv::Rect& a,
                   const std::vector<std::uint16_t>& w, std::vector<std::uint16_t>& rows,
                   std::vector<std::uint32_t>& sums) {
  const int taps = static_cast<int>(w.size()), rad = taps / 2;
  const int width = a.width, height = a.height + 2 * rad;
  // Rows: each source row's span with its reflected border, then its horizontal sums (at most
  // 255 x 256: 16 bits).
  rows.resize(static_cast<std::size_t>(width) * height + width + 2 * rad);
  std::uint16_t* line = rows.data() + static_cast<std::size_t>(width) * height;
  for (int r = 0; r < height; ++r) {
    const std::uint8_t* in = src.ptr<std::uint8_t>(reflect101(a.y - rad + r, src.rows));
    const int x0 = a.x - rad, span = width + 2 * rad;
    if (x0 >= 0 && x0 + span <= src.cols) {
      std::copy(in + x0, in + x0 + span, line);
    } else {
      for (int x = 0; x < span; ++x) line[x] = in[reflect101(x0 + x, src.cols)];
    }
    std::uint16_t* out = rows.data() + static_cast<std::size_t>(r) * width;
    std::fill(out, out + width, std::uint16_t{0});
    for (int t = 0; t < taps; ++t) {
      const std::uint16_t wt = w[t];
      const std::uint16_t* p = line + t;
      for (int x = 0; x < width; ++x) out[x] = static_cast<std::uint16_t>(out[x] + wt * p[x]);
    }
  }
  sums.resize(static_cast<std::size_t>(width));
  for (int y = 0; y < a.height; ++y) {
    std::fill(sums.begin(), sums.end(), 1u << 15);  // rounding
    for (int t = 0; t < taps; ++t) {
      const std::uint16_t* in = rows.data() + static_cast<std::size_t>(y + t) * width;
      const std::uint32_t wt = w[t];
      for (int x = 0; x < width; ++x) sums[x] += wt * in[x];
    }
    std::uint8_t* out = dst.ptr<std::uint8_t>(a.y + y) + a.x;
    for (int x = 0; x < width; ++x) out[x] = static_cast<std::uint8_t>(sums[x] >> 16);
  }
}

// How far refine_corners lets a corner run from its start [px] before it gives up.
constexpr double kMaxMove = 3;

// refine_corners, saying how it ended: true when the corners reached the fixed point (the last
// iteration moved them by less than 1e-3 px), false when they were given back as the start (too
// little contrast, or run away) or are the last of 30 iterations that did not settle (`c`).
bool refine_to_fixed_point(const cv::Mat& im, Corners& c, int cells) {
  // A fixed number of samples along and across each edge, spaced in proportion to it: each
  // iteration is then a continuous function of the corners, whose fixed point does not depend on
  // the start (a count that changed with the edge's length would move it by 0.05 px).
  constexpr int kAlong = 12, kAcross = 12;
  constexpr double kMinRise = 20;
  const Corners start = c;
  const auto give_up = [&] {
    c = start;
    return false;
  };
  for (int it = 0; it < 30; ++it) {
    double mx = 0, my = 0;
    for (const auto& p : c) mx += p[0] / 4, my += p[1] / 4;
    std::array<std::array<double, 4>, 4> line{};  // a point and the direction
    for (int k = 0; k < 4; ++k) {
      const auto& a = c[k];
      const auto& b = c[(k + 1) % 4];
      const double ex = b[0] - a[0], ey = b[1] - a[1], len = std::hypot(ex, ey);
      if (!(len >= 6)) return give_up();
      const double tx = ex / len, ty = ey / len;
      const double r = std::clamp(0.75 * len / cells, 1.5, 3.0), step = 2 * r / kAcross;
      double nx = -ty, ny = tx;
      if (nx * ((a[0] + b[0]) / 2 - mx) + ny * ((a[1] + b[1]) / 2 - my) < 0) nx = -nx, ny = -ny;
      // The samples span the edge's middle 70 % and r either side: when that is inside the
      // image, they need no clamping.
      bool inside = true;
      for (const double s : {0.15 * len, 0.85 * len})
        for (const double u : {-r, r}) {
          const double x = a[0] + s * tx + u * nx, y = a[1] + s * ty + u * ny;
          inside = inside && x >= 0 && y >= 0 && x <= im.cols - 2 && y <= im.rows - 2;
        }
      const auto at = [&](double x, double y) {
        return inside ? bilinear_inside(im, x, y) : bilinear(im, x, y);
      };
      double sw = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
      int used = 0;
      for (int j = 0; j < kAlong; ++j) {
        const double s = len * (0.15 + 0.7 * (j + 0.5) / kAlong);
        const double px = a[0] + s * tx, py = a[1] + s * ty;
        double prev = at(px - r * nx, py - r * ny), w = 0, wu = 0, rise = 0;
        for (int i = 1; i <= kAcross; ++i) {
          const double u = -r + i * step;
          const double v = at(px + u * nx, py + u * ny), dv = std::max(v - prev, 0.0);
          prev = v;
          // Only the rises (without a branch: adding 0 changes no sum).
          w += dv * dv;
          wu += dv * dv * (u - step / 2);
          rise += dv;
        }
        // Weighted by the rise beyond the least: a weight that fades in, not a step.
        const double weight = rise - kMinRise;
        if (weight <= 0) continue;
        const double qx = px + wu / w * nx, qy = py + wu / w * ny;
        sw += weight, sx += weight * qx, sy += weight * qy;
        sxx += weight * qx * qx, syy += weight * qy * qy, sxy += weight * qx * qy;
        ++used;
      }
      if (used < 3) return give_up();
      const double cx = sx / sw, cy = sy / sw;
      const double vxx = sxx / sw - cx * cx, vyy = syy / sw - cy * cy, vxy = sxy / sw - cx * cy;
      const double angle = 0.5 * std::atan2(2 * vxy, vxx - vyy);
      line[k] = {cx, cy, std::cos(angle), std::sin(angle)};
    }
    Corners next{};
    double move = 0;
    for (int k = 0; k < 4; ++k) {
      // Corner k: where edge k-1 (corner k-1 to k) and edge k (k to k+1) cross.
      const auto& p = line[(k + 3) % 4];
      const auto& q = line[k];
      const double den = p[2] * q[3] - p[3] * q[2];
      if (std::abs(den) < 1e-3) return give_up();
      const double t = ((q[0] - p[0]) * q[3] - (q[1] - p[1]) * q[2]) / den;
      next[k] = {p[0] + t * p[2], p[1] + t * p[3]};
      move = std::max({move, std::abs(next[k][0] - c[k][0]), std::abs(next[k][1] - c[k][1])});
      if (!(std::hypot(next[k][0] - start[k][0], next[k][1] - start[k][1]) < kMaxMove))
        return give_up();
    }
    c = next;
    if (move < 1e-3) return true;
  }
  return false;
}

// A marker's corners refined to its edges' fixed point (docs/vision.md, "Same corners"). Across
// each edge, at points along its middle 70 %, the edge lies at the centroid of the rise from
// ink to paper (the squared positive differences of bilinear samples along the outward normal,
// within 0.75 of a cell, 1.5 to 3 px, of the line); a line is fitted to those points, weighted by
// their rise; the corners are where adjacent lines cross; and that is repeated until the corners
// move by less than 1e-3 px. The result does not depend on where within a fraction of a pixel it
// starts (the AprilTag library's corners move by up to 0.15 px with the image's offset), so the
// corners of a cut-out are those of the whole frame. `cells`: the tag's cells a side. Returns the
// start when an edge has too little contrast or the corners run away from it.
Corners refine_corners(const cv::Mat& im, const Corners& start, int cells) {
  Corners c = start;
  refine_to_fixed_point(im, c, cells);
  return c;
}

// The printed corner (top-left 0, top-right 1, bottom-right 2, bottom-left 3 of the tag as
// tag_cells_of gives it) of each of a detector's corners. The AprilTag library's go round the
// other way from the printed top-right (its tag coordinates (-1, 1), (1, 1), (1, -1), (-1, -1)
// in apriltag_to_image's cells, which are the printed ones turned by 180 degrees); aruco's are
// the printed ones.
constexpr std::array<int, 4> kAprilTagCorners = {1, 0, 3, 2}, kArucoCorners = {0, 1, 2, 3};

// Whether the quad `c` (a detector's corners, `order` as above) reads as the printed tag
// `cells` (n x n, 0 black, 255 white: the black border and the data, tag_cells_of), modelled on
// the AprilTag library's decoding of a quad (not the library's code): the centre of each cell
// through the quad's homography, sharpened, thresholded halfway between the border's mean and
// the white quiet zone's (the centres of the cells round the border). Every cell must be the
// printed one (the code's bits with Hamming distance 0, where the library corrects up to 2, and
// the whole border), every quiet zone's cell white, the quiet zone white all along its middle
// (not only at the cells' centres), and the contrast at least 20 grey levels (modelled on the
// library's min_white_black_diff, which the detector is given).
bool reads_as(const cv::Mat& im, const Corners& c, const std::array<int, 4>& order,
              const std::vector<std::uint8_t>& cells, int n) {
  Corners p{};
  for (int k = 0; k < 4; ++k) p[order[k]] = c[k];
  // The unit square's (0, 0), (1, 0), (1, 1), (0, 1) to p[0..3] (Heckbert's square to quad).
  const double sx = p[0][0] - p[1][0] + p[2][0] - p[3][0],
               sy = p[0][1] - p[1][1] + p[2][1] - p[3][1];
  const double dx1 = p[1][0] - p[2][0], dx2 = p[3][0] - p[2][0];
  const double dy1 = p[1][1] - p[2][1], dy2 = p[3][1] - p[2][1];
  const double den = dx1 * dy2 - dx2 * dy1;
  if (!(std::abs(den) > 1e-9)) return false;
  const double g = (sx * dy2 - dx2 * sy) / den, h = (dx1 * sy - sx * dy1) / den;
  const double a = p[1][0] - p[0][0] + g * p[1][0], b = p[3][0] - p[0][0] + h * p[3][0];
  const double d = p[1][1] - p[0][1] + g * p[1][1], e = p[3][1] - p[0][1] + h * p[3][1];
  // A sample through the homography; `bad` when the point is behind the quad's horizon
  // (w <= 1e-9) or not finite: the quad is then no tag's.
  bool bad = false;
  const auto at = [&](double u, double v) {
    const double w = g * u + h * v + 1;
    const double x = (a * u + b * v + p[0][0]) / w, y = (d * u + e * v + p[0][1]) / w;
    if (!(w > 1e-9 && std::isfinite(x) && std::isfinite(y))) {
      bad = true;
      return 0.0;
    }
    return bilinear(im, x, y);
  };
  // The centres of the cells (row r, column q) and of the quiet zone's cells round them: a
  // grid of n + 2 a side.
  constexpr int kMaxSide = 8 + 2;  // tag_cells at most, and the quiet zone's cells
  const int side = n + 2;
  if (side > kMaxSide) return false;
  std::array<double, kMaxSide * kMaxSide> value{};
  for (int r = 0; r < side; ++r)
    for (int q = 0; q < side; ++q)
      value[static_cast<std::size_t>(r) * side + q] = at((q - 0.5) / n, (r - 0.5) / n);
  if (bad) return false;
  const auto cell = [&](int r, int q) {
    return value[static_cast<std::size_t>(r + 1) * side + q + 1];
  };
  double ink = 0, paper = 0;
  int inks = 0, papers = 0;
  for (int r = -1; r <= n; ++r)
    for (int q = -1; q <= n; ++q) {
      const bool ring = r == -1 || q == -1 || r == n || q == n;
      const bool border = !ring && (r == 0 || q == 0 || r == n - 1 || q == n - 1);
      if (ring && (r == q || r + q == n - 1)) continue;  // the ring's corners: not sampled
      if (ring) paper += cell(r, q), ++papers;
      if (border) ink += cell(r, q), ++inks;
    }
  ink /= inks;
  paper /= papers;
  const double contrast = paper - ink, mid = (paper + ink) / 2;
  if (!(contrast >= 20)) return false;
  // The tag's cells sharpened as the library sharpens them (its decode_sharpening, 0.25): a
  // cell among cells of the other colour is blurred towards them.
  constexpr double kSharpen = 0.25;
  for (int r = 0; r < n; ++r)
    for (int q = 0; q < n; ++q) {
      const double v = cell(r, q) + kSharpen * (4 * cell(r, q) - cell(r - 1, q) - cell(r + 1, q) -
                                                cell(r, q - 1) - cell(r, q + 1));
      if (cells[static_cast<std::size_t>(r) * n + q] ? v <= mid : v >= mid) return false;
    }
  for (int k = 0; k < n; ++k)
    if (!(std::min({cell(-1, k), cell(n, k), cell(k, -1), cell(k, n)}) > mid)) return false;
  // The quiet zone half a cell outside the border, about every pixel along it: a dark line
  // across it thinner than a cell, between the centres of its cells, joins the border to the
  // room in the detector's segmentation (no quad there), and is seen here.
  double longest = 0;
  for (int k = 0; k < 4; ++k)
    longest =
        std::max(longest, std::hypot(p[(k + 1) % 4][0] - p[k][0], p[(k + 1) % 4][1] - p[k][1]));
  const int steps = std::max(1, static_cast<int>(std::ceil(std::min(longest, 4096.0))));
  const double out = -0.5 / n;
  for (int j = 0; j <= steps; ++j) {
    const double t = static_cast<double>(j) / steps;
    for (const double v : {at(t, out), at(t, 1 - out), at(out, t), at(1 - out, t)})
      if (!(v > mid) || bad) return false;
  }
  return true;
}

// Whether the quad `c` can be the marker that was at `last` a frame before: convex, turning the
// same way, each side within 20 % of its last length.
bool like(const Corners& c, const Corners& last) {
  const auto turn = [](const Corners& q, int k) {
    const auto& a = q[k];
    const auto& b = q[(k + 1) % 4];
    const auto& o = q[(k + 2) % 4];
    return (b[0] - a[0]) * (o[1] - b[1]) - (b[1] - a[1]) * (o[0] - b[0]);
  };
  const auto side = [](const Corners& q, int k) {
    return std::hypot(q[(k + 1) % 4][0] - q[k][0], q[(k + 1) % 4][1] - q[k][1]);
  };
  const double way = turn(last, 0) > 0 ? 1 : -1;
  for (int k = 0; k < 4; ++k) {
    if (!(way * turn(c, k) > 0 && way * turn(last, k) > 0)) return false;
    const double ratio = side(c, k) / side(last, k);
    if (!(ratio > 0.8 && ratio < 1.25)) return false;
  }
  return true;
}

// The procedural room behind the beacon (vision.background = "texture"), the same for the same
// seed: a wall with a gradient, furniture and posters (filled and outlined rectangles), cables
// and shelf edges (lines), tiled patches (checkerboards): edges and corners everywhere, which
// the detectors see as candidate quads, as in a real room.
cv::Mat procedural_texture(int rows, int cols, std::uint64_t seed) {
  cv::RNG rng(seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull);
  cv::Mat t(rows, cols, CV_8U);
  for (int r = 0; r < rows; ++r) t.row(r).setTo(cv::Scalar(80 + 60 * r / std::max(1, rows - 1)));
  const int n = std::max(8, rows * cols / 2000);
  const auto grey = [&] { return cv::Scalar(rng.uniform(25, 231)); };
  for (int i = 0; i < n; ++i) {
    const int w = rng.uniform(6, 90), h = rng.uniform(6, 90);
    const cv::Point at(rng.uniform(-w / 2, cols), rng.uniform(-h / 2, rows));
    const cv::Rect box(at, cv::Size(w, h));
    cv::rectangle(t, box, grey(), cv::FILLED);
    if (rng.uniform(0, 3) == 0) cv::rectangle(t, box, grey(), rng.uniform(1, 4));
  }
  for (int i = 0; i < n / 4; ++i)
    cv::line(t, {rng.uniform(0, cols), rng.uniform(0, rows)},
             {rng.uniform(0, cols), rng.uniform(0, rows)}, grey(), rng.uniform(1, 3), cv::LINE_AA);
  for (int i = 0; i < n / 12; ++i) {
    const int cell = rng.uniform(4, 16), k = rng.uniform(2, 7);
    const cv::Point at(rng.uniform(0, cols), rng.uniform(0, rows));
    const cv::Scalar a = grey(), b = grey();
    for (int u = 0; u < k; ++u)
      for (int v = 0; v < k; ++v)
        cv::rectangle(t, cv::Rect(at + cv::Point(u * cell, v * cell), cv::Size(cell, cell)),
                      (u + v) % 2 ? a : b, cv::FILLED);
  }
  return t;
}

// vision.background's image as grey, or why not.
cv::Mat read_background(const std::string& path, int width, int height) {
  if (!std::ifstream(path)) throw std::runtime_error("cannot read the file");
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) throw std::runtime_error("not an image OpenCV reads (PNG, JPEG, ...)");
  if (img.cols < width || img.rows < height) {
    std::ostringstream os;
    os << "the image is " << img.cols << "x" << img.rows << ", smaller than the frame (" << width
       << "x" << height << ")";
    throw std::runtime_error(os.str());
  }
  return img;
}

// The backdrop as a panorama `rows` high that wraps round horizontally: the texture at fx
// pixels a radian all round, or the image (repeated side by side when narrower than `cols`,
// mirrored above and below when lower than `rows`).
cv::Mat make_backdrop(const EngineSetup& s, int rows, int cols) {
  if (s.background == Background::texture) {
    const int round = static_cast<int>(std::lround(2 * M_PI * s.camera.fx));
    return procedural_texture(rows, std::max(cols, round), s.seed);
  }
  cv::Mat img = read_background(s.background_file, s.camera.width, s.camera.height);
  if (img.rows > rows) img = img.rowRange((img.rows - rows) / 2, (img.rows - rows) / 2 + rows);
  if (img.rows < rows) {
    const int top = (rows - img.rows) / 2;
    cv::copyMakeBorder(img, img, top, rows - img.rows - top, 0, 0, cv::BORDER_REFLECT);
  }
  if (img.cols < cols) img = cv::repeat(img, 1, (cols + img.cols - 1) / img.cols);
  return img.clone();
}

#if PANSERVO_WITH_ARUCO
int aruco_dict(Family f) {
  switch (f) {
    case Family::tag25h9:
      return cv::aruco::DICT_APRILTAG_25h9;
    case Family::tag16h5:
      return cv::aruco::DICT_APRILTAG_16h5;
    case Family::tag36h10:
      return cv::aruco::DICT_APRILTAG_36h10;
    case Family::tag36h11:
      break;
  }
  return cv::aruco::DICT_APRILTAG_36h11;
}

// OpenCV's aruco (vision.detector = "aruco"), subpixel corner refinement.
class ArucoDetector {
 public:
  explicit ArucoDetector(Family f)
      : dict_(cv::aruco::getPredefinedDictionary(aruco_dict(f))),
        params_(cv::aruco::DetectorParameters::create()) {
    params_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  }
  void detect(const cv::Mat& frame, Found& found) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(frame, dict_, corners, ids, params_);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      Corners c{};
      for (int k = 0; k < 4; ++k) c[k] = {corners[i][k].x, corners[i][k].y};
      found.emplace_back(ids[i], c);
    }
  }

 private:
  cv::Ptr<cv::aruco::Dictionary> dict_;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
};
#else
// Built without OpenCV's aruco: the scene layer refuses vision.detector = "aruco" already.
class ArucoDetector {
 public:
  explicit ArucoDetector(Family) {
    throw std::runtime_error(
        "vision.detector = \"aruco\": this build has no OpenCV aruco (Debian package "
        "libopencv-contrib-dev, then rebuild); use \"apriltag\"");
  }
  void detect(const cv::Mat&, Found&) {}
};
#endif

class CvEngine final : public Engine {
 public:
  explicit CvEngine(const EngineSetup& s) : s_(s) {
    const Intrinsics& k = s_.camera;
    if (k.width < 16 || k.height < 16 || k.width > 8192 || k.height > 8192)
      throw std::runtime_error("camera resolution must be 16..8192 pixels a side");
    cv::setNumThreads(1);  // the detector runs on the calling thread (the simulation's)
    if (s_.detector == Detector::aruco) aruco_.emplace(s_.family);
    K_ = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    D_ = cv::Mat(1, 5, CV_64F, const_cast<double*>(s_.camera.dist.data())).clone();
    // Tiles: the tag with kQuietCells of paper around it, at kTexCell pixels a cell.
    const int n = tag_cells(s_.family), side = (n + 2 * kQuietCells) * kTexCell;
    for (int i = 0; i < 3; ++i) {
      cells_[i] = tag_cells_of(s_.family, s_.ids[i]);
      const cv::Mat cells = tag_cells_image(s_.family, s_.ids[i]);
      cv::Mat tile(side, side, CV_8U, cv::Scalar(kPaper));
      cv::Mat big;
      cv::resize(cells, big, cv::Size(n * kTexCell, n * kTexCell), 0, 0, cv::INTER_NEAREST);
      big.convertTo(big, CV_8U, (kPaper - kInk) / 255.0, kInk);
      big.copyTo(
          tile(cv::Rect(kQuietCells * kTexCell, kQuietCells * kTexCell, big.cols, big.rows)));
      tile_[i] = tile;
    }
    blank_ = cv::Mat(side, side, CV_8U, cv::Scalar(kPaper));
    if (k.distorted()) {
      // For every imaged (distorted) pixel, the ideal pixel it shows; the ideal canvas is
      // padded so that what barrel distortion pulls in from outside the frame is drawn.
      std::vector<cv::Point2f> px;
      px.reserve(static_cast<std::size_t>(k.width) * k.height);
      for (int v = 0; v < k.height; ++v)
        for (int u = 0; u < k.width; ++u)
          px.emplace_back(static_cast<float>(u), static_cast<float>(v));
      std::vector<cv::Point2f> ideal;
      cv::undistortPoints(px, ideal, K_, D_, cv::noArray(), K_);
      double over = 0;
      for (const cv::Point2f& p : ideal)
        if (std::isfinite(p.x) && std::isfinite(p.y))
          over = std::max(
              {over, -1.0 * p.x, p.x - (k.width - 1.0), -1.0 * p.y, p.y - (k.height - 1.0)});
      pad_ = static_cast<int>(std::ceil(std::min(over, 0.5 * std::max(k.width, k.height)))) + 2;
      map_x_.create(k.height, k.width, CV_32F);
      map_y_.create(k.height, k.width, CV_32F);
      for (int v = 0, j = 0; v < k.height; ++v)
        for (int u = 0; u < k.width; ++u, ++j) {
          map_x_.at<float>(v, u) = ideal[j].x + static_cast<float>(pad_);
          map_y_.at<float>(v, u) = ideal[j].y + static_cast<float>(pad_);
        }
    }
    ideal_.create(k.height + 2 * pad_, k.width + 2 * pad_, CV_8U);
    frame_.create(k.height, k.width, CV_8U);
    blur_.create(k.height, k.width, CV_8U);
    if (k.distorted()) lens_.create(k.height, k.width, CV_8U);
    if (s_.background != Background::flat) backdrop_ = make_backdrop(s_, ideal_.rows, ideal_.cols);
    if (s_.band > 0 && s_.detector == Detector::apriltag) {
      // The band's edges |y/D| = band in the imaged frame: through the lens, at every column.
      double half = 0;
      for (int u = 0; u <= 32; ++u) {
        const double x = (u / 32.0 * (k.width - 1) - k.cx) / k.fx;
        for (double sign : {-1.0, 1.0})
          half = std::max(half, std::abs(distort(x, sign * s_.band)[1] - k.cy));
      }
      const double margin = 2 * 8 + 8;  // two threshold tiles, and blur
      const int y0 = std::max(0, static_cast<int>(std::floor((k.cy - half - margin) / 8)) * 8);
      const int y1 = std::min(k.height, static_cast<int>(std::ceil(k.cy + half + margin)));
      if (y1 - y0 < k.height * 9 / 10) band_ = cv::Rect(0, y0, k.width, y1 - y0);
    }
    if (s_.detector == Detector::apriltag) {
      family_ = make_family(s_.family);
      td_ = apriltag_detector_create();
      apriltag_detector_add_family(td_, family_);
      td_->nthreads = 1;
      td_->quad_decimate = kDecimate;
      td_->qtp.min_white_black_diff = 20;  // flat noisy regions are no quads (docs/vision.md)
      td_->refine_edges = true;
      min_cluster_ = td_->qtp.min_cluster_pixels;
    }
  }

  ~CvEngine() override {
    if (td_) apriltag_detector_destroy(td_);
    if (family_) free_family(s_.family, family_);
  }
  CvEngine(const CvEngine&) = delete;
  CvEngine& operator=(const CvEngine&) = delete;

  // Keeps the frame's settings: the frame is drawn when it is needed, and only where (draw).
  void render(const RenderSettings& r) override {
    r_ = r;
    pending_ = true;
    whole_ = false;
    if (r.noise > 0) {
      // Drawing 300000 Gaussian numbers a frame took 3.2 ms, ten render times: the frame's
      // noise is instead a window of a field of Gaussian noise drawn once for the scene (from
      // EngineSetup::seed), at an offset drawn from the frame's seed. The field is kept as its
      // positive and negative parts in 8 bits: frame + p - n saturated is frame + noise
      // saturated (one of them is 0), and 8-bit sums are several times faster than a 16-bit one.
      constexpr int kSlack = 64;
      if (noise_pos_.empty() || noise_sigma_ != r.noise) {
        cv::Mat field(frame_.rows + kSlack, frame_.cols + kSlack, CV_16S);
        cv::RNG rng(s_.seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull);
        rng.fill(field, cv::RNG::NORMAL, 0.0, r.noise);
        field.convertTo(noise_pos_, CV_8U);
        cv::Mat neg = -field;
        neg.convertTo(noise_neg_, CV_8U);
        noise_sigma_ = r.noise;
      }
      cv::RNG rng(r.seed ? r.seed : 1);
      noise_at_.x = rng.uniform(0, kSlack + 1);
      noise_at_.y = rng.uniform(0, kSlack + 1);
    }
  }

  // The frame of render()'s settings over the rectangles `out` of the image, every pixel as the
  // whole frame's drawing gives it (docs/vision.md, "Tracking": a tracked frame is drawn only in
  // its windows). Each stage is drawn over what the next one reads of it: the motion blur reads
  // its box's length either side, the optics' blur its kernel's radius, the lens its map.
  void draw(const std::vector<cv::Rect>& out) {
    const RenderSettings& r = r_;
    const cv::Rect all(0, 0, frame_.cols, frame_.rows), canvas(0, 0, ideal_.cols, ideal_.rows);
    const int len = std::min(static_cast<int>(std::lround(std::abs(r.motion_px))), frame_.cols);
    const bool motion = len >= 2, optics = r.optics_sigma > 0.05;
    // OpenCV's kernel for 8-bit images and this sigma: cvRound(6 sigma + 1) | 1 taps.
    const int radius = optics ? blur_taps(r.optics_sigma) / 2 + 1 : 0;
    const auto grow = [](const cv::Rect& a, int dx, int dy) {
      return cv::Rect(a.x - dx, a.y - dy, a.width + 2 * dx, a.height + 2 * dy);
    };
    std::vector<cv::Rect> blurred, lens, ideal;
    for (const cv::Rect& o : out) {
      blurred.push_back(grow(o, motion ? len : 0, 0) & all);
      lens.push_back(grow(blurred.back(), radius, radius) & all);
      cv::Rect q = lens.back() + cv::Point(pad_, pad_);
      if (!map_x_.empty()) {
        // The ideal pixels the lens maps onto these: the map's extent, and the next pixel.
        double x0, x1, y0, y1;
        cv::minMaxLoc(map_x_(lens.back()), &x0, &x1);
        cv::minMaxLoc(map_y_(lens.back()), &y0, &y1);
        q = std::isfinite(x0 + x1 + y0 + y1)
                ? cv::Rect(cv::Point(static_cast<int>(std::floor(std::max(x0, -1.0))) - 1,
                                     static_cast<int>(std::floor(std::max(y0, -1.0))) - 1),
                           cv::Point(static_cast<int>(std::ceil(std::min(x1, 1e5))) + 2,
                                     static_cast<int>(std::ceil(std::min(y1, 1e5))) + 2))
                : canvas;
      }
      ideal.push_back(q & canvas);
    }
    draw_ideal(ideal);
    cv::Mat lensed = ideal_;
    if (!map_x_.empty()) {
      lensed = lens_;
      for (const cv::Rect& b : lens) {
        cv::Mat dst = lens_(b);
        cv::remap(ideal_, dst, map_x_(b), map_y_(b), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      }
    }
    // The box filter reads an ROI's neighbours in its parent image: its results are the whole's.
    cv::Mat sharp = lensed;
    if (optics) {
      sharp = blur_;
      if (kernel_sigma_ != r.optics_sigma) {
        kernel_ = blur_kernel(r.optics_sigma);
        kernel_sigma_ = r.optics_sigma;
      }
      // OpenCV's whole-image blur is the faster, and with up to 7 taps (sigma < 1) its pixels
      // are gaussian_blur's (VisionTracking.* compares them).
      const bool same = blur_taps(r.optics_sigma) <= 7;
      for (const cv::Rect& a : blurred) {
        if (a == all && same)
          cv::GaussianBlur(lensed, blur_, cv::Size(), r.optics_sigma);
        else
          gaussian_blur(lensed, blur_, a, kernel_, rows_, sums_);
      }
    }
    const int x0 = std::clamp(static_cast<int>(std::floor(r.occluder_x0)), 0, frame_.cols);
    const int x1 = std::clamp(static_cast<int>(std::ceil(r.occluder_x1)), 0, frame_.cols);
    for (const cv::Rect& o : out) {
      cv::Mat dst = frame_(o);
      if (motion)
        cv::blur(sharp(o), dst, cv::Size(len, 1));
      else
        sharp(o).copyTo(dst);
      const cv::Rect band = cv::Rect(x0, 0, x1 - x0, frame_.rows) & o;
      if (!band.empty()) frame_(band).setTo(cv::Scalar(kOccluder));
      if (r.brightness != 1.0) dst.convertTo(dst, CV_8U, r.brightness);
      if (r.noise > 0) {
        const cv::Rect at = o + noise_at_;
        cv::add(dst, noise_pos_(at), dst);
        cv::subtract(dst, noise_neg_(at), dst);
      }
    }
  }

  // The ideal (undistorted, padded) image over the rectangles `q`: the backdrop, then each
  // tile that meets one of them, warped whole into its bounding box.
  void draw_ideal(const std::vector<cv::Rect>& q) {
    const RenderSettings& r = r_;
    for (const cv::Rect& a : q) {
      if (backdrop_.empty()) {
        ideal_(a).setTo(cv::Scalar(kBackground));
        continue;
      }
      // A backdrop far behind the beacon: it turns with the camera (column c shows the
      // panorama's c - alpha fx) and does not shift with its position.
      const int period = backdrop_.cols;
      double o = std::fmod(-r.pan_px, static_cast<double>(period));
      if (!std::isfinite(o)) o = 0;
      int from = ((static_cast<int>(std::floor(o)) + a.x) % period + period) % period;
      for (int to = a.x; to < a.br().x;) {
        const int take = std::min(a.br().x - to, period - from);
        backdrop_(cv::Rect(from, a.y, take, a.height))
            .copyTo(ideal_(cv::Rect(to, a.y, take, a.height)));
        to += take;
        from = 0;
      }
    }
    const int n = tag_cells(s_.family);
    const float qz = kQuietCells * kTexCell - 0.5f, e = qz + static_cast<float>(n * kTexCell);
    const cv::Point2f tex[4] = {{qz, qz}, {e, qz}, {e, e}, {qz, e}};
    const cv::Rect canvas(0, 0, ideal_.cols, ideal_.rows);
    for (int i = 0; i < 3; ++i) {
      const TileView& t = r.tiles[i];
      if (!t.front) continue;
      cv::Point2f img[4];
      for (int c = 0; c < 4; ++c)
        img[c] = {static_cast<float>(t.corner[c][0] + pad_),
                  static_cast<float>(t.corner[c][1] + pad_)};
      const cv::Mat H = cv::getPerspectiveTransform(tex, img);
      // The tile's outline in the image, clipped: only that rectangle is warped.
      const float s = static_cast<float>(tile_[i].cols) - 0.5f;
      std::vector<cv::Point2f> outline = {{-0.5f, -0.5f}, {s, -0.5f}, {s, s}, {-0.5f, s}}, out;
      cv::perspectiveTransform(outline, out, H);
      cv::Rect box = cv::boundingRect(out) & canvas;
      box = box + cv::Size(2, 2) - cv::Point(1, 1);
      box &= canvas;
      if (box.empty() ||
          std::none_of(q.begin(), q.end(), [&](const cv::Rect& a) { return !(a & box).empty(); }))
        continue;
      // The whole box, in every drawing that meets it: the same pixels whatever the region.
      const cv::Mat shift = (cv::Mat_<double>(3, 3) << 1, 0, -box.x, 0, 1, -box.y, 0, 0, 1);
      cv::Mat roi = ideal_(box);
      cv::warpPerspective(tile_[i], roi, shift * H, roi.size(), cv::INTER_LINEAR,
                          cv::BORDER_TRANSPARENT);
    }
  }

  // The whole frame drawn, when it is not yet: for a whole-frame search, a recording, a view.
  void draw_whole() {
    if (!pending_ || whole_) return;
    draw({cv::Rect(0, 0, frame_.cols, frame_.rows)});
    whole_ = true;
  }

  bool read_frame() override {
    if (!cap_.isOpened()) throw std::runtime_error("no frame source is open");
    if (!cap_.read(raw_) || raw_.empty()) return false;
    if (raw_.cols != frame_.cols || raw_.rows != frame_.rows) {
      std::ostringstream os;
      os << source_ << ": frame is " << raw_.cols << "x" << raw_.rows << ", the calibration says "
         << frame_.cols << "x" << frame_.rows;
      throw std::runtime_error(os.str());
    }
    pending_ = false;  // the frame is the source's, whole
    if (raw_.channels() == 1)
      raw_.copyTo(frame_);
    else
      cv::cvtColor(raw_, frame_, raw_.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    return true;
  }

  Detection detect() override {
    const auto t0 = std::chrono::steady_clock::now();
    Detection d;
    const bool whole = !tracking_ || since_whole_ + 1 >= s_.full_frame_every;
    if (!whole) {
      // First each marker at its prediction: refined to its edges' fixed point and read as its
      // code (verify). Then the detector in the windows of those that were not. The corners do
      // not depend on where they start: refine_corners iterates them to the edges' fixed point,
      // in every path. Only what each step reads is drawn (when the frame is not drawn whole).
      const std::array<Prediction, 3> pred = predict();
      std::vector<cv::Rect> drawn;
      std::array<cv::Rect, 3> near{};
      for (int i = 0; i < 3; ++i) {
        near[i] = around(pred[i]);
        if (!near[i].empty()) drawn.push_back(near[i]);
      }
      if (pending_ && !whole_) draw(drawn);
      std::array<std::optional<Corners>, 3> verified;
      for (int i = 0; i < 3; ++i)
        if (!near[i].empty()) verified[i] = verify(i, pred[i]);
      const std::vector<Window> w = windows(pred, verified);
      std::vector<cv::Rect> rects;
      for (const Window& v : w) rects.push_back(v.r);
      if (pending_ && !whole_ && !rects.empty()) draw(rects);
      Found found;
      for (const Window& v : w) {
        // A marker whose edges refine_corners reads beyond its window is not counted: the window
        // saw too little of it.
        const cv::Rect& r = v.r;
        // In a window, no cluster smaller than the marker's side is its border: the border's
        // cluster has about 4 sides' worth of pixels (at decimation 2, on both sides of the edge).
        if (td_) td_->qtp.min_cluster_pixels = std::max(5, static_cast<int>(v.side));
        const std::size_t before = found.size();
        find(frame_(r), r.tl(), found);
        // The window less kReach on each side that is not the frame's edge.
        const int left = r.x > 0 ? kReach : 0, top = r.y > 0 ? kReach : 0;
        const int right = r.br().x < frame_.cols ? kReach : 0;
        const int bottom = r.br().y < frame_.rows ? kReach : 0;
        const cv::Rect2d inner(r.x + left, r.y + top, r.width - left - right,
                               r.height - top - bottom);
        const auto outside = [&](const std::pair<int, Corners>& f) {
          return std::any_of(f.second.begin(), f.second.end(), [&](const auto& c) {
            return !inner.contains(cv::Point2d(c[0], c[1]));
          });
        };
        found.erase(std::remove_if(found.begin() + static_cast<std::ptrdiff_t>(before), found.end(),
                                   outside),
                    found.end());
      }
      if (td_) td_->qtp.min_cluster_pixels = min_cluster_;  // the whole frame's
      d = assemble(found, verified);
      drawn.insert(drawn.end(), rects.begin(), rects.end());
      for (std::size_t i = 0; i < drawn.size(); ++i)
        d.window[i] = {drawn[i].x, drawn[i].y, drawn[i].width, drawn[i].height};
      d.tracked = std::all_of(d.found.begin(), d.found.end(), [](bool f) { return f; });
      d.windows = static_cast<int>(drawn.size());
      d.searched = static_cast<int>(w.size());
    }
    if (d.tracked) {
      ++since_whole_;
    } else {
      // Not tracking, due, or a marker not in its window: the whole frame. What was tried
      // first (its regions, verified markers, searched windows) is kept.
      const Detection tried = d;
      draw_whole();
      d = search_whole();
      d.windows += tried.windows;
      d.searched = tried.searched;
      d.verified = tried.verified;
      since_whole_ = 0;
    }
    const bool all = std::all_of(d.found.begin(), d.found.end(), [](bool f) { return f; });
    have_prev_ = all && tracking_;
    prev_ = last_;
    last_ = d.corners;
    tracking_ = all;
    d.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return d;
  }

  Detection detect_whole() override {
    const auto t0 = std::chrono::steady_clock::now();
    draw_whole();
    Found found;
    find(frame_, {0, 0}, found);
    Detection d = assemble(found);
    d.windows = 1;
    d.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return d;
  }

  void restart_tracking() override {
    tracking_ = have_prev_ = false;
    since_whole_ = 0;
  }

  const std::uint8_t* drawn() const override { return frame_.data; }
  const std::uint8_t* frame() override {
    draw_whole();
    return frame_.data;
  }
  const Intrinsics& camera() const override { return s_.camera; }

  void record_frame() override {
    if (!writer_.isOpened()) return;
    draw_whole();
    cv::cvtColor(frame_, bgr_, cv::COLOR_GRAY2BGR);
    writer_.write(bgr_);
    ++recorded_;
  }

  std::string finish_recording() override {
    if (!writer_.isOpened()) return {};
    writer_.release();
    // Read back: the container's frame count, and its last frame decoded.
    cv::VideoCapture back(record_path_, cv::CAP_FFMPEG);
    long readable = -1;
    if (back.isOpened()) {
      readable = static_cast<long>(back.get(cv::CAP_PROP_FRAME_COUNT));
      cv::Mat last;
      if (readable >= recorded_ && recorded_ > 0 &&
          !(back.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(recorded_ - 1)) &&
            back.read(last) && !last.empty()))
        readable = recorded_ - 1;
    }
    if (readable >= recorded_) return {};
    return "the recording " + record_path_ + " was not written whole (" +
           (readable < 0 ? std::string("it does not open")
                         : std::to_string(readable) + " of " + std::to_string(recorded_) +
                               " frames readable") +
           "; disk full?)";
  }

  void open_source(const std::string& source) {
    source_ = source;
    // A source that does not open is said once, by the caller: not OpenCV's warnings.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    const bool number = !source.empty() && std::all_of(source.begin(), source.end(), ::isdigit);
    // A camera through V4L2, a file through FFmpeg: not every back-end OpenCV can try (its
    // GStreamer probe of a file it cannot read leaks and prints pipeline errors).
    const bool ok = number ? cap_.open(std::stoi(source), cv::CAP_V4L2)
                    : source.rfind("/dev/video", 0) == 0 ? cap_.open(source, cv::CAP_V4L2)
                                                         : cap_.open(source, cv::CAP_FFMPEG);
    if (!ok || !cap_.isOpened())
      throw std::runtime_error("cannot open the video source '" + source +
                               "' (a device number, /dev/videoN or a video file)");
  }

  void record(const std::string& path, double fps) {
    const int fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
    if (!writer_.open(path, cv::CAP_OPENCV_MJPEG, fourcc, fps, frame_.size(), true))
      throw std::runtime_error("cannot open the video " + path + " for writing (an .avi file)");
    writer_.set(cv::VIDEOWRITER_PROP_QUALITY, 100);
    record_path_ = path;
    recorded_ = 0;
  }

 private:
  // A pixel of the frame from normalised camera coordinates, through the lens.
  std::array<double, 2> distort(double x, double y) const {
    const Intrinsics& k = s_.camera;
    const auto& d = k.dist;
    const double r2 = x * x + y * y, radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    const double xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
    const double yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
    return {k.cx + k.fx * xd, k.cy + k.fy * yd};
  }

  // The whole frame as detection searches it: the band of rows where the beacon can be first
  // (a cut-out, as the windows), the rest too when a marker is not found there.
  Detection search_whole() {
    if (!band_.empty()) {
      Found found;
      find(frame_(band_), band_.tl(), found);
      Detection d = assemble(found);
      d.windows = 1;
      if (std::all_of(d.found.begin(), d.found.end(), [](bool f) { return f; })) return d;
    }
    Found found;
    find(frame_, {0, 0}, found);
    Detection d = assemble(found);
    d.windows = band_.empty() ? 1 : 2;
    return d;
  }

  // The markers of the family in `img` (the frame or a cut-out of it at `at`), corners in the
  // frame's pixels.
  void find(const cv::Mat& img, cv::Point at, Found& found) {
    const std::size_t before = found.size();
    if (td_) {
      image_u8_t im{img.cols, img.rows, static_cast<int32_t>(img.step[0]), img.data};
      zarray_t* z = apriltag_detector_detect(td_, &im);
      for (int i = 0; i < zarray_size(z); ++i) {
        apriltag_detection_t* det = nullptr;
        zarray_get(z, i, &det);
        Corners c{};
        // The AprilTag library puts pixel centres at +0.5, OpenCV at integers.
        for (int k = 0; k < 4; ++k) c[k] = {det->p[k][0] - 0.5, det->p[k][1] - 0.5};
        found.emplace_back(det->id, c);
      }
      apriltag_detections_destroy(z);
    } else if (aruco_) {
      aruco_->detect(img, found);
    }
    for (std::size_t i = before; i < found.size(); ++i)
      for (auto& c : found[i].second) c = {c[0] + at.x, c[1] + at.y};
  }

  // Each tracked marker's corners predicted from the last two frames at constant image velocity
  // (the last detection plus ydot over one frame, per corner; no motion when the frame before
  // the last lacked a marker, have_prev_), with its last side and its corners' last motion [px]
  // (docs/vision.md, "Tracking").
  struct Prediction {
    Corners c{};
    double side = 0, speed = 0;
  };
  std::array<Prediction, 3> predict() const {
    std::array<Prediction, 3> p{};
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 4; ++k) {
        const auto& a = last_[i][k];
        const auto& b = last_[i][(k + 1) % 4];
        p[i].side = std::max(p[i].side, std::hypot(b[0] - a[0], b[1] - a[1]));
        double dx = 0, dy = 0;
        if (have_prev_) dx = a[0] - prev_[i][k][0], dy = a[1] - prev_[i][k][1];
        p[i].speed = std::max(p[i].speed, std::hypot(dx, dy));
        p[i].c[k] = {a[0] + dx, a[1] + dy};
      }
    return p;
  }

  // What verify reads of the frame for a marker predicted at `p`: the corners' bounding box and
  // what refine_corners may read round it (its corners move by kMaxMove at most, its profiles
  // reach 3 px across the edges), or the quiet zone's samples (half a cell outside the corners),
  // and the bilinear samples' next pixel. Empty when a corner is not kReach inside the frame.
  cv::Rect around(const Prediction& p) const {
    if (!inside(frame_, p.c, kReach + kMaxMove)) return {};
    const auto [x0, y0, x1, y1] = bounds(p.c);
    const double m = kMaxMove + std::max(3.0, 0.75 * p.side / tag_cells(s_.family)) + 2;
    const cv::Rect all(0, 0, frame_.cols, frame_.rows);
    return cv::Rect(cv::Point(static_cast<int>(std::floor(x0 - m)),
                              static_cast<int>(std::floor(y0 - m))),
                    cv::Point(static_cast<int>(std::ceil(x1 + m)) + 1,
                              static_cast<int>(std::ceil(y1 + m)) + 1)) &
           all;
  }

  // Marker i at its prediction, without the detector: the predicted corners refined to the
  // edges' fixed point, accepted only when they settled there (the last iteration moved them by
  // less than 1e-3 px, none ran kMaxMove away), are kReach inside the frame, make a quad like
  // the last frame's (like) and read as the marker's own code, every bit and the border
  // (reads_as). Otherwise nothing: the detector searches its window.
  std::optional<Corners> verify(int i, const Prediction& p) const {
    Corners c = p.c;
    const int n = tag_cells(s_.family);
    if (!refine_to_fixed_point(frame_, c, n)) return std::nullopt;
    if (!inside(frame_, c, kReach)) return std::nullopt;
    if (!like(c, last_[i])) return std::nullopt;
    if (!reads_as(frame_, c, td_ ? kAprilTagCorners : kArucoCorners, cells_[i], n))
      return std::nullopt;
    return c;
  }

  // The windows of the predicted markers not `verified` (docs/vision.md, "Tracking"): each one's
  // predicted corners' bounding box with a margin of 0.3 of the marker's last side (its quiet
  // zone is 0.25; the rest for growth when it nears) and at least one of the detector's
  // threshold tiles, twice its last motion (the prediction's uncertainty: its speed may double
  // or reverse in a frame) and 4 px. Its corner is aligned to the detector's grid (decimation
  // times its 4-pixel tiles). Windows that overlap are merged.
  struct Window {
    cv::Rect r;
    double side;  // the smallest marker's last side in it [px]
  };
  std::vector<Window> windows(const std::array<Prediction, 3>& pred,
                              const std::array<std::optional<Corners>, 3>& verified) const {
    const int align = td_ ? 4 * static_cast<int>(std::ceil(kDecimate)) : 1;
    const cv::Rect all(0, 0, frame_.cols, frame_.rows);
    std::vector<Window> w;
    for (int i = 0; i < 3; ++i) {
      if (verified[i]) continue;
      const auto [x0, y0, x1, y1] = bounds(pred[i].c);
      const double m = std::max(0.3 * pred[i].side, 1.0 * align) + 2 * pred[i].speed + 4;
      const auto lo = [&](double v) {
        return static_cast<int>(std::floor(std::clamp(v - m, -1.0, 1e5) / align)) * align;
      };
      const auto hi = [&](double v) {
        return static_cast<int>(std::ceil(std::clamp(v + m, -1.0, 1e5)));
      };
      const int a0 = lo(x0), b0 = lo(y0);
      w.push_back({cv::Rect(a0, b0, hi(x1) - a0, hi(y1) - b0) & all, pred[i].side});
    }
    std::erase_if(w, [](const Window& v) { return v.r.width < 8 || v.r.height < 8; });
    // Windows that overlap are searched as one: their union.
    for (bool merged = true; merged;) {
      merged = false;
      for (std::size_t i = 0; i < w.size() && !merged; ++i)
        for (std::size_t j = i + 1; j < w.size() && !merged; ++j)
          if (!(w[i].r & w[j].r).empty()) {
            w[i].r |= w[j].r;
            w[i].side = std::min(w[i].side, w[j].side);
            w.erase(w.begin() + static_cast<std::ptrdiff_t>(j));
            merged = true;
          }
    }
    return w;
  }

  // The markers `found` by the detector, their corners refined (refine_corners), and those
  // `verified` at their prediction (verify): which were found, their corners and centres. A
  // detector's hit of a verified marker's id is that marker when its centre is within
  // kSameMarker of the verified quad's (a window of another marker that saw it too), else a
  // second copy of the id.
  Detection assemble(const Found& found,
                     const std::array<std::optional<Corners>, 3>& verified = {}) const {
    constexpr double kSameMarker = 4;  // [px]
    Detection d;
    d.candidates = static_cast<int>(found.size());
    for (int i = 0; i < 3; ++i) {
      int hits = 0;
      std::array<double, 2> at{};  // a verified marker's centre
      if (verified[i]) {
        d.corners[i] = *verified[i];
        d.verified[i] = true;
        ++d.candidates;
        hits = 1;
        at = cross_point(d.corners[i]);
      }
      for (const auto& [id, c] : found) {
        if (id != s_.ids[i]) continue;
        if (!verified[i]) {
          ++hits;
          d.corners[i] = refine_corners(frame_, c, tag_cells(s_.family));
        } else if (const std::array<double, 2> o = cross_point(c);
                   !(std::hypot(o[0] - at[0], o[1] - at[1]) <= kSameMarker)) {
          ++hits;
        }
      }
      // The same id twice in one frame is no measurement: which one is the beacon's?
      d.found[i] = hits == 1;
      if (!d.found[i]) continue;
      d.centre_px[i] = verified[i] ? at : cross_point(d.corners[i]);
      std::array<std::array<double, 2>, 4> nc{};
      if (s_.camera.distorted()) {
        std::vector<cv::Point2d> in(4), out;
        for (int k = 0; k < 4; ++k) in[k] = {d.corners[i][k][0], d.corners[i][k][1]};
        cv::undistortPoints(in, out, K_, D_);
        for (int k = 0; k < 4; ++k) nc[k] = {out[k].x, out[k].y};
      } else {
        const Intrinsics& k = s_.camera;
        for (int c = 0; c < 4; ++c)
          nc[c] = {(d.corners[i][c][0] - k.cx) / k.fx, (d.corners[i][c][1] - k.cy) / k.fy};
      }
      d.centre_norm[i] = cross_point(nc);
    }
    return d;
  }

  EngineSetup s_;
  std::optional<ArucoDetector> aruco_;
  apriltag_family_t* family_ = nullptr;
  apriltag_detector_t* td_ = nullptr;
  cv::Mat K_, D_;
  std::array<cv::Mat, 3> tile_;
  std::array<std::vector<std::uint8_t>, 3> cells_;  // the markers' printed cells (tag_cells_of)
  // The frame's stages (draw): the ideal image (padded for the lens), through the lens, through
  // the optics' blur; the frame.
  cv::Mat ideal_, lens_, blur_, frame_;
  std::vector<std::uint16_t> kernel_;  // gaussian_blur's, for kernel_sigma_
  double kernel_sigma_ = -1;
  std::vector<std::uint16_t> rows_;  // gaussian_blur's scratch
  std::vector<std::uint32_t> sums_;
  cv::Mat blank_, noise_pos_, noise_neg_, map_x_, map_y_, raw_, bgr_, backdrop_;
  RenderSettings r_;      // the frame's, from render()
  cv::Point noise_at_;    // where the frame's noise is in the noise field
  bool pending_ = false;  // a synthetic frame to draw (render() called)
  bool whole_ = false;    // drawn whole
  int min_cluster_ = 5;   // the AprilTag library's least cluster for the whole frame (its own)
  // Tracking: the markers' corners in the last two frames, whether all three were found in
  // each, frames since the last whole one.
  std::array<Corners, 3> last_{}, prev_{};
  bool tracking_ = false, have_prev_ = false;
  int since_whole_ = 0;
  double noise_sigma_ = 0;  // of the noise field noise_pos_ - noise_neg_
  cv::Rect band_;           // the rows where the beacon can be (EngineSetup::band); empty: none
  int pad_ = 0;
  cv::VideoCapture cap_;
  cv::VideoWriter writer_;
  std::string record_path_;
  long recorded_ = 0;  // frames given to the recording
  std::string source_;
};

Intrinsics read_calibration(const std::string& path) {
  if (!std::ifstream(path)) throw std::runtime_error("cannot read the calibration file " + path);
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw std::runtime_error("not readable");
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not an OpenCV calibration file (YAML or XML): " +
                             std::string(e.what()).substr(0, 200));
  }
  const auto need = [&](const char* key) {
    const cv::FileNode n = fs[key];
    if (n.empty()) throw std::runtime_error(path + ": missing '" + key + "'");
    return n;
  };
  Intrinsics k;
  cv::Mat K, D;
  try {
    k.width = static_cast<int>(need("image_width"));
    k.height = static_cast<int>(need("image_height"));
    need("camera_matrix") >> K;
    need("distortion_coefficients") >> D;
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": malformed entry: " + std::string(e.what()).substr(0, 200));
  }
  if (K.rows != 3 || K.cols != 3) throw std::runtime_error(path + ": camera_matrix must be 3x3");
  if (D.total() != 4 && D.total() != 5 && D.total() != 8 && D.total() != 12 && D.total() != 14)
    throw std::runtime_error(path +
                             ": distortion_coefficients must have 4, 5, 8, 12 or 14 entries");
  K.convertTo(K, CV_64F);
  D = D.reshape(1, 1);
  D.convertTo(D, CV_64F);
  for (int i = 5; i < static_cast<int>(D.total()); ++i)
    if (D.at<double>(i) != 0)
      throw std::runtime_error(path + ": only k1, k2, p1, p2, k3 are supported (entry " +
                               std::to_string(i + 1) + " is not 0)");
  k.fx = K.at<double>(0, 0);
  k.fy = K.at<double>(1, 1);
  k.cx = K.at<double>(0, 2);
  k.cy = K.at<double>(1, 2);
  for (int i = 0; i < std::min<int>(5, static_cast<int>(D.total())); ++i)
    k.dist[i] = D.at<double>(i);
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!(k.width >= 16 && k.height >= 16 && k.width <= 8192 && k.height <= 8192))
    throw std::runtime_error(path + ": image_width and image_height must be 16..8192");
  if (!(k.fx > 0 && k.fy > 0 && finite(k.cx) && finite(k.cy)) ||
      !std::all_of(k.dist.begin(), k.dist.end(), finite))
    throw std::runtime_error(path + ": camera_matrix needs fx, fy > 0 and finite entries");
  return k;
}

// One page, the tags' black cells as filled rectangles, to scale (1 pt = 1/72 in).
void write_pdf(const std::string& path, const std::vector<cv::Mat>& cells, double cell_pt,
               const std::vector<cv::Point2d>& origin_pt, double w_pt, double h_pt) {
  std::ostringstream content;
  content << "0 g\n";
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (int r = 0; r < cells[i].rows; ++r)
      for (int c = 0; c < cells[i].cols; ++c)
        if (cells[i].at<std::uint8_t>(r, c) < 128)
          content << origin_pt[i].x + c * cell_pt << " "
                  << h_pt - origin_pt[i].y - (r + 1) * cell_pt << " " << cell_pt << " " << cell_pt
                  << " re f\n";
  const std::string stream = content.str();
  std::ostringstream pdf;
  std::vector<std::size_t> off;
  pdf << "%PDF-1.4\n";
  const auto obj = [&](const std::string& body) {
    off.push_back(static_cast<std::size_t>(pdf.tellp()));
    pdf << off.size() << " 0 obj\n" << body << "\nendobj\n";
  };
  obj("<< /Type /Catalog /Pages 2 0 R >>");
  obj("<< /Type /Pages /Kids [3 0 R] /Count 1 >>");
  std::ostringstream page;
  page << "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " << w_pt << " " << h_pt
       << "] /Contents 4 0 R >>";
  obj(page.str());
  obj("<< /Length " + std::to_string(stream.size()) + " >>\nstream\n" + stream + "endstream");
  const std::size_t xref = static_cast<std::size_t>(pdf.tellp());
  pdf << "xref\n0 " << off.size() + 1 << "\n0000000000 65535 f \n";
  for (std::size_t o : off) {
    char line[24];
    std::snprintf(line, sizeof line, "%010zu 00000 n \n", o);
    pdf << line;
  }
  pdf << "trailer\n<< /Size " << off.size() + 1 << " /Root 1 0 R >>\nstartxref\n"
      << xref << "\n%%EOF\n";
  std::ofstream f(path, std::ios::binary);
  f << pdf.str();
  if (!f.flush()) throw std::runtime_error("cannot write " + path);
}

void write_board(const std::string& path, const EngineSetup& s, double marker_size_m,
                 double half_spacing_m, double dpi) {
  const int n = tag_cells(s.family);
  const double cell_m = marker_size_m / n, tile_m = cell_m * (n + 2 * kQuietCells);
  const double board_w = 2 * half_spacing_m + tile_m, board_h = tile_m;
  std::vector<cv::Mat> cells;
  for (int id : s.ids) cells.push_back(tag_cells_image(s.family, id));
  const bool pdf = path.size() >= 4 && path.compare(path.size() - 4, 4, ".pdf") == 0;
  // The PNG's side is at most kMaxBoardPx: dpi 0 takes the most up to 300 that keeps to it.
  constexpr int kMaxBoardPx = 30000;
  const double fits = std::floor(kMaxBoardPx * 0.0254 / std::max(board_w, board_h));
  if (!pdf && dpi <= 0) dpi = std::min(300.0, fits);
  const double unit = pdf ? 72.0 / 0.0254 : dpi / 0.0254;  // points or pixels per metre
  std::vector<cv::Point2d> origin;
  for (int i = 0; i < 3; ++i)
    origin.emplace_back((board_w / 2 + (i - 1) * half_spacing_m - marker_size_m / 2) * unit,
                        (board_h - marker_size_m) / 2 * unit);
  if (pdf) return write_pdf(path, cells, cell_m * unit, origin, board_w * unit, board_h * unit);
  const int w = static_cast<int>(std::lround(board_w * unit)),
            h = static_cast<int>(std::lround(board_h * unit));
  if (w < 8 || h < 8 || w > kMaxBoardPx || h > kMaxBoardPx) {
    std::ostringstream os;
    os << "--dpi " << dpi << ": the board would be " << w << "x" << h << " pixels (at most "
       << kMaxBoardPx << " on a side, at least 8): choose at most " << fits
       << " dpi for this board, or a .pdf";
    throw std::invalid_argument(os.str());  // a bad option, found before anything is written
  }
  cv::Mat img(h, w, CV_8U, cv::Scalar(255));
  for (int i = 0; i < 3; ++i) {
    const int side = static_cast<int>(std::lround(marker_size_m * unit));
    cv::Mat tag;
    cv::resize(cells[i], tag, cv::Size(side, side), 0, 0, cv::INTER_NEAREST);
    const cv::Rect at(static_cast<int>(std::lround(origin[i].x)),
                      static_cast<int>(std::lround(origin[i].y)), side, side);
    tag.copyTo(img(at & cv::Rect(0, 0, w, h)));
  }
  // The print's scale, so that a printer can keep it.
  const std::vector<int> png = {cv::IMWRITE_PNG_COMPRESSION, 6};
  if (!cv::imwrite(path, img, png)) throw std::runtime_error("cannot write " + path);
}

void write_frame(const std::string& path, const CameraFrame& f) {
  if (f.pixels.size() != static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height))
    throw std::runtime_error("the camera frame has no image (its video ended)");
  const cv::Mat grey(f.height, f.width, CV_8U, const_cast<std::uint8_t*>(f.pixels.data()));
  cv::Mat img;
  cv::cvtColor(grey, img, cv::COLOR_GRAY2BGR);
  const cv::Scalar found(60, 200, 60), lost(40, 40, 230), text(255, 255, 255);
  for (int i = 0; i < 3; ++i) {
    const CameraMarker& m = f.markers[i];
    if (!m.found) continue;
    std::vector<cv::Point> poly;
    for (const auto& c : m.corners)
      poly.emplace_back(static_cast<int>(std::lround(c[0])), static_cast<int>(std::lround(c[1])));
    cv::polylines(img, poly, true, found, 2, cv::LINE_AA);
    const cv::Point at(static_cast<int>(m.centre[0]), static_cast<int>(m.centre[1]));
    cv::drawMarker(img, at, found, cv::MARKER_CROSS, 10, 1);
    char label[64];
    std::snprintf(label, sizeof label, "%d  y%d %+.4f", m.id, i + 1, m.y);
    // Labels above and below in turn, so that neighbours do not overlap.
    const int dy = i % 2 ? static_cast<int>(std::abs(m.corners[2][1] - at.y)) + 18
                         : -static_cast<int>(std::abs(at.y - m.corners[0][1])) - 8;
    cv::putText(img, label, at + cv::Point(-40, dy), cv::FONT_HERSHEY_SIMPLEX, 0.45, found, 1,
                cv::LINE_AA);
  }
  char status[96];
  std::snprintf(status, sizeof status, "%d/3 markers  %.2f ms%s", f.found, f.detect_ms,
                f.valid ? "" : "  LOST: safe command");
  cv::putText(img, status, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, f.valid ? text : lost, 1,
              cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

EngineApi make_api() {
  EngineApi a;
  a.make = [](const EngineSetup& s) -> std::unique_ptr<Engine> {
    return std::make_unique<CvEngine>(s);
  };
  a.open_source = [](Engine& e, const std::string& src) {
    static_cast<CvEngine&>(e).open_source(src);
  };
  a.record = [](Engine& e, const std::string& p, double fps) {
    static_cast<CvEngine&>(e).record(p, fps);
  };
  a.read_calibration = &read_calibration;
  a.write_board = &write_board;
  a.write_frame = &write_frame;
  a.tag_cells = &tag_cells_of;
  a.check_background = [](const std::string& path, int width, int height) {
    read_background(path, width, height);
  };
  return a;
}

}  // namespace

}  // namespace panservo::vision

extern "C" __attribute__((visibility("default"))) const panservo::vision::EngineApi*
panservo_vision_api() {
  static const panservo::vision::EngineApi api = panservo::vision::make_api();
  return &api;
}
