#include "message_log.hpp"

#include <imgui.h>

#include <cstdio>
#include <utility>

namespace panservo::gui {

const char* MessageLog::level_name(Level l) {
  return l == Level::error     ? "error"
         : l == Level::warning ? "warning"
         : l == Level::done    ? "done"
                               : "info";
}

std::string MessageLog::format(const LogLine& l) {
  char head[64];
  std::snprintf(head, sizeof head, "[%7.2f s, sim %6.2f s] %-7s ", l.wall, l.sim_t,
                level_name(l.level));
  return head + l.text + (l.count > 1 ? " (x" + std::to_string(l.count) + ")" : "");
}

void MessageLog::notify(Level level, const std::string& text) {
  const double wall = ImGui::GetCurrentContext() ? ImGui::GetTime() : 0.0;
  if (!lines_.empty() && lines_.back().level == level && lines_.back().text == text &&
      wall - lines_.back().wall < kShownSeconds) {
    ++lines_.back().count;
    lines_.back().wall = wall;
    return;
  }
  LogLine line;
  line.wall = wall;
  line.sim_t = sim_t_;
  line.level = level;
  line.text = text;
  // Also on standard output, where scripted runs and tests read it.
  std::printf("gui: %s: %s\n", level_name(level), text.c_str());
  std::fflush(stdout);
  lines_.push_back(std::move(line));
}

void MessageLog::refuse(const std::string& why) {
  message_ = why;
  if (gesture_ && std::exchange(gesture_refused_, true)) return;
  notify(Level::error, why);
}

}  // namespace panservo::gui
