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
#include "panservo/scene/keys.hpp"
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
    if (p.info().scalar()) out.push_back(p);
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

// Every key the code names is in its section's table (what main checks at start-up), and one
// that is not is reported and refused with an exception, not dereferenced as null.
TEST(ParamKeys, EveryNamedKeyIsInItsSectionsTable) {
  EXPECT_TRUE(check_named_keys().empty()) << check_named_keys().front();
  EXPECT_GE(named_keys().size(), 10u);
  for (const ParamKey& k : named_keys()) {
    ASSERT_NE(find_section(k.section), nullptr) << k.key << ": section " << k.section;
    EXPECT_EQ(param_info(k).key, k.key);
  }
  EXPECT_THROW((void)param_info(ParamKey{"core", "nf.no_such_key"}), std::logic_error);
  EXPECT_THROW((void)param_info(ParamKey{"vision", "nf.kind"}), std::logic_error);  // not its
  EXPECT_THROW((void)core_param("nf.no_such_key"), std::logic_error);
}

// Vectors and texts are entries like the scalars: read by the table, written back by the
// scene writer, read by get_param_vector / get_param_string.
TEST(ParamTable, EveryVectorAndTextIsReadAndWrittenBack) {
  int vectors = 0, texts = 0;
  for (const ParamRef& p : all_params()) {
    const ParamInfo& i = p.info();
    if (i.indexed() || !p.section->bound(p.index)) continue;
    if (i.type == ParamType::vector) {
      ++vectors;
      const Scene s = parse_scene(kMinimal, "s.toml");
      std::vector<double> v = *get_param_vector(s, i.key);
      ASSERT_EQ(v.size(), i.size) << i.key;
      for (double& x : v) x += 0.125;  // a small move keeps the goal and the start in V
      std::string set = std::string(i.key) + "=[";
      for (std::size_t k = 0; k < v.size(); ++k) set += (k ? ", " : "") + std::to_string(v[k]);
      const Scene moved = parse_scene(kMinimal, "s.toml", {set + "]"});
      EXPECT_EQ(*get_param_vector(moved, i.key), v) << set;
      const Scene again = parse_scene(write_scene(moved), "written.toml");
      EXPECT_EQ(*get_param_vector(again, i.key), v) << set << " after write_scene";
      EXPECT_FALSE(get_param(s, i.key)) << i.key << " is not a scalar";
    }
    if (i.type == ParamType::text) {
      ++texts;
      const Scene s = parse_scene(kMinimal, "s.toml");
      EXPECT_EQ(*get_param_string(s, i.key), i.def_text) << i.key;
    }
  }
  EXPECT_GE(vectors, 2);  // goal.p, initial.p
  EXPECT_GE(texts, 1);    // sim.plant
  const Scene s = parse_scene(kMinimal, "s.toml");
  EXPECT_EQ(*get_param_vector(s, keys::kGoalP),
            (std::vector<double>{s.nf.z_goal[0], s.nf.z_goal[1]}));
  EXPECT_EQ(*get_param_string(s, keys::kSimPlant), s.sim.plant);
}

// The caches of phi and Upsilon2 key on every entry that affects the NF or the sensor: each
// changes the key when it changes, an entry without the flags does not; and every NF entry
// lives in SceneConfig::nf, so nf_cache_key (the level sets' key, from an NfParams) sees it.
TEST(ParamTable, CacheKeysFollowTheEntriesThatAffectThem) {
  const Scene base = parse_scene(kMinimal, "s.toml");
  const SceneConfig& bc = base;
  const unsigned nf = kAffectsNf | kAffectsSensor;
  int affecting = 0;
  for (const Param<SceneConfig>& p : core_params()) {
    if (!p.access.set) continue;
    SceneConfig c = bc;
    p.set(c, other_value(p.info));
    const bool changed = cache_key(core_params(), c, nf) != cache_key(core_params(), bc, nf);
    EXPECT_EQ(changed, (p.info.affects & nf) != 0) << p.info.key;
    affecting += changed;
    if (p.info.affects & kAffectsNf) {
      EXPECT_NE(nf_cache_key(c.nf), nf_cache_key(bc.nf)) << p.info.key << " outside nf";
      SceneConfig only_nf;
      only_nf.nf = c.nf;
      EXPECT_EQ(p.get(only_nf), p.get(c)) << p.info.key << " is not stored in SceneConfig::nf";
    }
  }
  EXPECT_GE(affecting, 6);  // h, half FOV, goal alpha, kind, eps, k, alpha weight
  // The vector entries too (the goal's position).
  SceneConfig c = bc;
  c.nf.z_goal[0] += 0.1;
  EXPECT_NE(nf_cache_key(c.nf), nf_cache_key(bc.nf));
  // Every core entry says what it affects.
  for (const Param<SceneConfig>& p : core_params()) EXPECT_NE(p.info.affects, 0u) << p.info.key;
}
}  // namespace
}  // namespace panservo
