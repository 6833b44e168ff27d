// Subcommands of the panservo executable register themselves here.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace panservo {

// Exit statuses of every subcommand.
inline constexpr int kExitOk = 0, kExitRuntime = 1, kExitUsage = 2;

struct Subcommand {
  // Adds the subcommand's options to `sub`; returns the function to run once parsed.
  using Setup = std::function<std::function<int()>(CLI::App& sub)>;
  Subcommand(const char* name, const char* help, Setup setup);
};

}  // namespace panservo
