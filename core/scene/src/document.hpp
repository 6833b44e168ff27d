// The parsed TOML of a scene (private to the scene layer).
#pragma once

#include <string>

#include <toml++/toml.h>

#include "panservo/scene/scene.hpp"

namespace panservo {

struct SceneDocument {
  toml::table table;  // the whole validated document, overrides applied
};

// The node at a dotted path ("terrain.patch[1].friction"), or null.
const toml::node* find_node(const Scene& s, std::string_view key);
// Scene::fail with the node to show (an element of the key's value).
[[noreturn]] void fail_at(const Scene& s, std::string_view key, const toml::node* node,
                          std::string_view why);
// A value as the user wrote it (shortest round-trip form for floats).
std::string show(const toml::node& n);

}  // namespace panservo
