// Runs a command the way a user does, for the tests of the panservo executable.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace panservo::test {

struct CmdRun {
  int status;       // exit status, -1 when it did not exit normally
  std::string out;  // stdout and stderr
};

// Runs `cmd` through the shell with stderr joined to stdout.
inline CmdRun run_command(const std::string& cmd) {
  CmdRun r{-1, {}};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// `panservo ARGS` from this build.
inline CmdRun panservo(const std::string& args) {
  return run_command(std::string(PANSERVO_BINARY_DIR) + "/panservo " + args);
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace panservo::test
