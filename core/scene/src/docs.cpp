#include "panservo/scene/docs.hpp"
#include <cmath>

#include <set>
#include <sstream>

#include "panservo/scene/section.hpp"

namespace panservo {

namespace {

constexpr std::string_view kBegin = "<!-- params ", kEnd = "<!-- end params -->";

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string type_of(const ParamInfo& p) {
  switch (p.type) {
    case ParamType::real:
    case ParamType::integer: {
      std::string t = p.type == ParamType::real ? "number" : "integer";
      const ParamRange& r = p.range;
      const bool lo = std::isfinite(r.lo), hi = std::isfinite(r.hi);
      if (lo && hi)
        return t + " in " + (r.lo_open ? "(" : "[") + number(r.lo) + ", " + number(r.hi) +
               (r.hi_open ? ")" : "]");
      if (lo) return t + (r.lo_open ? " > " : " >= ") + number(r.lo);
      if (hi) return t + (r.hi_open ? " < " : " <= ") + number(r.hi);
      return t;
    }
    case ParamType::choice: {
      std::string t;
      for (std::size_t i = 0; i < p.choices.size(); ++i)
        t += (i == 0                      ? ""
              : i + 1 == p.choices.size() ? " or "
                                          : ", ") +
             std::string("`\"") + std::string(p.choices[i]) + "\"`";
      return t;
    }
    case ParamType::text:
      return "string";
    case ParamType::vector:
      return "array of " + std::to_string(p.size) + " numbers";
    case ParamType::polygon:
      return "polygon";
    case ParamType::table_array:
      return "array of tables";
  }
  return "?";
}

std::string default_of(const ParamInfo& p) {
  if (p.flags & kRequired) return "required";
  switch (p.type) {
    case ParamType::choice:
      return "`\"" + std::string(p.choices[static_cast<std::size_t>(p.def)]) + "\"`";
    case ParamType::text:
      return p.def_text.empty() ? "" : "`\"" + std::string(p.def_text) + "\"`";
    case ParamType::vector: {
      std::string zeros;
      for (std::size_t i = 0; i < p.size; ++i) zeros += i ? ", 0" : "0";
      return "[" + zeros + "]";
    }
    case ParamType::polygon:
    case ParamType::table_array:
      return "none";
    default:
      return number(p.def);
  }
}

bool starts_with_table(std::string_view key, const std::vector<std::string>& tables) {
  if (tables.empty()) return true;
  for (const std::string& t : tables)
    if (key.size() > t.size() && key.compare(0, t.size(), t) == 0 &&
        (key[t.size()] == '.' || key[t.size()] == '['))
      return true;
  return false;
}

struct Block {
  std::size_t begin, body, end;  // marker start, text after the marker line, end marker start
  std::string section;
  std::vector<std::string> tables;
};

std::vector<Block> blocks(std::string_view page) {
  std::vector<Block> out;
  for (std::size_t at = page.find(kBegin); at != std::string_view::npos;
       at = page.find(kBegin, at + 1)) {
    const std::size_t close = page.find("-->", at);
    const std::size_t end = page.find(kEnd, at);
    if (close == std::string_view::npos || end == std::string_view::npos) break;
    std::istringstream words(
        std::string(page.substr(at + kBegin.size(), close - at - kBegin.size())));
    Block b{at, page.find('\n', close) + 1, end, {}, {}};
    words >> b.section;
    for (std::string w; words >> w;) b.tables.push_back(w);
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace

std::string params_markdown(std::string_view section, const std::vector<std::string>& tables) {
  const Section* s = find_section(section);
  if (!s) return "(no section " + std::string(section) + ")\n";
  std::string out =
      "| key | type | default | unit | enters | live | meaning |\n|---|---|---|---|---|---|---|\n";
  for (const ParamInfo* p : s->params()) {
    if (!starts_with_table(p->key, tables)) continue;
    out += "| `" + std::string(p->key) + "` | " + type_of(*p) + " | " + default_of(*p) + " | " +
           std::string(p->unit) + " | " + std::string(p->equation) + " | " +
           (p->live() ? "yes" : "") + " | " + std::string(p->help) + " |\n";
  }
  return out;
}

std::vector<std::string> check_params_doc(std::string_view page) {
  std::vector<std::string> problems;
  std::set<std::string> listed;
  for (const Block& b : blocks(page)) {
    const std::string want = params_markdown(b.section, b.tables);
    if (page.substr(b.body, b.end - b.body) != want)
      problems.push_back("block \"params " + b.section +
                         "\" differs from the table; it should read:\n" + want);
    if (const Section* s = find_section(b.section))
      for (const ParamInfo* p : s->params())
        if (starts_with_table(p->key, b.tables)) listed.insert(std::string(p->key));
  }
  for (const ParamRef& p : all_params())
    if (!listed.count(std::string(p.info().key)))
      problems.push_back("no block lists " + std::string(p.info().key) + " (section " +
                         std::string(p.section->name()) + ")");
  return problems;
}

std::string update_params_doc(std::string_view page) {
  std::string out;
  std::size_t at = 0;
  for (const Block& b : blocks(page)) {
    out += page.substr(at, b.body - at);
    out += params_markdown(b.section, b.tables);
    at = b.end;
  }
  out += page.substr(at);
  return out;
}

}  // namespace panservo
