#include "window.hpp"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <stdexcept>
#include <tuple>

#include "panservo/render/headless.hpp"

namespace panservo::gui {

namespace {

std::vector<std::string>* g_dropped = nullptr;

// Dear ImGui 1.86 sees a key or a mouse button as its state at each NewFrame, so a press and
// its release delivered by one glfwPollEvents (a quick tap, xdotool's, or two clicks within one
// slow frame) would be seen once or never. Key and button events go through this queue
// instead: each key or button changes at most once per frame, and a release waits for a frame
// in which nothing went down, so a chord is seen whole even when its modifier is let go first
// (xdotool's Ctrl+D: Ctrl down, D down, Ctrl up, D up). Later events (and everything after
// them, to keep the order) wait for the next frames. A typed character waits for a frame in
// which no key went down before it: ImGui's text fields take a frame's characters before its
// keys, so "Ctrl+A, 1" in one frame would insert the 1 and then select it.
struct InputEvent {
  GLFWwindow* w;
  enum Kind : unsigned char { key, button, character } kind;
  int code, scancode, action, mods;  // character: code is the code point
};
struct InputQueue {
  std::deque<InputEvent> pending;
  bool holding = false;      // between frames (Window::wait): every event waits for next_frame
  std::vector<int> touched;  // keys (>= 0) and buttons (-1 - button) changed this frame
  bool pressed = false;      // something went down this frame
  // Delivers e if it may change the input this frame.
  bool offer(const InputEvent& e) {
    if (e.kind == InputEvent::character) {
      if (pressed) return false;
      ImGui_ImplGlfw_CharCallback(e.w, static_cast<unsigned>(e.code));
      return true;
    }
    if (e.action != GLFW_REPEAT) {
      const int id = e.kind == InputEvent::button ? -1 - e.code : e.code;
      if (e.action == GLFW_RELEASE && pressed) return false;
      if (std::find(touched.begin(), touched.end(), id) != touched.end()) return false;
      touched.push_back(id);
      pressed = pressed || e.action == GLFW_PRESS;
    }
    if (e.kind == InputEvent::button)
      ImGui_ImplGlfw_MouseButtonCallback(e.w, e.code, e.action, e.mods);
    else
      ImGui_ImplGlfw_KeyCallback(e.w, e.code, e.scancode, e.action, e.mods);
    return true;
  }
  void push(const InputEvent& e) {
    if (holding || !pending.empty() || !offer(e)) pending.push_back(e);
  }
  // At the start of a frame's poll: what waited, as far as the rules let it.
  void next_frame() {
    touched.clear();
    pressed = false;
    while (!pending.empty() && offer(pending.front())) pending.pop_front();
  }
} g_input;

void on_key(GLFWwindow* w, int key, int scancode, int action, int mods) {
  g_input.push({w, InputEvent::key, key, scancode, action, mods});
}

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  g_input.push({w, InputEvent::button, button, 0, action, mods});
}

void on_char(GLFWwindow* w, unsigned codepoint) {
  g_input.push({w, InputEvent::character, static_cast<int>(codepoint), 0, 0, 0});
}

void on_drop(GLFWwindow*, int n, const char** paths) {
  if (g_dropped)
    for (int i = 0; i < n; ++i) g_dropped->push_back(paths[i]);
}

class GlfwWindow final : public Window {
 public:
  GlfwWindow(int w, int h, bool fit_screen, const std::string& title, bool vsync) {
    if (!glfwInit()) {
      const char* d = std::getenv("DISPLAY");
      throw std::runtime_error(std::string("cannot open a window (no display? DISPLAY is ") +
                               (d ? d : "unset") +
                               "); use `panservo gui --headless` or `panservo render`");
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    if (fit_screen) {
      int ax = 0, ay = 0, aw = 0, ah = 0;
      if (GLFWmonitor* m = glfwGetPrimaryMonitor()) glfwGetMonitorWorkarea(m, &ax, &ay, &aw, &ah);
      std::tie(w, h) = fit_window_size(w, h, aw, ah);
      std::printf("gui: window %dx%d, work area %dx%d\n", w, h, aw, ah);
    }
    win_ = glfwCreateWindow(w, h, title.c_str(), nullptr, nullptr);
    if (!win_) {
      glfwTerminate();
      throw std::runtime_error("cannot create an OpenGL 3.3 core window");
    }
    glfwMakeContextCurrent(win_);
    glfwSwapInterval(vsync ? 1 : 0);
    ImGui_ImplGlfw_InitForOpenGL(win_, true);
    glfwSetKeyCallback(win_, on_key);  // in front of ImGui's (InputQueue)
    glfwSetMouseButtonCallback(win_, on_mouse_button);
    glfwSetCharCallback(win_, on_char);
    glfwSetDropCallback(win_, on_drop);
  }
  ~GlfwWindow() override {
    ImGui_ImplGlfw_Shutdown();
    glfwDestroyWindow(win_);
    glfwTerminate();
  }

  bool should_close() const override { return glfwWindowShouldClose(win_); }
  void poll(std::vector<std::string>& dropped) override {
    dropped.insert(dropped.end(), waited_drops_.begin(), waited_drops_.end());
    waited_drops_.clear();
    g_dropped = &dropped;
    g_input.next_frame();
    glfwPollEvents();
    g_dropped = nullptr;
  }
  Size size() const override {
    int fw, fh, ww, wh;
    glfwGetFramebufferSize(win_, &fw, &fh);
    glfwGetWindowSize(win_, &ww, &wh);
    return {fw, fh, ww > 0 ? static_cast<float>(fw) / ww : 1.0f};
  }
  void new_frame() override { ImGui_ImplGlfw_NewFrame(); }
  void bind() override {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
  }
  void present() override { glfwSwapBuffers(win_); }
  void wait(double seconds) override {
    g_input.holding = true;
    g_dropped = &waited_drops_;
    glfwWaitEventsTimeout(seconds);
    g_dropped = nullptr;
    g_input.holding = false;
  }
  void set_title(const std::string& title) override { glfwSetWindowTitle(win_, title.c_str()); }
  Size window_size() const override {
    int ww, wh;
    glfwGetWindowSize(win_, &ww, &wh);
    return {ww, wh, 1};
  }
  bool offscreen() const override { return false; }

 private:
  GLFWwindow* win_ = nullptr;
  std::vector<std::string> waited_drops_;  // dropped during wait(), handed out by poll()
};

class HeadlessWindow final : public Window {
 public:
  HeadlessWindow(int w, int h) : fb_(w, h), w_(w), h_(h) {}

  bool should_close() const override { return false; }
  void poll(std::vector<std::string>&) override {}
  Size size() const override { return {w_, h_, 1}; }
  void new_frame() override {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = {static_cast<float>(w_), static_cast<float>(h_)};
    io.DisplayFramebufferScale = {1, 1};
    io.DeltaTime = 1.0f / 60.0f;
  }
  void bind() override { fb_.bind(); }
  void present() override {}
  bool offscreen() const override { return true; }

 private:
  render::HeadlessContext ctx_;  // first: the framebuffer needs its context
  render::Framebuffer fb_;
  int w_, h_;
};

}  // namespace

std::pair<int, int> fit_window_size(int w, int h, int aw, int ah) {
  if (aw <= 0 || ah <= 0) return w > 0 && h > 0 ? std::pair{w, h} : std::pair{1280, 720};
  if (w <= 0 || h <= 0) return {aw, ah};
  return {std::min(w, aw), std::min(h, ah)};
}

std::unique_ptr<Window> open_glfw_window(int w, int h, bool fit_screen, const std::string& title,
                                         bool vsync) {
  return std::make_unique<GlfwWindow>(w, h, fit_screen, title, vsync);
}

std::unique_ptr<Window> open_headless_window(int w, int h) {
  return std::make_unique<HeadlessWindow>(w, h);
}

}  // namespace panservo::gui
