// The controls' widgets (widgets.hpp) in Dear ImGui.
#include "widgets.hpp"

#include <imgui.h>

#include <string>

namespace panservo::gui {

bool slider(const char* label, double* v, double lo, double hi, bool log, const char* fmt) {
  return ImGui::SliderScalar(label, ImGuiDataType_Double, v, &lo, &hi, fmt,
                             log ? ImGuiSliderFlags_Logarithmic : 0);
}

bool combo(const char* label, const ParamInfo& p, double* v,
           std::span<const std::string_view> labels) {
  bool changed = false;
  const std::size_t now = static_cast<std::size_t>(*v);
  if (ImGui::BeginCombo(label, std::string(labels[now]).c_str())) {
    for (std::size_t i = 0; i < p.choices.size(); ++i)
      if (ImGui::Selectable(std::string(labels[i]).c_str(), i == now)) {
        *v = static_cast<double>(i);
        changed = true;
      }
    ImGui::EndCombo();
  }
  return changed;
}
bool combo(const ParamInfo& p, double* v) {
  return combo(std::string(p.label).c_str(), p, v,
               p.choice_labels.empty() ? p.choices : p.choice_labels);
}

std::string tooltip(const ParamInfo& p) {
  // All from the parameter table: symbol (label), key, unit, the equation it enters, its help.
  std::string t(p.label.empty() ? p.key : p.label);
  if (!p.unit.empty()) t.append(" [").append(p.unit).append("]");
  if (!p.equation.empty()) t.append(", in ").append(p.equation);
  t.append("\n").append(p.key);
  if (!p.help.empty()) t.append(": ").append(p.help);
  return t;
}

bool control(const ParamInfo& p, double* v) {
  const bool changed = p.type == ParamType::choice ? combo(p, v)
                                                   : slider(std::string(p.label).c_str(), v,
                                                            p.slider.lo, p.slider.hi, p.slider.log);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tooltip(p).c_str());
  return changed;
}

void readout_text(const char* name, const char* text) {
  ImGui::TableNextRow();
  ImGui::TableNextColumn();
  ImGui::TextUnformatted(name);
  ImGui::TableNextColumn();
  ImGui::TextUnformatted(text);
}

void readout_row(const char* name, const char* fmt, double v) {
  ImGui::TableNextRow();
  ImGui::TableNextColumn();
  ImGui::TextUnformatted(name);
  ImGui::TableNextColumn();
  ImGui::Text(fmt, v);
}

}  // namespace panservo::gui
