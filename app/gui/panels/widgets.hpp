// The controls' widgets: a parameter's slider or combo, and a readout table's row.
#pragma once

#include <set>
#include <span>
#include <string>
#include <string_view>

#include "panservo/core/params.hpp"

namespace panservo::gui {

bool slider(const char* label, double* v, double lo, double hi, bool log, const char* fmt = "%.4g");
// A choice of the parameter table, by its labels.
bool combo(const char* label, const ParamInfo& p, double* v,
           std::span<const std::string_view> labels);
bool combo(const ParamInfo& p, double* v);
// A table entry's tooltip: its label, unit, equation, key and help (the parameter table's).
std::string tooltip(const ParamInfo& p);
// The control of a live table entry: a slider or a combo. Returns true when it changed *v.
bool control(const ParamInfo& p, double* v);
// Where the widgets a test drives with real X input (xdotool) are: once enabled (the script's
// `where items`), each named item prints `gui: item NAME at window pixel X Y` (its centre, in
// window coordinates) the first frame it is drawn after not being drawn, and a parameter's
// tooltip prints `gui: tooltip KEY: TEXT` when it opens.
struct ItemTrace {
  bool on = false;
  std::set<std::string> drawn, seen;  // this frame's, and the last frame's
  std::set<std::string> tips, tips_seen;
  std::set<std::string> clipped;  // named items now cut by their window's edge
  // After the item (ImGui's last item), named kind:name; nothing is built unless on. An item
  // that its window's edge cuts prints `gui: clipped NAME` once, when it becomes so.
  void item(std::string_view kind, std::string_view name);
  void window(std::string_view title);  // inside a window: its title bar's centre
  void tooltip(const std::string& key, const std::string& text);
  // A value committed: "gui: value NAME = V" (a field whose typing ended, a parameter applied).
  void value(std::string_view name, double v);
  std::string committed;  // the last value committed this frame
  // The window's columns when they change: "gui: layout W H controls X0 X1 task X0 X1 ...".
  void layout(const std::string& text);
  void end_frame();
};
ItemTrace& item_trace();

// A text field has the keyboard now (the shortcuts wait): one is active, or Tab is moving the
// keyboard to the next. Unlike io.WantTextInput, decided at the end of the previous frame, it
// is false at once after Escape or a click has left the field, so the next key acts.
bool typing_text();
// Called at the start of each frame, before typing_text.
void typing_new_frame();
// A one-key shortcut went down (again, while held, when `repeat`): not while a text field has
// the keyboard, nor with Ctrl held (Ctrl+S saves; it does not also step).
bool shortcut(int key, bool repeat = false);

// Text wrapped to the region's width at spaces only, so a number ("0.981") is never cut in two
// (ImGui's own wrap also breaks after a full stop).
void wrapped_text(std::string_view text);
// Keeps the next item on this line when an item of that label's width still fits in the
// window; else it goes on the next line.
void same_line_if_fits(const char* next_label);

// One row of a two-column readout table: name, then v printed with fmt.
void readout_row(const char* name, const char* fmt, double v);
// The same with a text in the second column.
void readout_text(const char* name, const char* text);

}  // namespace panservo::gui
