// An OpenGL 3.3 core context with no display (EGL: device platform, then surfaceless Mesa) and
// offscreen framebuffers to draw into and read back. Used by `panservo render`, the image
// tests, and the GUI's headless frame test.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace panservo::render {

// No EGL display, no 3.3 core context, or an incomplete framebuffer.
class HeadlessError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class HeadlessContext {
 public:
  // Creates the context and makes it current on this thread. Tries the EGL device platform
  // first, then EGL_PLATFORM_SURFACELESS_MESA; the environment variable
  // PANSERVO_EGL_PLATFORM=device|surfaceless picks one. Throws HeadlessError.
  HeadlessContext();
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  void make_current();
  std::string renderer() const;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string version() const;   // GL_VERSION
  std::string platform() const;  // "device" or "surfaceless"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// An offscreen colour target (RGBA8), optionally multisampled (resolved on read).
class Framebuffer {
 public:
  // Needs a current context. Throws HeadlessError on a bad size or an incomplete framebuffer.
  Framebuffer(int width, int height, int samples = 0);
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  // Binds it for drawing and sets the viewport to the whole target.
  void bind();
  int width() const { return w_; }
  int height() const { return h_; }
  // Pixels, top row first, RGBA8 (width * height * 4 bytes).
  void read_rgba(std::vector<std::uint8_t>& out);
  // Pixels as an 8-bit BGR cv::Mat (OpenCV's order), top row first.
  cv::Mat read_bgr();

 private:
  int w_, h_, samples_;
  unsigned fbo_ = 0, color_ = 0, resolve_fbo_ = 0, resolve_color_ = 0;
};

// Waits until the current context has finished drawing (glFinish), for timing.
void gl_finish();

// The largest framebuffer side this context allows.
int max_framebuffer_size();

// Converts read_rgba's buffer to BGR (cv::Mat, copy).
cv::Mat rgba_to_bgr(const std::vector<std::uint8_t>& rgba, int width, int height);

}  // namespace panservo::render
