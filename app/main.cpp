// panservo: the visual servo controller of a legged robot with a panning camera.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "panservo/scene/keys.hpp"
#include "panservo/scene/scene.hpp"
#include "panservo/scene/trace.hpp"

namespace panservo {

namespace {

struct Entry {
  const char* name;
  const char* help;
  Subcommand::Setup setup;
};
std::vector<Entry>& commands() {
  static std::vector<Entry> list;
  return list;
}

}  // namespace

Subcommand::Subcommand(const char* name, const char* help, Setup setup) {
  commands().push_back({name, help, std::move(setup)});
}

}  // namespace panservo

int main(int argc, char** argv) {
  using namespace panservo;
  // Every key the code names is in its section's table (a renamed entry is caught here).
  if (const std::vector<std::string> bad = check_named_keys(); !bad.empty()) {
    for (const std::string& b : bad)
      std::fprintf(stderr, "panservo: internal error: %s\n", b.c_str());
    return kExitRuntime;
  }
  CLI::App app{
      "panservo: tune, render and run the visual servo controller of a legged robot with a "
      "panning camera.\nWith no subcommand it opens the GUI on the default scene, or renders it "
      "headless when there is no display."};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", "panservo " PANSERVO_VERSION);
  std::vector<std::pair<CLI::App*, std::function<int()>>> runs;
  for (const auto& c : commands()) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    runs.emplace_back(sub, c.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  try {
    for (auto& [sub, run] : runs)
      if (sub->parsed()) return run();
    // No subcommand: the main job on the default scene. With a display, the GUI; without
    // one, a short headless render; without either part built, the simulation.
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    const bool has_display = (display && *display) || (wayland && *wayland);
    for (const char* name : {has_display ? "gui" : "render", "render", "sim"})
      for (auto& [sub, run] : runs)
        if (sub->get_name() == name) {
          if (std::string_view(name) == "render")
            std::fprintf(stderr, "panservo: no display: rendering the default scene headless\n");
          return run();
        }
  } catch (const SceneError& e) {
    std::fprintf(stderr, "panservo: %s\n", e.what());
    return kExitUsage;
  } catch (const std::invalid_argument& e) {  // a bad option value found after parsing
    std::fprintf(stderr, "panservo: %s\n", e.what());
    return kExitUsage;
  } catch (const TraceError& e) {  // a trace to read (replay) that is missing or malformed
    std::fprintf(stderr, "panservo: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "panservo: error: %s\n", e.what());
    return kExitRuntime;
  }
  return kExitOk;
}
