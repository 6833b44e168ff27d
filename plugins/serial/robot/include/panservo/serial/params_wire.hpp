// The PARAMS message from the parameter table: its layout, its part of the link's schema, and
// the conversion of a controller configuration to and from it. A new table entry with the
// flag kWire is carried, checked and named in the schema with no change here.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>

#include "panservo/core/controller.hpp"
#include "panservo/serial/messages.hpp"

namespace panservo::serial {

// The counts of the table's PARAMS entries.
wire::ParamsLayout params_layout();
// The whole schema text (messages.hpp, kSchemaHead ... kSchemaTail) and its hash, HELLO's.
const std::string& link_schema();
std::uint32_t link_schema_hash();

// An empty PARAMS with the layout set, to decode into.
wire::Params params_message();
// An empty message of type M to decode into (PARAMS with its layout).
template <class M>
M empty_message() {
  if constexpr (std::is_same_v<M, wire::Params>)
    return params_message();
  else
    return M{};
}
wire::Params to_wire(const ControllerConfig& c);
// Every value inside its table entry's range.
bool params_valid(const wire::Params& p);
// Call only with params_valid(p); the modes and gains PARAMS does not carry come from `base`.
ControllerConfig from_wire(const wire::Params& p, const ControllerConfig& base = {});

}  // namespace panservo::serial
