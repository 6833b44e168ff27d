#include "panservo/render/headless.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "gl.hpp"

namespace panservo::render {

namespace {

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

std::string egl_error() {
  const EGLint e = eglGetError();
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04x", static_cast<unsigned>(e));
  return buf;
}

// A 3.3 core context on display d, or EGL_NO_CONTEXT (why in `why`).
EGLContext make_context(EGLDisplay d, std::string& why) {
  if (!eglBindAPI(EGL_OPENGL_API)) {
    why = "the display has no desktop OpenGL (" + egl_error() + ")";
    return EGL_NO_CONTEXT;
  }
  const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION,
                          3,
                          EGL_CONTEXT_MINOR_VERSION,
                          3,
                          EGL_CONTEXT_OPENGL_PROFILE_MASK,
                          EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                          EGL_NONE};
  EGLConfig cfg = nullptr;  // EGL_NO_CONFIG_KHR
  const char* ext = eglQueryString(d, EGL_EXTENSIONS);
  if (!has_extension(ext, "EGL_KHR_no_config_context") &&
      !has_extension(ext, "EGL_MESA_configless_context")) {
    const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                           EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(d, want, &cfg, 1, &n) || n < 1) {
      why = "no OpenGL config (" + egl_error() + ")";
      return EGL_NO_CONTEXT;
    }
  }
  EGLContext ctx = eglCreateContext(d, cfg, EGL_NO_CONTEXT, attrs);
  if (ctx == EGL_NO_CONTEXT) why = "no OpenGL 3.3 core context (" + egl_error() + ")";
  if (ctx != EGL_NO_CONTEXT && !eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    why = "cannot make a context current without a surface (" + egl_error() + ")";
    eglDestroyContext(d, ctx);
    return EGL_NO_CONTEXT;
  }
  return ctx;
}

}  // namespace

struct HeadlessContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string platform;
};

HeadlessContext::HeadlessContext() : impl_(std::make_unique<Impl>()) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client)
    throw HeadlessError("EGL is not usable here: no client extensions (" + egl_error() +
                        "); install Mesa's EGL (libegl1, libgl1-mesa-dri)");
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display || !has_extension(client, "EGL_EXT_platform_base"))
    throw HeadlessError("EGL has no EGL_EXT_platform_base: cannot open a display-less context");

  const char* force = std::getenv("PANSERVO_EGL_PLATFORM");
  const std::string want = force ? force : "";
  if (!want.empty() && want != "device" && want != "surfaceless")
    throw HeadlessError("PANSERVO_EGL_PLATFORM must be 'device' or 'surfaceless', not '" + want +
                        "'");
  std::string tried;
  auto attempt = [&](EGLDisplay d, const char* name) {
    if (d == EGL_NO_DISPLAY) {
      tried += std::string(tried.empty() ? "" : "; ") + name + ": no display";
      return false;
    }
    EGLint major = 0, minor = 0;
    if (!eglInitialize(d, &major, &minor)) {
      tried += std::string(tried.empty() ? "" : "; ") + name + ": eglInitialize failed (" +
               egl_error() + ")";
      return false;
    }
    std::string why;
    EGLContext ctx = make_context(d, why);
    if (ctx == EGL_NO_CONTEXT) {
      tried += std::string(tried.empty() ? "" : "; ") + name + ": " + why;
      eglTerminate(d);
      return false;
    }
    impl_->display = d;
    impl_->context = ctx;
    impl_->platform = name;
    return true;
  };

  bool ok = false;
  if ((want.empty() || want == "device") && has_extension(client, "EGL_EXT_platform_device")) {
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (query_devices && query_devices(16, devices, &n)) {
      for (EGLint i = 0; i < n && !ok; ++i)
        ok = attempt(get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr), "device");
    }
  }
  if (!ok && (want.empty() || want == "surfaceless") &&
      has_extension(client, "EGL_MESA_platform_surfaceless"))
    ok = attempt(get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                 "surfaceless");
  if (!ok)
    throw HeadlessError("no display-less EGL context could be made" +
                        (tried.empty() ? std::string(" (neither the EGL device platform nor "
                                                     "EGL_MESA_platform_surfaceless is offered)")
                                       : " (" + tried + ")"));
}

HeadlessContext::~HeadlessContext() {
  if (impl_->display != EGL_NO_DISPLAY) {
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (impl_->context != EGL_NO_CONTEXT) eglDestroyContext(impl_->display, impl_->context);
    eglTerminate(impl_->display);
  }
}

void HeadlessContext::make_current() {
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context))
    throw HeadlessError("cannot make the headless context current (" + egl_error() + ")");
}

std::string HeadlessContext::renderer() const {
  const auto* s = glGetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "unknown";
}
std::string HeadlessContext::version() const {
  const auto* s = glGetString(GL_VERSION);
  return s ? reinterpret_cast<const char*>(s) : "unknown";
}
std::string HeadlessContext::platform() const {
  return impl_->platform;
}

void gl_finish() {
  glFinish();
}

int max_framebuffer_size() {
  GLint tex = 0, rb = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &tex);
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb);
  return std::min(tex, rb);
}

Framebuffer::Framebuffer(int width, int height, int samples)
    : w_(width), h_(height), samples_(samples) {
  const int max = max_framebuffer_size();
  if (width < 1 || height < 1 || width > max || height > max)
    throw HeadlessError("framebuffer size " + std::to_string(width) + "x" + std::to_string(height) +
                        " is outside 1.." + std::to_string(max));
  auto make = [&](GLuint& fbo, GLuint& rb, int ns) {
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    if (ns > 0)
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, ns, GL_RGBA8, w_, h_);
    else
      glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w_, h_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
    const GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    if (st != GL_FRAMEBUFFER_COMPLETE)
      throw HeadlessError("offscreen framebuffer incomplete (status 0x" +
                          std::to_string(static_cast<unsigned>(st)) + ")");
  };
  make(fbo_, color_, samples_);
  if (samples_ > 0) make(resolve_fbo_, resolve_color_, 0);
  bind();
}

Framebuffer::~Framebuffer() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  for (GLuint* f : {&fbo_, &resolve_fbo_})
    if (*f) glDeleteFramebuffers(1, f);
  for (GLuint* r : {&color_, &resolve_color_})
    if (*r) glDeleteRenderbuffers(1, r);
}

void Framebuffer::bind() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, w_, h_);
}

void Framebuffer::read_rgba(std::vector<std::uint8_t>& out) {
  const std::size_t row = static_cast<std::size_t>(w_) * 4;
  out.resize(row * static_cast<std::size_t>(h_));
  GLuint src = fbo_;
  if (samples_ > 0) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
    glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    src = resolve_fbo_;
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, src);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, out.data());
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  // GL's rows go bottom-up; flip to top row first.
  std::vector<std::uint8_t> tmp(row);
  for (int y = 0; y < h_ / 2; ++y) {
    std::uint8_t* a = out.data() + row * static_cast<std::size_t>(y);
    std::uint8_t* b = out.data() + row * static_cast<std::size_t>(h_ - 1 - y);
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
}

cv::Mat rgba_to_bgr(const std::vector<std::uint8_t>& rgba, int width, int height) {
  const cv::Mat m(height, width, CV_8UC4, const_cast<std::uint8_t*>(rgba.data()));
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGBA2BGR);
  return bgr;
}

cv::Mat Framebuffer::read_bgr() {
  std::vector<std::uint8_t> rgba;
  read_rgba(rgba);
  return rgba_to_bgr(rgba, w_, h_);
}

}  // namespace panservo::render
