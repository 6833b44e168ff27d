// The level sets of phi on one alpha slice, evaluated per fragment: the same formulas as
// core/nav.hpp (phi_z_value) in single precision, so they are smooth at any zoom and a change
// of eps, k, the goal or the slice costs nothing but new uniforms. While a parameter is being
// dragged (step > 1) phi is evaluated on a grid of one sample every `step` pixels and the
// bands and contours are shaded at every pixel from the interpolated field.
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
  // The values of the NF's table entries (nf_cache_key(nf)), set once by LevelSetLayer::draw.
  std::vector<double> nf_key;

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

  // Draws into rectangle r of a framebuffer fb_w x fb_h with view transform v. step: 1 for
  // phi at every pixel, 2..8 for phi every `step` pixels per axis, interpolated.
  void draw(int fb_w, int fb_h, const Rect& r, const ViewTransform& v, const LevelSetParams& p,
            int step = 1);
  long updates() const { return updates_; }
  // Times the layer was evaluated (a cache miss); otherwise it is copied from the cache, keyed
  // on the field's parameters, the view transform and the rectangle's size. Only full
  // resolution layers are cached; an interactive miss is drawn directly.
  long evaluations() const { return evaluations_; }

 private:
  struct Entry {
    LevelSetParams params;
    ViewTransform view;
    int w = 0, h = 0;
    GLuint fbo = 0, tex = 0;
    long used = 0;
  };
  // One of the three fragment programs with its uniform locations (-1 where it has none) and
  // the parameters last uploaded to it.
  struct Program {
    GLuint prog = 0;
    GLint u_fb, u_rect, u_half, u_mpp, u_centre_goal, u_goal, u_cs, u_h, u_tanfov, u_kind, u_eps,
        u_k, u_walpha, u_dalpha, u_lut, u_nlevels, u_flags, u_lw, u_colors, u_step, u_pad, u_field,
        u_fsize;
    LevelSetParams last;
    bool have_last = false;
    void make(const char* name, const char* fs);
    void upload(const LevelSetParams& p);  // when p changes phi or the shading
    void place(int fb_w, int fb_h, const Rect& quad, double size_w, double size_h,
               const ViewTransform& v, const LevelSetParams& p) const;
  };
  void evaluate(int fb_w, int fb_h, const Rect& r, const ViewTransform& v, const LevelSetParams& p,
                int step);
  void evaluate_coarse(const Rect& r, const ViewTransform& v, const LevelSetParams& p, int step,
                       int pad);
  void draw_quad(bool opaque);
  std::vector<Entry> cache_;
  long clock_ = 0, evaluations_ = 0;
  static constexpr int kLutSize = 4096;
  void update_lut(const std::vector<double>& levels);
  Program full_, coarse_, composite_;
  GLuint vao_ = 0, lut_ = 0;
  std::vector<double> lut_levels_;
  bool have_lut_ = false;
  // The coarse field of the interactive mode (RG32F), reused by every view.
  GLuint field_fbo_ = 0, field_tex_ = 0;
  int field_w_ = 0, field_h_ = 0;
  LevelSetParams last_;
  bool have_last_ = false;
  long updates_ = 0;
};

}  // namespace panservo::render
