// The parameter table as documentation: docs/scenes.md's key tables and `panservo params`.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace panservo {

// The Markdown table of the parameters of section `section` whose key starts with one of
// `tables` ("controller" matches "controller.k0"; empty: all of the section's).
std::string params_markdown(std::string_view section, const std::vector<std::string>& tables);

// Checks a Markdown page's generated blocks, each between
//   <!-- params SECTION [TABLE ...] -->   and   <!-- end params -->
// against params_markdown. Returns one line per block that differs (with the text it should
// have) and per parameter no block lists; empty when the page agrees with the table.
std::vector<std::string> check_params_doc(std::string_view page);
// The page with every block regenerated.
std::string update_params_doc(std::string_view page);

}  // namespace panservo
