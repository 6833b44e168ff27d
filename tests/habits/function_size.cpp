#include "habits/function_size.hpp"

#include <cctype>
#include <string>
#include <string_view>
#include <vector>

namespace panservo::habits {
namespace {

bool ident_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

// Whether the ' at `i` separates digits (1'000), not opens a character literal.
bool digit_separator(std::string_view t, std::size_t i) {
  std::size_t j = i;
  while (j > 0 && (ident_char(t[j - 1]) || t[j - 1] == '\'')) --j;
  return j < i && std::isdigit(static_cast<unsigned char>(t[j])) != 0;
}

// Whether the " at `i` opens a raw string: R" with no identifier before the R but its prefix.
bool raw_string_start(std::string_view t, std::size_t i) {
  if (i == 0 || t[i - 1] != 'R') return false;
  std::size_t j = i - 1;
  while (j > 0 && (t[j - 1] == 'u' || t[j - 1] == 'U' || t[j - 1] == 'L' || t[j - 1] == '8')) --j;
  return j == 0 || !ident_char(t[j - 1]);
}

// Blanks t[from, to) but its new lines.
void blank(std::string& out, std::size_t from, std::size_t to) {
  for (std::size_t k = from; k < to && k < out.size(); ++k) {
    if (out[k] != '\n') out[k] = ' ';
  }
}

// The end of the literal opened by the quote at `i` (one past its closing quote).
std::size_t literal_end(std::string_view t, std::size_t i) {
  const char q = t[i];
  std::size_t k = i + 1;
  while (k < t.size() && t[k] != q && t[k] != '\n') k += t[k] == '\\' ? 2 : 1;
  return k < t.size() ? k + 1 : t.size();
}

// The end of the raw string whose quote is at `i` (one past its closing quote).
std::size_t raw_string_end(std::string_view t, std::size_t i) {
  const std::size_t open = t.find('(', i);
  if (open == std::string_view::npos) return t.size();
  std::string close(1, ')');  // )delimiter"
  close.append(t.substr(i + 1, open - i - 1));
  close.push_back('"');
  const std::size_t end = t.find(close, open);
  return end == std::string_view::npos ? t.size() : end + close.size();
}

// The end of the preprocessor line starting at `i` (its new line, continuations included).
std::size_t directive_end(std::string_view t, std::size_t i) {
  std::size_t k = i;
  while (k < t.size() && !(t[k] == '\n' && (k == 0 || t[k - 1] != '\\'))) ++k;
  return k;
}

}  // namespace

std::string code_only(std::string_view t) {
  std::string out(t);
  bool line_start = true;
  std::size_t i = 0;
  while (i < t.size()) {
    const char c = t[i];
    std::size_t end = i;
    if (line_start && c == '#') {
      end = directive_end(t, i);
    } else if (c == '/' && i + 1 < t.size() && t[i + 1] == '/') {
      end = t.find('\n', i);
      if (end == std::string_view::npos) end = t.size();
    } else if (c == '/' && i + 1 < t.size() && t[i + 1] == '*') {
      end = t.find("*/", i + 2);
      end = end == std::string_view::npos ? t.size() : end + 2;
    } else if (c == '"' && raw_string_start(t, i)) {
      end = raw_string_end(t, i);
      blank(out, i + 1, end - 1);
      i = end;
      line_start = false;
      continue;
    } else if (c == '"' || (c == '\'' && !digit_separator(t, i))) {
      end = literal_end(t, i);
      blank(out, i + 1, end - 1);  // the quotes stay: `extern "C"` reads as `extern ""`
      i = end;
      line_start = false;
      continue;
    }
    if (end > i) {
      blank(out, i, end);
      i = end;
      continue;
    }
    if (c == '\n') {
      line_start = true;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      line_start = false;
    }
    ++i;
  }
  return out;
}

namespace {

enum class Kind { kNamespace, kClass, kFunction, kOther };

struct Scope {
  Kind kind;
  int line;
  std::string name;
};

std::string trim(std::string_view s) {
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b])) != 0) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])) != 0) --e;
  return std::string(s.substr(b, e - b));
}

bool starts_with_word(std::string_view s, std::string_view w) {
  return s.substr(0, w.size()) == w && (s.size() == w.size() || !ident_char(s[w.size()]));
}

// `h` without its leading `template <...>` clauses and `[[attributes]]`.
std::string without_prefixes(std::string h) {
  for (;;) {
    h = trim(h);
    if (starts_with_word(h, "template")) {
      std::size_t k = h.find('<');
      if (k == std::string::npos) return h;
      int depth = 0;
      for (; k < h.size(); ++k) {
        if (h[k] == '<') ++depth;
        if (h[k] == '>' && --depth == 0) break;
      }
      h = h.substr(k < h.size() ? k + 1 : h.size());
    } else if (h.rfind("[[", 0) == 0) {
      const std::size_t k = h.find("]]");
      h = k == std::string::npos ? std::string() : h.substr(k + 2);
    } else {
      return h;
    }
  }
}

// The position of the first `(` outside parentheses that opens a parameter list (not the `()`
// of `operator()`), or npos.
std::size_t parameters_open(const std::string& h) {
  for (std::size_t k = h.find('('); k != std::string::npos; k = h.find('(', k + 1)) {
    const std::string before = trim(h.substr(0, k));
    const bool call_operator = before.size() >= 8 && before.substr(before.size() - 8) == "operator";
    if (!call_operator) return k;
    k = h.find(')', k);
    if (k == std::string::npos) return k;
  }
  return std::string::npos;
}

// Whether `h` has, outside parentheses and brackets, an `=` of an initialiser (not `==`, `<=`,
// `operator=`).
bool has_initialiser(const std::string& h) {
  int depth = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const char c = h[k];
    if (c == '(' || c == '[') ++depth;
    if (c == ')' || c == ']') --depth;
    if (c != '=' || depth != 0) continue;
    const char prev = k > 0 ? h[k - 1] : ' ';
    const char next = k + 1 < h.size() ? h[k + 1] : ' ';
    if (next == '=' || prev == '=' || prev == '!' || prev == '<' || prev == '>') continue;
    const std::string before = trim(h.substr(0, k));
    if (before.size() >= 8 && before.substr(before.size() - 8) == "operator") continue;
    if (before.find("operator") != std::string::npos && !ident_char(before.back())) continue;
    return true;
  }
  return false;
}

// Whether a class key (class, struct, union, enum) stands as a word in `s`.
bool has_class_key(std::string_view s) {
  std::size_t k = 0;
  while (k < s.size()) {
    if (!ident_char(s[k])) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < s.size() && ident_char(s[e])) ++e;
    const std::string_view w = s.substr(k, e - k);
    if (w == "class" || w == "struct" || w == "union" || w == "enum") return true;
    k = e;
  }
  return false;
}

// Whether the parameter list closing before `from` is followed by a constructor's member
// initialisers (a lone `:` outside parentheses).
bool has_member_initialisers(const std::string& h, std::size_t from) {
  int depth = 0;
  for (std::size_t k = from; k < h.size(); ++k) {
    const char c = h[k];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (c != ':' || depth != 0) continue;
    if ((k + 1 < h.size() && h[k + 1] == ':') || (k > 0 && h[k - 1] == ':')) continue;
    return true;
  }
  return false;
}

// The function's name: what stands before its parameters; a macro (`TEST(A, B)`) with them.
std::string function_name(const std::string& h, std::size_t open) {
  std::size_t b = open;
  while (b > 0 && std::isspace(static_cast<unsigned char>(h[b - 1])) != 0) --b;
  const std::size_t e = b;
  const std::size_t op = h.rfind("operator", e);  // operator==, operator new, operator T
  if (op != std::string::npos && (op == 0 || !ident_char(h[op - 1])) &&
      (trim(h.substr(op + 8, e - op - 8)) == "()" ||
       h.substr(op, e - op).find_first_of("(),;") == std::string::npos)) {
    b = op;
  }
  while (b > 0 && (ident_char(h[b - 1]) || h[b - 1] == ':' || h[b - 1] == '~')) --b;
  std::string name = h.substr(b, e - b);
  bool macro = name.size() >= 3;
  for (const char c : name) {
    if (std::islower(static_cast<unsigned char>(c)) != 0 || c == ':') macro = false;
  }
  if (macro) {
    const std::size_t close = h.find(')', open);
    std::string args = h.substr(open, close == std::string::npos ? close : close - open + 1);
    std::string squeezed;
    for (const char c : args) {
      if (std::isspace(static_cast<unsigned char>(c)) != 0) {
        if (!squeezed.empty() && squeezed.back() != ' ') squeezed += ' ';
      } else {
        squeezed += c;
      }
    }
    name += squeezed;
  }
  return name;
}

// What the brace after `header` opens, at namespace or class scope.
Scope classify(const std::string& header, int line) {
  const std::string h = without_prefixes(header);
  if (starts_with_word(h, "namespace") || starts_with_word(h, "inline") ||
      starts_with_word(h, "extern")) {
    if (h.find('(') == std::string::npos) return {Kind::kNamespace, line, ""};
  }
  const std::size_t open = parameters_open(h);
  if (has_class_key(h.substr(0, open))) return {Kind::kClass, line, ""};
  if (open == std::string::npos || has_initialiser(h)) return {Kind::kOther, line, ""};
  const std::size_t close = h.find(')', open);
  if (close == std::string::npos) return {Kind::kOther, line, ""};
  const char last = h.empty() ? ' ' : h.back();
  if (has_member_initialisers(h, close + 1) && (ident_char(last) || last == '>')) {
    return {Kind::kOther, line, ""};  // a member's brace initialiser: `x_{a}`
  }
  return {Kind::kFunction, line, function_name(h, open)};
}

// Whether `header` ends with an access specifier's `public`, `protected` or `private`.
bool access_specifier(const std::string& header) {
  const std::string h = trim(header);
  return h == "public" || h == "protected" || h == "private";
}

}  // namespace

std::vector<FunctionSpan> function_spans(std::string_view text) {
  const std::string code = code_only(text);
  std::vector<FunctionSpan> spans;
  std::vector<Scope> stack;
  std::string header;
  int line = 1;
  const auto at_container = [&] {
    return stack.empty() || stack.back().kind == Kind::kNamespace ||
           stack.back().kind == Kind::kClass;
  };
  for (std::size_t i = 0; i < code.size(); ++i) {
    const char c = code[i];
    if (c == '\n') ++line;
    if (!at_container()) {
      if (c == '{') stack.push_back({Kind::kOther, line, ""});
      if (c == '}' && !stack.empty()) {
        const Scope s = stack.back();
        stack.pop_back();
        if (s.kind == Kind::kFunction) {
          spans.push_back({s.name, s.line, line - s.line});
          header.clear();
        } else if (at_container()) {
          header += "{}";  // a datum's or a member's initialiser: the declaration goes on
        }
      }
      continue;
    }
    if (c == '{') {
      stack.push_back(classify(header, line));
      if (stack.back().kind != Kind::kOther) header.clear();
    } else if (c == '}') {
      if (!stack.empty()) stack.pop_back();
      header.clear();
    } else if (c == ';') {
      header.clear();
    } else if (c == ':' && (i + 1 == code.size() || code[i + 1] != ':') &&
               (i == 0 || code[i - 1] != ':') && access_specifier(header)) {
      header.clear();
    } else {
      header += c;
    }
  }
  return spans;
}

}  // namespace panservo::habits
