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

bool SessionState::waiting_for_first_frame(int lane) const {
  const LaneView& l = lanes[static_cast<std::size_t>(lane)];
  return l.state.current.out.status != Status::ok &&
         l.state.current.t < l.scene.frames.latency - 1e-9;
}

}  // namespace panservo::gui
