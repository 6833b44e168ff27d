// The video encoder as a module of its own (libpanservo_video.so), loaded by FrameWriter only
// when a video is asked for: OpenCV's videoio pulls in some 200 shared libraries (codecs,
// GStreamer, GDAL through imgcodecs) that every other start of panservo would pay for.
#include <cstdint>
#include <cstdio>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "video_module.hpp"

namespace {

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
    auto* w = new cv::VideoWriter;
    if (!w->open(p, fourcc, fps, cv::Size(width, height), true)) {
      delete w;
      say(err, err_size,
          "cannot open the video " + p + " for writing (use .mp4 or .avi in a writable folder)");
      return nullptr;
    }
    return w;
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
    static_cast<cv::VideoWriter*>(video)->write(bgr);
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

void panservo_video_close(void* video) {
  auto* w = static_cast<cv::VideoWriter*>(video);
  try {
    w->release();
  } catch (const std::exception&) {
  }
  delete w;
}

}  // extern "C"
