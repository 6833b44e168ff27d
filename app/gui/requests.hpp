// What the UI asks of the simulation thread: named requests, applied between ticks in the
// order sent (SimThread::send). Each carries the values, not a closure.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "panservo/core/controller.hpp"
#include "panservo/core/types.hpp"

namespace panservo::gui {

namespace req {

// Every lane back to t = 0 from its start.
struct Reset {
  std::vector<BodyState> starts;  // one per lane
};
// The controller's gains and modes, one per lane.
struct SetController {
  std::vector<ControllerConfig> configs;
};
// The navigation function, one per lane; lane 1 takes upsilon2, the others keep theirs or, when
// `estimate_others`, estimate it again for their own NF.
struct SetNf {
  std::vector<NfParams> nf;
  double upsilon2 = 0;
  bool estimate_others = false;
};
// A live back-end parameter (parameter table key), every lane.
struct SetBackendParam {
  std::string key;
  double value = 0;
};
// A hand on lane 1's robot at a world point, or let go.
struct Shove {
  std::optional<Vec2> target;
};
// Lane 1's timeline to t (a replay).
struct Seek {
  double t = 0;
};
// A message the simulation thread leaves for the UI.
class SharedText {
 public:
  void set(std::string s) {
    std::lock_guard lock(m_);
    s_ = std::move(s);
  }
  std::string get() const {
    std::lock_guard lock(m_);
    return s_;
  }

 private:
  mutable std::mutex m_;
  std::string s_;
};

// Starts (path) or stops (empty path) recording lane 1's trace; a failure is left in *error.
struct RecordTrace {
  std::string path;
  std::shared_ptr<SharedText> error;
};

}  // namespace req

using Request = std::variant<req::Reset, req::SetController, req::SetNf, req::SetBackendParam,
                             req::Shove, req::Seek, req::RecordTrace>;

}  // namespace panservo::gui
