// Shared by the renderer tests: a headless context per process and scenes run to a time.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "panservo/app/session.hpp"
#include "panservo/render/headless.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/render/views.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo::render::testing {

// One EGL context and Renderer per test process.
inline Renderer& renderer() {
  static HeadlessContext ctx;
  static Renderer r;
  return r;
}

// docs/model.md's closed-loop example on the ideal plant (tests/scenes/model_example.toml).
inline Scene reference_scene(const std::vector<std::string>& overrides = {}) {
  return load_scene_file(PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml", overrides);
}

// The scene's run to time t as the views see it.
inline Snapshot run_to(const Scene& scene, double t) {
  Session session(scene);
  Trace trace(static_cast<std::size_t>(t / scene.sim.sample_every) + 16);
  session.runner().add_sink(&trace);
  while (session.runner().time() < t - 1e-9) session.runner().step();
  Snapshot s = snapshot_of(scene, session.backend(), session.controller());
  s.t_end = scene.sim.duration;
  copy_trace(trace, s);
  capture_current(session.backend(), session.controller(), s);
  return s;
}

// Draws with `draw(renderer)` between begin_frame and end_frame into a fresh w x h
// framebuffer, and reads it back.
template <class F>
cv::Mat draw_frame(int w, int h, F draw) {
  Renderer& rd = renderer();
  Framebuffer fb(w, h);
  rd.begin_frame(w, h);
  draw(rd);
  rd.end_frame();
  return fb.read_bgr();
}

}  // namespace panservo::render::testing
