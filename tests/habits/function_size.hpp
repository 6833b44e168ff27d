// The length of every function in a C or C++ source, read as text (docs/contributing.md, "No
// function over 120 lines"). A function's length is counted as clang-tidy's
// readability-function-size counts it: the line of its closing brace minus the line of its
// opening one. Lambdas and local classes count in the function that holds them; data
// (`constexpr P kCore[] = {...}`, `const Foo kX{...}`) is not a function.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace panservo::habits {

struct FunctionSpan {
  std::string name;  // as written before its parameters: `run_certify`, `Box2dBackend::step`
  int line = 0;      // the line of its opening brace (1-based)
  int lines = 0;     // closing brace's line minus opening brace's line
};

// Every function defined at namespace or class scope in `text`.
std::vector<FunctionSpan> function_spans(std::string_view text);

// `text` with comments, string and character literals and preprocessor lines blanked out
// (new lines kept, so that line numbers hold).
std::string code_only(std::string_view text);

}  // namespace panservo::habits
