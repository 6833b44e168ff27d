// The video encoder as a module of its own (libpanservo_video.so), loaded by FrameWriter only
// when a video is asked for: OpenCV's videoio pulls in some 200 shared libraries (codecs,
// GStreamer, GDAL through imgcodecs) that every other start of panservo would pay for.
#include <cstdint>
#include <cstdio>
#include <exception>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "video_module.hpp"

namespace {

// OpenCV's VideoWriter reports no write or close error: a full disk leaves a cut file behind
// without a word. So the module counts the frames it was given and, once the file is closed,
// reads it back (VideoCapture): a file that does not open, counts fewer frames or whose last
// frame does not decode was not written whole.
struct Video {
  cv::VideoWriter w;
  std::string path;
  long frames = 0;
};

void say(char* err, std::size_t n, const std::string& what) {
  if (err && n > 0) std::snprintf(err, n, "%s", what.c_str());
}

}  // namespace

extern "C" {

void* panservo_video_open(const char* path, double fps, int width, int height, char* err,
                          std::size_t err_size) {
  try {
    const std::string p(path);
    const bool avi = p.size() >= 4 && (p.compare(p.size() - 4, 4, ".avi") == 0 ||
                                       p.compare(p.size() - 4, 4, ".AVI") == 0);
    const int fourcc = avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                           : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    // A refusal is said once, by the caller: not OpenCV's log of every back-end it tried.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    auto* v = new Video;
    v->path = p;
    if (!v->w.open(p, fourcc, fps, cv::Size(width, height), true)) {
      delete v;
      say(err, err_size,
          "cannot open the video " + p + " for writing (use .mp4 or .avi in a writable folder)");
      return nullptr;
    }
    return v;
  } catch (const std::exception& e) {
    say(err, err_size, e.what());
    return nullptr;
  }
}

int panservo_video_write(void* video, const std::uint8_t* rgba, int width, int height) {
  try {
    const cv::Mat m(height, width, CV_8UC4, const_cast<std::uint8_t*>(rgba));
    cv::Mat bgr;
    cv::cvtColor(m, bgr, cv::COLOR_RGBA2BGR);
    auto* v = static_cast<Video*>(video);
    v->w.write(bgr);
    ++v->frames;
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

int panservo_video_close(void* video, char* err, std::size_t err_size) {
  auto* v = static_cast<Video*>(video);
  int rc = 0;
  try {
    v->w.release();
    cv::VideoCapture back(v->path);
    long frames = -1;
    if (back.isOpened()) {
      // The container's count, and its last frame decoded (a cut file may claim more).
      frames = static_cast<long>(back.get(cv::CAP_PROP_FRAME_COUNT));
      cv::Mat last;
      if (frames >= v->frames && v->frames > 0 &&
          !(back.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(v->frames - 1)) &&
            back.read(last) && !last.empty()))
        frames = v->frames - 1;
    }
    if (frames < v->frames) {
      say(err, err_size,
          "the video " + v->path + " was not written whole (" +
              (frames < 0 ? std::string("it does not open")
                          : std::to_string(frames) + " of " + std::to_string(v->frames) +
                                " frames readable") +
              "; disk full?)");
      rc = -1;
    }
  } catch (const std::exception& e) {
    say(err, err_size, "cannot finish the video " + v->path + ": " + e.what());
    rc = -1;
  }
  delete v;
  return rc;
}

}  // extern "C"
