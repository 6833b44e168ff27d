// The camera section (a back-end with a Camera: the vision plugin, docs/vision.md), and the
// camera's image (camera_image.hpp; LOST: the controller gives the safe command).
#include <GL/gl.h>
#include <GL/glext.h>
#include <imgui.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>

#include "camera_image.hpp"
#include "panel.hpp"
#include "panservo/core/capabilities.hpp"

namespace panservo::gui {

// The grey texture of the frame last drawn (swizzled so that red gives grey).
struct CameraImage::State {
  GLuint tex = 0;
  std::uint64_t uploaded = ~std::uint64_t{0};  // the frame index in the texture
  ~State() {
    if (tex) glDeleteTextures(1, &tex);
  }
  void upload(const CameraFrame& frame) {
    if (frame.index == uploaded) return;
    if (!tex) {
      glGenTextures(1, &tex);
      glBindTexture(GL_TEXTURE_2D, tex);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_G, GL_RED);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_B, GL_RED);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_A, GL_ONE);
    }
    glBindTexture(GL_TEXTURE_2D, tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, frame.width, frame.height, 0, GL_RED, GL_UNSIGNED_BYTE,
                 frame.pixels.data());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glBindTexture(GL_TEXTURE_2D, 0);
    uploaded = frame.index;
  }
};

CameraImage::CameraImage() : st_(std::make_unique<State>()) {}
CameraImage::~CameraImage() = default;

namespace {

// The camera's image sits beside the image line (views_panel.cpp); this section of the
// controls opens it larger in a window of its own (movable, resizable, at first over the task
// view).
class CameraPanel : public Panel {
 public:
  void draw(PanelContext& c) override {
    if (ImGui::CollapsingHeader("Camera", ImGuiTreeNodeFlags_DefaultOpen))
      ImGui::Checkbox("large camera window", &window_);
    if (!window_) return;
    const ImVec2 size(500, 430);
    ImGui::SetNextWindowPos({c.cols.left + 20, ImGui::GetFrameHeight() + 20},
                            ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(size, ImGuiCond_FirstUseEver);
    if (ImGui::Begin("Camera", &window_, ImGuiWindowFlags_NoSavedSettings))
      image_.draw(c.now.lanes[0].snap.camera.get());
    ImGui::End();
  }

 private:
  bool window_ = false;
  CameraImage image_;
};

PANSERVO_PANEL(
    CameraPanel, "camera", Slot::section, 30,
    [](const Capabilities& k) { return k.camera != nullptr; }, false);

}  // namespace

void CameraImage::draw(const CameraFrame* frame) {
  State& st = *st_;
  if (!frame) {
    ImGui::TextDisabled("no frame yet");
    return;
  }
  const CameraFrame& f = *frame;
  const bool image =
      f.width > 0 && f.height > 0 &&
      f.pixels.size() == static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height);
  if (!image) {
    ImGui::TextDisabled("no image (the video ended)");
    return;
  }
  st.upload(f);
  // The image as large as the region allows with the lines of text under it (three when
  // narrow, beside the image line).
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const bool narrow = avail.x < 320;
  const float text_h = ImGui::GetTextLineHeightWithSpacing() * (narrow ? 3.3f : 2.3f);
  const float scale =
      std::max(0.05f, std::min(std::max(avail.x, 64.0f) / static_cast<float>(f.width),
                               (avail.y - text_h) / static_cast<float>(f.height)));
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(st.tex)),
               {static_cast<float>(f.width) * scale, static_cast<float>(f.height) * scale});
  const ImVec2 o = ImGui::GetItemRectMin(), e = ImGui::GetItemRectMax();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->PushClipRect(o, e, true);
  // Image pixel centres are at integers (OpenCV's convention).
  auto P = [&](const std::array<double, 2>& p) {
    return ImVec2(o.x + static_cast<float>(p[0] + 0.5) * scale,
                  o.y + static_cast<float>(p[1] + 0.5) * scale);
  };
  const ImU32 colour[3] = {IM_COL32(214, 39, 40, 255), IM_COL32(44, 160, 44, 255),
                           IM_COL32(31, 119, 220, 255)};
  for (int i = 0; i < 3; ++i) {
    const CameraMarker& m = f.markers[i];
    if (!m.found) continue;
    ImVec2 q[4];
    for (int c = 0; c < 4; ++c) q[c] = P(m.corners[c]);
    dl->AddPolyline(q, 4, colour[i], ImDrawFlags_Closed, 2.0f);
    const ImVec2 c = P(m.centre);
    dl->AddLine({c.x - 4, c.y}, {c.x + 4, c.y}, colour[i]);
    dl->AddLine({c.x, c.y - 4}, {c.x, c.y + 4}, colour[i]);
    char label[48];
    std::snprintf(label, sizeof label, "id %d", m.id);
    const float top = std::min({q[0].y, q[1].y, q[2].y, q[3].y});
    const float bottom = std::max({q[0].y, q[1].y, q[2].y, q[3].y});
    const ImVec2 ts = ImGui::CalcTextSize(label);
    const ImVec2 at(c.x - ts.x / 2, i == 1 ? bottom + 2 : top - ts.y - 2);
    dl->AddRectFilled(at, {at.x + ts.x, at.y + ts.y}, IM_COL32(255, 255, 255, 200));
    dl->AddText(at, colour[i], label);
  }
  if (!f.valid) {
    dl->AddRect({o.x + 1, o.y + 1}, {e.x - 1, e.y - 1}, IM_COL32(220, 30, 20, 255), 0, 0, 3.0f);
    const ImVec2 ts = ImGui::CalcTextSize("LOST");
    dl->AddRectFilled({o.x + 6, o.y + 6}, {o.x + 14 + ts.x, o.y + 10 + ts.y},
                      IM_COL32(220, 30, 20, 255));
    dl->AddText({o.x + 10, o.y + 8}, IM_COL32(255, 255, 255, 255), "LOST");
  }
  dl->PopClipRect();
  if (narrow) {
    ImGui::Text("t = %.2f s  frame %llu", f.t, static_cast<unsigned long long>(f.index));
    ImGui::Text("%d/3 markers  %.2f ms", f.found, f.detect_ms);
  } else {
    ImGui::Text("t = %.2f s  frame %llu  %d/3 markers  %.2f ms", f.t,
                static_cast<unsigned long long>(f.index), f.found, f.detect_ms);
  }
  if (f.valid)
    ImGui::Text("y = (%+.3f, %+.3f, %+.3f)", f.markers[0].y, f.markers[1].y, f.markers[2].y);
  else
    ImGui::TextColored({1, 0.35f, 0.3f, 1}, "LOST: safe command");
}

}  // namespace panservo::gui
