#include "panservo/serial/params_wire.hpp"

#include <string_view>

#include "panservo/core/params.hpp"

namespace panservo::serial {

namespace {

bool is_choice(const Param<SceneConfig>* p) {
  return p->info.type == ParamType::choice;
}

}  // namespace

wire::ParamsLayout params_layout() {
  wire::ParamsLayout l;
  for (const Param<SceneConfig>* p : wire_params()) ++(is_choice(p) ? l.choices : l.reals);
  return l;
}

namespace {

// The schema text piece by piece (messages.hpp: kSchemaHead, PARAMS=..., kSchemaTail), to a
// string on the host or into its hash on a robot, which then needs no heap.
template <class Out>
void schema_pieces(Out out) {
  out(wire::kSchemaHead);
  out("PARAMS=");
  bool first = true;
  for (const bool choices : {false, true})
    for (const Param<SceneConfig>* p : wire_params())
      if (is_choice(p) == choices) {
        out(first ? (choices ? "u8 " : "f32 ") : (choices ? ",u8 " : ",f32 "));
        out(p->info.name());
        first = false;
      }
  const wire::ParamsLayout l = params_layout();
  for (std::size_t i = 4u * l.reals + l.choices; i < l.size(); ++i) out(",u8 reserved");
  out(wire::kSchemaTail);
}

}  // namespace

const std::string& link_schema() {
  static const std::string schema = [] {
    std::string s;
    schema_pieces([&s](std::string_view piece) { s += piece; });
    return s;
  }();
  return schema;
}

std::uint32_t link_schema_hash() {
  std::uint32_t h = 2166136261u;  // FNV-1a (messages.hpp: fnv1a32), over the pieces
  schema_pieces([&h](std::string_view piece) {
    for (const char ch : piece) h = (h ^ static_cast<std::uint8_t>(ch)) * 16777619u;
  });
  return h;
}

wire::Params params_message() {
  wire::Params m;
  m.layout = params_layout();
  return m;
}

wire::Params to_wire(const ControllerConfig& c) {
  SceneConfig sc;
  sc.controller = c;
  wire::Params m = params_message();
  std::size_t r = 0, k = 0;
  for (const Param<SceneConfig>* p : wire_params()) {
    const double v = p->get(sc);
    if (is_choice(p))
      m.choices[k++] = static_cast<std::uint8_t>(v);
    else
      m.reals[r++] = static_cast<float>(v);
  }
  return m;
}

bool params_valid(const wire::Params& m) {
  const wire::ParamsLayout l = params_layout();
  if (m.layout.reals != l.reals || m.layout.choices != l.choices) return false;
  std::size_t r = 0, k = 0;
  for (const Param<SceneConfig>* p : wire_params()) {
    const double v = is_choice(p) ? m.choices[k++] : static_cast<double>(m.reals[r++]);
    if (!p->info.accepts(v)) return false;
  }
  return true;
}

ControllerConfig from_wire(const wire::Params& m, const ControllerConfig& base) {
  SceneConfig sc;
  sc.controller = base;
  std::size_t r = 0, k = 0;
  for (const Param<SceneConfig>* p : wire_params())
    p->set(sc, is_choice(p) ? m.choices[k++] : static_cast<double>(m.reals[r++]));
  return sc.controller;
}

}  // namespace panservo::serial
