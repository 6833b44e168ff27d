// Runs a command the way a user does, for the tests of the panservo executable.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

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

// Starts `args` (args[0] is the program's path) with stdout and stderr to `log`; the pid, or -1.
inline pid_t spawn_process(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

// Sends `sig` to `pid` and waits up to `timeout` for it to exit; past that it is killed
// (SIGKILL) and reaped. The wait status, or -1 when it had to be killed.
inline int signal_and_wait(pid_t pid, int sig, std::chrono::seconds timeout) {
  kill(pid, sig);
  int st = 0;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (waitpid(pid, &st, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return st;
}

// Writes `text` to the file (made or replaced); false when it cannot.
inline bool write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  return !out.fail();
}

#ifdef PANSERVO_SOURCE_DIR
// The scene of the paper's model example, which most command tests run.
inline const std::string kModelScene =
    std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml";
#endif

// The folder `name` in the temporary directory, removed with what it held (not made).
inline std::string fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  return d.string();
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace panservo::test
