// The level sets of phi on one alpha slice, evaluated per fragment: the same formulas as
// core/nav.hpp (phi_z_value) in single precision, so they are smooth at any zoom and a change
// of eps, k, the goal or the slice costs nothing but new uniforms.
#pragma once

#include <vector>

#include "gl.hpp"
#include "panservo/core/nav.hpp"
#include "panservo/render/view.hpp"

namespace panservo::render {

struct LevelSetParams {
  SensorModel sensor;
  NfParams nf;
  double alpha = 0;  // the slice
  std::vector<double> levels;
  bool bands = true, contours = true, boundary = true;
  float contour_width_px = 1.5f;

  bool same_field(const LevelSetParams& o) const;  // everything that changes phi or the levels
};

// Band colour for band i of n (0: below the first level), as the shader draws it.
Color band_color(int i, int n);
inline constexpr int kMaxLevels = 32;

class LevelSetLayer {
 public:
  LevelSetLayer();
  ~LevelSetLayer();
  LevelSetLayer(const LevelSetLayer&) = delete;
  LevelSetLayer& operator=(const LevelSetLayer&) = delete;

  // Draws into rectangle r of a framebuffer fb_w x fb_h with view transform v.
  void draw(int fb_w, int fb_h, const Rect& r, const ViewTransform& v, const LevelSetParams& p);
  long updates() const { return updates_; }
  // Times the layer was evaluated per pixel (a cache miss); otherwise it is copied from the
  // cache, keyed on the field's parameters, the view transform and the rectangle's size.
  long evaluations() const { return evaluations_; }

 private:
  struct Entry {
    LevelSetParams params;
    ViewTransform view;
    int w = 0, h = 0;
    GLuint fbo = 0, tex = 0;
    long used = 0;
  };
  void evaluate(int fb_w, int fb_h, const Rect& r, const ViewTransform& v, const LevelSetParams& p);
  std::vector<Entry> cache_;
  long clock_ = 0, evaluations_ = 0;
  static constexpr int kLutSize = 4096;
  void upload_lut(const std::vector<double>& levels, int n);
  GLuint prog_ = 0, vao_ = 0, lut_ = 0;
  GLint u_fb_, u_rect_, u_mpp_, u_centre_goal_, u_goal_, u_cs_, u_h_, u_tanfov_, u_kind_, u_eps_,
      u_k_, u_walpha_, u_dalpha_, u_lut_, u_nlevels_, u_flags_, u_lw_, u_colors_;
  LevelSetParams last_;
  bool have_last_ = false;
  long updates_ = 0;
};

}  // namespace panservo::render
