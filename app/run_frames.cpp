#include "run_frames.hpp"

#include <cmath>
#include <regex>

namespace panservo {

RunFrames::RunFrames(const Scene& scene, const Options& o)
    : o_(o),
      fb_(o.width, o.height),
      session_(scene),
      trace_(static_cast<std::size_t>(std::ceil(o.t_end / scene.sim.sample_every)) + 16),
      view_(o.view == "all" ? nullptr : &render::view_named(o.view)) {
  session_.runner().add_sink(&trace_);
  snap_ = render::snapshot_of(scene, session_.backend(), session_.controller());
  snap_.t_end = o.t_end;
  const render::Rect full{0, 0, static_cast<double>(o.width), static_cast<double>(o.height)};
  // The task view framed on its tile of the "all" layout with no camera (as before a camera
  // view existed, so frames stay the same), or on the whole frame when drawn alone.
  const render::View& task = render::view_for<render::TaskViewOptions>();
  vo_.get<render::TaskViewOptions>().view = render::default_view(
      view_ ? full : render::tile_of(render::layout_all(full, render::Snapshot{}), task), snap_);
}

void RunFrames::draw(double t, std::vector<std::uint8_t>& rgba) {
  Runner& runner = session_.runner();
  while (runner.time() < t - 1e-9) runner.step();
  render::copy_trace(trace_, snap_);
  // The instant drawn is the plant's state now, with the controller's view of it.
  render::capture_current(session_.backend(), session_.controller(), snap_);
  const render::Rect full{0, 0, static_cast<double>(o_.width), static_cast<double>(o_.height)};
  fb_.bind();
  renderer_.begin_frame(o_.width, o_.height);
  if (view_)
    view_->draw(renderer_, full, snap_, vo_);
  else
    render::draw_all(renderer_, full, snap_, vo_);
  renderer_.end_frame();
  fb_.read_rgba(rgba);
}

std::string view_help() {
  std::string s = "What to draw:";
  for (const render::View* v : render::views())
    s += "\n  " + std::string(v->name()) + ": " + std::string(v->description());
  return s + "\n  all: the registered views tiled (the camera only with a camera)";
}

CLI::Validator view_check() {
  std::string choices;
  for (const render::View* v : render::views()) choices += std::string(v->name()) + ",";
  choices += "all";
  return CLI::Validator(
      [](std::string& name) {
        if (name == "all" || render::find_view(name)) return std::string();
        return "unknown view '" + name + "': the known views are " + render::view_names() +
               ", or all (those tiled)";
      },
      "{" + choices + "}");
}

bool parse_frame_size(const std::string& s, int& w, int& h) {
  constexpr int kMinSide = 64, kMaxSide = 8192;
  static const std::regex re(R"(^\s*(\d{1,5})\s*[xX]\s*(\d{1,5})\s*$)");
  std::smatch m;
  if (!std::regex_match(s, m, re)) return false;
  w = std::stoi(m[1]);
  h = std::stoi(m[2]);
  return w >= kMinSide && h >= kMinSide && w <= kMaxSide && h <= kMaxSide;
}

}  // namespace panservo
