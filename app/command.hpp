// Subcommands of the panservo executable register themselves here.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

namespace panservo {

// Exit statuses of every subcommand (README.md): 0 success, 1 a runtime failure (the run could
// not be done or finished as asked: a write failed, no EGL, a port failed mid-run), 2 bad usage
// or input (an option, a scene, a --set, a port that is missing or not a terminal, a trace to
// replay), refused before any work. `check` adds its own 1 and 3 (docs/regression.md).
inline constexpr int kExitOk = 0, kExitRuntime = 1, kExitUsage = 2;

// A number option's check: finite and in [lo, hi], or (lo, hi] when `open_lo`. CLI11's
// PositiveNumber and NonNegativeNumber let nan and inf through.
inline CLI::Validator finite_in(double lo, double hi, bool open_lo = false) {
  std::ostringstream desc;
  desc << (open_lo ? "(" : "[") << lo << ", " << hi << "]";
  return CLI::Validator(
      [=](std::string& text) {
        double v = 0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        std::ostringstream os;
        os << "'" << text.substr(0, 40) << (text.size() > 40 ? "...'" : "'");
        if (used == 0 || used != text.size() || !std::isfinite(v))
          return os.str() + " is not a finite number";
        if (v < lo || v > hi || (open_lo && v == lo)) {
          os << " is outside " << (open_lo ? "(" : "[") << lo << ", " << hi << "]";
          return os.str();
        }
        return std::string();
      },
      desc.str());
}

// A whole number from `text` (all of it) into `out` when it lies in [lo, hi]: read as 64 bits
// and range-checked before any narrowing, so 4294967297 is not 1. False otherwise.
template <class Int>
bool parse_whole(std::string_view text, long long lo, long long hi, Int& out) {
  long long v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || v < lo || v > hi)
    return false;
  out = static_cast<Int>(v);
  return true;
}

// A whole-number option's check on its text, before CLI11 converts it (which saturates
// 18446744073709551616 to 2^63 - 1): a whole number in [lo, hi].
inline CLI::Validator whole_in(long long lo, long long hi) {
  return CLI::Validator(
      [=](std::string& text) {
        long long v = 0;
        if (parse_whole(text, lo, hi, v)) return std::string();
        return "'" + text.substr(0, 40) + (text.size() > 40 ? "...'" : "'") +
               " is not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
      },
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

struct Subcommand {
  // Adds the subcommand's options to `sub`; returns the function to run once parsed.
  using Setup = std::function<std::function<int()>(CLI::App& sub)>;
  Subcommand(const char* name, const char* help, Setup setup);
};

}  // namespace panservo
