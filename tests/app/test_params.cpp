// The parameter table: one entry reaches the scene reader, --set, the writer, the docs and
// the typed configurations; every entry is checked, so a new one is tested by being added.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "minimal_scene.hpp"
#include "panservo/scene/docs.hpp"
#include "panservo/scene/section.hpp"

namespace panservo {
namespace {

const char* const kMinimal = test::kMinimalScene;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A value inside the entry's range other than its default (a choice: another one).
double other_value(const ParamInfo& p) {
  if (p.type == ParamType::choice) return p.def == 0 ? 1 : 0;
  const ParamRange& r = p.range;
  double v = p.def == 0 ? 1 : p.def * 1.5;
  if (!r.contains(v)) v = std::isfinite(r.hi) ? (p.def + r.hi) / 2 : p.def + 1;
  if (p.type == ParamType::integer) v = std::round(v);
  return v;
}

std::string text_of(const ParamInfo& p, double v) {
  if (p.type == ParamType::choice) return std::string(p.choices[static_cast<std::size_t>(v)]);
  std::ostringstream os;
  os.precision(17);
  os << v;
  std::string t = os.str();
  if (p.type == ParamType::real && t.find_first_of(".e") == std::string::npos) t += ".0";
  return t;
}

std::vector<ParamRef> scalars() {
  std::vector<ParamRef> out;
  for (const ParamRef& p : all_params())
    if (p.info().scalar() && p.info().key.find("[]") == std::string_view::npos) out.push_back(p);
  return out;
}

TEST(ParamTable, HasTheSectionsOfTheCoreAndThePlugins) {
  for (const char* s : {"core", "terrain", "box2d", "link"})
    EXPECT_NE(find_section(s), nullptr) << s;
  EXPECT_GE(scalars().size(), 40u);
  // One key, one entry.
  std::set<std::string_view> keys;
  for (const ParamRef& p : all_params())
    EXPECT_TRUE(keys.insert(p.info().key).second) << p.info().key;
}

TEST(ParamTable, DefaultsAgreeWithTheTypedConfigs) {
  const Scene s = parse_scene(kMinimal, "s.toml");
  for (const ParamRef& p : scalars()) {
    const ParamInfo& i = p.info();
    if (i.flags & kRequired) continue;
    EXPECT_EQ(p.section->default_value(p.index), i.def) << i.key << ": struct vs table";
    EXPECT_EQ(*get_param(s, i.key), i.def) << i.key << ": a scene without it";
    EXPECT_TRUE(i.check(i.def).empty()) << i.key << ": the default is outside the range";
  }
}

TEST(ParamTable, EveryScalarIsReadFromAFileAndFromSet) {
  for (const ParamRef& p : scalars()) {
    const ParamInfo& i = p.info();
    if (i.key == "initial.theta" || i.key == "initial.alpha" || i.key == "goal.alpha" ||
        i.key.substr(0, 7) == "camera." || i.key.substr(0, 7) == "beacon.")
      continue;  // they move the start or the goal out of V; covered by test_scene
    const double v = other_value(i);
    const std::string set = std::string(i.key) + "=" + text_of(i, v);
    // Cross-key rules: the Box2D control rate must divide the physics rate.
    std::vector<std::string> ov = {set};
    if (i.key == "sim.physics_hz") ov.push_back("controller.rate_hz=" + text_of(i, v));
    if (i.key == "controller.rate_hz") ov.push_back("sim.physics_hz=" + text_of(i, v * 10));
    const Scene s = parse_scene(kMinimal, "s.toml", ov);
    EXPECT_EQ(*get_param(s, i.key), v) << set;
    // And written back by the scene writer.
    const Scene again = parse_scene(write_scene(s), "written.toml");
    EXPECT_EQ(*get_param(again, i.key), v) << set << " after write_scene";
  }
}

// Numbers are written in the shortest form that reads back exactly, floats stay floats, and
// the text is read back to the same values.
TEST(ParamTable, TheWriterWritesTheShortestNumberThatReadsBack) {
  const Scene s = parse_scene(kMinimal, "s.toml",
                              {"controller.eps_angle=0.03", "controller.k0=4", "nf.eps=1e-5",
                               "controller.k1=0.1", "sim.duration=20.000000000000004"});
  const std::string text = write_scene(s);
  for (const char* line : {"eps_angle = 0.03\n", "k0 = 4.0\n", "k1 = 0.1\n", "eps = 1e-05\n",
                           "duration = 20.000000000000004\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << " in\n" << text;
  EXPECT_EQ(text.find("9999999"), std::string::npos) << text;
  const Scene again = parse_scene(text, "written.toml");
  for (const char* key : {"controller.eps_angle", "controller.k0", "nf.eps", "sim.duration"})
    EXPECT_EQ(*get_param(again, key), *get_param(s, key)) << key;
  EXPECT_EQ(scene_hash(again), scene_hash(s));
}

TEST(ParamTable, EveryScalarRefusesWhatItsRangeExcludes) {
  for (const ParamRef& p : scalars()) {
    const ParamInfo& i = p.info();
    std::vector<std::string> bad;
    if (i.type == ParamType::choice) bad.push_back("\"no-such-choice\"");
    const auto step = [](double x) { return std::max(1.0, std::abs(x)); };
    if (std::isfinite(i.range.lo))
      bad.push_back(text_of(ParamInfo{}, i.range.lo - step(i.range.lo)));
    if (std::isfinite(i.range.hi))
      bad.push_back(text_of(ParamInfo{}, i.range.hi + step(i.range.hi)));
    if (i.type != ParamType::choice) bad.push_back("\"text\"");
    for (const std::string& b : bad) {
      const std::string set = std::string(i.key) + "=" + b;
      try {
        (void)parse_scene(kMinimal, "s.toml", {set});
        ADD_FAILURE() << set << " was accepted";
      } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("--set " + set + ": " + std::string(i.key)),
                  std::string::npos)
            << e.what();
      }
      Scene s = parse_scene(kMinimal, "s.toml");
      if (i.type != ParamType::choice && b[0] != '"') {
        EXPECT_FALSE(set_param(s, i.key, std::stod(b)).empty()) << set;
      }
    }
  }
}

TEST(ParamTable, LiveEntriesHaveWhatTheGuiNeeds) {
  for (const ParamRef& p : all_params()) {
    const ParamInfo& i = p.info();
    if (!i.live()) continue;
    EXPECT_FALSE(i.label.empty()) << i.key;
    EXPECT_FALSE(i.help.empty()) << i.key;
    if (i.type == ParamType::real) {
      EXPECT_LT(i.slider.lo, i.slider.hi) << i.key << ": no slider range";
      EXPECT_TRUE(i.check(i.slider.lo).empty() && i.check(i.slider.hi).empty())
          << i.key << ": slider beyond the range";
    }
  }
}

TEST(ParamTable, DocsScenesMdIsTheTable) {
  const std::string page = read(PANSERVO_SOURCE_DIR "/docs/scenes.md");
  ASSERT_FALSE(page.empty());
  for (const std::string& problem : check_params_doc(page))
    ADD_FAILURE() << "docs/scenes.md: " << problem
                  << "\n(run: panservo params --update-doc docs/scenes.md)";
}

TEST(ParamTable, DocsCheckCatchesAStaleRow) {
  std::string page = read(PANSERVO_SOURCE_DIR "/docs/scenes.md");
  const auto at = page.find("| `controller.k1` |");
  ASSERT_NE(at, std::string::npos);
  page.insert(at, "| `controller.k9` | number | 1 | | | | stale |\n");
  EXPECT_FALSE(check_params_doc(page).empty());
  EXPECT_TRUE(check_params_doc(update_params_doc(page)).empty());
}

}  // namespace
}  // namespace panservo
