// The controls' widgets (widgets.hpp) in Dear ImGui.
#include "widgets.hpp"

#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

namespace panservo::gui {

bool slider(const char* label, double* v, double lo, double hi, bool log, const char* fmt) {
  // A dragged slider applies as it moves; a typed value (Ctrl+click) waits for Enter or the
  // focus leaving, so no half-typed number ("2" of "2e6", "-" of "-5") is ever applied.
  static ImGuiID typed_id = 0;  // the slider being typed into, if any
  static double typed = 0;      // its value as typed so far
  double x = *v;
  const bool moved = ImGui::SliderScalar(label, ImGuiDataType_Double, &x, &lo, &hi, fmt,
                                         log ? ImGuiSliderFlags_Logarithmic : 0);
  const ImGuiID id = ImGui::GetItemID();
  if (ImGui::TempInputIsActive(id)) {
    if (typed_id != id) typed_id = id, typed = *v;
    if (moved) typed = x;
    return false;
  }
  if (typed_id == id) {  // the typing just ended: Enter, Tab or a click elsewhere
    typed_id = 0;
    if (moved) typed = x;
    if (typed == *v) return false;
    *v = typed;
    return true;
  }
  if (moved) *v = x;
  return moved;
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
  return combo(std::string(p.label).c_str(), p, v, p.labels());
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
  item_trace().item("param", p.key);
  if (ImGui::IsItemHovered()) {
    const std::string t = tooltip(p);
    ImGui::SetTooltip("%s", t.c_str());
    item_trace().tooltip(std::string(p.key), t);
  }
  return changed;
}

namespace {
bool g_escaped_before = false;  // Escape went down in the last frame
}  // namespace

bool shortcut(int key, bool repeat) {
  return !ImGui::GetIO().KeyCtrl && !typing_text() && ImGui::IsKeyPressed(key, repeat);
}

void typing_new_frame() {
  static bool now = false;
  g_escaped_before = now;
  now = ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false);
}

bool typing_text() {
  if (const ImGuiID id = ImGui::GetActiveID(); id != 0)
    return ImGui::GetInputTextState(id) != nullptr;
  // None active: between two fields after Tab (the next one takes the keyboard this frame),
  // unless Escape left the field.
  return ImGui::GetIO().WantTextInput && !g_escaped_before;
}

ItemTrace& item_trace() {
  static ItemTrace t;
  return t;
}

namespace {
void print_at(const std::string& name, const ImVec2& c) {
  const ImVec2 w = ImGui::GetMainViewport()->Pos;
  std::printf("gui: item %s at window pixel %.0f %.0f\n", name.c_str(), c.x - w.x, c.y - w.y);
  std::fflush(stdout);
}
}  // namespace

void ItemTrace::item(std::string_view kind, std::string_view id) {
  if (!on) return;
  const std::string name = std::string(kind) + ":" + std::string(id);
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  const ImVec2 wp = ImGui::GetWindowPos(), ws = ImGui::GetWindowSize();
  if (b.x > wp.x + ws.x + 0.5f || b.y > wp.y + ws.y + 0.5f) {
    if (clipped.insert(name).second) {
      std::printf("gui: clipped %s by %.0f px\n", name.c_str(),
                  std::max(b.x - wp.x - ws.x, b.y - wp.y - ws.y));
      std::fflush(stdout);
    }
  } else {
    clipped.erase(name);
  }
  if (!drawn.insert(name).second || seen.count(name)) return;
  print_at(name, {(a.x + b.x) / 2, (a.y + b.y) / 2});
}

void wrapped_text(std::string_view text) {
  const float width = std::max(40.0f, ImGui::GetContentRegionAvail().x);
  std::size_t start = 0;
  while (start < text.size()) {
    // The longest run of whole words that fits (one word at least); a newline ends a line.
    std::size_t end = start, next = start;
    for (std::size_t i = start; i <= text.size(); ++i) {
      if (i < text.size() && text[i] != ' ' && text[i] != '\n') continue;
      const std::string_view line = text.substr(start, i - start);
      if (end > start && ImGui::CalcTextSize(line.data(), line.data() + line.size()).x > width)
        break;
      end = i;
      next = i + 1;
      if (i < text.size() && text[i] == '\n') break;
    }
    const std::string_view line = text.substr(start, end - start);
    ImGui::TextUnformatted(line.data(), line.data() + line.size());
    start = next;
  }
}

void same_line_if_fits(const char* next_label) {
  const ImGuiStyle& st = ImGui::GetStyle();
  const float w = ImGui::CalcTextSize(next_label, nullptr, true).x + st.FramePadding.x * 2;
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  if (ImGui::GetItemRectMax().x + st.ItemSpacing.x + w <= right) ImGui::SameLine();
}

void ItemTrace::window(std::string_view title) {
  if (!on) return;
  const std::string name = "window:" + std::string(title);
  if (!drawn.insert(name).second || seen.count(name)) return;
  const ImVec2 p = ImGui::GetWindowPos(), s = ImGui::GetWindowSize();
  print_at(name, {p.x + s.x / 2, p.y + ImGui::GetFrameHeight() / 2});
}

void ItemTrace::tooltip(const std::string& key, const std::string& text) {
  if (!on || !tips.insert(key).second || tips_seen.count(key)) return;
  std::string one = text;
  for (char& c : one)
    if (c == '\n') c = ' ';
  std::printf("gui: tooltip %s: %s\n", key.c_str(), one.c_str());
  std::fflush(stdout);
}

void ItemTrace::value(std::string_view name, double v) {
  if (!on) return;
  std::printf("gui: value %.*s = %.17g\n", static_cast<int>(name.size()), name.data(), v);
  std::fflush(stdout);
  committed = name;
}

void ItemTrace::layout(const std::string& text) {
  if (!on) return;
  std::printf("gui: layout %s\n", text.c_str());
  std::fflush(stdout);
}

void ItemTrace::end_frame() {
  seen = std::exchange(drawn, {});
  tips_seen = std::exchange(tips, {});
  committed.clear();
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
