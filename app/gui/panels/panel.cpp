#include "panel.hpp"

#include <algorithm>
#include <tuple>

namespace panservo::gui {

namespace {

std::vector<PanelInfo>& registry() {
  static std::vector<PanelInfo> r;
  return r;
}

}  // namespace

bool register_panel(const PanelInfo& info) {
  std::vector<PanelInfo>& r = registry();
  r.push_back(info);
  std::stable_sort(r.begin(), r.end(), [](const PanelInfo& a, const PanelInfo& b) {
    return std::tie(a.slot, a.order) < std::tie(b.slot, b.order);
  });
  return true;
}

std::span<const PanelInfo> panel_registry() {
  return registry();
}

double SessionState::drawn_time(int lane) const {
  const LaneView& l = lanes[static_cast<std::size_t>(lane)];
  if (lane != 0 || !no_robot()) return l.state.current.t;
  return l.snap.trace.empty() ? 0.0 : l.snap.trace.back().t;
}

bool SessionState::waiting_for_first_frame(int lane) const {
  const LaneView& l = lanes[static_cast<std::size_t>(lane)];
  return l.state.current.out.status != Status::ok &&
         l.state.current.t < l.scene.frames.latency - 1e-9;
}

}  // namespace panservo::gui
