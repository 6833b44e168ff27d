#include "check_baseline.hpp"

#include <toml++/toml.h>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "run_frames.hpp"

namespace panservo {

render::ImageTolerance ToleranceSpec::over(const render::ImageTolerance& base) const {
  render::ImageTolerance t = base;
  if (threshold) t.threshold = *threshold;
  if (border) t.border = *border;
  if (max_share) t.max_share = *max_share;
  if (edge_mask) t.edge_mask = *edge_mask;
  return t;
}

ToleranceSpec ToleranceSpec::merged(const ToleranceSpec& o) const {
  ToleranceSpec t = *this;
  if (o.threshold) t.threshold = o.threshold;
  if (o.border) t.border = o.border;
  if (o.max_share) t.max_share = o.max_share;
  if (o.edge_mask) t.edge_mask = o.edge_mask;
  return t;
}

std::string ToleranceSpec::check() const {
  if (threshold && (*threshold < 0 || *threshold > 255))
    return "threshold " + std::to_string(*threshold) + ": must be in [0, 255] levels";
  if (border && (*border < 0 || *border > 4096))
    return "border " + std::to_string(*border) + ": must be in [0, 4096] pixels";
  if (max_share && !(*max_share >= 0 && *max_share <= 1))
    return "max_share " + std::to_string(*max_share) + ": must be in [0, 1]";
  return {};
}

std::string hex64(std::uint64_t v) {
  char b[19];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

namespace {

// The shortest text that reads back as the same double, as a TOML float.
std::string num(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  std::string s(b, r.ptr);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";  // a TOML float
  return s;
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) q += c;
  }
  return q + "\"";
}

class ManifestReader {
 public:
  explicit ManifestReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& why) {
    std::ostringstream os;
    os << path_;
    if (n && n->source().begin.line > 0) os << ":" << n->source().begin.line;
    os << ": " << key << ": " << why;
    throw std::invalid_argument(os.str());
  }
  template <class T>
  T get(const toml::table& t, const std::string& prefix, const char* key) {
    const toml::node* n = t.get(key);
    if (!n) fail(&t, prefix + key, "missing");
    const std::optional<T> v = n->value<T>();
    if (!v) fail(n, prefix + key, "has the wrong type");
    return *v;
  }
  template <class T>
  std::optional<T> maybe(const toml::table& t, const std::string& prefix, const char* key) {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    const std::optional<T> v = n->value<T>();
    if (!v) fail(n, prefix + key, "has the wrong type");
    return v;
  }
  std::uint64_t hash(const toml::table& t, const std::string& prefix, const char* key) {
    const std::string s = get<std::string>(t, prefix, key);
    std::uint64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v, 16);
    if (s.size() != 16 || r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(t.get(key), prefix + key, "'" + s + "' is not 16 hexadecimal digits");
    return v;
  }

 private:
  std::string path_;
};

}  // namespace

BaselineManifest read_manifest(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir))
    throw std::invalid_argument("no baseline folder " + dir + "; make one with --update");
  const std::string path = (fs::path(dir) / kManifestName).string();
  if (!fs::exists(path))
    throw std::invalid_argument(path + ": missing, so " + dir +
                                " is not a baseline; make one with --update");
  toml::table doc;
  try {
    doc = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(path + ":" + std::to_string(e.source().begin.line) + ": " +
                                std::string(e.description()));
  }
  ManifestReader r(path);
  BaselineManifest m;
  const toml::table* b = doc["baseline"].as_table();
  if (!b) r.fail(&doc, "[baseline]", "missing");
  m.format = static_cast<int>(r.get<std::int64_t>(*b, "baseline.", "format"));
  if (m.format != 1)
    r.fail(b->get("format"), "baseline.format",
           std::to_string(m.format) + ": this panservo reads format 1");
  m.panservo = r.get<std::string>(*b, "baseline.", "panservo");
  m.renderer = r.get<std::string>(*b, "baseline.", "renderer");
  m.scene = r.get<std::string>(*b, "baseline.", "scene");
  m.scene_hash = r.hash(*b, "baseline.", "scene_hash");
  const std::string size = r.get<std::string>(*b, "baseline.", "size");
  if (!parse_frame_size(size, m.width, m.height))
    r.fail(b->get("size"), "baseline.size",
           "'" + size + "' is not WIDTHxHEIGHT with sides from 64 to 8192");
  m.view = r.get<std::string>(*b, "baseline.", "view");
  if (m.view != "all" && !render::find_view(m.view))
    r.fail(b->get("view"), "baseline.view",
           "unknown view '" + m.view + "' (known: " + render::view_names() + ", all)");
  m.fps = r.get<double>(*b, "baseline.", "fps");
  if (!(m.fps > 0 && m.fps <= 1000)) r.fail(b->get("fps"), "baseline.fps", "must be in (0, 1000]");

  if (const toml::table* t = doc["tolerance"].as_table()) {
    if (auto v = r.maybe<std::int64_t>(*t, "tolerance.", "threshold"))
      m.tolerance.threshold = static_cast<int>(std::clamp<std::int64_t>(*v, -1, 256));
    if (auto v = r.maybe<std::int64_t>(*t, "tolerance.", "border"))
      m.tolerance.border = static_cast<int>(std::clamp<std::int64_t>(*v, -1, 1 << 20));
    m.tolerance.max_share = r.maybe<double>(*t, "tolerance.", "max_share");
    m.tolerance.edge_mask = r.maybe<bool>(*t, "tolerance.", "edge_mask");
    if (const std::string why = m.tolerance.check(); !why.empty()) r.fail(t, "[tolerance]", why);
  }

  const toml::array* frames = doc["frame"].as_array();
  if (!frames || frames->empty()) r.fail(&doc, "[[frame]]", "no frames");
  constexpr std::size_t kMaxFrames = 100000;
  constexpr double kMaxTime = 86400;
  if (frames->size() > kMaxFrames)
    r.fail(&doc, "[[frame]]", std::to_string(frames->size()) + " frames, more than 100000");
  for (const toml::node& n : *frames) {
    const toml::table* f = n.as_table();
    if (!f) r.fail(&n, "frame", "is not a table");
    BaselineFrame fr;
    fr.file = r.get<std::string>(*f, "frame.", "file");
    if (fr.file.empty() || fr.file.find('/') != std::string::npos || fr.file == "..")
      r.fail(f->get("file"), "frame.file", "'" + fr.file + "' must name a file in the folder");
    fr.t = r.get<double>(*f, "frame.", "t");
    if (!(fr.t >= 0 && fr.t <= kMaxTime)) r.fail(f->get("t"), "frame.t", "must be in [0, 86400] s");
    if (!m.frames.empty() && fr.t <= m.frames.back().t)
      r.fail(f->get("t"), "frame.t", "times must increase from frame to frame");
    fr.hash = r.hash(*f, "frame.", "hash");
    fr.file_hash = r.hash(*f, "frame.", "file_hash");
    m.frames.push_back(fr);
  }
  return m;
}

std::string manifest_toml(const BaselineManifest& m) {
  std::ostringstream os;
  os << "# A panservo check baseline (docs/regression.md): the frames beside this file and what\n"
        "# they were made from. `panservo check --update` rewrites it.\n\n"
     << "[baseline]\nformat = " << m.format << "\npanservo = " << quoted(m.panservo)
     << "\nrenderer = " << quoted(m.renderer) << "\nscene = " << quoted(m.scene)
     << "\nscene_hash = \"" << hex64(m.scene_hash) << "\"\nsize = \"" << m.width << "x" << m.height
     << "\"\nview = " << quoted(m.view) << "\nfps = " << num(m.fps) << "\n";
  const ToleranceSpec& t = m.tolerance;
  if (t.threshold || t.max_share || t.border || t.edge_mask) {
    os << "\n[tolerance]\n";
    if (t.threshold) os << "threshold = " << *t.threshold << "\n";
    if (t.max_share) os << "max_share = " << num(*t.max_share) << "\n";
    if (t.border) os << "border = " << *t.border << "\n";
    if (t.edge_mask) os << "edge_mask = " << (*t.edge_mask ? "true" : "false") << "\n";
  }
  for (const BaselineFrame& f : m.frames)
    os << "\n[[frame]]\nfile = " << quoted(f.file) << "\nt = " << num(f.t) << "\nhash = \""
       << hex64(f.hash) << "\"\nfile_hash = \"" << hex64(f.file_hash) << "\"\n";
  return os.str();
}

}  // namespace panservo
