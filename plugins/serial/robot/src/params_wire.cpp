#include "panservo/serial/params_wire.hpp"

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

const std::string& link_schema() {
  static const std::string schema = [] {
    std::string fields;
    for (const Param<SceneConfig>* p : wire_params())
      if (!is_choice(p))
        fields += (fields.empty() ? "f32 " : ",f32 ") + std::string(p->info.name());
    for (const Param<SceneConfig>* p : wire_params())
      if (is_choice(p)) fields += (fields.empty() ? "u8 " : ",u8 ") + std::string(p->info.name());
    const wire::ParamsLayout l = params_layout();
    for (std::size_t i = 4u * l.reals + l.choices; i < l.size(); ++i) fields += ",u8 reserved";
    return std::string(wire::kSchemaHead) + "PARAMS=" + fields + wire::kSchemaTail;
  }();
  return schema;
}

std::uint32_t link_schema_hash() {
  static const std::uint32_t h = wire::fnv1a32(link_schema().c_str());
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
    if (!p->info.check(v).empty()) return false;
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
