#include "panservo/render/image_compare.hpp"

#include <spng.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "panservo/render/frame_writer.hpp"

namespace panservo::render {

namespace {

// Pixels on an edge: |Sobel x| + |Sobel y| of the grey image above `level`, grown by one pixel
// so that a line moved by one pixel stays inside its own mask. A line of contrast c gives about
// 2c to 4c beside it, and moving it changes pixels by up to c: so a level of 1.5 x the
// threshold masks every line whose move could count.
cv::Mat edges(const cv::Mat& bgr, double level) {
  cv::Mat grey, gx, gy, mag, mask;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, gx, CV_16S, 1, 0);
  cv::Sobel(grey, gy, CV_16S, 0, 1);
  cv::convertScaleAbs(gx, gx);
  cv::convertScaleAbs(gy, gy);
  cv::add(gx, gy, mag, cv::noArray(), CV_16U);
  mask = mag > level;
  cv::dilate(mask, mask, cv::Mat());
  return mask;
}

}  // namespace

ImageComparison compare_images(const cv::Mat& expected, const cv::Mat& actual,
                               const ImageTolerance& tol) {
  CV_Assert(expected.type() == CV_8UC3 && actual.type() == CV_8UC3 &&
            expected.size() == actual.size());
  ImageComparison c;
  c.compared = static_cast<std::int64_t>(expected.total());
  c.exact = cv::norm(expected, actual, cv::NORM_INF) == 0;
  if (c.exact) {
    c.passed = true;
    return c;
  }
  cv::Mat d;
  cv::absdiff(expected, actual, d);
  c.diff = d.reshape(1, static_cast<int>(d.total())).clone();
  cv::reduce(c.diff, c.diff, 1, cv::REDUCE_MAX);
  c.diff = c.diff.reshape(1, expected.rows);

  const int b = std::max(tol.border, 0);
  if (b > 0 || tol.edge_mask) {
    c.ignored = cv::Mat(expected.size(), CV_8U, cv::Scalar(0));
    if (tol.edge_mask) {
      const double level = std::max(8.0, 1.5 * tol.threshold);
      c.ignored = edges(expected, level) | edges(actual, level);
    }
    if (b > 0) {
      const int bx = std::min(b, expected.cols), by = std::min(b, expected.rows);
      c.ignored.rowRange(0, by).setTo(255);
      c.ignored.rowRange(expected.rows - by, expected.rows).setTo(255);
      c.ignored.colRange(0, bx).setTo(255);
      c.ignored.colRange(expected.cols - bx, expected.cols).setTo(255);
    }
    c.compared -= cv::countNonZero(c.ignored);
  }
  cv::Mat over = c.diff > tol.threshold;
  cv::Mat counted = c.diff.clone();
  if (!c.ignored.empty()) {
    over.setTo(0, c.ignored);
    counted.setTo(0, c.ignored);
  }
  double max_diff = 0;
  cv::minMaxLoc(counted, nullptr, &max_diff);
  c.max_diff = static_cast<int>(max_diff);
  c.over = cv::countNonZero(over);
  c.share = c.compared > 0 ? static_cast<double>(c.over) / static_cast<double>(c.compared) : 0;
  c.passed = c.share <= tol.max_share;
  return c;
}

cv::Mat diff_image(const cv::Mat& expected, const ImageComparison& c, int threshold) {
  cv::Mat grey, out;
  cv::cvtColor(expected, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey / 4 + 180, out, cv::COLOR_GRAY2BGR);
  if (c.diff.empty()) return out;
  for (int y = 0; y < out.rows; ++y) {
    const std::uint8_t* d = c.diff.ptr<std::uint8_t>(y);
    const std::uint8_t* ig = c.ignored.empty() ? nullptr : c.ignored.ptr<std::uint8_t>(y);
    auto* px = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (d[x] == 0) continue;
      // Amplified eightfold: a one-level difference shows.
      const auto a = static_cast<std::uint8_t>(std::min(255, 96 + 8 * d[x]));
      if (ig && ig[x])
        px[x] = {a, 0, 0};
      else if (d[x] > threshold)
        px[x] = {0, 0, 255};
      else
        px[x] = {0, 0, a};
    }
  }
  return out;
}

std::uint64_t hash_bytes(const std::uint8_t* p, std::size_t n, std::uint64_t h) {
  constexpr std::uint64_t kPrime = 1099511628211ull;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * kPrime;
    h ^= h >> 29;
  }
  for (; i < n; ++i) h = (h ^ p[i]) * kPrime;
  return h;
}

std::uint64_t pixel_hash(const cv::Mat& image) {
  std::uint64_t h = kHashSeed;
  const std::size_t row = image.cols * image.elemSize();
  for (int y = 0; y < image.rows; ++y) h = hash_bytes(image.ptr<std::uint8_t>(y), row, h);
  return h;
}

std::uint64_t file_hash(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::uint64_t h = kHashSeed;
  std::vector<std::uint8_t> buf(1 << 16);
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), f.get())) > 0;)
    h = hash_bytes(buf.data(), n, h);  // chunks are multiples of 8 but the last
  if (std::ferror(f.get())) throw std::runtime_error("cannot read " + path);
  return h;
}

cv::Mat read_png_bgr(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(0), spng_ctx_free);
  spng_set_png_file(ctx.get(), f.get());
  spng_ihdr ihdr{};
  std::size_t size = 0;
  int err = spng_get_ihdr(ctx.get(), &ihdr);
  if (!err) err = spng_decoded_image_size(ctx.get(), SPNG_FMT_RGB8, &size);
  if (err) throw std::runtime_error(path + ": not a PNG image (" + spng_strerror(err) + ")");
  constexpr std::uint32_t kMaxSide = 16384;
  if (ihdr.width > kMaxSide || ihdr.height > kMaxSide)
    throw std::runtime_error(path + ": " + std::to_string(ihdr.width) + "x" +
                             std::to_string(ihdr.height) + " is larger than a frame can be");
  cv::Mat rgb(static_cast<int>(ihdr.height), static_cast<int>(ihdr.width), CV_8UC3);
  err = spng_decode_image(ctx.get(), rgb.data, size, SPNG_FMT_RGB8, 0);
  if (err) throw std::runtime_error(path + ": cannot decode (" + spng_strerror(err) + ")");
  cv::cvtColor(rgb, rgb, cv::COLOR_RGB2BGR);
  return rgb;
}

bool png_size(const std::string& path, int& width, int& height) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  std::uint8_t h[24];
  if (!f || std::fread(h, 1, sizeof h, f.get()) != sizeof h) return false;
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(kSignature, kSignature + 8, h) || !std::equal(h + 12, h + 16, "IHDR"))
    return false;
  const auto be32 = [](const std::uint8_t* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
  };
  const std::uint32_t w = be32(h + 16), hh = be32(h + 20);
  if (w == 0 || hh == 0 || w > 1u << 20 || hh > 1u << 20) return false;
  width = static_cast<int>(w);
  height = static_cast<int>(hh);
  return true;
}

void write_png_bgr(const std::string& path, const cv::Mat& bgr) {
  cv::Mat rgba;
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  write_png_rgb(path, rgba.data, rgba.cols, rgba.rows);
}

}  // namespace panservo::render
