// Draws the views of a Snapshot (views.hpp) into rectangles of whatever OpenGL 3.3 core
// framebuffer is bound, in the context current when the Renderer was made; the views' options.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "panservo/render/snapshot.hpp"
#include "panservo/render/view.hpp"

namespace panservo::render {

struct HeatmapChart;
struct CurveChart;

class View;

// A drawing failure that the caller should report (shader, font or GL context problems).
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An extra polyline in the task view, e.g. the GUI's predicted ("ghost") trajectory.
struct Polyline {
  std::vector<Vec2> points;  // world [m]
  Color color{0.85f, 0.2f, 0.75f, 0.9f};
  float width_px = 2.0f;
  std::string label;  // shown in the task view's legend when not empty
};

// A point marked on the task view's trajectory (the GUI: where a command saturated, the
// landmark was lost, eta rose), with its legend entry when `label` is not empty.
struct Mark {
  Vec2 p = Vec2::Zero();  // world [m]
  Color color{1.0f, 0.55f, 0.0f, 1};
  int shape = 0;  // 0 a ring, 1 a cross, 2 a filled disc
  std::string label;
  std::string tag;  // drawn beside the mark (e.g. a time tick "3 s"), when not empty
};

// A basin map (docs/sweeps.md, "Basin maps") drawn under the trajectory: one translucent cell
// per grid point of the task plane, coloured by the outcome of the run started there at rest.
struct BasinOverlay {
  std::vector<double> p1, p2;  // the grid [m], increasing (at least 2 each)
  // outcome[j * p1.size() + i] at (p1[i], p2[j]): 0 converged, 1 landmark lost, 2 not
  // settled, -1 not a start (outside V or phi too high; not drawn).
  std::vector<signed char> outcome;
  std::string label;   // what it was computed for, shown in the view's corner ('\n': lines)
  bool stale = false;  // computed for other parameters than the view's: drawn faded
  // A map being computed meanwhile: its runs done of total (total 0: none), a line of the label.
  std::uint64_t done = 0, total = 0;
};

enum class Slice {
  goal,    // phi on alpha = the goal's alpha (the default)
  camera,  // phi on alpha = the camera's current alpha
};

struct TaskViewOptions {
  ViewTransform view;
  Slice slice = Slice::goal;
  // Contour levels of phi, increasing, in (0, 1). Filled bands lie between them.
  std::vector<double> levels{0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95};
  bool bands = true;             // filled bands between levels
  bool contours = true;          // contour lines at the levels
  bool visible_boundary = true;  // the boundary of the visible set V on the slice
  bool trajectory = true;
  bool fov = true;  // the camera's field-of-view wedge
  bool terrain = true;
  bool field_arrows = false;  // the reference field f = -grad phi_z on the slice
  double arrow_spacing_px = 36;
  bool axes = true;      // metre ticks along the left and bottom edges
  bool labels = true;    // title, legend and marker labels
  bool colorbar = true;  // phi's colour bar (with labels; side-by-side views may share one)
  // Lines under the title, wrapped to the view's width (a comparison lane's readouts and why
  // its robot does not move); empty: none.
  std::string note;
  std::vector<Polyline> extra;
  std::vector<Mark> marks;              // over the trajectory; one legend entry per distinct label
  const BasinOverlay* basin = nullptr;  // not owned; null: none (the default)
  float contour_width_px = 1.5f;
  // Set while a parameter that changes phi is being dragged (an eps slider, the goal): phi is
  // then evaluated on a coarse grid, one sample every interactive_step_px pixels per axis, and
  // the bands, contours and boundary are shaded at every pixel from its bilinear
  // interpolation, so they stay smooth curves (close to the exact ones; see docs/rendering.md)
  // at about two thirds of the cost on llvmpipe. Such a layer is not cached. Clear it when the
  // drag ends: the next frame evaluates phi at every pixel once and caches that, as without it.
  bool interactive = false;
  int interactive_step_px = 3;  // 2..8
};

struct ImageViewOptions {
  bool history = true;  // the features' image coordinates over the last seconds, below the line
  double history_s = 5.0;
  bool labels = true;
};

struct CameraViewOptions {
  bool labels = true;  // the title
};

// One run of a comparison drawn in the plots (PlotOptions::runs).
struct PlotRun {
  const std::vector<Sample>* trace = nullptr;        // not owned
  const std::vector<Sample>* predicted = nullptr;    // drawn dashed; null: none
  std::vector<std::pair<double, double>> saturated;  // marked under the command plots
  Color color;
  std::string label;  // in the legend
};

struct PlotOptions {
  double t_min = 0;  // left end of the time axis [s]
  double t_max = 0;  // right end; 0: the snapshot's t_end (or the latest sample)
  bool legend = true;
  // Time intervals [t0, t1] in which a command hit a limit of the robot: shaded in the
  // command panel.
  std::vector<std::pair<double, double>> saturated;
  // Times at which eta rose (Proposition 1's decrease broken): flagged on the eta plot.
  std::vector<double> eta_rises;
  // A predicted run (the GUI's prediction) drawn dashed over the same series; not owned.
  const std::vector<Sample>* predicted = nullptr;
  // The pointer's time over the plots (NaN: not over them): a cursor line at the nearest
  // sample (plot_sample_at), its values in each panel and its time on the time axis.
  double cursor_t = std::numeric_limits<double>::quiet_NaN();
  // A note at the right of the title row ("frozen ..."); empty: none.
  std::string note;
  // Comparison: every run, each in its colour, the snapshot's first; each command then has a
  // panel of its own. Empty: the snapshot's run alone, each series in its colour.
  std::vector<PlotRun> runs;
};

// The time axis of a plots view drawn into r: the data area's left edge and width [pixels].
void plot_time_axis(const Rect& r, double* x0, double* w);
// The sample of s.trace nearest to time t among those in [t0, t1] with a valid output (the
// one the hover readout shows); nullptr when there is none.
const Sample* plot_sample_at(const Snapshot& s, double t0, double t1, double t);
const Sample* plot_sample_at(const std::vector<Sample>& trace, double t0, double t1, double t);

// The phi slice a task view draws: the goal's alpha or the camera's current alpha.
double slice_alpha(const Snapshot& s, Slice slice);

// Where the image view draws image coordinate y (in [-1, 1] on the visible line) for a view
// drawn into r: the pixel column, and the row of the image line.
double image_x_to_pixel(const Rect& r, double y);
double image_line_row(const Rect& r);
// Where the camera view drawn into r puts a width x height camera image (framebuffer pixels);
// image pixel (u, v) covers [x + u w/width, x + (u+1) w/width) and likewise in v.
Rect camera_image_rect(const Rect& r, int width, int height);

// The default task view for a snapshot: beacon, goal, start and trajectory in view.
ViewTransform default_view(const Rect& r, const Snapshot& s);

// What a frame laid out, recorded while Renderer::record_layout is on (issue 21: labels that
// never collide or clip): every text's box as drawn [px] with the clip rectangle it was drawn
// in (the framebuffer when none), the rectangles no text may overlap (a colour bar, a limit
// line) and the frames a text may lie inside or outside but not across (a plot's).
struct LayoutBox {
  Rect box, clip;
  std::string what;  // the text, or what the rectangle is
};
struct FrameLayout {
  std::vector<LayoutBox> texts, keepout, frames;
};
// Every collision of a layout, one line each (none: empty): two texts that overlap by more
// than `slack` pixels each way, a text cut by its clip rectangle, over a keep-out rectangle or
// across a frame.
std::vector<std::string> layout_problems(const FrameLayout& l, double slack = 0.5);

class Renderer {
 public:
  // Compiles the shaders and loads the font (the data folder's fonts/, panservo/scene/locate.hpp,
  // or Debian's fonts-dejavu-core). Needs a current OpenGL 3.3 core context; throws
  // RenderError.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Starts drawing into the bound framebuffer of size fb_w x fb_h pixels. Clears it to the
  // background when `clear` is set.
  void begin_frame(int fb_w, int fb_h, bool clear = true);
  // The views draw between begin_frame and end_frame, through the registry (views.hpp):
  // View::draw, render::draw(renderer, rect, snapshot, options), draw_all.
  // A sweep's figures (charts.hpp) filling r.
  void draw_heatmap(const Rect& r, const HeatmapChart& c);
  void draw_curves(const Rect& r, const CurveChart& c);
  // While on, each frame's layout is recorded (from begin_frame on; layout() reads it).
  void record_layout(bool on);
  const FrameLayout& layout() const;
  // Flushes queued geometry; the GL state afterwards: blending on, scissor and depth test off,
  // program, vertex array and textures unbound, viewport the whole framebuffer.
  void end_frame();

  // Number of times the level-set program was rebuilt or its parameters re-uploaded because a
  // parameter that changes phi moved (for tests and benchmarks).
  long level_set_updates() const;
  // Number of times the level sets were evaluated per pixel rather than copied from the cache
  // (keyed on the field's parameters, the view transform and the rectangle's size).
  long level_set_evaluations() const;

  struct Impl;

 private:
  friend class View;
  std::unique_ptr<Impl> impl_;
};

}  // namespace panservo::render
