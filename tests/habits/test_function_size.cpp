// No function over 120 lines (docs/contributing.md): every C and C++ source of the tree is read
// and each function longer than that is named, file:line, with its length.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "habits/function_size.hpp"

namespace fs = std::filesystem;
using panservo::habits::function_spans;
using panservo::habits::FunctionSpan;

namespace {

constexpr int kMaxLines = 120;

// A function `name` whose body spans `lines` lines (closing brace's line minus opening's).
std::string function_of(const std::string& name, int lines) {
  std::string s = "int " + name + "(int x) {\n";
  for (int k = 2; k < lines; ++k) s += "  x += " + std::to_string(k) + ";\n";
  return s + "  return x;\n}\n";
}

const FunctionSpan* find(const std::vector<FunctionSpan>& spans, const std::string& name) {
  const auto it = std::find_if(spans.begin(), spans.end(),
                               [&](const FunctionSpan& s) { return s.name == name; });
  return it == spans.end() ? nullptr : &*it;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(HabitsFunctionSize, CountsLinesAsClangTidyDoes) {
  const auto spans = function_spans("namespace a {\n" + function_of("f", 121) + "}\n");
  ASSERT_EQ(spans.size(), 1u);
  EXPECT_EQ(spans[0].name, "f");
  EXPECT_EQ(spans[0].line, 2);
  EXPECT_EQ(spans[0].lines, 121);
}

TEST(HabitsFunctionSize, ReadsMembersConstructorsOperatorsAndMacros) {
  const std::string text = R"(
template <class T>
struct Box : Base<T> {
 public:
  explicit Box(int a) noexcept : a_{a}, b_(a) {
    int k = 0;
  }
  int operator()(int x) const {
    return x;
  }
  bool operator==(const Box& o) const {
    return a_ == o.a_;
  }
  int a_{0};
  int b_ = 1;
};
int Box2::step(double dt) const {
  auto f = [](int k) {
    return k;
  };
  const char* s = "}{";
  return f('}');
}
TEST(Suite, Name) {
  EXPECT_EQ(1'000, 1000);
}
)";
  const auto spans = function_spans(text);
  ASSERT_EQ(spans.size(), 5u);
  ASSERT_NE(find(spans, "Box"), nullptr);
  EXPECT_EQ(find(spans, "Box")->lines, 2);
  ASSERT_NE(find(spans, "operator()"), nullptr);
  ASSERT_NE(find(spans, "operator=="), nullptr);
  ASSERT_NE(find(spans, "Box2::step"), nullptr);
  EXPECT_EQ(find(spans, "Box2::step")->lines, 6);
  ASSERT_NE(find(spans, "TEST(Suite, Name)"), nullptr);
}

TEST(HabitsFunctionSize, DataTablesAreNotFunctions) {
  std::string table = "constexpr P kCore[] = {\n";
  for (int k = 0; k < 200; ++k) table += "  {.key = \"k\", .f = [](auto& c) { return c.x; }},\n";
  table += "};\nconst Foo kX{\n";
  for (int k = 0; k < 200; ++k) table += "  " + std::to_string(k) + ",\n";
  table += "};\n";
  const auto spans = function_spans(table + function_of("g", 3));
  ASSERT_EQ(spans.size(), 1u);
  EXPECT_EQ(spans[0].name, "g");
}

TEST(HabitsFunctionSize, CommentsStringsAndDirectivesHoldNoBraces) {
  const std::string text = "// {\n/* { */\n#define OPEN {\nconst char* s = R\"x({)x\";\n" +
                           function_of("h", 4) + "char c = '{';\n" + function_of("k", 2);
  const auto spans = function_spans(text);
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(spans[0].name, "h");
  EXPECT_EQ(spans[0].lines, 4);
  EXPECT_EQ(spans[1].name, "k");
}

// The rule itself: names every function of the tree over 120 lines.
TEST(Habits, FunctionSize) {
  const fs::path root = PANSERVO_SOURCE_DIR;
  std::vector<fs::path> files;
  for (const char* part : {"core", "app", "plugins", "render", "robot", "tests"}) {
    for (const auto& e : fs::recursive_directory_iterator(root / part)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() &&
          (ext == ".cpp" || ext == ".hpp" || ext == ".h" || ext == ".c" || ext == ".cc")) {
        files.push_back(e.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  ASSERT_GT(files.size(), 100u) << "the tree's sources were not found under " << root;
  std::string too_long;
  int functions = 0;
  for (const auto& f : files) {
    for (const auto& s : function_spans(read_file(f))) {
      ++functions;
      if (s.lines > kMaxLines) {
        too_long += "\n  " + fs::relative(f, root).string() + ":" + std::to_string(s.line) + ": " +
                    s.name + ": " + std::to_string(s.lines) + " lines";
      }
    }
  }
  EXPECT_GT(functions, 1000);
  EXPECT_TRUE(too_long.empty()) << "functions over " << kMaxLines
                                << " lines (docs/contributing.md):" << too_long;
}
