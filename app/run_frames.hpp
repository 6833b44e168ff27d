// A scene's run drawn with no display: the run is stepped on to each time asked for and the
// instant drawn into an offscreen framebuffer (panservo render, panservo check).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "panservo/app/session.hpp"
#include "panservo/core/runner.hpp"
#include "panservo/render/headless.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/render/snapshot.hpp"
#include "panservo/render/views.hpp"

namespace panservo {

class RunFrames {
 public:
  struct Options {
    int width = 1280, height = 720;
    std::string view = "all";  // a registered view (render/views.hpp) or "all"
    double t_end = 5;          // the plots' time axis and the trace's capacity [s]
  };
  // Makes the EGL context; throws render::HeadlessError when there is none.
  RunFrames(const Scene& scene, const Options& o);

  // Runs on to time t (never back) and draws that instant: RGBA8, top row first.
  void draw(double t, std::vector<std::uint8_t>& rgba);
  double time() { return session_.runner().time(); }
  const render::HeadlessContext& context() const { return ctx_; }

 private:
  render::HeadlessContext ctx_;
  Options o_;
  render::Framebuffer fb_;
  render::Renderer renderer_;
  Session session_;
  Trace trace_;
  render::Snapshot snap_;
  const render::View* view_;  // null: the "all" layout
  render::ViewOptions vo_;
};

// --view's help and check: a registered view (render/views.hpp) or "all".
std::string view_help();
CLI::Validator view_check();

// WIDTHxHEIGHT, each side from 64 to 8192 pixels; false when `s` is not that.
bool parse_frame_size(const std::string& s, int& w, int& h);

}  // namespace panservo
