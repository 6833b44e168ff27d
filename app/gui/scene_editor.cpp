#include "scene_editor.hpp"

#include <cmath>

#include "panservo/scene/keys.hpp"
#include "panservo/scene/section.hpp"

namespace panservo::gui {

SceneEditor::SceneEditor(Scene& base, std::vector<LaneView>& lanes, SimThread& sim, double upsilon2,
                         Hooks hooks)
    : base_(base), lanes_(lanes), sim_(sim), upsilon2_(upsilon2), hooks_(std::move(hooks)) {}

std::string SceneEditor::set(std::string_view key, double v, bool settled) {
  if (!std::isfinite(v)) return std::string(key) + " = " + std::to_string(v) + ": must be finite";
  if (key == keys::kGoalAlpha.key) {  // with the rest of the goal, checked to lie in V
    Vec3 z = lanes_[0].scene.nf.z_goal;
    z[2] = v;
    return set_goal(z, settled);
  }
  const auto ref = find_param(key);
  if (!ref || !ref->info().live()) return "Unknown parameter " + std::string(key);
  const ParamInfo& p = ref->info();
  if (const std::string why = p.check(v); !why.empty()) return std::string(key) + ": " + why;
  if (ref->section->name() != "core") {  // a back-end's (terrain friction, disturbance)
    for (LaneView& l : lanes_) (void)panservo::set_param(l.scene, key, v);
    sim_.send(req::SetBackendParam{std::string(key), v});
    hooks_.changed();
    return {};
  }
  const bool own = p.type == ParamType::choice;
  for (std::size_t i = 0; i < lanes_.size(); ++i)
    if (i == 0 || !own) (void)panservo::set_param(lanes_[i].scene, key, v);
  if (p.affects & kAffectsNf)
    nf_changed(settled);
  else
    controller_changed();
  return {};
}

std::string SceneEditor::set_lane(int lane, std::string_view key, double v) {
  const Param<SceneConfig>* p = find_core_param(key);
  if (!p || p->info.type != ParamType::choice) return "Unknown parameter " + std::string(key);
  if (const std::string why = p->info.check(v); !why.empty()) return std::string(key) + ": " + why;
  (void)panservo::set_param(lanes_[static_cast<std::size_t>(lane)].scene, key, v);
  if (p->info.affects & kAffectsNf)
    nf_changed(true);
  else
    controller_changed();
  return {};
}

std::string SceneEditor::set_goal(const Vec3& z, bool settled) {
  if (!z.allFinite() || !in_visible_set(lanes_[0].scene.sensor, z))
    return "The goal would be outside the visible set; not applied.";
  for (LaneView& l : lanes_) l.scene.nf.z_goal = z;
  nf_changed(settled);
  return {};
}

std::string SceneEditor::set_start(const BodyState& x) {
  if (!in_visible_set(lanes_[0].scene.sensor, x.z()))
    return "That start is outside the visible set: not applied.";
  for (LaneView& l : lanes_) l.scene.initial = x;
  base_.initial = x;
  reset();
  return {};
}

void SceneEditor::shove(const std::optional<Vec2>& target) {
  sim_.send(req::Shove{target});
}

Scene SceneEditor::edited_base() const {
  Scene s = base_;
  const Scene& l = lanes_[0].scene;
  s.nf = l.nf;
  s.controller = l.controller;
  s.initial = l.initial;
  return s;
}

void SceneEditor::restart(Scene base, bool reframe) {
  restart_ = Restart{std::move(base), reframe};
}

void SceneEditor::reset() {
  std::vector<BodyState> starts;
  for (const LaneView& l : lanes_) starts.push_back(l.scene.initial);
  sim_.send(req::Reset{starts});
  hooks_.changed();
}

void SceneEditor::controller_changed() {
  std::vector<ControllerConfig> cfg;
  for (const LaneView& l : lanes_) cfg.push_back(l.scene.controller);
  sim_.send(req::SetController{cfg});
  hooks_.controller();
  hooks_.changed();
}

// While a slider or the goal moves the old Upsilon2 stays (it only scales eta's display);
// when the change settles it is estimated again (about 50 ms).
void SceneEditor::nf_changed(bool settled) {
  if (settled) upsilon2_ = estimate_upsilon2(lanes_[0].scene.sensor, lanes_[0].scene.nf);
  std::vector<NfParams> nf;
  for (const LaneView& l : lanes_) nf.push_back(l.scene.nf);
  sim_.send(req::SetNf{nf, upsilon2_, settled && lanes_.size() > 1});
  hooks_.changed();
}

}  // namespace panservo::gui
