#include "panservo/scene/locate.hpp"

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <cstdlib>

// The install layout, relative to the prefix (cmake/Install.cmake), and the build tree.
#ifndef PANSERVO_INSTALL_BINDIR
#define PANSERVO_INSTALL_BINDIR "bin"
#endif
#ifndef PANSERVO_INSTALL_PYDIR
#define PANSERVO_INSTALL_PYDIR "lib/python3/dist-packages/panservo"
#endif
#ifndef PANSERVO_INSTALL_DATADIR
#define PANSERVO_INSTALL_DATADIR "share/panservo"
#endif
#ifndef PANSERVO_INSTALL_MODULEDIR
#define PANSERVO_INSTALL_MODULEDIR "lib/panservo"
#endif

namespace panservo {

namespace fs = std::filesystem;

namespace {

// Whether `dir` ends with the components of `tail`.
bool ends_with(const fs::path& dir, const fs::path& tail) {
  std::vector<fs::path> d(dir.begin(), dir.end()), t(tail.begin(), tail.end());
  while (!d.empty() && d.back().empty()) d.pop_back();  // a trailing separator
  return t.size() <= d.size() && std::equal(t.rbegin(), t.rend(), d.rbegin());
}

bool is_under(const fs::path& dir, const fs::path& root) {
  const fs::path rel = dir.lexically_relative(root);
  return !rel.empty() && *rel.begin() != "..";
}

struct Layout {
  enum Kind { kInstalled, kBuildTree, kNone } kind = kNone;
  fs::path prefix;  // kInstalled
};

// An installed program is <prefix>/bin/panservo and the Python module
// <prefix>/lib/python3/dist-packages/panservo/_panservo*.so, with <prefix>/share/panservo or
// <prefix>/lib/panservo beside; a program of the build tree is anywhere under it.
const Layout& layout() {
  static const Layout l = [] {
    Layout out;
    std::error_code ec;
    const fs::path dir = self_path().parent_path();
    for (const fs::path& tail :
         {fs::path(PANSERVO_INSTALL_BINDIR), fs::path(PANSERVO_INSTALL_PYDIR)}) {
      if (!ends_with(dir, tail)) continue;
      fs::path prefix = dir;
      for (auto it = tail.begin(); it != tail.end(); ++it) prefix = prefix.parent_path();
      if (fs::is_directory(prefix / PANSERVO_INSTALL_DATADIR, ec) ||
          fs::is_directory(prefix / PANSERVO_INSTALL_MODULEDIR, ec)) {
        out.kind = Layout::kInstalled;
        out.prefix = prefix;
        return out;
      }
    }
#ifdef PANSERVO_BUILD_DIR
    if (is_under(dir, fs::weakly_canonical(PANSERVO_BUILD_DIR, ec))) out.kind = Layout::kBuildTree;
#endif
    return out;
  }();
  return l;
}

const char* env_value(const char* name) {
  const char* v = name ? std::getenv(name) : nullptr;
  return v && *v ? v : nullptr;
}

}  // namespace

fs::path self_path() {
  // The object that holds this variable: the program, or the shared object it was linked into.
  static const char anchor = 0;
  Dl_info info{};
  link_map* map = nullptr;
  std::error_code ec;
  if (dladdr1(&anchor, &info, reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP) && map &&
      map->l_name && map->l_name[0]) {  // the program's own link map has no name
    const fs::path p = fs::weakly_canonical(map->l_name, ec);
    if (!ec) return p;
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

fs::path data_dir() {
  if (const char* env = env_value("PANSERVO_ASSETS_DIR")) return env;
  const Layout& l = layout();
  if (l.kind == Layout::kInstalled) return l.prefix / PANSERVO_INSTALL_DATADIR;
#ifdef PANSERVO_SOURCE_ASSETS
  if (l.kind == Layout::kBuildTree) return PANSERVO_SOURCE_ASSETS;
#endif
  return {};
}

fs::path module_path(const std::string& file, const char* env) {
  if (const char* v = env_value(env)) return v;
  const Layout& l = layout();
  if (l.kind == Layout::kInstalled) return l.prefix / PANSERVO_INSTALL_MODULEDIR / file;
#ifdef PANSERVO_BUILD_DIR
  if (l.kind == Layout::kBuildTree) return fs::path(PANSERVO_BUILD_DIR) / file;
#endif
  // Neither: where an installed program beside it would have it.
  return self_path().parent_path().parent_path() / PANSERVO_INSTALL_MODULEDIR / file;
}

std::string module_error(const std::string& needer, const fs::path& path, const std::string& why,
                         const std::string& target, const std::string& option) {
  return needer + " needs " + path.string() + ", which did not load (" + why +
         "): it is installed by the Debian package panservo, built by the target " + target +
         " (CMake option " + option + ")";
}

std::vector<std::string> bundled_scenes() {
  std::vector<std::string> out;
  const fs::path dir = data_dir();
  if (dir.empty()) return out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "scenes", ec))
    if (e.path().extension() == ".toml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace panservo
