#include "sweep_panel.hpp"

#include <GLFW/glfw3.h>  // key codes (Dear ImGui 1.86 indexes KeysDown by them)
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "../scene_editor.hpp"
#include "panservo/app/basin.hpp"
#include "panservo/core/nav.hpp"
#include "panservo/core/sensor.hpp"
#include "panservo/render/charts.hpp"
#include "panservo/scene/keys.hpp"
#include "panservo/scene/section.hpp"
#include "widgets.hpp"

namespace panservo::gui {

namespace {

struct Metric {
  const char* name;
  const char* unit;
  bool unit_range;  // the colour map spans [0, 1]; else the cells' own range
};
constexpr Metric kMetrics[] = {{"success_rate", "", true},
                               {"lost_rate", "", true},
                               {"settling_median", "s", false},
                               {"worst final_error", "m", false},
                               {"mean effort", "", false}};
constexpr int kMetricCount = sizeof kMetrics / sizeof kMetrics[0];

struct BasinGrid {
  const char* name;
  int nx, ny;
};
constexpr BasinGrid kBasinGrids[] = {{"13x10", 13, 10}, {"25x19", 25, 19}, {"41x31", 41, 31}};

std::string num(double v, const char* fmt = "%.4g") {
  char b[48];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// Every key a sweep takes as a grid axis (parse_grid_axis): the table's numbers and choices of
// the sections the scene has.
std::vector<std::string> sweep_keys(const Scene& s) {
  std::vector<std::string> keys;
  for (const ParamRef& p : all_params()) {
    const ParamInfo& i = p.info();
    if (!i.scalar()) continue;
    const std::string section(p.section->name());
    if (section != "core" && section != "terrain" && !s.sections.count(section)) continue;
    keys.emplace_back(i.key);
  }
  return keys;
}

// A key's value as the heatmap and the tooltips print it (a choice by its name).
std::string value_text(const std::string& key, double v) {
  if (const auto ref = find_param(key); ref && ref->info().type == ParamType::choice) {
    const auto& c = ref->info().choices;
    const auto i = static_cast<std::size_t>(v);
    if (v >= 0 && i < c.size()) return std::string(c[i]);
  }
  return num(v);
}

// The axis's defaults when its key is chosen: the slider's range, else about the value.
void axis_defaults(SweepAxisUi& a, const std::string& key, const Scene& s) {
  const auto ref = find_param(key);
  if (!ref) return;
  const ParamInfo& i = ref->info();
  const double v = get_param(s, key).value_or(i.def);
  a.log = i.slider.log;
  if (i.slider.hi > i.slider.lo) {
    a.lo = i.slider.lo;
    a.hi = i.slider.hi;
  } else if (v > 0) {
    a.lo = v / 2;
    a.hi = v * 2;
  } else {
    a.lo = v - 1;
    a.hi = v + 1;
  }
  a.n = i.type == ParamType::choice ? static_cast<int>(i.choices.size()) : 5;
}

// The grid spec of an axis, as panservo sweep --grid takes it.
std::string axis_spec(const SweepAxisUi& a, const std::string& key) {
  const auto ref = find_param(key);
  if (ref && ref->info().type == ParamType::choice) {
    std::string s = key + "=";
    for (std::size_t k = 0; k < ref->info().choices.size(); ++k)
      s += (k ? "," : "") + std::string(ref->info().choices[k]);
    return s;
  }
  return key + "=" + num(a.lo, "%.10g") + ":" + num(a.hi, "%.10g") + ":" + std::to_string(a.n) +
         (a.log ? ":log" : "");
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

double metric_of(const SweepCell& c, int metric) {
  if (c.runs == 0) return NAN;
  switch (metric) {
    case 0:
      return static_cast<double>(c.converged) / c.runs;
    case 1:
      return static_cast<double>(c.lost) / c.runs;
    case 2:
      return c.settling_median;
    case 3:
      return c.worst_error;
    default:
      return c.mean_effort;
  }
}

// The parameters a basin map depends on: the whole scene but the start (write_scene's text).
std::string basin_signature(const Scene& s) {
  Scene c = s;
  c.initial = BodyState{};
  return scene_identity(c);
}

// "k0 3 k1 2 ...": the real gains of the controller, as the overlay's label names them.
std::string gains_text(const Scene& s) {
  std::string out;
  for (const Param<SceneConfig>& p : core_params()) {
    if (!p.info.live() || p.info.group() != "controller" || p.info.type == ParamType::choice)
      continue;
    out += (out.empty() ? "" : " ") + std::string(p.info.name()) + " " + num(p.get(s));
  }
  return out;
}

ImU32 colour_of(double t) {
  const render::Rgb c = render::chart_colour(std::clamp(t, 0.0, 1.0));
  return IM_COL32(static_cast<int>(c.r * 255), static_cast<int>(c.g * 255),
                  static_cast<int>(c.b * 255), 255);
}

// The colour map's range of a metric: [0, 1] for a rate, else the cells' own.
void metric_range(const std::vector<SweepCell>& cells, int metric, double* lo, double* hi) {
  if (kMetrics[metric].unit_range) return;
  *lo = INFINITY;
  *hi = -INFINITY;
  for (const SweepCell& cell : cells)
    if (const double v = metric_of(cell, metric); std::isfinite(v)) {
      *lo = std::min(*lo, v);
      *hi = std::max(*hi, v);
    }
  if (!(*lo <= *hi)) *lo = 0, *hi = 1;
  if (*hi - *lo < 1e-12) *hi = *lo + 1;
}

// Tick labels: axis 1's values below, axis 2's on the left (o: the map's top-left corner).
void axis_ticks(ImDrawList* dl, const std::vector<GridAxis>& axes, const ImVec2& o, float w,
                float h, int nx, int ny) {
  const float cw = w / static_cast<float>(nx), ch = h / static_cast<float>(ny);
  const ImU32 text = ImGui::GetColorU32(ImGuiCol_Text);
  const int xstep = std::max(1, static_cast<int>(std::ceil(52.0f / cw)));
  for (int ix = 0; ix < nx; ix += xstep) {
    const std::string l = value_text(axes[0].key, axes[0].values[static_cast<std::size_t>(ix)]);
    const ImVec2 ts = ImGui::CalcTextSize(l.c_str());
    dl->AddText({o.x + (ix + 0.5f) * cw - ts.x / 2, o.y + h + 2}, text, l.c_str());
  }
  const std::string xk = axes[0].key;
  dl->AddText({o.x + w / 2 - ImGui::CalcTextSize(xk.c_str()).x / 2, o.y + h + 20}, text,
              xk.c_str());
  if (axes.size() > 1) {
    const int ystep = std::max(1, static_cast<int>(std::ceil(16.0f / ch)));
    for (int iy = 0; iy < ny; iy += ystep) {
      const std::string l = value_text(axes[1].key, axes[1].values[static_cast<std::size_t>(iy)]);
      const ImVec2 ts = ImGui::CalcTextSize(l.c_str());
      dl->AddText({o.x - ts.x - 4, o.y + (ny - 1 - iy + 0.5f) * ch - ts.y / 2}, text, l.c_str());
    }
  }
}

// A heatmap cell's values and figures, under the pointer.
void cell_tooltip(const SweepCell& hc) {
  ImGui::BeginTooltip();
  for (const auto& [key, v] : hc.values)
    ImGui::Text("%s = %s", key.c_str(), value_text(key, v).c_str());
  ImGui::Separator();
  ImGui::Text("runs %d (%d distinct), converged %d", hc.runs, hc.distinct, hc.converged);
  if (hc.distinct < hc.runs) ImGui::TextDisabled("the seed changes nothing here: runs repeat");
  if (hc.distinct < static_cast<int>(kFewRuns))
    ImGui::TextDisabled("marked: fewer than %d distinct runs", static_cast<int>(kFewRuns));
  ImGui::Text("success_rate %.3f", metric_of(hc, 0));
  ImGui::Text("lost_rate %.3f", metric_of(hc, 1));
  ImGui::Text("settling_median %.3g s", hc.settling_median);
  ImGui::Text("worst final_error %.3g m", hc.worst_error);
  ImGui::Text("mean effort %.3g", hc.mean_effort);
  ImGui::TextDisabled("click: load these values and the worst run");
  ImGui::EndTooltip();
}

}  // namespace

PANSERVO_PANEL(SweepPanel, SweepPanel::kName, Slot::window, 50, nullptr, false);

void SweepPanel::keys(PanelContext& c) {
  if (shortcut(GLFW_KEY_B)) set_basin(c, !u_.basin_on);
}

bool SweepPanel::set_metric(const std::string& name, MessageLog& log) {
  for (int i = 0; i < kMetricCount; ++i)
    if (std::string(kMetrics[i].name).find(name) != std::string::npos) {
      u_.metric = i;
      return true;
    }
  log.refuse("No sweep metric " + name);
  return false;
}

bool SweepPanel::run(PanelContext& c, const std::vector<std::string>& axes, int starts, int seeds,
                     int seed) {
  SweepUi& u = u_;
  u.error.clear();
  const Scene& s = c.now.lanes[0].scene;
  if (u.keys.empty()) u.keys = sweep_keys(s);
  if (axes.empty() || axes.size() > 2) {
    u.error = "A sweep of the panel has one or two keys.";
    c.log.refuse(u.error);
    return false;
  }
  std::vector<GridAxis> grid;
  try {
    for (const std::string& a : axes) grid.push_back(parse_grid_axis(a));
    (void)grid_cell_count(grid, 100000);
  } catch (const std::exception& e) {
    u.error = e.what();
    c.log.refuse(u.error);
    return false;
  }
  // The panel's fields show the sweep that runs.
  u.axis[1].key = -1;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    SweepAxisUi& a = u.axis[k];
    const auto it = std::find(u.keys.begin(), u.keys.end(), grid[k].key);
    a.key = it == u.keys.end() ? -1 : static_cast<int>(it - u.keys.begin());
    a.n = static_cast<int>(grid[k].values.size());
    a.lo = grid[k].values.front();
    a.hi = grid[k].values.back();
    a.log =
        grid[k].spec.size() > 4 && grid[k].spec.compare(grid[k].spec.size() - 4, 4, ":log") == 0;
  }
  SweepSpec spec;
  spec.axes = std::move(grid);
  spec.starts = std::max(0, starts);
  spec.seeds = std::max(1, seeds);
  spec.seed = static_cast<std::uint64_t>(std::max(0, seed));
  // As panservo sweep's defaults: the same runs as `panservo sweep --grid ...` of this scene.
  spec.max_phi = 0.9;
  spec.tolerance = 0.05;
  spec.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::uint64_t runs = grid_cell_count(spec.axes) *
                             static_cast<std::uint64_t>(std::max(spec.starts, 1) * spec.seeds);
  if (runs > 200000) {
    u.error = std::to_string(runs) +
              " runs are more than the panel runs (200000): use panservo "
              "sweep (docs/sweeps.md).";
    c.log.refuse(u.error);
    return false;
  }
  u.starts = spec.starts;
  u.seeds = spec.seeds;
  u.seed = static_cast<int>(spec.seed);
  u.job.start(s, spec);
  std::printf("gui: sweep started: %llu runs\n", static_cast<unsigned long long>(runs));
  std::fflush(stdout);
  return true;
}

// A finished sweep: its runs reduced per cell.
void SweepPanel::poll_sweep(MessageLog& log) {
  SweepUi& u = u_;
  std::optional<SweepJob::Result> r = u.job.take();
  if (!r) return;
  if (!r->error.empty()) {
    u.error = r->error;
    log.refuse("The sweep did not run: " + r->error);
    return;
  }
  u.result = std::move(r);
  const SweepJob::Result& res = *u.result;
  const std::vector<GridAxis>& axes = res.spec.axes;
  u.nx = static_cast<int>(axes[0].values.size());
  u.ny = axes.size() > 1 ? static_cast<int>(axes[1].values.size()) : 1;
  u.cells.assign(static_cast<std::size_t>(u.nx * u.ny), SweepCell{});
  u.selected = -1;
  u.loaded.clear();
  std::vector<std::vector<double>> settling(u.cells.size());
  std::vector<std::vector<const RunMetrics*>> by_cell(u.cells.size());
  for (std::size_t c = 0; c < u.cells.size(); ++c) u.cells[c].values = grid_cell(axes, c);
  for (std::size_t k = 0; k < res.runs.size(); ++k) {
    const RunMetrics& m = res.runs[k];
    SweepCell& c = u.cells[static_cast<std::size_t>(m.cell)];
    ++c.runs;
    by_cell[m.cell].push_back(&m);
    c.converged += m.converged;
    c.lost += m.landmark_lost > 0;
    if (m.converged) settling[m.cell].push_back(m.settling_time);
    c.mean_effort += m.effort;
    // The worst run: the largest final error (NaN counts as the worst).
    const double e = std::isnan(m.final_error) ? INFINITY : m.final_error;
    if (c.worst < 0 || e > c.worst_error) {
      c.worst = static_cast<int>(k);
      c.worst_error = e;
    }
  }
  for (std::size_t c = 0; c < u.cells.size(); ++c) {
    SweepCell& cell = u.cells[c];
    cell.settling_median = median(settling[c]);
    cell.distinct = static_cast<int>(distinct_runs(by_cell[c]));
    cell.mean_effort = cell.runs ? cell.mean_effort / cell.runs : NAN;
    if (cell.runs == 0) cell.worst_error = NAN;
  }
  std::printf("gui: sweep %s: %zu runs over %zu cells in %.2f s\n",
              res.cancelled ? "cancelled" : "done", res.runs.size(), u.cells.size(), res.seconds);
  std::fflush(stdout);
}

bool SweepPanel::cell_centre(int ix, int iy, float* x, float* y) const {
  const SweepUi& u = u_;
  if (!u.heat_drawn || ix < 0 || iy < 0 || ix >= u.nx || iy >= u.ny) return false;
  *x = u.heat_x + (static_cast<float>(ix) + 0.5f) * u.cell_w;
  *y = u.heat_y + (static_cast<float>(u.ny - 1 - iy) + 0.5f) * u.cell_h;
  return true;
}

void SweepPanel::load_cell(PanelContext& c, long cell) {
  SweepUi& u = u_;
  const Scene& now = c.now.lanes[0].scene;
  if (!u.result || cell < 0 || cell >= static_cast<long>(u.cells.size())) return;
  const SweepJob::Result& res = *u.result;
  const SweepCell& sc = u.cells[static_cast<std::size_t>(cell)];
  // The sweep ran on the scene as it was then: its gains first (they may have moved since),
  // then the cell's values, each through the path its slider uses.
  std::vector<std::pair<std::string, double>> values;
  for (const Param<SceneConfig>& p : core_params()) {
    if (!p.info.live() || !p.info.scalar()) continue;
    const auto was = get_param(res.base, p.info.key), is = get_param(now, p.info.key);
    if (was && is && *was != *is) values.emplace_back(std::string(p.info.key), *was);
  }
  if (res.base.nf.z_goal != now.nf.z_goal)
    c.log.refuse_if(c.editor.set_goal(res.base.nf.z_goal, true));
  values.insert(values.end(), sc.values.begin(), sc.values.end());
  std::vector<std::pair<std::string, double>> not_live;
  std::string text;
  for (const auto& [key, v] : values) {
    const auto ref = find_param(key);
    if (ref && ref->info().live())
      c.log.refuse_if(c.editor.set(key, v));
    else
      not_live.emplace_back(key, v);
  }
  for (const auto& [key, v] : sc.values)
    text += (text.empty() ? "" : ", ") + key + " = " + value_text(key, v);
  u.selected = cell;
  // Its worst run into the views: the simulation restarts from that run's start and seed (a
  // simulation only: a robot or a recording has neither).
  if (sc.worst >= 0 && c.now.simulated()) {
    const RunMetrics& m = res.runs[static_cast<std::size_t>(sc.worst)];
    Scene base = c.now.lanes[0].scene;
    for (const auto& [key, v] : not_live) c.log.refuse_if(panservo::set_param(base, key, v));
    base.initial = res.sweep->start(m.start);
    base.sim.seed = m.seed;
    c.editor.restart(std::move(base), true);  // framed on the run loaded (its start)
    text += "; the views: its worst run (start " + std::to_string(m.start) + ", seed " +
            std::to_string(m.seed) + ", final error " + num(m.final_error) + " m)";
  }
  u.loaded = text;
  std::printf("gui: loaded sweep cell %ld: %s\n", cell, text.c_str());
  std::fflush(stdout);
}

void SweepPanel::draw(PanelContext& c) {
  SweepUi& u = u_;
  poll_sweep(c.log);
  u.heat_drawn = false;
  if (!u.open) return;
  const Scene& s = c.now.lanes[0].scene;
  if (u.keys.empty()) {
    u.keys = sweep_keys(s);
    for (int k = 0; k < 2; ++k) {
      const std::string_view want = (k == 0 ? keys::kK0 : keys::kK1).key;
      const auto it = std::find(u.keys.begin(), u.keys.end(), want);
      if (it == u.keys.end()) continue;
      u.axis[k].key = static_cast<int>(it - u.keys.begin());
      axis_defaults(u.axis[k], *it, s);
    }
  }
  const ImGuiIO& io = ImGui::GetIO();
  // At first over the plots (the task view stays in sight); it moves and resizes.
  const float top = ImGui::GetFrameHeight() + c.cols.image_h;
  ImGui::SetNextWindowPos({io.DisplaySize.x - c.cols.right, top}, ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize({c.cols.right, std::max(300.0f, io.DisplaySize.y - top)},
                           ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(1.0f);
  if (!ImGui::Begin("Sweep", &u.open)) {
    ImGui::End();
    return;
  }
  const bool busy = u.job.busy();
  ImGui::BeginDisabled(busy);
  for (int k = 0; k < 2; ++k) {
    ImGui::PushID(k);
    SweepAxisUi& a = u.axis[k];
    ImGui::AlignTextToFramePadding();
    ImGui::TextUnformatted(k == 0 ? "x" : "y");
    ImGui::SameLine();
    const char* shown = a.key >= 0 ? u.keys[static_cast<std::size_t>(a.key)].c_str() : "(none)";
    ImGui::SetNextItemWidth(170);
    if (ImGui::BeginCombo("##key", shown)) {
      if (k == 1 && ImGui::Selectable("(none)", a.key < 0)) a.key = -1;
      for (int i = 0; i < static_cast<int>(u.keys.size()); ++i)
        if (ImGui::Selectable(u.keys[static_cast<std::size_t>(i)].c_str(), a.key == i)) {
          a.key = i;
          axis_defaults(a, u.keys[static_cast<std::size_t>(i)], s);
        }
      ImGui::EndCombo();
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(k == 0 ? "The first key: the heatmap's columns"
                               : "The second key: the heatmap's rows (or none)");
    if (a.key >= 0) {
      const auto ref = find_param(u.keys[static_cast<std::size_t>(a.key)]);
      ImGui::SameLine();
      if (ref && ref->info().type == ParamType::choice) {
        ImGui::TextDisabled("every choice");
      } else {
        ImGui::SetNextItemWidth(64);
        ImGui::InputDouble("##lo", &a.lo, 0, 0, "%.4g");
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("LO");
        ImGui::SameLine();
        ImGui::TextUnformatted("..");
        ImGui::SameLine();
        ImGui::SetNextItemWidth(64);
        ImGui::InputDouble("##hi", &a.hi, 0, 0, "%.4g");
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("HI");
        ImGui::SameLine();
        ImGui::SetNextItemWidth(36);
        ImGui::InputInt("N", &a.n, 0);
        a.n = std::clamp(a.n, 1, 100);
        ImGui::SameLine();
        ImGui::Checkbox("log", &a.log);
      }
    }
    ImGui::PopID();
  }
  ImGui::SetNextItemWidth(50);
  ImGui::InputInt("starts", &u.starts, 0);
  item_trace().item("field", "starts");
  if (ImGui::IsItemDeactivatedAfterEdit()) item_trace().value("starts", u.starts);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Random starts per cell (0: the scene's own start), as panservo sweep's");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(50);
  ImGui::InputInt("seeds", &u.seeds, 0);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("seed", &u.seed, 0);
  u.starts = std::clamp(u.starts, 0, 10000);
  u.seeds = std::clamp(u.seeds, 1, 10000);
  u.seed = std::max(u.seed, 0);
  ImGui::EndDisabled();

  if (!busy) {
    if (ImGui::Button("Run")) {
      std::vector<std::string> axes;
      for (const SweepAxisUi& a : u.axis)
        if (a.key >= 0) axes.push_back(axis_spec(a, u.keys[static_cast<std::size_t>(a.key)]));
      run(c, axes, u.starts, u.seeds, u.seed);
    }
  } else {
    if (ImGui::Button(u.job.cancelling() ? "Cancelling..." : "Cancel")) cancel();
    ImGui::SameLine();
    const double total = static_cast<double>(std::max<std::uint64_t>(1, u.job.total()));
    const std::string over = std::to_string(u.job.done()) + " / " +
                             (u.job.total() ? std::to_string(u.job.total()) : "?") + " runs";
    ImGui::ProgressBar(static_cast<float>(u.job.done() / total), {-1, 0}, over.c_str());
  }
  if (!u.error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.35f, 1));
    wrapped_text(u.error);
    ImGui::PopStyleColor();
  }
  if (u.result) heatmap(c);
  basin_controls(c);
  ImGui::End();
}

void SweepPanel::basin_controls(PanelContext& c) {
  SweepUi& u = u_;
  ImGui::Separator();
  if (ImGui::Checkbox("basin overlay (B)", &u.basin_on)) set_basin(c, u.basin_on);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(80);
  if (ImGui::BeginCombo("grid", kBasinGrids[u.basin_grid].name)) {
    for (int i = 0; i < 3; ++i)
      if (ImGui::Selectable(kBasinGrids[i].name, u.basin_grid == i) && u.basin_grid != i) {
        u.basin_grid = i;
        u.recompute = true;
      }
    ImGui::EndCombo();
  }
  if (u.basin_on) {
    ImGui::SameLine();
    if (ImGui::SmallButton("at the heading now")) u.recompute = true;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Compute it again at the robot's current heading and pan angle");
    if (!u.basin_status.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
      wrapped_text(u.basin_status);
      ImGui::PopStyleColor();
    }
    if (u.have_overlay) {
      ImGui::PushStyleColor(
          ImGuiCol_Text, u.overlay.stale ? ImVec4{1, 0.6f, 0.3f, 1} : ImVec4{0.6f, 0.9f, 0.6f, 1});
      wrapped_text(u.overlay.label + (u.overlay.stale ? " (stale: the parameters changed)" : ""));
      ImGui::PopStyleColor();
    }
  }
}

void SweepPanel::heatmap(PanelContext& c) {
  SweepUi& u = u_;
  const SweepJob::Result& res = *u.result;
  const std::vector<GridAxis>& axes = res.spec.axes;
  ImGui::Separator();
  // Wrapped: a cancelled sweep's summary is long and the panel may be narrow.
  wrapped_text((res.cancelled ? "cancelled, partial " : "") +
               (axes.size() > 1 ? "x " + axes[0].key + ", y " + axes[1].key : axes[0].key) + ": " +
               std::to_string(res.runs.size()) + " runs, " + std::to_string(u.cells.size()) +
               " cells, " + num(res.seconds, "%.2f") + " s");
  ImGui::SetNextItemWidth(160);
  ImGui::Combo(
      "metric", &u.metric,
      [](void*, int i, const char** out) {
        *out = kMetrics[i].name;
        return true;
      },
      nullptr, kMetricCount);
  const Metric& mt = kMetrics[u.metric];
  double lo = 0, hi = 1;
  metric_range(u.cells, u.metric, &lo, &hi);
  // Lost rate and errors are better low: the map's bright end is the good one either way.
  const bool low_good = u.metric != 0;

  const float left = 62, bottom = 40;
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float w = std::max(120.0f, avail.x - left - 8);
  const float h = std::clamp(avail.y - bottom - 110, 80.0f, w * 0.75f);
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const ImVec2 o{p.x + left, p.y + 4};
  const float cw = w / static_cast<float>(u.nx), ch = h / static_cast<float>(u.ny);
  ImGui::InvisibleButton("heatmap", {left + w, h + bottom});
  const bool hovered = ImGui::IsItemHovered();
  const bool clicked = ImGui::IsItemClicked(ImGuiMouseButton_Left);
  u.heat_drawn = true;
  u.heat_x = o.x;
  u.heat_y = o.y;
  u.cell_w = cw;
  u.cell_h = ch;

  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 m = ImGui::GetIO().MousePos;
  long hover = -1;
  if (hovered && m.x >= o.x && m.x < o.x + w && m.y >= o.y && m.y < o.y + h) {
    const int ix = std::clamp(static_cast<int>((m.x - o.x) / cw), 0, u.nx - 1);
    const int iy = u.ny - 1 - std::clamp(static_cast<int>((m.y - o.y) / ch), 0, u.ny - 1);
    hover = static_cast<long>(ix) * u.ny + iy;
  }
  for (int ix = 0; ix < u.nx; ++ix)
    for (int iy = 0; iy < u.ny; ++iy) {
      const long cell = static_cast<long>(ix) * u.ny + iy;  // the last axis varies fastest
      const double v = metric_of(u.cells[static_cast<std::size_t>(cell)], u.metric);
      const ImVec2 a{o.x + ix * cw, o.y + (u.ny - 1 - iy) * ch}, b{a.x + cw, a.y + ch};
      double t = std::isfinite(v) ? (v - lo) / (hi - lo) : 0;
      if (low_good) t = 1 - t;
      dl->AddRectFilled(a, b, std::isfinite(v) ? colour_of(t) : IM_COL32(90, 90, 90, 255));
      if (cw > 38 && ch > 16 && std::isfinite(v)) {
        const std::string label = num(v, "%.3g");
        const ImVec2 ts = ImGui::CalcTextSize(label.c_str());
        dl->AddText({a.x + (cw - ts.x) / 2, a.y + (ch - ts.y) / 2},
                    t > 0.6 ? IM_COL32(20, 20, 30, 255) : IM_COL32(240, 240, 240, 255),
                    label.c_str());
      }
      // Too few distinct runs to quote: a corner mark (the tooltip says why).
      const SweepCell& sc = u.cells[static_cast<std::size_t>(cell)];
      if (sc.runs > 0 && sc.distinct < static_cast<int>(kFewRuns))
        dl->AddTriangleFilled({b.x - std::min(cw, ch) * 0.3f, a.y}, {b.x, a.y},
                              {b.x, a.y + std::min(cw, ch) * 0.3f}, IM_COL32(250, 250, 250, 230));
      if (cell == u.selected)
        dl->AddRect({a.x + 1, a.y + 1}, {b.x - 1, b.y - 1}, IM_COL32(255, 255, 255, 255), 0, 0, 3);
      else if (cell == hover)
        dl->AddRect(a, b, IM_COL32(255, 255, 255, 160), 0, 0, 1.5f);
    }
  dl->AddRect(o, {o.x + w, o.y + h}, IM_COL32(160, 160, 170, 255));
  axis_ticks(dl, axes, o, w, h, u.nx, u.ny);
  // The colour map's range.
  {
    const ImVec2 c0 = ImGui::GetCursorScreenPos();
    const float bw = 160, bh = 10;
    for (int k = 0; k < 32; ++k)
      dl->AddRectFilled({c0.x + bw * k / 32, c0.y + 3}, {c0.x + bw * (k + 1) / 32, c0.y + 3 + bh},
                        colour_of(low_good ? 1 - k / 31.0 : k / 31.0));
    ImGui::Dummy({bw, bh + 4});
    ImGui::SameLine();
    ImGui::Text("%s %s .. %s %s", mt.name, num(lo, "%.3g").c_str(), num(hi, "%.3g").c_str(),
                mt.unit);
  }

  if (hover >= 0) cell_tooltip(u.cells[static_cast<std::size_t>(hover)]);
  if (clicked && hover >= 0) load_cell(c, hover);
  if (!u.loaded.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    wrapped_text("loaded: " + u.loaded);
    ImGui::PopStyleColor();
  }
}

// ---- The basin overlay ----

void SweepPanel::set_basin(PanelContext& c, bool on) {
  SweepUi& u = u_;
  u.basin_on = on;
  item_trace().value("basin", on);
  if (on) {
    u.wanted_sig = basin_signature(c.now.lanes[0].scene);
    u.wanted_since = -1e9;  // the first map starts at once
  } else {
    u.basin_job.cancel();
  }
}

void SweepPanel::start_basin(const LaneView& l) {
  SweepUi& u = u_;
  const Scene& s = l.scene;
  // The robot's heading and pan angle now (before its first sample: the start's).
  const BodyState& x = l.snap.trace.empty() ? s.initial : l.state.current.x;
  const BasinGrid& g = kBasinGrids[u.basin_grid];
  // As panservo basin: starts at rest, in V with phi <= 1, over the default window.
  BasinSpec spec;
  spec.nx = g.nx;
  spec.ny = g.ny;
  spec.theta = x.theta;
  spec.alpha = x.alpha;
  spec.max_phi = 1.0;
  spec.tolerance = 0.05;
  spec.cache = &u.basin_runs;
  spec.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  u.pending.sig = u.wanted_sig;
  u.pending.what = " for " + gains_text(s) + "\nat theta " + num(wrap_angle(x.theta), "%.2f") +
                   ", alpha " + num(x.alpha, "%.2f") + " rad";
  u.recompute = false;
  u.basin_job.start(s, spec);
}

// A map the job handed out: a coarse level's (drawn while the whole map is computed) or the
// whole grid's.
void SweepPanel::finish_basin(BasinJob::Result r) {
  SweepUi& u = u_;
  if (r.final && r.cancelled) return;  // the parameters moved on: a new one follows
  if (!r.error.empty()) {
    u.basin_status = "The basin map failed: " + r.error;
    u.have_overlay = true;  // not tried again until the parameters change
    u.overlay_sig = u.pending.sig;
    u.overlay = render::BasinOverlay{};
    u.overlay.label =
        "basin " + std::string(kBasinGrids[u.basin_grid].name) + u.pending.what + ": no starts";
    return;
  }
  const BasinMap& m = r.map;
  render::BasinOverlay b;
  b.p1 = m.p1s;
  b.p2 = m.p2s;
  b.outcome.reserve(m.outcome.size());
  int n[3] = {0, 0, 0};
  for (const BasinOutcome o : m.outcome) {
    b.outcome.push_back(static_cast<signed char>(o));
    if (o != BasinOutcome::not_a_start) ++n[static_cast<int>(o)];
  }
  const std::string grid = std::to_string(m.p1s.size()) + "x" + std::to_string(m.p2s.size());
  b.label = "basin " + grid + u.pending.what + (r.final ? "" : " (refining)") + ": " +
            std::to_string(n[0]) + " converged, " + std::to_string(n[1]) + " lost, " +
            std::to_string(n[2]) + " not settled";
  u.overlay = std::move(b);
  u.overlay_sig = u.pending.sig;
  u.have_overlay = true;
  u.refining = !r.final;
  if (r.final) u.basin_status = "computed in " + num(r.seconds, "%.1f") + " s";
  std::string line = u.overlay.label;
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::printf("gui: %s (%.1f s)\n", line.c_str(), r.seconds);
  std::fflush(stdout);
}

// Once per frame: a fresh map when the parameters have not moved for half a second (or at
// once when forced), the running one cancelled when they move again.
void SweepPanel::basin_update(PanelContext& c, bool force) {
  SweepUi& u = u_;
  while (auto r = u.basin_job.take()) finish_basin(std::move(*r));
  if (!u.basin_on) return;
  const std::string sig = basin_signature(c.now.lanes[0].scene);
  const double now = ImGui::GetTime();
  if (sig != u.wanted_sig) {
    u.wanted_sig = sig;
    u.wanted_since = now;
  }
  const bool fresh = u.have_overlay && u.overlay_sig == sig && !u.refining;
  u.overlay.stale = u.have_overlay && u.overlay_sig != sig;  // a coarse map is not stale
  if (u.basin_job.busy()) {
    if (u.pending.sig != sig) u.basin_job.cancel();
    if (!u.basin_job.cancelling())
      u.basin_status = "computing: " + std::to_string(u.basin_job.done()) + " / " +
                       std::to_string(u.basin_job.total()) + " starts";
    return;
  }
  if (fresh && !u.recompute) return;
  if (!force && !u.recompute && (c.now.interactive || now - u.wanted_since < 0.5)) return;
  start_basin(c.now.lanes[0]);
}

bool SweepPanel::wait_for(PanelContext& c, const std::string& what, double timeout_s) {
  SweepUi& u = u_;
  bool ok = true;
  if (what == "sweep") {
    ok = u.job.wait(timeout_s);
    poll_sweep(c.log);
  } else if (what == "basin" && u.basin_on) {
    // A map for parameters that moved meanwhile is cancelled and started again.
    for (int k = 0; k < 4 && ok; ++k) {
      basin_update(c, true);
      if (!u.basin_job.busy()) break;
      ok = u.basin_job.wait(timeout_s);
    }
  }
  if (!ok) c.log.refuse("gave up waiting for the " + what + " after " + num(timeout_s) + " s");
  return ok;
}

const render::BasinOverlay* SweepPanel::overlay_shown() {
  SweepUi& u = u_;
  if (!u.basin_on) return nullptr;
  if (!u.have_overlay)
    shown_.label = u.basin_status.empty() ? "basin: computing" : "basin: " + u.basin_status;
  render::BasinOverlay& o = u.have_overlay ? u.overlay : shown_;
  const bool busy = u.basin_job.busy();  // the next map's progress, in the label
  o.done = busy ? u.basin_job.done() : 0;
  o.total = busy ? u.basin_job.total() : 0;
  return &o;
}

std::string SweepPanel::summary() const {
  if (!u_.basin_on || !u_.have_overlay) return {};
  std::string b = u_.overlay.label;
  std::replace(b.begin(), b.end(), '\n', ' ');
  return " | " + b + (u_.overlay.stale ? " (stale)" : "");
}

}  // namespace panservo::gui
