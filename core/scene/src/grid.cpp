#include "panservo/scene/grid.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "panservo/scene/section.hpp"

namespace panservo {

namespace {

[[noreturn]] void refuse(std::string_view spec, const std::string& why) {
  throw SceneError("--grid " + truncated(spec) + ": " + why);
}

bool number(const std::string& text, double* v) {
  char* end = nullptr;
  *v = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(*v);
}

}  // namespace

std::vector<std::string> split_fields(std::string_view s, char sep) {
  std::vector<std::string> out;
  std::size_t at = 0;
  for (std::size_t next; (next = s.find(sep, at)) != std::string_view::npos; at = next + 1)
    out.emplace_back(s.substr(at, next - at));
  out.emplace_back(s.substr(at));
  return out;
}

GridAxis parse_grid_axis(std::string_view spec) {
  if (spec.find_first_of(" \t\n") != std::string_view::npos)
    refuse(spec, "write it without spaces, e.g. nf.kind=new,kr");
  const auto eq = spec.find('=');
  if (eq == std::string_view::npos || eq == 0)
    refuse(spec, "expected KEY=LO:HI:N, KEY=LO:HI:N:log or KEY=V1,V2,...");
  GridAxis a;
  a.spec = std::string(spec);
  a.key = std::string(spec.substr(0, eq));
  const std::string_view rhs = spec.substr(eq + 1);
  const auto ref = find_param(a.key);
  if (!ref) refuse(spec, "unknown key " + truncated(a.key) + " (panservo params lists them)");
  a.info = &ref->info();
  if (!a.info->scalar())
    refuse(spec, a.key + " is not a number or a choice; it cannot be a grid axis");
  const bool choice = a.info->type == ParamType::choice;
  const std::vector<std::string> range = split_fields(rhs, ':');
  if (range.size() >= 3) {
    if (choice)
      refuse(spec, a.key + " is a choice: list its values, e.g. " + a.key + "=" +
                       std::string(a.info->choices[0]) + "," + std::string(a.info->choices.back()));
    if (range.size() > 4 || (range.size() == 4 && range[3] != "log"))
      refuse(spec, "expected LO:HI:N or LO:HI:N:log");
    double lo, hi, n;
    if (!number(range[0], &lo) || !number(range[1], &hi) || !number(range[2], &n))
      refuse(spec, "LO, HI and N must be numbers");
    if (n < 1 || n != std::floor(n) || n > 1e6)
      refuse(spec, "N must be a whole number in [1, 1e6]");
    const bool log = range.size() == 4;
    if (log && !(lo > 0 && hi > 0) && !(lo < 0 && hi < 0))
      refuse(spec, "a log range cannot reach or cross 0");
    const auto count = static_cast<std::size_t>(n);
    for (std::size_t k = 0; k < count; ++k) {
      const double s = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
      a.values.push_back(log ? lo * std::pow(hi / lo, s) : lo + s * (hi - lo));
    }
    if (count > 1) a.values.back() = hi;  // exactly, whatever the rounding
  } else if (range.size() == 1) {
    for (const std::string& item : split_fields(rhs, ',')) {
      double v;
      if (choice) {
        const int i = a.info->choice_index(item);
        if (i < 0) {
          std::string why = "'" + truncated(item);
          why += "': ";
          why += a.info->check(-1);
          refuse(spec, why);
        }
        v = i;
      } else if (!number(item, &v)) {
        refuse(spec, "'" + truncated(item) + "' is not a number");
      }
      a.values.push_back(v);
    }
  } else {
    refuse(spec, "expected LO:HI:N, LO:HI:N:log or V1,V2,...");
  }
  for (double v : a.values)
    if (const std::string why = a.info->check(v); !why.empty()) {
      std::ostringstream os;
      os << a.key << " = " << v << ": " << why;
      refuse(spec, os.str());
    }
  return a;
}

std::uint64_t grid_cell_count(const std::vector<GridAxis>& axes, std::uint64_t limit) {
  std::uint64_t n = 1;
  for (const GridAxis& a : axes) {
    if (a.values.empty()) return 0;
    if (n > limit / a.values.size())
      throw SceneError("the grid has more than " + std::to_string(limit) + " cells");
    n *= a.values.size();
  }
  return n;
}

std::vector<std::pair<std::string, double>> grid_cell(const std::vector<GridAxis>& axes,
                                                      std::uint64_t i) {
  std::vector<std::pair<std::string, double>> out(axes.size());
  for (std::size_t k = axes.size(); k-- > 0;) {
    const std::uint64_t n = axes[k].values.size();
    out[k] = {axes[k].key, axes[k].values[i % n]};
    i /= n;
  }
  return out;
}

Scene apply_grid_cell(const Scene& base, const std::vector<GridAxis>& axes, std::uint64_t i) {
  Scene s = base;
  for (const auto& [key, v] : grid_cell(axes, i))
    if (const std::string why = set_param(s, key, v); !why.empty())
      throw SceneError(key + " = " + std::to_string(v) + ": " + why);
  return s;
}

}  // namespace panservo
