#include "panservo/render/frame_writer.hpp"

#include <dlfcn.h>
#include <spng.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "panservo/scene/locate.hpp"

namespace panservo::render {

void write_png_rgb(const std::string& path, const std::uint8_t* rgba, int width, int height,
                   int compression_level) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<std::uint8_t> rgb(n * 3);
  for (std::size_t i = 0; i < n; ++i) {
    rgb[3 * i] = rgba[4 * i];
    rgb[3 * i + 1] = rgba[4 * i + 1];
    rgb[3 * i + 2] = rgba[4 * i + 2];
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path);
  spng_ctx* ctx = spng_ctx_new(SPNG_CTX_ENCODER);
  spng_set_png_file(ctx, f);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(width);
  ihdr.height = static_cast<std::uint32_t>(height);
  ihdr.bit_depth = 8;
  ihdr.color_type = SPNG_COLOR_TYPE_TRUECOLOR;
  spng_set_ihdr(ctx, &ihdr);
  // No filtering and fast deflate: about 5 ms for 1280x720 here (docs/rendering.md).
  spng_set_option(ctx, SPNG_FILTER_CHOICE, SPNG_DISABLE_FILTERING);
  spng_set_option(ctx, SPNG_IMG_COMPRESSION_LEVEL, compression_level);
  const int err =
      spng_encode_image(ctx, rgb.data(), rgb.size(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE);
  spng_ctx_free(ctx);
  const bool closed = std::fclose(f) == 0;
  if (err) throw std::runtime_error("cannot encode " + path + ": " + spng_strerror(err));
  if (!closed) throw std::runtime_error("cannot write " + path + " (disk full?)");
}

// The video module (video_module.cpp), loaded on first use: installed or in the build tree
// (locate.hpp), or where PANSERVO_VIDEO_MODULE says.
struct FrameWriter::Video {
  void* (*open)(const char*, double, int, int, char*, std::size_t) = nullptr;
  int (*write)(void*, const std::uint8_t*, int, int) = nullptr;
  int (*close)(void*, char*, std::size_t) = nullptr;
  void* writer = nullptr;
};

FrameWriter::FrameWriter(const Options& o) : o_(o) {
  if (!o_.video.empty()) {
    const std::string path =
        panservo::module_path("libpanservo_video.so", "PANSERVO_VIDEO_MODULE").string();
    void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib)
      throw std::runtime_error(panservo::module_error("video output", path, dlerror(),
                                                      "panservo_video", "PANSERVO_WITH_RENDER"));
    auto v = std::make_unique<Video>();
    v->open = reinterpret_cast<decltype(v->open)>(dlsym(lib, "panservo_video_open"));
    v->write = reinterpret_cast<decltype(v->write)>(dlsym(lib, "panservo_video_write"));
    v->close = reinterpret_cast<decltype(v->close)>(dlsym(lib, "panservo_video_close"));
    if (!v->open || !v->write || !v->close)
      throw std::runtime_error(path + " is not panservo's video module");
    char err[512] = "";
    v->writer = v->open(o_.video.c_str(), o_.fps, o_.width, o_.height, err, sizeof err);
    if (!v->writer) throw std::runtime_error(err);
    video_ = v.release();
    video_thread_ = std::thread([this] { video_worker(); });
  }
  if (!o_.dir.empty()) {
    int n = o_.threads;
    if (n <= 0) n = std::clamp(static_cast<int>(std::thread::hardware_concurrency()) - 1, 1, 4);
    for (int i = 0; i < n; ++i) workers_.emplace_back([this] { png_worker(); });
  }
}

FrameWriter::~FrameWriter() {
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  cv_work_.notify_all();
  cv_space_.notify_all();
  for (std::thread& t : workers_) t.join();
  if (video_thread_.joinable()) video_thread_.join();
  if (video_) video_->close(video_->writer, nullptr, 0);
  delete video_;
}

void FrameWriter::close() {
  finish();
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  cv_work_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  if (video_thread_.joinable()) video_thread_.join();
  if (!video_) return;
  char err[512] = "";
  const int rc = video_->close(video_->writer, err, sizeof err);
  delete video_;
  video_ = nullptr;
  if (rc != 0) throw std::runtime_error(err);
}

std::string FrameWriter::png_path(int index) const {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d.png", index);
  return (std::filesystem::path(o_.dir) / name).string();
}

void FrameWriter::rethrow() {
  if (error_) throw std::runtime_error(*error_);
}

void FrameWriter::submit(int index, std::vector<std::uint8_t> rgba) {
  std::unique_lock<std::mutex> lk(m_);
  cv_space_.wait(lk, [&] {
    return error_ || (static_cast<int>(png_q_.size() + video_q_.size()) < o_.queue_frames);
  });
  rethrow();
  if (video_ && !o_.dir.empty()) {
    video_q_.push_back({index, rgba});
    png_q_.push_back({index, std::move(rgba)});
  } else if (video_) {
    video_q_.push_back({index, std::move(rgba)});
  } else if (!o_.dir.empty()) {
    png_q_.push_back({index, std::move(rgba)});
  }
  lk.unlock();
  cv_work_.notify_all();
}

void FrameWriter::finish() {
  std::unique_lock<std::mutex> lk(m_);
  cv_space_.wait(lk, [&] { return error_ || (png_q_.empty() && video_q_.empty() && busy_ == 0); });
  rethrow();
}

void FrameWriter::png_worker() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lk(m_);
      cv_work_.wait(lk, [&] { return stop_ || !png_q_.empty(); });
      if (png_q_.empty()) return;
      job = std::move(png_q_.front());
      png_q_.pop_front();
      ++busy_;
    }
    std::optional<std::string> err;
    try {
      write_png_rgb(png_path(job.index), job.rgba.data(), o_.width, o_.height,
                    o_.compression_level);
    } catch (const std::exception& e) {
      err = e.what();
    }
    {
      std::lock_guard<std::mutex> lk(m_);
      --busy_;
      if (err && !error_) error_ = err;
    }
    cv_space_.notify_all();
  }
}

void FrameWriter::video_worker() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lk(m_);
      cv_work_.wait(lk, [&] { return stop_ || !video_q_.empty(); });
      if (video_q_.empty()) return;
      job = std::move(video_q_.front());
      video_q_.pop_front();
      ++busy_;
    }
    const int rc = video_->write(video_->writer, job.rgba.data(), o_.width, o_.height);
    {
      std::lock_guard<std::mutex> lk(m_);
      --busy_;
      if (rc != 0 && !error_) error_ = "cannot write a frame to the video " + o_.video;
    }
    cv_space_.notify_all();
  }
}

void ensure_writable_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) throw std::runtime_error("the output folder name is empty");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw std::runtime_error(dir + " exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the folder " + dir + ": " + ec.message());
  const fs::path probe = fs::path(dir) / ".panservo-write-test";
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) throw std::runtime_error("the folder " + dir + " is not writable");
  std::fclose(f);
  fs::remove(probe, ec);
}

}  // namespace panservo::render
