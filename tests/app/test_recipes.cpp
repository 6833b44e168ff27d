// The recipes of docs/contributing.md list every file their example touches. Each recipe's
// check is an HTML comment `<!-- Habits.Recipes: REGEX -->`; the paragraph that follows names
// the files (as `backticked/paths`). The source files of the tree (core, plugins, render, app,
// robot, the CMake files) whose text matches REGEX must be exactly those.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = PANSERVO_SOURCE_DIR;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool is_source(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".cpp" || e == ".hpp" || e == ".h" || e == ".c" || e == ".cmake" ||
         p.filename() == "CMakeLists.txt";
}

// The tree's files (relative paths) whose text matches `re`.
std::set<std::string> files_matching(const std::regex& re) {
  std::set<std::string> out;
  for (const char* top : {"core", "plugins", "render", "app", "robot", "cmake"})
    for (const auto& e : fs::recursive_directory_iterator(kRoot / top))
      if (e.is_regular_file() && is_source(e.path()) && std::regex_search(read(e.path()), re))
        out.insert(fs::relative(e.path(), kRoot).generic_string());
  if (std::regex_search(read(kRoot / "CMakeLists.txt"), re)) out.insert("CMakeLists.txt");
  return out;
}

struct Recipe {
  std::string regex;
  std::set<std::string> files;
};

std::vector<Recipe> recipes() {
  const std::string doc = read(kRoot / "docs" / "contributing.md");
  const std::regex check(R"(<!-- Habits\.Recipes: (.+?) -->\n((?:.+\n)+))");
  const std::regex path("`([A-Za-z0-9_./-]+/[A-Za-z0-9_.-]+|CMakeLists\\.txt)`");
  std::vector<Recipe> out;
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), check); it != std::sregex_iterator();
       ++it) {
    Recipe r{(*it)[1], {}};
    const std::string para = (*it)[2];
    for (auto p = std::sregex_iterator(para.begin(), para.end(), path); p != std::sregex_iterator();
         ++p)
      if (fs::exists(kRoot / (*p)[1].str()) && is_source((*p)[1].str())) r.files.insert((*p)[1]);
    out.push_back(std::move(r));
  }
  return out;
}

std::string list(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& f : s) out += "\n  " + f;
  return out.empty() ? " (none)" : out;
}

}  // namespace

TEST(Recipes, EachRecipesFileListIsEveryFileItsExampleTouches) {
  const std::vector<Recipe> all = recipes();
  // A gain, a panel, a back-end, a capability, a back-end decorator.
  ASSERT_GE(all.size(), 5u) << "docs/contributing.md lost its recipe checks";
  for (const Recipe& r : all) {
    const std::set<std::string> found = files_matching(std::regex(r.regex));
    std::set<std::string> missing, extra;
    for (const std::string& f : found)
      if (!r.files.count(f)) missing.insert(f);
    for (const std::string& f : r.files)
      if (!found.count(f)) extra.insert(f);
    EXPECT_TRUE(missing.empty() && extra.empty())
        << "the recipe checked by /" << r.regex << "/ in docs/contributing.md:\n"
        << "files the example touches that it does not list:" << list(missing)
        << "\nfiles it lists that the example does not touch:" << list(extra);
  }
}
