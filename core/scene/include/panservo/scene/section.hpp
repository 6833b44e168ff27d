// Sections of the scene schema. Each part of panservo that reads scene keys (the core, the
// terrain, each back-end) registers one section: its parameters (Param<C> entries of the one
// parameter table) and a reader for what is not a plain scalar. Scenes are read once, at load
// time, into each section's typed configuration C.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/params.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {

// What a section's reader sees of the document: values by key, no TOML. Every refusal names
// file, line, key and value.
class SceneReader {
 public:
  explicit SceneReader(const Scene& scene) : scene_(scene) {}

  const Scene& scene() const { return scene_; }
  bool has(std::string_view key) const;
  // Entries of an array of tables ("terrain.patch"); 0 when absent.
  std::size_t count(std::string_view key) const;
  // A number with a table entry's default, range and required flag; `key` may be an indexed
  // form of info.key ("disturbance.push[2].t" for "disturbance.push[].t").
  double number(std::string_view key, const ParamInfo& info) const;
  // info.size reals; zeros when absent (or refused when info is required).
  std::vector<double> vector(std::string_view key, const ParamInfo& info) const;
  // A convex polygon [[x, y], ...], either winding, returned counter-clockwise.
  std::vector<Vec2> polygon(std::string_view key) const;
  std::string text(std::string_view key, std::string_view def) const;
  [[noreturn]] void fail(std::string_view key, std::string_view why) const {
    scene_.fail(key, why);
  }

 private:
  const Scene& scene_;
};

// A section, whatever its configuration type (the registry's view).
class Section {
 public:
  virtual ~Section() = default;
  // Registry name ("core", "terrain", "box2d", "link").
  virtual std::string_view name() const = 0;
  // Title for docs/scenes.md and panservo params.
  virtual std::string_view title() const = 0;
  virtual std::span<const ParamInfo* const> params() const = 0;
  // Parameter i of the scene's typed configuration of this section: a scalar (its number), a
  // text, a vector (info.size reals).
  virtual double get(const Scene& s, std::size_t i) const = 0;
  virtual void set(Scene& s, std::size_t i, double v) const = 0;
  virtual std::string get_text(const Scene& s, std::size_t i) const = 0;
  virtual std::vector<double> get_vector(const Scene& s, std::size_t i) const = 0;
  // Whether parameter i has accessors (not read by the section's reader alone).
  virtual bool bound(std::size_t i) const = 0;
  // Scalar parameter i of a default-constructed configuration (tests: the table's defaults
  // agree with the struct's).
  virtual double default_value(std::size_t i) const = 0;
  // Reads this section from the document into s (its scalars, then its reader).
  virtual void read(Scene& s) const = 0;
};

template <class C>
struct SectionSpec {
  std::string_view name, title;
  std::span<const Param<C>> params;
  // Non-scalar keys and checks across keys, after the scalars are in `c`.
  void (*read)(const SceneReader& r, C& c) = nullptr;
  // Where the configuration lives in a Scene; null: Scene::sections[name].
  C& (*slot)(Scene& s) = nullptr;
};

void register_section(std::unique_ptr<Section> section);
// Every section, in registration order (the core first, then the terrain).
std::span<const std::unique_ptr<Section>> sections();
const Section* find_section(std::string_view name);

// One parameter wherever it lives.
struct ParamRef {
  const Section* section = nullptr;
  std::size_t index = 0;
  const ParamInfo& info() const { return *section->params()[index]; }
};
std::optional<ParamRef> find_param(std::string_view key);
// Every parameter of every section, in order.
std::vector<ParamRef> all_params();

namespace detail {

template <class C>
class TypedSection final : public Section {
 public:
  explicit TypedSection(const SectionSpec<C>& spec) : spec_(spec) {
    for (const Param<C>& p : spec_.params) infos_.push_back(&p.info);
  }
  std::string_view name() const override { return spec_.name; }
  std::string_view title() const override { return spec_.title; }
  std::span<const ParamInfo* const> params() const override { return infos_; }
  double get(const Scene& s, std::size_t i) const override {
    return spec_.params[i].get(slot(const_cast<Scene&>(s)));
  }
  void set(Scene& s, std::size_t i, double v) const override { spec_.params[i].set(slot(s), v); }
  std::string get_text(const Scene& s, std::size_t i) const override {
    return std::string(spec_.params[i].access.get_text(slot(const_cast<Scene&>(s))));
  }
  std::vector<double> get_vector(const Scene& s, std::size_t i) const override {
    std::vector<double> v(spec_.params[i].info.size);
    spec_.params[i].access.get_vector(slot(const_cast<Scene&>(s)), v.data());
    return v;
  }
  bool bound(std::size_t i) const override {
    const ParamAccess<C>& a = spec_.params[i].access;
    return a.get || a.get_text || a.get_vector;
  }
  double default_value(std::size_t i) const override {
    const C c{};
    return spec_.params[i].get(c);
  }
  void read(Scene& s) const override {
    if (!spec_.slot) s.sections[std::string(spec_.name)] = C{};
    C& c = slot(s);
    const SceneReader r(s);
    // In table order, so that the first bad key of the table is the one refused; every kind
    // by its accessors, the rest (polygons, table arrays) by the section's reader.
    for (const Param<C>& p : spec_.params) {
      const ParamAccess<C>& a = p.access;
      if (a.set)
        a.set(c, r.number(p.info.key, p.info));
      else if (a.set_text)
        a.set_text(c, r.text(p.info.key, p.info.def_text));
      else if (a.set_vector)
        a.set_vector(c, r.vector(p.info.key, p.info).data());
    }
    if (spec_.read) spec_.read(r, c);
  }

 private:
  C& slot(Scene& s) const {
    return spec_.slot ? spec_.slot(s) : std::any_cast<C&>(s.sections.at(std::string(spec_.name)));
  }
  SectionSpec<C> spec_;
  std::vector<const ParamInfo*> infos_;
};

}  // namespace detail

// Registers a section at static initialisation: `const bool r = register_section(spec);`.
template <class C>
bool register_section(const SectionSpec<C>& spec) {
  register_section(std::make_unique<detail::TypedSection<C>>(spec));
  return true;
}

}  // namespace panservo
