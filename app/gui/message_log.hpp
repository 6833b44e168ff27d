// The session's messages: every line in the Log window and on standard output, warnings and
// errors as notifications, and the last refusal in the status bar until dismissed
// (panels/status_panel.cpp draws them).
#pragma once

#include <string>
#include <vector>

namespace panservo::gui {

// How much a message matters. `done` confirms work the user asked for (a file written): shown
// on screen like a warning.
enum class Level { info, done, warning, error };

struct LogLine {
  double wall = 0;   // ImGui's clock [s]
  double sim_t = 0;  // lane 1's simulated time then [s]
  Level level = Level::info;
  std::string text;
  int count = 1;  // the same message this many times in a row (coalesced)
};

class MessageLog {
 public:
  static constexpr double kShownSeconds = 6.0;  // how long a notification stays up

  // A message: into the log and on standard output; the same one again while the last is still
  // shown adds to its count.
  void notify(Level level, const std::string& text);
  // A refusal or error: the status bar's message, and an error notification. During a gesture
  // (a drag) only the first is told, not one per motion.
  void refuse(const std::string& why);
  void refuse_if(const std::string& why) {  // when not empty
    if (!why.empty()) refuse(why);
  }
  void begin_gesture() { gesture_ = true, gesture_refused_ = false; }
  void end_gesture() { gesture_ = false; }

  const std::string& message() const { return message_; }
  void dismiss() { message_.clear(); }
  const std::vector<LogLine>& lines() const { return lines_; }
  // Lane 1's simulated time, stamped on the lines that follow.
  void set_sim_time(double t) { sim_t_ = t; }

  static const char* level_name(Level l);
  static std::string format(const LogLine& l);  // "[wall s, sim t s] level text (xN)"

 private:
  std::vector<LogLine> lines_;
  std::string message_;
  double sim_t_ = 0;
  bool gesture_ = false, gesture_refused_ = false;
};

}  // namespace panservo::gui
