// Frames against baselines (docs/regression.md): exact first (the same pixels), then a
// tolerance: a per-pixel channel threshold and the share of pixels allowed over it, optionally
// ignoring a border and anti-aliased edges (a Sobel edge mask of either image).
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

namespace panservo::render {

struct ImageTolerance {
  int threshold = 32;       // a pixel differs when a channel differs by more [levels]
  double max_share = 2e-4;  // the image differs when a larger share of its pixels do
  int border = 0;           // pixels ignored along each side
  bool edge_mask = false;   // ignore pixels on an edge of either image
};

struct ImageComparison {
  bool exact = false;         // the same pixels
  bool passed = false;        // exact, or within the tolerance
  std::int64_t over = 0;      // pixels over the threshold, of those compared
  std::int64_t compared = 0;  // pixels not ignored
  double share = 0;           // over / compared
  int max_diff = 0;           // the largest channel difference of a compared pixel [levels]
  cv::Mat diff;               // CV_8U: the largest channel difference per pixel
  cv::Mat ignored;            // CV_8U: 255 where ignored (border, edges); empty when none
};

// `expected` and `actual`: 8-bit BGR images of one size (the caller checks the size).
ImageComparison compare_images(const cv::Mat& expected, const cv::Mat& actual,
                               const ImageTolerance& tol);

// The diff picture: the baseline faded to light grey, every difference amplified in red
// (pixels over the threshold pure red), ignored differences in blue.
cv::Mat diff_image(const cv::Mat& expected, const ImageComparison& c, int threshold);

// 64-bit hashes (FNV-1a over 8-byte words, each step folded): of bytes, of an image's pixel
// bytes row by row, of a file's bytes (throws std::runtime_error naming it).
inline constexpr std::uint64_t kHashSeed = 1469598103934665603ull;
std::uint64_t hash_bytes(const std::uint8_t* p, std::size_t n, std::uint64_t h = kHashSeed);
std::uint64_t pixel_hash(const cv::Mat& image);
std::uint64_t file_hash(const std::string& path);

// PNG files through libspng, as 8-bit BGR; throw std::runtime_error naming the path.
cv::Mat read_png_bgr(const std::string& path);
// A PNG's size from its header; false when the file is missing or not a PNG.
bool png_size(const std::string& path, int& width, int& height);
void write_png_bgr(const std::string& path, const cv::Mat& bgr);

}  // namespace panservo::render
