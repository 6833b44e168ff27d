// Writes rendered frames: PNG files encoded on worker threads (libspng, no filtering, fast
// deflate) and optionally a video (OpenCV VideoWriter) on a thread of its own.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace panservo::render {

// Encodes an RGBA8 image (top row first) as an RGB PNG; throws std::runtime_error naming path.
void write_png_rgb(const std::string& path, const std::uint8_t* rgba, int width, int height,
                   int compression_level = 1);

class FrameWriter {
 public:
  struct Options {
    std::string dir;            // PNG folder; empty: no PNGs
    std::string video;          // video file (.mp4: mp4v, .avi: MJPG); empty: none
    double fps = 30;            // the video's frame rate
    int width = 0, height = 0;  // frame size
    int threads = 0;            // PNG encoders; 0: from the number of cores
    int queue_frames = 8;       // frames waiting before submit() blocks
    int compression_level = 1;  // deflate, 0-9
  };
  // Opens the video when asked; throws std::runtime_error when it cannot.
  explicit FrameWriter(const Options& o);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // The PNG path of frame `index`: DIR/frame_00042.png.
  std::string png_path(int index) const;
  // Queues one frame (RGBA8, top row first); blocks while the queue is full. Rethrows the
  // first error a worker met.
  void submit(int index, std::vector<std::uint8_t> rgba);
  // Waits for every queued frame; rethrows the first error a worker met.
  void finish();
  // Waits for every queued frame, then closes the video and checks it holds every frame
  // (docs/rendering.md); throws std::runtime_error naming what failed. Submit nothing after.
  void close();

 private:
  struct Job {
    int index;
    std::vector<std::uint8_t> rgba;
  };
  void png_worker();
  void video_worker();
  void rethrow();

  Options o_;
  std::mutex m_;
  std::condition_variable cv_work_, cv_space_;
  std::deque<Job> png_q_, video_q_;
  int busy_ = 0;
  bool stop_ = false;
  std::optional<std::string> error_;
  std::vector<std::thread> workers_;
  std::thread video_thread_;
  struct Video;
  Video* video_ = nullptr;
};

// Checks that `dir` exists or can be made and that a file can be written in it; throws
// std::runtime_error saying why not.
void ensure_writable_dir(const std::string& dir);

}  // namespace panservo::render
